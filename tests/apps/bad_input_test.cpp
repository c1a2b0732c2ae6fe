// Strict input (issue 9): one table of bad scene inputs, each refused by the `voidwave`
// command before any work with exit code 2, nothing on stdout, and a message that names
// the source (file:line or the --set argument), the key, the value and the rule. Types,
// ranges, non-finite numbers, unknown keys and sections, malformed TOML (with its line),
// keys that do not apply, and settings that conflict.
//
// VOIDWAVE_EXPORT_BAD_SCENES=DIR writes every file input of the table to DIR/bad-NN.toml
// (the fuzzer's seed corpus, tests/fuzz/seeds/, is made that way).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"

namespace voidwave {
namespace {

struct BadInput {
  const char* what;                 // the rule broken
  std::optional<std::string> file;  // scene text (written to FILE); none: the built-in seed scene
  std::vector<std::string> args;    // after the command; "FILE" is replaced by the scene path
  std::string fragment;             // expected in the message; "FILE" replaced as well
  std::string command = "stability";
};

// A valid piston scene to break one key of (the seed scene's sections).
const std::string kFluid = "[fluid]\nsuperficial_velocity = 0.03\n";

const std::vector<BadInput>& table() {
  static const std::vector<BadInput> t = {
      // Unknown names.
      {"unknown key, with suggestion and line",
       "[fluid]\nviscosity = 1e-3\nsuperficial_velocty = 0.03\n",
       {},
       "FILE:3: unknown key 'fluid.superficial_velocty' (did you mean "
       "'fluid.superficial_velocity'?)"},
      {"unknown key lists the section's keys",
       kFluid + "colour = \"blue\"\n",
       {},
       "FILE:3: unknown key 'fluid.colour'; keys of [fluid]: density, viscosity, "
       "superficial_velocity"},
      {"unknown section", kFluid + "[fluidd]\ndensity = 1000.0\n", {}, "unknown section [fluidd]"},
      {"unknown top-level key", "speed = 1.0\n" + kFluid, {}, "FILE:1: unknown key 'speed'"},
      {"unknown key by --set",
       std::nullopt,
       {"--set", "fluid.velocity=0.02"},
       "--set fluid.velocity=0.02: unknown key 'fluid.velocity'"},
      {"--set without '='", std::nullopt, {"--set", "fluid.viscosity"}, "expected key=value"},
      // Types.
      {"string for a number",
       "[fluid]\nviscosity = \"water\"\n",
       {},
       "FILE:2: fluid.viscosity = \"water\": must be a number in Pa s"},
      {"float for an integer",
       kFluid + "[particles]\ncount = 2.5\n",
       {},
       "FILE:4: particles.count = 2.5: must be an integer"},
      {"integer for a boolean",
       kFluid + "[closures]\nfluid_inertia = 1\n",
       {},
       "closures.fluid_inertia = 1: must be a boolean (true/false)"},
      {"number for a string",
       kFluid + "[closures]\ndrag = 3\n",
       {},
       "closures.drag = 3: must be a string"},
      {"string not among the choices",
       kFluid + "[twofluid]\nscheme = \"weno\"\n",
       {},
       "twofluid.scheme = \"weno\" is not allowed: choose one of \"muscl\", \"central2\", "
       "\"central4\""},
      {"scalar for a list",
       kFluid + "[twofluid]\nprobe_heights = 0.05\n",
       {},
       "twofluid.probe_heights = 0.05: must be an array of numbers in m"},
      {"string in a number list",
       kFluid + "[twofluid]\nprobe_heights = [0.05, \"top\"]\n",
       {},
       "twofluid.probe_heights: every element must be a number in m"},
      {"a bare word by --set is a string",
       std::nullopt,
       {"--set", "particles.count=many"},
       "--set particles.count=many: particles.count = \"many\": must be an integer"},
      {"table for a key",
       kFluid + "[fluid.viscosity]\nvalue = 1\n",
       {},
       "'fluid.viscosity' is a key, not a table"},
      {"key for a table",
       "closures = 1\n" + kFluid,
       {},
       "FILE:1: 'closures' must be a table [closures]"},
      // Ranges.
      {"negative viscosity by --set",
       std::nullopt,
       {"--set", "fluid.viscosity=-1e-3"},
       "--set fluid.viscosity=-1e-3: fluid.viscosity = -0.001 is out of range: allowed (0, 10] Pa "
       "s"},
      {"zero diameter (open bound)",
       kFluid + "[particles]\ndiameter = 0.0\n",
       {},
       "particles.diameter = 0 is out of range: allowed (0, 0.1] m"},
      {"packing fraction 1 (open bound)",
       kFluid + "[closures]\npacking_fraction = 1.0\n",
       {},
       "closures.packing_fraction = 1 is out of range: allowed (0, 1)"},
      {"too few cells",
       kFluid + "[twofluid]\ncells = 4\n",
       {},
       "twofluid.cells = 4 is out of range: allowed [8, 1e+06]"},
      {"zero beads",
       kFluid + "[particles]\ncount = 0\n",
       {},
       "particles.count = 0 is out of range: allowed [1, 1e+09]"},
      {"negative probe height",
       kFluid + "[twofluid]\nprobe_heights = [0.01, -0.02]\n",
       {},
       "twofluid.probe_heights element -0.02 is out of range: allowed [0, 100] m"},
      {"NaN",
       kFluid + "[particles]\ndensity = nan\n",
       {},
       "particles.density = nan is out of range"},
      {"infinity where the range is unbounded",
       kFluid + "[closures.particle_pressure]\nslope = inf\n",
       {},
       "closures.particle_pressure.slope = inf is out of range: allowed [0, inf) Pa"},
      {"negative infinity",
       std::nullopt,
       {"--set", "base.amplitude=-inf"},
       "base.amplitude = -inf is out of range"},
      {"--frequencies below zero",
       std::nullopt,
       {"--frequencies", "-1"},
       "--frequencies: -1 Hz is out of range"},
      // Malformed TOML: the line (and column) of the error.
      {"unclosed table header",
       "[fluid]\nviscosity = 1e-3\n[closures\ndrag = \"difelice\"\n",
       {},
       "FILE:3:10: malformed TOML: Error while parsing table header"},
      {"missing value",
       "[fluid]\nviscosity =\n",
       {},
       "FILE:2:12: malformed TOML: Error while parsing key-value pair: expected value"},
      {"duplicate key",
       "[fluid]\nviscosity = 1e-3\nviscosity = 2e-3\n",
       {},
       "FILE:3:13: malformed TOML: Error while parsing key-value pair: cannot redefine existing"},
      {"unterminated string",
       kFluid + "[closures]\ndrag = \"difelice\n",
       {},
       "FILE:4:17: malformed TOML: Error while parsing string"},
      {"integer overflow",
       kFluid + "[particles]\ncount = 99999999999999999999\n",
       {},
       "FILE:4:29: malformed TOML: Error while parsing decimal integer: '99999999999999999999' is "
       "not representable in 64 bits"},
      {"binary garbage",
       std::string("[fluid]\n\x01\x02\xff = 3\n"),
       {},
       "FILE:2:2: malformed TOML: Encountered invalid utf-8 sequence"},
      // Keys that do not apply, keys that are missing.
      {"slope of a non-linear pressure",
       kFluid +
           "[closures.particle_pressure]\nmodel = \"contact\"\ncontact_scale = 1.0\nslope = 3.0\n",
       {},
       "closures.particle_pressure.slope applies only when closures.particle_pressure.model = "
       "\"linear\" (here "
       "\"contact\"); remove it"},
      {"missing required key",
       kFluid + "[closures.particle_pressure]\nmodel = \"kinetic\"\nexponent = 2.0\n",
       {},
       "missing key 'closures.particle_pressure.scale'"},
      {"Richardson-Zaki exponent with Di Felice drag",
       std::nullopt,
       {"--set", "closures.richardson_zaki_exponent=4.8"},
       "closures.richardson_zaki_exponent applies only when closures.drag = \"richardson-zaki\""},
      {"fixed step with CVODE",
       std::nullopt,
       {"--set", "twofluid.fixed_step=1e-3"},
       "twofluid.fixed_step applies only when twofluid.method = \"arkode-imex\" or \"arkode-erk\" "
       "(here "
       "\"cvode-bdf\")",
       "twofluid"},
      // Settings that conflict (checked by the model before any work).
      {"checkpoints between outputs",
       std::nullopt,
       {"--set", "twofluid.checkpoint_interval=0.015"},
       "twofluid.checkpoint_interval = 0.015 s is not a whole number of twofluid.output_interval = "
       "0.01 s",
       "twofluid"},
      {"end time between outputs",
       std::nullopt,
       {"--set", "twofluid.end_time=1.005"},
       "twofluid.end_time = 1.005 s is not a whole number of twofluid.output_interval = 0.01 s",
       "twofluid"},
      {"output interval beyond the end",
       std::nullopt,
       {"--set", "twofluid.end_time=0.5", "--set", "twofluid.output_interval=1"},
       "twofluid.end_time = 0.5 s is not a whole number of twofluid.output_interval = 1 s",
       "twofluid"},
      {"domain shorter than the bed",
       std::nullopt,
       {"--set", "twofluid.length=0.1"},
       "twofluid.length = 0.1 m is too short: the bed would leave the domain",
       "twofluid"},
      {"perturbation beyond packing",
       std::nullopt,
       {"--set", "twofluid.boundary=periodic", "--set", "twofluid.initial_amplitude=0.3"},
       "twofluid.initial_amplitude = 0.3 takes phi outside",
       "twofluid"},
      {"flow above the terminal velocity",
       std::nullopt,
       {"--set", "fluid.superficial_velocity=0.2"},
       "fluid.superficial_velocity = 0.2 m/s has no uniformly fluidized state"},
      {"flow below minimum fluidization",
       std::nullopt,
       {"--set", "fluid.superficial_velocity=0.005"},
       "below minimum fluidization",
       "twofluid"},
      {"ill-posed particle pressure",
       std::nullopt,
       {"--set", "closures.particle_pressure.model=linear", "--set",
        "closures.particle_pressure.slope=0.5"},
       "P'(phi0) = 0.5 Pa is below the hyperbolicity threshold",
       "twofluid"},
      {"dry scene for a fluid model",
       "[particles]\ndiameter = 1e-3\n",
       {},
       "needs a [fluid] section"},
      {"collision time and stiffness both given",
       "[dem]\ncollision_time = 1e-4\nnormal_stiffness = 1000.0\n",
       {"--set", "dem.duration=0.001"},
       "dem.collision_time = 0.0001 s and dem.normal_stiffness = 1000 N/m are both given",
       "dem"},
      {"restitution above 1",
       "[dem]\nrestitution = 1.5\n",
       {},
       "dem.restitution = 1.5 is out of range",
       "dem"},
      {"missing scene file",
       std::nullopt,
       {"/nonexistent/scene.toml"},
       "/nonexistent/scene.toml: cannot open scene file"},
  };
  return t;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size())
    s.replace(p, from.size(), to);
  return s;
}

TEST(BadInput, EveryEntryExitsTwoWithItsMessage) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("voidwave_bad_input_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const char* export_dir = std::getenv("VOIDWAVE_EXPORT_BAD_SCENES");
  int n = 0, files = 0;
  for (const BadInput& b : table()) {
    ++n;
    const std::string file = (dir / ("bad-" + std::to_string(n) + ".toml")).string();
    std::vector<std::string> args{b.command};
    if (b.file) {
      std::ofstream(file, std::ios::binary) << *b.file;
      args.push_back(file);
      ++files;
      if (export_dir) {
        char name[32];
        std::snprintf(name, sizeof name, "bad-%02d.toml", n);
        std::ofstream(std::filesystem::path(export_dir) / name, std::ios::binary) << *b.file;
      }
    }
    for (const std::string& a : b.args) args.push_back(replace_all(a, "FILE", file));
    if (b.command == "twofluid" || b.command == "dem")
      args.insert(args.end(), {"--out", (dir / "out").string()});
    std::ostringstream out, err;
    const int code = run_cli(args, out, err);
    const std::string fragment = replace_all(b.fragment, "FILE", file);
    EXPECT_EQ(code, 2) << "#" << n << " " << b.what << ": " << err.str();
    EXPECT_NE(err.str().find(fragment), std::string::npos)
        << "#" << n << " " << b.what << "\n  expected: " << fragment << "\n  got: " << err.str();
    EXPECT_TRUE(out.str().empty()) << "#" << n << " " << b.what << ": nothing on stdout on error";
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "fields.csv"))
        << "#" << n << " " << b.what << ": work started";
  }
  EXPECT_GE(n, 30);
  std::cout << n << " bad inputs (" << files << " scene files) refused with exit code 2\n";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace voidwave
