// `voidwave import lammps` on small hand-written dumps (issue 21): the fields against the exact
// sphere–slab volumes, the clock, the per-atom stress, the series order, and every bad input
// (exit 2, a message naming file, timestep, column or atom and the allowed values, nothing
// written).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/dem/coarse_grain.hpp"

namespace voidwave {
namespace {
namespace fs = std::filesystem;
using test_support::run;

constexpr double kD = 1.0e-3, kRho = 2500.0, kWidth = 0.004, kSlab = 1.0e-3;
const double kMass = kRho * std::numbers::pi * kD * kD * kD / 6.0;

struct Atom {
  long id;
  double x, y, z, vx, vy, vz;
  double szz = 0.0;  // c_s[3] [Pa m^3]
};

// One frame of `dump custom ... id x y z vx vy vz radius mass c_s[1..6]` (3D, z up).
std::string frame(long step, const std::vector<Atom>& atoms, const std::string& columns = "",
                  const char* bounds = "pp pp ff") {
  std::ostringstream s;
  s.precision(17);
  s << "ITEM: TIMESTEP\n"
    << step << "\nITEM: NUMBER OF ATOMS\n"
    << atoms.size() << "\nITEM: BOX BOUNDS " << bounds << "\n0 " << kWidth
    << "\n0 0.001\n-0.002 0.01\nITEM: ATOMS "
    << (columns.empty() ? "id x y z vx vy vz radius mass c_s[1] c_s[2] c_s[3] c_s[4] c_s[5] c_s[6]"
                        : columns)
    << "\n";
  for (const Atom& a : atoms) {
    s << a.id << ' ' << a.x << ' ' << a.y << ' ' << a.z;
    if (columns.find("vx") != std::string::npos || columns.empty()) s << ' ' << a.vx;
    if (columns.find("vy") != std::string::npos || columns.empty()) s << ' ' << a.vy;
    s << ' ' << a.vz << ' ' << 0.5 * kD << ' ' << kMass << " 0 0 " << a.szz << " 0 0 0\n";
  }
  return s.str();
}

const std::vector<Atom> kAtoms = {{1, 0.0005, 0.0005, 0.0005, 0.0, 0.0, 0.01, -2e-9},
                                  {2, 0.0015, 0.0005, 0.0012, 0.0, 0.0, -0.02, -1e-9},
                                  {3, 0.0030, 0.0005, 0.0031, 0.0, 0.0, 0.03, 0.0}};

class ImportLammps : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("voidwave-import-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    write("scene.toml",
          "[particles]\ndiameter = 1.0e-3\ndensity = 2500.0\n[channel]\nwidth = 0.004\n[dem]\n"
          "field_slab = 1.0e-3\nprobe_heights = [0.001]\nprobe_thickness = 1.0e-3\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // `voidwave import lammps FILES --scene --out run --units si --time-step 1e-5 EXTRA...`
  test_support::CliRun import(std::vector<std::string> files, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"import", "lammps"};
    for (const auto& f : files) args.push_back(f);
    for (const auto& a : {"--scene", "scene.toml", "--out", "run"}) args.push_back(a);
    args[args.size() - 3] = path("scene.toml");
    args.back() = path("run");
    if (std::find(extra.begin(), extra.end(), "--lammps-input") == extra.end() &&
        std::find(extra.begin(), extra.end(), "--units") == extra.end())
      extra.insert(extra.end(), {"--units", "si"});
    if (std::find(extra.begin(), extra.end(), "--lammps-input") == extra.end())
      extra.insert(extra.end(), {"--time-step", "1e-5"});
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args);
  }
  // A failed import leaves neither the run directory nor its temporary beside it.
  void expect_nothing_written() const {
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_EQ(e.path().filename().string().find("run"), std::string::npos) << e.path();
  }
  void expect_refused(const test_support::CliRun& r, const std::vector<std::string>& parts) const {
    EXPECT_EQ(r.code, 2) << r.err;
    for (const std::string& p : parts)
      EXPECT_NE(r.err.find(p), std::string::npos) << "missing '" << p << "' in: " << r.err;
    expect_nothing_written();
  }
  fs::path dir_;
};

