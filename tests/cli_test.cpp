// The `voidwave` command in-process: exit codes, messages, the JSON contract.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <unistd.h>

#include "cli.hpp"

namespace voidwave {
namespace {

struct CliRun {
  int code;
  std::string out, err;
};

CliRun run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

std::filesystem::path temp_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("voidwave_cli_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

void expect_input_error(const CliRun& r, const std::string& fragment) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "nothing on stdout on error: " << r.out;
}

TEST(Cli, JsonContractOfStability) {
  const CliRun r = run({"stability", "--json", "--frequencies", "1,2"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"phi0", "kinematic_wave_speed", "slip_exponent", "dynamic_wave_speed_plus",
                          "dynamic_wave_speed_minus", "wallis_threshold", "max_temporal_growth_rate",
                          "wavenumber_at_max_growth", "neutral_wavenumber", "absolute_frequency_re",
                          "absolute_frequency_im", "classification", "forcing", "scene"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["phi0"].get<double>(), 0.428, 0.0005);
  ASSERT_EQ(j["forcing"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["forcing"][1]["frequency"].get<double>(), 2.0);
  for (const char* key : {"frequency", "wavenumber", "spatial_growth_rate", "phase_speed"})
    EXPECT_TRUE(j["forcing"][0].contains(key)) << key;
  EXPECT_EQ(j["scene"]["fluid"]["superficial_velocity"].get<double>(), 0.030);
  // The resolved scene goes to stderr at start.
  EXPECT_NE(r.err.find("# resolved scene: <built-in seed scene>"), std::string::npos);
}

TEST(Cli, SetOverridesReachTheAnalysis) {
  const CliRun r = run({"stability", "--json", "--set", "fluid.superficial_velocity=0.018"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["phi0"].get<double>(), 0.518, 0.0005);
}

TEST(Cli, UnknownKeyInSceneFile) {
  const auto p = temp_file("unknown.toml", "[fluid]\nviscosity = 1e-3\nsuperficial_velocty = 0.03\n");
  expect_input_error(run({"stability", p.string()}),
                     p.string() + ":3: unknown key 'fluid.superficial_velocty' (did you mean "
                                  "'fluid.superficial_velocity'?)");
}

TEST(Cli, NegativeViscosity) {
  expect_input_error(run({"stability", "--set", "fluid.viscosity=-1e-3"}),
                     "fluid.viscosity = -0.001 is out of range: allowed (0, 10] Pa s");
}

TEST(Cli, NoUniformStateAboveTerminalVelocity) {
  expect_input_error(run({"stability", "--set", "fluid.superficial_velocity=0.2"}),
                     "fluid.superficial_velocity = 0.2 m/s has no uniformly fluidized state");
}

TEST(Cli, IllPosedParticlePressure) {
  const CliRun r = run({"stability", "--set", "closures.particle_pressure.model=linear", "--set",
                        "closures.particle_pressure.slope=0.5"});
  expect_input_error(r, "ill-posed");
  EXPECT_NE(r.err.find("P'(phi0) = 0.5 Pa is below the hyperbolicity threshold"), std::string::npos);
}

TEST(Cli, MalformedToml) {
  const auto p = temp_file("broken.toml", "[fluid]\nviscosity = 1e-3\n[closures\ndrag = \"difelice\"\n");
  expect_input_error(run({"stability", p.string()}), p.string() + ":3:");
}

TEST(Cli, MissingSceneFile) {
  expect_input_error(run({"stability", "/nonexistent/scene.toml"}), "cannot open scene file");
}

TEST(Cli, DryScene) {
  const auto p = temp_file("dry.toml", "[particles]\ndiameter = 1e-3\n");
  expect_input_error(run({"stability", p.string()}), "needs a [fluid] section");
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run({}).code, 2);
  EXPECT_EQ(run({"stability", "--bogus"}).code, 2);
  EXPECT_EQ(run({"stability", "--help"}).code, 0);
}

TEST(Cli, MapWritesCsvAndRejectsBadAxes) {
  const auto dir = std::filesystem::temp_directory_path() / ("voidwave_map_test_" + std::to_string(::getpid()));
  const CliRun r = run({"stability", "map", "--x", "fluid.superficial_velocity=0.012:0.06:7", "--y",
                     "base.frequency=0.5:5:5", "--out", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["points"].get<int>(), 35);
  std::ifstream csv(dir / "map.csv");
  int data_rows = 0;
  bool header_seen = false;
  for (std::string line; std::getline(csv, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) { header_seen = true; EXPECT_EQ(line.rfind("x,y,classification", 0), 0u); continue; }
    ++data_rows;
  }
  EXPECT_EQ(data_rows, 35);
  EXPECT_TRUE(std::filesystem::exists(dir / "scene.toml"));
  expect_input_error(run({"stability", "map", "--x", "fluid.viscosity=-1:1:3", "--y", "base.frequency=1:2:2",
                          "--out", dir.string()}), "--x fluid.viscosity=-1:1:3");
  expect_input_error(run({"stability", "map", "--x", "closures.drag=1:2:3", "--y", "base.frequency=1:2:2",
                          "--out", dir.string()}), "not a number key");
  expect_input_error(run({"stability", "map", "--x", "closures.particle_viscosity.exponent=1:2:3", "--y",
                          "base.frequency=1:2:2", "--out", dir.string()}), "is not \"divergent\"");
  expect_input_error(run({"stability", "map", "--x", "fluid.viscosity=1e-3", "--y", "base.frequency=1:2:2",
                          "--out", dir.string()}), "expected KEY=LO:HI:N");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace voidwave
