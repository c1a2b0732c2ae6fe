// The real external example of issue 21: the Debian package's LAMMPS (`lmp`, installed by
// scripts/setup.sh) runs the small dry bed of in.vibrated_bed (300 beads, 2D, units si, settled,
// then the base vibrated with fix wall/gran ... wiggle; about 2 s of CPU), `voidwave import
// lammps` reads its dump, and
//  (a) the imported φ(z) of every frame is the sphere–slab volume computed here from the dump's
//      positions with the cap formula (not the library's kernel);
//  (b) in the settled frame −σ_zz (contact + kinetic) at mid-height is the weight of the beads
//      above per area;
//  (c) `voidwave fit --method stress` fits the vibrated import.
// Without lmp on PATH the test fails: setup installs it, so a missing one is a broken set-up.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "voidwave/common/analysis.hpp"

namespace voidwave {
namespace {
namespace fs = std::filesystem;

std::string find_lammps() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    for (const char* name : {"lmp", "lmp_serial", "lmp_mpi"})
      if (!dir.empty() && ::access((fs::path(dir) / name).c_str(), X_OK) == 0)
        return (fs::path(dir) / name).string();
  return "";
}

struct Frame {
  long step;
  std::vector<double> y;  // vertical (2D LAMMPS run: y up)
  double mass = 0.0;
};

// The dump read here on its own terms (whitespace tokens under the ATOMS header).
std::vector<Frame> read_frames(const fs::path& file) {
  std::ifstream in(file);
  std::vector<Frame> frames;
  for (std::string line; std::getline(in, line);) {
    if (line != "ITEM: TIMESTEP") continue;
    Frame f;
    std::string n, item;
    std::getline(in, line), f.step = std::stol(line);
    std::getline(in, line), std::getline(in, n);
    for (int k = 0; k < 4; ++k) std::getline(in, line);
    std::getline(in, line);
    std::istringstream h(line);
    std::vector<std::string> names;
    for (std::string w; h >> w;) names.push_back(w);
    const auto col = [&](const std::string& c) {
      return std::find(names.begin(), names.end(), c) - names.begin() - 2;
    };
    for (long i = 0; i < std::stol(n); ++i) {
      std::getline(in, line);
      std::istringstream s(line);
      std::vector<double> v;
      for (double x; s >> x;) v.push_back(x);
      f.y.push_back(v[col("y")]);
      f.mass = v[col("mass")];
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

// Volume of a sphere (radius r, centre c) below the plane at z: the cap of height h = z − c + r,
// π h² (3r − h)/3, clipped to [0, 4/3 π r³].
double below(double r, double c, double z) {
  const double h = std::clamp(z - c + r, 0.0, 2.0 * r);
  return std::numbers::pi * h * h * (3.0 * r - h) / 3.0;
}

TEST(ImportLammpsExternal, DebianLammpsBedImportsWithExactSlabsWeightAndAStressFit) {
  const std::string lmp = find_lammps();
  ASSERT_FALSE(lmp.empty())
      << "no lmp, lmp_serial or lmp_mpi on PATH: scripts/setup.sh installs the Debian "
         "package lammps";
  const fs::path dir =
      fs::temp_directory_path() / ("voidwave-lammps-external-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string source = VOIDWAVE_IMPORT_DATA_DIR;
  const std::string cmd =
      "cd '" + dir.string() + "' && '" + lmp + "' -in '" + source +
      "/in.vibrated_bed' -log log.lammps -screen none -var dump dump.txt > lmp.out 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "LAMMPS failed: " << cmd << " (see " << dir / "lmp.out"
                                         << ")";

  const auto r = test_support::run({"import", "lammps", (dir / "dump.txt").string(), "--scene",
                                    source + "/vibrated_bed.toml", "--out", (dir / "run").string(),
                                    "--vertical", "y", "--discard", "0.4", "--lammps-input",
                                    (dir / "log.lammps").string()});
  ASSERT_EQ(r.code, 0) << r.err;

  // (a) φ(z) of every imported frame against the cap formula: W = d (2D bed), width 15 mm,
  // slabs of 2 mm up to the box top (0.08 m). Agreement to the CSV's 9 significant digits
  // (%.9g, a relative rounding <= 5e-9): the kernels themselves agree to ~1e-15.
  const double d = 1.0e-3, r0 = 0.5 * d, width = 0.015, dz = 2.0e-3, g = 9.81;
  const std::vector<Frame> frames = read_frames(dir / "dump.txt");
  std::map<long, const Frame*> by_step;
  for (const Frame& f : frames) by_step[f.step] = &f;
  const CsvTable t = read_csv(dir / "run" / "fields.csv");
  const int cs = t.column("step", "f"), ct = t.column("time", "f"), cz = t.column("height", "f"),
            cp = t.column("solid_fraction", "f"), ck = t.column("stress_zz_kinetic", "f"),
            cc = t.column("stress_zz_contact", "f");
  std::size_t compared = 0;
  for (const auto& row : t.rows) {
    const Frame& f = *by_step.at(static_cast<long>(row[cs]));
    const double z1 = row[cz] - 0.5 * dz, z2 = row[cz] + 0.5 * dz;
    double volume = 0.0;
    for (double y : f.y) volume += below(r0, y, z2) - below(r0, y, z1);
    const double phi = volume / (width * d * dz);
    ASSERT_NEAR(row[cp], phi, 5e-9 * phi + 1e-300) << "step " << row[cs] << " height " << row[cz];
    ++compared;
  }
  EXPECT_EQ(compared, 101u * 40u);  // 101 frames from t = 0.4 s, 40 slabs

  // (b) The settled frame (time 0, the base still): static equilibrium across the plane z gives
  // −σ_zz(z) = (weight of the beads with centres above z) / (width W); averaged over the slab
  // [z1, z2] each bead counts with the fraction of the slab below its centre. LAMMPS splits each
  // contact's virial half to each bead (deposited here over the bead's volume) where the exact
  // plane stress spreads it along the branch vector: both have the same first moment, so they
  // differ only through the layering of the beads within a bead of the slab faces; over this
  // bed's interior 2 mm slabs that difference is at most 4.5 % (slab at 5 mm; 0.2 % at mid-height),
  // hence 5 %. The kinetic part is ~1e-17 Pa (kinetic energy 1e-19 J after the damped settle).
  const Frame& settled = *by_step.at(32000);
  const double top = *std::max_element(settled.y.begin(), settled.y.end()) + r0;
  const int mid = static_cast<int>(std::floor(0.5 * top / dz));
  const auto& row = t.rows.at(static_cast<std::size_t>(mid));
  ASSERT_EQ(row[ct], 0.0);
  const double z1 = mid * dz;
  double weight = 0.0;
  for (double y : settled.y) weight += settled.mass * g * std::clamp((y - z1) / dz, 0.0, 1.0);
  const double expected = weight / (width * d), measured = -(row[ck] + row[cc]);
  EXPECT_NEAR(measured, expected, 0.05 * expected) << "mid-height slab " << row[cz] << " m";
  std::ifstream summary(dir / "run" / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(summary);
  EXPECT_NEAR(j["settle"]["solid_fraction"].get<double>(), 0.55, 0.03);  // a random 2D bed in W = d

  // (c) The stress fit on the vibrated import: converges, finite estimates and errors.
  const auto fit = test_support::run({"fit", (dir / "run").string(), "--method", "stress", "--out",
                                      (dir / "closures.toml").string(), "--discard", "0.1"});
  ASSERT_EQ(fit.code, 0) << fit.err << fit.out;
  EXPECT_TRUE(fs::exists(dir / "closures.toml"));
  int estimates = 0;
  std::istringstream lines(fit.out);
  for (std::string line; std::getline(lines, line);) {
    if (!line.starts_with("  closures.")) continue;
    std::istringstream s(line);
    std::string key, pm;
    double value = NAN, error = NAN;
    s >> key >> value >> pm >> error;
    EXPECT_TRUE(std::isfinite(value) && std::isfinite(error) && error > 0.0) << line;
    ++estimates;
  }
  EXPECT_GE(estimates, 2) << fit.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace voidwave
