// The `voidwave` command in-process: exit codes, messages, the JSON contract.
#include "cli.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "cli_run.hpp"

namespace voidwave {
namespace {

using test_support::CliRun;
using test_support::run;

std::filesystem::path temp_file(const std::string& name, const std::string& text) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("voidwave_cli_test_" + std::to_string(::getpid()));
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
  for (const char* key :
       {"phi0", "kinematic_wave_speed", "slip_exponent", "dynamic_wave_speed_plus",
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

// Found by tests/stress/stress_commands.py: a bad option was refused (exit 2) without the
// "error: " every other refusal starts with.
TEST(Cli, BadOptionsAreRefusedWithAnErrorLine) {
  const CliRun r = run({"fit", "run-dir", "--method", "bogus"});
  EXPECT_EQ(r.code, 2);  // kExitInputError
  EXPECT_EQ(r.err.rfind("error: --method: bogus not in {stress,response,waveform}\n", 0), 0u)
      << r.err;
  const CliRun q = run({"stability", "--frobnicate"});
  EXPECT_EQ(q.code, 2);
  EXPECT_EQ(q.err.rfind("error: The following argument was not expected: --frobnicate\n", 0), 0u)
      << q.err;
}

TEST(Cli, UnknownKeyInSceneFile) {
  const auto p =
      temp_file("unknown.toml", "[fluid]\nviscosity = 1e-3\nsuperficial_velocty = 0.03\n");
  expect_input_error(run({"stability", p.string()}),
                     p.string() +
                         ":3: unknown key 'fluid.superficial_velocty' (did you mean "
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
  EXPECT_NE(r.err.find("P'(phi0) = 0.5 Pa is below the hyperbolicity threshold"),
            std::string::npos);
}

TEST(Cli, MalformedToml) {
  const auto p =
      temp_file("broken.toml", "[fluid]\nviscosity = 1e-3\n[closures\ndrag = \"difelice\"\n");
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
  const auto dir =
      std::filesystem::temp_directory_path() / ("voidwave_map_test_" + std::to_string(::getpid()));
  const CliRun r = run({"stability", "map", "--x", "fluid.superficial_velocity=0.012:0.06:7", "--y",
                        "base.frequency=0.5:5:5", "--out", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["points"].get<int>(), 35);
  std::ifstream csv(dir / "map.csv");
  int data_rows = 0;
  bool header_seen = false;
  for (std::string line; std::getline(csv, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      header_seen = true;
      EXPECT_EQ(line.rfind("x,y,classification", 0), 0u);
      continue;
    }
    ++data_rows;
  }
  EXPECT_EQ(data_rows, 35);
  EXPECT_TRUE(std::filesystem::exists(dir / "scene.toml"));
  expect_input_error(run({"stability", "map", "--x", "fluid.viscosity=-1:1:3", "--y",
                          "base.frequency=1:2:2", "--out", dir.string()}),
                     "--x fluid.viscosity=-1:1:3");
  expect_input_error(run({"stability", "map", "--x", "closures.drag=1:2:3", "--y",
                          "base.frequency=1:2:2", "--out", dir.string()}),
                     "not a number key");
  expect_input_error(run({"stability", "map", "--x", "closures.particle_viscosity.exponent=1:2:3",
                          "--y", "base.frequency=1:2:2", "--out", dir.string()}),
                     "is not \"divergent\"");
  expect_input_error(run({"stability", "map", "--x", "fluid.viscosity=1e-3", "--y",
                          "base.frequency=1:2:2", "--out", dir.string()}),
                     "expected KEY=LO:HI:N");
  std::filesystem::remove_all(dir);
}

// --- twofluid ----------------------------------------------------------------------------

std::filesystem::path temp_dir(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

int data_rows(const std::filesystem::path& csv) {
  std::ifstream f(csv);
  int rows = -1;  // the column-name line
  for (std::string line; std::getline(f, line);)
    if (!line.empty() && line[0] != '#') ++rows;
  return rows;
}

TEST(CliTwofluid, PeriodicRunWritesFieldsProbesAndSummary) {
  const auto dir = temp_dir("voidwave_tf");
  const CliRun r = run({"twofluid", "--set", "twofluid.boundary=periodic", "--set",
                        "twofluid.cells=32", "--set", "twofluid.initial_amplitude=0.01", "--set",
                        "twofluid.end_time=0.5", "--set", "twofluid.output_interval=0.1", "--set",
                        "twofluid.probe_heights=[0.01, 0.02]", "--out", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["outputs"].get<int>(), 6);  // t = 0, 0.1, ..., 0.5
  EXPECT_LT(j["particle_volume_drift"].get<double>(), 1e-12);
  EXPECT_GT(j["solver"]["steps"].get<long>(), 0);
  EXPECT_EQ(data_rows(dir / "fields.csv"), 6 * 32);
  EXPECT_EQ(data_rows(dir / "probes.csv"), 6 * 2);
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "fields.csv.tmp"));
  std::filesystem::remove_all(dir);
}

TEST(CliTwofluid, IllPosedParticlePressureIsRefused) {
  expect_input_error(run({"twofluid", "--set", "closures.particle_pressure.model=linear", "--set",
                          "closures.particle_pressure.slope=0.5"}),
                     "ill-posed");
}

TEST(CliTwofluid, BedThatWouldLeaveTheDomain) {
  expect_input_error(run({"twofluid", "--set", "twofluid.length=0.1"}),
                     "twofluid.length = 0.1 m is too short: the bed would leave the domain");
}

TEST(CliTwofluid, BelowMinimumFluidization) {
  expect_input_error(run({"twofluid", "--set", "fluid.superficial_velocity=0.005"}),
                     "below minimum fluidization");
}

TEST(CliTwofluid, PerturbationBeyondPacking) {
  expect_input_error(run({"twofluid", "--set", "twofluid.boundary=periodic", "--set",
                          "twofluid.initial_amplitude=0.3"}),
                     "twofluid.initial_amplitude = 0.3 takes phi outside");
}

TEST(CliTwofluid, HardRegimesRunCleanly) {
  // phi0 = 0.635, 0.8 % below packing (P' = 4800 Pa: fast, stiff pressure waves), and a huge
  // particle viscosity (1e4 Pa s) on a fine grid (viscous rate nu k^2 ~ 1e11 1/s): BDF with
  // the exact Jacobian takes both in a few hundred steps.
  const auto dir = temp_dir("voidwave_tf_hard");
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--set", "fluid.superficial_velocity=0.007", "--set",
                                 "twofluid.initial_amplitude=0.002"},
        std::vector<std::string>{"--set", "closures.particle_viscosity.value=1e4", "--set",
                                 "twofluid.cells=1024", "--set",
                                 "twofluid.initial_amplitude=0.02"}}) {
    std::vector<std::string> args{"twofluid",
                                  "--set",
                                  "twofluid.boundary=periodic",
                                  "--set",
                                  "twofluid.end_time=0.5",
                                  "--out",
                                  dir.string(),
                                  "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliRun r = run(args);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_LT(j["solver"]["steps"].get<long>(), 5000);
    EXPECT_LT(j["particle_volume_drift"].get<double>(), 1e-12);
  }
  std::filesystem::remove_all(dir);
}

TEST(CliTwofluid, StabilityGlobalNeedsAPistonBed) {
  expect_input_error(run({"stability", "global", "--set", "twofluid.boundary=periodic"}),
                     "finite piston bed");
}

TEST(CliTwofluid, StabilityGlobalOnASmallBed) {
  const auto dir = temp_dir("voidwave_global");
  const CliRun r = run({"stability", "global", "--set", "particles.count=800", "--set",
                        "twofluid.cells=96", "--modes", "3", "--out", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["modes"].size(), 3u);
  EXPECT_LT(j["modes"][0]["growth_rate"].get<double>(),
            0.0);  // the finite seed bed is globally stable
  EXPECT_EQ(data_rows(dir / "forced-2Hz.csv"), 96);
  std::filesystem::remove_all(dir);
}

TEST(CliAnalyze, TwofluidRunGivesTheForcingFrequencyAndAWave) {
  // A small forced bed (800 beads, 96 cells, 6 s) analysed after a 2 s transient: the probe's
  // spectral peak is at the forcing frequency within the spectral resolution, 8 cycles are
  // averaged, and the harmonic-vs-height fit returns a finite wave.
  const auto dir = temp_dir("voidwave_analyze");
  CliRun r =
      run({"twofluid", "--set", "particles.count=800", "--set", "twofluid.cells=96", "--set",
           "twofluid.end_time=6", "--set", "twofluid.probe_heights=[0.02]", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"analyze", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& p = j["probes"][0];
  EXPECT_NEAR(p["peak_frequency_solid_fraction"].get<double>(), 2.0,
              p["spectral_resolution"].get<double>());
  EXPECT_EQ(p["cycles_averaged"].get<int>(), 8);  // t in [2, 6] s at 2 Hz
  ASSERT_TRUE(j.contains("spatial_wave"));
  EXPECT_GT(j["spatial_wave"]["phase_speed"].get<double>(), 0.0);  // waves travel up
  EXPECT_TRUE(std::filesystem::exists(dir / "analysis" / "harmonic_vs_height.csv"));
  std::filesystem::remove_all(dir);
  expect_input_error(run({"analyze", dir.string()}), "cannot open");
}

// A synthetic run directory (scene.toml, fields.csv, probes.csv): phi = 0.55 + 0.01 exp(10 z)
// cos(125.66 z - 4 pi t) + white noise 0.01 at 40 heights, 8 s sampled at 100 Hz; without
// `forced`, noise only and no [base] (a still bed).
void write_synthetic_run(const std::filesystem::path& dir, unsigned seed, bool forced) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "scene.toml")
      << "[particles]\ndiameter = 1.0e-3\ndensity = 2500.0\n[fluid]\ndensity = 1000.0\n"
         "viscosity = 1.0e-3\nsuperficial_velocity = 0.03\n"
      << (forced ? "[base]\namplitude = 1.5e-3\nfrequency = 2.0\n" : "");
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::ofstream fields(dir / "fields.csv"), probes(dir / "probes.csv");
  fields << "# synthetic\ntime,height,solid_fraction,particle_velocity\n";
  probes << "# synthetic\ntime,probe_height,solid_fraction,particle_velocity\n";
  for (int n = 0; n < 800; ++n)
    for (int i = 0; i < 40; ++i) {
      const double t = 0.01 * n, z = 0.0025 * (i + 0.5);
      const double phi =
          0.55 +
          (forced ? 0.01 * std::exp(10.0 * z) * std::cos(125.66 * z - 4.0 * M_PI * t) : 0.0) +
          noise(rng);
      fields << t << ',' << z << ',' << phi << ",0\n";
      if (i == 20) probes << t << ',' << z << ',' << phi << ",0\n";
    }
}

// Several run directories are the members of an ensemble (issue 16): each is analysed,
// ensemble_summary.json goes to the sibling ensemble/ by default, errors are the members'
// scatter; --noise gives each member its verdict; bad bootstrap options are input errors.
TEST(CliAnalyze, SeveralRunsAreAnEnsembleWithANoiseReference) {
  const auto root = std::filesystem::temp_directory_path() /
                    ("voidwave_cli_ensemble_" + std::to_string(::getpid()));
  std::filesystem::remove_all(root);
  write_synthetic_run(root / "m1", 1, true);
  write_synthetic_run(root / "m2", 2, true);
  write_synthetic_run(root / "still", 3, false);
  CliRun r = run({"analyze", (root / "m1").string(), "--discard", "1", "--fit-bottom", "0.005"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(block-bootstrap; formal +-"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("noise: no noise reference"), std::string::npos) << r.out;
  r = run({"analyze", (root / "m1").string(), (root / "m2").string(), "--discard", "1",
           "--fit-bottom", "0.005", "--noise", (root / "still").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto e = nlohmann::json::parse(r.out);
  EXPECT_EQ(e["error_method"], "member-scatter");
  EXPECT_EQ(e["member_count"], 2);
  EXPECT_EQ(e["members"][1]["noise_verdict"], "above noise");
  EXPECT_NEAR(e["spatial_growth_rate"].get<double>(), 10.0,
              3.0 * e["spatial_growth_rate_error"].get<double>() + 1.0);
  EXPECT_TRUE(std::filesystem::exists(root / "ensemble" / "ensemble_summary.json"));
  EXPECT_TRUE(std::filesystem::exists(root / "ensemble" / "ensemble_harmonic_vs_height.csv"));
  expect_input_error(run({"analyze", (root / "m1").string(), "--cycles-per-block", "0"}),
                     "--cycles-per-block: cycles_per_block = 0: allowed >= 1");
  expect_input_error(run({"analyze", (root / "m1").string(), "--noise", (root / "none").string()}),
                     "cannot open");
  std::filesystem::remove_all(root);
}

// voidwave pipeline (issue 8): bad study arguments are refused before any run starts, and
// nothing is written (the output directory is not created).
TEST(Cli, PipelineRefusesBadStudiesBeforeAnyRun) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("voidwave_pipeline_bad_" + std::to_string(::getpid()));
  expect_input_error(run({"pipeline", "--held-out", "5", "--out", out.string()}),
                     "--held-out 5 Hz is not among");
  expect_input_error(run({"pipeline", "--frequencies", "2", "--out", out.string()}),
                     "need at least two");
  expect_input_error(
      run({"pipeline", "--frequencies", "2,-1", "--held-out", "2", "--out", out.string()}),
      "-1 Hz is out of range");
  expect_input_error(run({"pipeline", "--size", "huge", "--out", out.string()}), "--size");
  expect_input_error(run({"pipeline", "--closures-from", "guess", "--out", out.string()}),
                     "allowed stress, response, waveform");
  expect_input_error(
      run({"pipeline", "--study", "linear", "--linear-swing", "1.5", "--out", out.string()}),
      "--linear-swing 1.5 is out of range: allowed (0, 1)");
  expect_input_error(run({"pipeline", "--study", "quadratic", "--out", out.string()}), "--study");
  // A scene that is not CFD-DEM with a piston (the 1D seed scene has no [dem]).
  const auto scene =
      temp_file("twofluid-only.toml",
                "[particles]\ndiameter = 1.0e-3\ndensity = 2500.0\n[fluid]\n"
                "density = 1000.0\nviscosity = 1.0e-3\nsuperficial_velocity = 0.03\n");
  expect_input_error(run({"pipeline", scene.string(), "--out", out.string()}),
                     "needs a CFD-DEM scene");
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace voidwave