TEST_F(ImportLammps, FieldsAreTheExactSlabVolumesOnTheDumpClock) {
  // Two frames 100 steps of 1e-5 s apart; --discard 0.001 s = step 100: the first frame is the
  // settled bed (left out of the fields), the second is time 0.
  std::vector<Atom> moved = kAtoms;
  for (Atom& a : moved) a.z += 1e-4;
  write("dump.txt", frame(0, kAtoms) + frame(100, moved) + frame(200, moved));
  const auto r = import({path("dump.txt")}, {"--discard", "0.001"});
  ASSERT_EQ(r.code, 0) << r.err;
  const CsvTable t = read_csv(dir_ / "run" / "fields.csv");
  const int time = t.column("time", "f"), z = t.column("height", "f"),
            phi = t.column("solid_fraction", "f"), contact = t.column("stress_zz_contact", "f"),
            step = t.column("step", "f");
  const std::size_t slabs = 10;  // from the base (z = 0) to the box top 0.01 m, 1 mm each
  ASSERT_EQ(t.rows.size(), 2 * slabs);
  EXPECT_EQ(t.rows[0][step], 100);
  EXPECT_EQ(t.rows[0][time], 0.0);
  EXPECT_NEAR(t.rows[slabs][time], 0.001, 1e-15);
  for (std::size_t j = 0; j < slabs; ++j) {
    const double z1 = static_cast<double>(j) * kSlab, z2 = z1 + kSlab;
    double volume = 0.0, stress = 0.0;
    for (const Atom& a : moved) {
      const double v = std::numbers::pi * kD * kD * kD / 6.0,
                   s = dem::sphere_slab_volume(0.5 * kD, a.z, z1, z2);
      volume += s, stress += s / v * a.szz;
    }
    const double cell = kWidth * kD * kSlab;  // channel.depth absent: W = d
    EXPECT_NEAR(t.rows[j][z], z1 + 0.5 * kSlab, 1e-12);
    EXPECT_NEAR(t.rows[j][phi], volume / cell, 1e-8 * volume / cell + 1e-15);  // %.9g in the CSV
    EXPECT_NEAR(t.rows[j][contact], stress / cell, 1e-8 * std::abs(stress / cell) + 1e-15);
  }
  std::ifstream in(dir_ / "run" / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["settle"]["timestep"], 100);  // the last frame at or before --discard
  EXPECT_TRUE(j["settle"]["solid_fraction"].is_number());
  EXPECT_EQ(j["import"]["dumps"][0]["frames"], 3);
  std::ifstream scene(dir_ / "run" / "scene.toml");
  const std::string text((std::istreambuf_iterator<char>(scene)), {});
  EXPECT_NE(text.find("# dump " + path("dump.txt") + " (FNV-1a "), std::string::npos) << text;
  EXPECT_NE(text.find("count = 3"), std::string::npos) << text;
}

TEST_F(ImportLammps, KineticTermOfTheStressComputeIsRemoved) {
  // compute s all stress/atom NULL (no keywords): S_zz = −(m v_z² + W_zz). With W = 0 the
  // contact stress is zero to round-off.
  std::vector<Atom> atoms = kAtoms;
  for (Atom& a : atoms) a.szz = -kMass * a.vz * a.vz;
  write("dump.txt", frame(0, atoms));
  write("log.lammps", "units si\ntimestep 1e-5\ncompute s all stress/atom NULL\n");
  const auto r = import({path("dump.txt")}, {"--lammps-input", path("log.lammps")});
  ASSERT_EQ(r.code, 0) << r.err;
  const CsvTable t = read_csv(dir_ / "run" / "fields.csv");
  for (const auto& row : t.rows) EXPECT_NEAR(row[t.column("stress_zz_contact", "f")], 0.0, 1e-12);
}

TEST_F(ImportLammps, SeriesPatternIsOrderedByTimestepAndGzipIsRead) {
  write("dump.1000.txt", frame(1000, kAtoms));
  write("dump.200.txt", frame(200, kAtoms));
  write("other.txt", frame(100, kAtoms));
  ASSERT_EQ(std::system(("gzip -c " + path("dump.200.txt") + " > " + path("dump.200.txt.gz") +
                         " && rm " + path("dump.200.txt"))
                            .c_str()),
            0);
  const auto r = import({path("dump.*.txt*")});
  ASSERT_EQ(r.code, 0) << r.err;
  const CsvTable t = read_csv(dir_ / "run" / "fields.csv");
  EXPECT_EQ(t.rows.front()[0], 200);
  EXPECT_EQ(t.rows.back()[0], 1000);
  EXPECT_NEAR(t.rows.back()[t.column("time", "f")], 1000 * 1e-5, 1e-15);
}

