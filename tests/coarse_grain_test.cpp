// DEM coarse-graining into slab fields (dem/coarse_grain.hpp) and its outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <unistd.h>

#include "cli.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/dem/coarse_grain.hpp"

namespace voidwave::dem {
namespace {

TEST(CoarseGrain, SphereSlabVolumesAddUpToTheSphere) {
  // Exact formula: the slices of one sphere sum to 4/3 pi r^3 to round-off; half-space: half.
  const double r = 0.5e-3, zc = 3.3e-3, sphere = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  double sum = 0.0;
  for (int j = 0; j < 10; ++j) sum += sphere_slab_volume(r, zc, j * 0.7e-3, (j + 1) * 0.7e-3);
  EXPECT_NEAR(sum, sphere, 1e-14 * sphere);
  EXPECT_NEAR(sphere_slab_volume(r, zc, zc, 1.0), 0.5 * sphere, 1e-14 * sphere);
  EXPECT_EQ(sphere_slab_volume(r, zc, zc + r, 1.0), 0.0);
}

TEST(CoarseGrain, SlabProfileOfALatticeConservesVolumeAndVelocity) {
  // 20 x 10 spheres (d = 1 mm) at random-ish heights in a 2 cm x 1 mm slab, all moving up at
  // 3 mm/s: sum of phi dz = total sphere volume / (width depth), v = 3 mm/s in every filled slab.
  ParticleSet p;
  for (int i = 0; i < 200; ++i) {
    p.x.push_back(1e-3 * (i % 20) + 0.5e-3);
    p.z.push_back(0.6e-3 + 1.13e-3 * (i / 20) + 0.1e-3 * std::sin(i));
    p.velocity_x.push_back(0.0);
    p.velocity_z.push_back(3e-3);
    p.spin.push_back(0.0);
  }
  const double d = 1e-3, width = 0.02, depth = 1e-3, dz = 2e-3;
  const std::vector<BandAverage> s = slab_profile(p, d, width, depth, dz, 0.02);
  double integral = 0.0;
  for (const BandAverage& b : s) {
    integral += b.solid_fraction * dz;
    if (b.solid_fraction > 0.0) {
      EXPECT_NEAR(b.particle_velocity, 3e-3, 1e-15);
    }
  }
  const double expected = 200 * std::numbers::pi * d * d * d / 6.0 / (width * depth);
  EXPECT_NEAR(integral, expected, 1e-13 * expected);
  const BandAverage all = band_average(p, d, width, depth, 0.0, 0.02);
  EXPECT_NEAR(all.solid_fraction * 0.02, expected, 1e-13 * expected);
}

TEST(CoarseGrain, DemRunWritesFieldsAndProbes) {
  // The dry vibrated bed (15 Hz) for 0.2 s, fields every 5 ms in 2 mm slabs of the 6 cm
  // container (30 slabs), one probe band inside the bed: 41 rows of each (t = 0 .. 0.2 s).
  const auto dir = std::filesystem::temp_directory_path() / ("voidwave_cg_" + std::to_string(::getpid()));
  std::ostringstream out, err;
  ASSERT_EQ(run_cli({"dem", VOIDWAVE_SCENES_DIR "/dry-bed.toml", "--set", "dem.duration=0.2", "--set",
                     "dem.field_interval=0.005", "--set", "dem.probe_heights=[0.006]", "--set", "dem.png_interval=0",
                     "--out", dir.string()},
                    out, err),
            0)
      << err.str();
  const CsvTable fields = read_csv(dir / "fields.csv"), probes = read_csv(dir / "probes.csv");
  EXPECT_EQ(fields.rows.size(), 41u * 30u);
  ASSERT_EQ(probes.rows.size(), 41u);
  const int phi = probes.column("solid_fraction", "probes.csv");
  for (const auto& r : probes.rows) {  // inside the bed at 6 mm: a packed bed's solid fraction
    EXPECT_GT(r[phi], 0.3);
    EXPECT_LT(r[phi], 0.8);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace voidwave::dem
