// DEM coarse-graining into slab fields (dem/coarse_grain.hpp) and its outputs.
#include "voidwave/dem/coarse_grain.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>

#include "cli.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/dem/initial_conditions.hpp"
#include "voidwave/dem/output.hpp"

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

TEST(CoarseGrain, KineticStressOfTwoOpposedBeads) {
  // Two beads in the middle of one 4 mm slab moving at +-v: mean 0, sigma_zz^k = -2 m v^2 / V.
  ParticleSet p;
  p.add(5e-3, 2e-3);
  p.add(10e-3, 2e-3);
  p.velocity_z = {0.01, -0.01};
  const double d = 1e-3, rho = 2500.0, w = 0.02, depth = 1e-3, dz = 4e-3;
  const auto profile = slab_profile(p, d, w, depth, dz, 8e-3);
  const auto k = slab_kinetic_stress_zz(p, d, rho, w, depth, dz, profile);
  const double m = rho * std::numbers::pi * d * d * d / 6.0;
  ASSERT_EQ(k.size(), 2u);
  EXPECT_NEAR(profile[0].particle_velocity, 0.0, 1e-18);
  EXPECT_NEAR(k[0], -2.0 * m * 1e-4 / (w * depth * dz), 1e-12 * m * 1e-4 / (w * depth * dz));
  EXPECT_EQ(k[1], 0.0);
}

// The contact virial of a settled frictionless bed (PHYSICS.md §8): in static equilibrium the
// virial theorem gives sum_c f_z l_z = sum_i m g (z_i - z_b) (no wall can carry weight
// without friction), so sum_j (-sigma^c_zz,j) V = m g sum_i (z_i - z_b); and the stress at
// mid-height is the weight of the beads above per area (the slab containing the mid plane
// within the spread of one bead layer).
TEST(CoarseGrain, ContactStressOfASettledBedCarriesItsWeight) {
  DemParameters par;
  par.contact.normal_stiffness = 1000.0;
  par.contact.restitution = 0.5;
  par.contact.friction_coefficient = 0.0;
  par.container.width = 0.02;
  par.container.height = 0.05;
  LatticeParameters lat;
  lat.count = 320;
  DemSystem bed(par, loose_lattice(lat), {1, 100});
  const SettleReport r = settle(bed, {1e-12, 20000, 40});
  ASSERT_TRUE(r.settled);
  const double dz = 2e-3, depth = 1e-3;
  const std::size_t slabs = 25;
  const std::vector<double> s = bed.contact_stress_zz(dz, slabs, depth);
  const double volume = par.container.width * depth * dz;
  const ParticleSet p = bed.particles();
  const double m = par.particles.density * std::numbers::pi * 1e-9 / 6.0, g = 9.81;
  double virial = 0.0, expected = 0.0;
  for (double v : s) virial += -v * volume;
  for (double z : p.z) expected += m * g * z;  // z_b = 0
  // The residual kinetic energy (< 1e-12 J) leaves the bed in equilibrium to ~1e-4.
  EXPECT_NEAR(virial, expected, 1e-3 * expected);
  // Slab 5 (10-12 mm): the beads above its centre weigh -sigma_zz there, to a bead layer.
  double above = 0.0;
  for (double z : p.z) above += z > 11e-3 ? m * g : 0.0;
  const double per_area = above / (par.container.width * depth);
  const double layer = m * g * 16 / (par.container.width * depth);  // 16 beads per row
  EXPECT_NEAR(-s[5], per_area, layer) << "weight above " << per_area << " Pa";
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
  const auto dir =
      std::filesystem::temp_directory_path() / ("voidwave_cg_" + std::to_string(::getpid()));
  std::ostringstream out, err;
  ASSERT_EQ(run_cli({"dem", VOIDWAVE_SCENES_DIR "/dry-bed.toml", "--set", "dem.duration=0.2",
                     "--set", "dem.field_interval=0.005", "--set", "dem.probe_heights=[0.006]",
                     "--set", "dem.png_interval=0", "--out", dir.string()},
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

namespace voidwave::dem {
namespace {

// The dispersion pipeline of `voidwave analyze` on synthetic snapshots (issue 6): 400 random
// walkers (steps of sigma = 30 um per 0.05 s frame, D = sigma^2 / (2 dt) = 9e-9 m^2/s per
// axis) on a 4 mm lattice (rms excursion 0.4 mm: no two meet), the whole bed oscillating by 1.5 mm
// at 2 Hz (the piston's motion, which the centre-of-mass reference removes) and moving at a known
// velocity (read back in the frames). 200 frames, D fitted over lags 1-3 s: the MSD of 400 walkers
// over ~50 independent windows is within ~3 %; 10 % allowed.
TEST(Analysis, DispersionOfRandomWalkersAndFramesFromSnapshots) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("voidwave_disp_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "snapshots");
  DemParameters par;
  par.contact.normal_stiffness = 1000.0;
  par.container.width = 0.1;
  par.container.height = 0.2;
  par.integration.initial_overlap_tolerance = 4.9e-4;  // should two walkers meet
  const int n = 400, frames = 200;
  const double sigma = 30e-6, dt = 0.05;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> step(0.0, sigma);
  std::vector<double> x(n), z(n);
  for (int i = 0; i < n; ++i) x[i] = 10e-3 + 4e-3 * (i % 20), z[i] = 20e-3 + 4e-3 * (i / 20);
  std::vector<std::pair<double, std::string>> pvd;
  for (int k = 0; k < frames; ++k) {
    ParticleSet p;
    const double offset = 1.5e-3 * std::sin(2.0 * std::numbers::pi * 2.0 * k * dt);
    for (int i = 0; i < n; ++i) {
      p.add(x[i], z[i] + offset);
      p.velocity_x.back() = 0.001 * i;
      p.velocity_z.back() = -0.002;
      x[i] += step(rng), z[i] += step(rng);
    }
    DemSystem frame(par, p, {1, 100});
    const std::string name = "snapshots/s" + std::to_string(k) + ".vtp";
    std::ofstream(dir / name) << particles_vtp(frame);
    pvd.emplace_back(k * dt, name);
  }
  std::ofstream(dir / "particles.pvd") << pvd_collection(pvd);
  AnalysisOptions o;
  o.discard = 0.0;
  o.dispersion_min_lag = 1.0;
  o.dispersion_max_lag = 3.0;
  o.frames_start = 0.5;
  o.frames_step = 0.05;
  o.frames_count = 2;
  nlohmann::json summary;
  AnalysisFiles files;
  analyze_particles(dir, o, summary, files);
  for (const auto& [path, text] : files) write_file_atomically(path, text);
  const double d = sigma * sigma / (2.0 * dt);
  EXPECT_NEAR(summary["dispersion"]["coefficient_x"].get<double>(), d, 0.1 * d);
  EXPECT_NEAR(summary["dispersion"]["coefficient_z"].get<double>(), d, 0.1 * d);
  // Frame 1: the snapshot at 0.55 s, with the velocities as written.
  const CsvTable f = read_csv(dir / "analysis" / "frame_1.csv");
  ASSERT_EQ(f.rows.size(), static_cast<std::size_t>(n));
  EXPECT_DOUBLE_EQ(f.rows[7][f.column("velocity_x", "frame_1.csv")], 0.007);
  EXPECT_DOUBLE_EQ(f.rows[7][f.column("velocity_z", "frame_1.csv")], -0.002);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace voidwave::dem