TEST_F(ImportLammps, TruncatedLastFrameIsLeftOutWithAWarning) {
  const std::string last = frame(300, kAtoms);
  write("dump.txt", frame(100, kAtoms) + last.substr(0, last.size() - 20));
  const auto r = import({path("dump.txt")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + path("dump.txt") + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the frame at timestep 300 is truncated"), std::string::npos) << r.err;
  EXPECT_EQ(read_csv(dir_ / "run" / "fields.csv").rows.size(), 10u);  // one frame of 10 slabs
}

TEST_F(ImportLammps, TruncatedFrameBeforeTheLastFileIsRefused) {
  const std::string f = frame(100, kAtoms);
  write("dump.100.txt", f.substr(0, f.size() - 20));
  write("dump.200.txt", frame(200, kAtoms));
  expect_refused(
      import({path("dump.100.txt"), path("dump.200.txt")}),
      {path("dump.100.txt"), "timestep 100 is truncated", "only the last frame of the last file"});
}

TEST_F(ImportLammps, MissingColumnIsRefused) {
  write("dump.txt",
        frame(0, kAtoms, "id x y z vx vz radius mass c_s[1] c_s[2] c_s[3] c_s[4] c_s[5] c_s[6]"));
  expect_refused(import({path("dump.txt")}), {path("dump.txt"), "timestep 0", "no column 'vy'",
                                              "the dump has: id x y z vx vz"});
}

TEST_F(ImportLammps, TimestepsOutOfOrderAreRefused) {
  write("dump.txt", frame(200, kAtoms) + frame(100, kAtoms));
  expect_refused(import({path("dump.txt")}),
                 {path("dump.txt"), "timestep 100 follows timestep 200", "out of order"});
  write("a.txt", frame(100, kAtoms));
  write("b.txt", frame(100, kAtoms));
  expect_refused(import({path("a.txt"), path("b.txt")}), {"both start at timestep 100"});
  write("c.txt", frame(100, kAtoms) + frame(300, kAtoms));
  write("d.txt", frame(200, kAtoms));
  expect_refused(import({path("c.txt"), path("d.txt")}),
                 {path("d.txt"), "timestep 200 follows timestep 300 of " + path("c.txt")});
}

TEST_F(ImportLammps, AtomLeavingTheBoxIsRefused) {
  std::vector<Atom> out = kAtoms;
  out[1].z = 0.0125;  // box z in [-0.002, 0.01], boundary ff
  write("dump.txt", frame(0, kAtoms) + frame(100, out));
  expect_refused(import({path("dump.txt")}),
                 {path("dump.txt") + ": timestep 100",
                  "atom 2 has z = 0.0125 m outside the box [-0.002, 0.01] m"});
  out.pop_back();
  write("lost.txt", frame(0, kAtoms) + frame(100, out));
  expect_refused(import({path("lost.txt")}),
                 {"timestep 100: 2 atoms, the first frame had 3", "atoms lost"});
}

TEST_F(ImportLammps, OtherUnitsAreRefused) {
  write("dump.txt", frame(0, kAtoms));
  write("log.lammps", "LAMMPS (29 Sep 2021)\nunits metal\ntimestep 0.001\n");
  expect_refused(import({path("dump.txt")}, {"--lammps-input", path("log.lammps")}),
                 {path("log.lammps") + ":2: units metal", "units si only (allowed: si"});
  expect_refused(import({path("dump.txt")}, {"--units", "lj"}),
                 {"--units: units lj", "allowed: si"});
  write("nounits.lammps", "timestep 1e-5\n");
  expect_refused(import({path("dump.txt")}, {"--lammps-input", path("nounits.lammps")}),
                 {"units of the dump are not stated", "no units command"});
}

TEST_F(ImportLammps, BeadsOtherThanTheScenesAreRefused) {
  write("dump.txt", frame(0, kAtoms));
  write("scene.toml",
        "[particles]\ndiameter = 2.0e-3\ndensity = 2500.0\n[channel]\nwidth = "
        "0.004\n[dem]\nfield_slab = 1.0e-3\n");
  expect_refused(import({path("dump.txt")}),
                 {"timestep 0", "diameter 0.001 m", "particles.diameter = 0.002 m"});
  write("scene.toml", "[particles]\ndiameter = 1.0e-3\n[channel]\nwidth = 0.004\n");
  expect_refused(import({path("dump.txt")}), {"no [dem] section"});
}

TEST_F(ImportLammps, ExistingDirectoryThatIsNotAnImportIsKept) {
  write("dump.txt", frame(0, kAtoms));
  fs::create_directories(dir_ / "run");
  std::ofstream(dir_ / "run" / "mine.txt") << "keep";
  const auto r = import({path("dump.txt")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is not the run directory of an earlier voidwave import"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "run" / "mine.txt"));
  fs::remove_all(dir_ / "run");
  ASSERT_EQ(import({path("dump.txt")}).code, 0);
  EXPECT_EQ(import({path("dump.txt")}).code, 0);  // an earlier import is replaced
}

}  // namespace
}  // namespace voidwave
