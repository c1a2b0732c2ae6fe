// Damaged checkpoints are refused with a message naming the file, never taken for a fresh
// start (issue 9), for twofluid (twofluid/run.hpp: magic, version, FNV-1a checksum) and dem
// (dem/src/checkpoint.cpp: magic, version, lengths, FNV-1a checksum); a restart over rows written
// after the checkpoint; the interrupt flag (common/interrupt.hpp) and the stop path it triggers;
// and the numerical guard of the twofluid run: an explicit method with too large a fixed step stops
// with the time, the place and the fix.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "cli_run.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/twofluid/run.hpp"

namespace fs = std::filesystem;

namespace voidwave {
namespace {

using test_support::CliRun;
using test_support::run;

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void put(const fs::path& f, const std::string& bytes) {
  std::ofstream(f, std::ios::binary) << bytes;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("voidwave_ckpt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// A 0.4 s periodic run of 16 cells with outputs every 0.05 s and checkpoints every 0.1 s.
const std::vector<std::string> kTwofluid{"twofluid",
                                         "--set",
                                         "twofluid.boundary=periodic",
                                         "--set",
                                         "twofluid.cells=16",
                                         "--set",
                                         "twofluid.initial_amplitude=0.02",
                                         "--set",
                                         "twofluid.end_time=0.4",
                                         "--set",
                                         "twofluid.output_interval=0.05",
                                         "--set",
                                         "twofluid.checkpoint_interval=0.1"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& extra) {
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

TEST(TwofluidCheckpoint, DamagedFilesAreRefusedNamingTheFile) {
  const fs::path dir = temp_dir("tf");
  const fs::path ckpt = dir / "twofluid.ckpt", copy = dir / "damaged.ckpt";
  ASSERT_EQ(run(with(kTwofluid, {"--out", dir.string()})).code, 0);
  const std::string good = slurp(ckpt), fields = slurp(dir / "fields.csv");
  ASSERT_GT(good.size(), 200u);
  // The intact file restarts (at the end already: nothing more to do, the same outputs).
  ASSERT_EQ(run(with(kTwofluid, {"--out", dir.string(), "--restart", ckpt.string()})).code, 0);
  EXPECT_EQ(slurp(dir / "fields.csv"), fields);

  std::string flipped = good, version = good, magic = good;
  flipped[good.size() / 2] ^= 0x10;  // in the state vector
  version[8] = 2;                    // uint32 version after the 8-byte magic
  magic[0] = 'X';
  const struct {
    const char* what;
    std::string bytes;
    std::string fragment;
  } cases[] = {
      {"truncated to half", good.substr(0, good.size() / 2),
       "corrupt twofluid checkpoint (checksum mismatch"},
      {"last byte lost", good.substr(0, good.size() - 1),
       "corrupt twofluid checkpoint (checksum mismatch"},
      {"one bit flipped", flipped, "corrupt twofluid checkpoint (checksum mismatch"},
      {"header only", good.substr(0, 12), "corrupt twofluid checkpoint (truncated)"},
      {"empty", "", "not a voidwave twofluid checkpoint"},
      {"other magic", magic, "not a voidwave twofluid checkpoint (no VWTFCKP1 magic at its start)"},
      {"other version", version, "twofluid checkpoint format version 2, this build reads 1"},
      {"a DEM checkpoint", "VWDEMCK1" + good.substr(8), "not a voidwave twofluid checkpoint"},
  };
  for (const auto& c : cases) {
    put(copy, c.bytes);
    const CliRun r = run(with(kTwofluid, {"--out", dir.string(), "--restart", copy.string()}));
    EXPECT_EQ(r.code, 2) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find("--restart " + copy.string() + ": " + c.fragment), std::string::npos)
        << c.what << ": " << r.err;
    EXPECT_EQ(slurp(dir / "fields.csv"), fields) << c.what << ": the outputs were touched";
  }
  const CliRun missing =
      run(with(kTwofluid, {"--out", dir.string(), "--restart", (dir / "none.ckpt").string()}));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find((dir / "none.ckpt").string() + ": cannot read the checkpoint file"),
            std::string::npos)
      << missing.err;

  // Intact file, but the wrong scene or the wrong run directory.
  const CliRun physics = run(with(kTwofluid, {"--set", "twofluid.cells=32", "--out", dir.string(),
                                              "--restart", ckpt.string()}));
  EXPECT_EQ(physics.code, 2);
  EXPECT_NE(physics.err.find("the checkpoint has twofluid.cells = 16, the scene 32"),
            std::string::npos)
      << physics.err;
  const CliRun shorter = run(with(kTwofluid, {"--set", "twofluid.end_time=0.2", "--out",
                                              dir.string(), "--restart", ckpt.string()}));
  EXPECT_EQ(shorter.code, 2);
  EXPECT_NE(shorter.err.find("lies beyond the end of the run"), std::string::npos) << shorter.err;
  put(dir / "fields.csv", "# another run\n" + fields);
  const CliRun moved = run(with(kTwofluid, {"--out", dir.string(), "--restart", ckpt.string()}));
  EXPECT_EQ(moved.code, 2);
  EXPECT_NE(moved.err.find((dir / "fields.csv").string() + " does not start with the"),
            std::string::npos)
      << moved.err;
  const CliRun elsewhere =
      run(with(kTwofluid, {"--out", (dir / "new").string(), "--restart", ckpt.string()}));
  EXPECT_EQ(elsewhere.code, 2);
  EXPECT_NE(elsewhere.err.find("fields.csv is missing; restart in the directory of the run"),
            std::string::npos)
      << elsewhere.err;
  fs::remove_all(dir);
}

TEST(TwofluidCheckpoint, RestartDropsRowsWrittenAfterTheCheckpointForEveryMethod) {
  // A run killed between rewriting fields.csv/probes.csv and the checkpoint leaves rows after
  // the checkpoint time: here a 0.2 s run (its checkpoint at the end, a scheduled time) with
  // junk appended, continued to 0.4 s. The rows equal the uninterrupted 0.4 s run's, byte for
  // byte below the header (whose scene hash differs in twofluid.end_time), with CVODE and
  // both ARKODE methods (each restarts at the checkpoint times).
  for (const char* method : {"cvode-bdf", "arkode-imex", "arkode-erk"}) {
    const fs::path whole = temp_dir("whole"), split = temp_dir("split");
    const auto args = with(kTwofluid, {"--set", std::string("twofluid.method=") + method});
    ASSERT_EQ(run(with(args, {"--out", whole.string()})).code, 0) << method;
    ASSERT_EQ(run(with(args, {"--set", "twofluid.end_time=0.2", "--out", split.string()})).code, 0)
        << method;
    for (const char* f : {"fields.csv", "probes.csv"})
      put(split / f, slurp(split / f) + "0.250000,junk\n");
    const CliRun r =
        run(with(args, {"--out", split.string(), "--restart", (split / "twofluid.ckpt").string()}));
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    for (const char* f : {"fields.csv", "probes.csv"}) {
      const std::string a = slurp(whole / f), b = slurp(split / f);
      EXPECT_EQ(a.substr(a.find('\n')), b.substr(b.find('\n'))) << method << " " << f;
    }
    EXPECT_EQ(slurp(whole / "twofluid.ckpt").size(), slurp(split / "twofluid.ckpt").size());
    fs::remove_all(whole);
    fs::remove_all(split);
  }
}

TEST(Interrupt, SignalsSetTheFlagAndTheRunStopsWithACheckpoint) {
  install_interrupt_handlers();
  EXPECT_FALSE(interrupted());
  std::raise(SIGTERM);  // the handler re-arms the default action (SA_RESETHAND)
  EXPECT_TRUE(interrupted());
  EXPECT_EQ(interrupt_signal(), SIGTERM);
  EXPECT_STREQ(interrupt_signal_name(), "SIGTERM");
  std::signal(SIGTERM, SIG_DFL);
  clear_interrupt();
  EXPECT_FALSE(interrupted());

  // The stop path without timing: the flag is set before the run, whose first right-hand
  // side then stops it at its last output, t = 0 (the scheduled checkpoint there); it writes
  // the outputs, says how to go on, and exits with 4; the printed continuation completes the
  // run (9 outputs to t = 0.4 s).
  const fs::path dir = temp_dir("interrupt");
  request_interrupt(SIGINT);
  const CliRun r = run(with(kTwofluid, {"--out", dir.string()}));
  clear_interrupt();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("twofluid: stopped by SIGINT at t = 0 s of 0.4 s"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("Continue with:\n  voidwave twofluid --set twofluid.boundary=periodic"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--out " + dir.string() + " --restart " + (dir / "twofluid.ckpt").string()),
            std::string::npos)
      << r.err;
  const CliRun resumed = run(with(
      kTwofluid, {"--out", dir.string(), "--restart", (dir / "twofluid.ckpt").string(), "--json"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("\"outputs\": 9"), std::string::npos) << resumed.out;
  fs::remove_all(dir);
}

// A signal inside an output interval stops the run at the next right-hand side, not at the
// next output (issue 19: at tight tolerances one interval took minutes, so SIGTERM waited
// for it): the run stops at the last output written, with an interrupt checkpoint there,
// and a restart from it completes the run.
TEST(Interrupt, ASignalWithinAnOutputIntervalStopsAtTheLastOutput) {
  const std::vector<std::string> keys{
      "twofluid.boundary=periodic",      "twofluid.cells=16",
      "twofluid.initial_amplitude=0.02", "twofluid.end_time=0.4",
      "twofluid.output_interval=0.05",   "twofluid.checkpoint_interval=0.1"};
  const Scene scene = Scene::builtin_seed(keys);
  const twofluid::TwoFluidRun tf = twofluid::twofluid_run_from_scene(scene);
  const fs::path dir = temp_dir("interval");
  fs::create_directories(dir);
  // The flag is raised by the progress report of the first output (t = 0.05 s): the
  // interval (0.05, 0.1] then stops at its first right-hand side.
  const twofluid::TwoFluidResult r =
      run_twofluid(tf, twofluid::TwoFluidFiles{dir, "# test\n", scene.to_toml(), {}}, [](double t) {
        if (t > 0.0) request_interrupt(SIGTERM);
      });
  clear_interrupt();
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.end_time, 0.05);
  EXPECT_EQ(r.outputs, 2);  // t = 0 and 0.05 s: nothing of the interrupted interval
  EXPECT_EQ(r.final_state.size(), 32u);
  ASSERT_TRUE(fs::exists(dir / "twofluid.ckpt"));
  const twofluid::TwoFluidResult whole = run_twofluid(tf, fs::path(), "");
  const twofluid::TwoFluidResult resumed = run_twofluid(
      tf, twofluid::TwoFluidFiles{dir, "# test\n", scene.to_toml(), dir / "twofluid.ckpt"});
  EXPECT_FALSE(resumed.interrupted);
  EXPECT_FALSE(resumed.restart_scheduled);
  EXPECT_EQ(resumed.restart_time, 0.05);
  EXPECT_EQ(resumed.end_time, 0.4);
  // Not a scheduled checkpoint time: the same run to the integrator tolerance (rtol 1e-6 of
  // phi ~ 0.43, a few steps' local errors), not bitwise.
  ASSERT_EQ(resumed.final_state.size(), whole.final_state.size());
  for (std::size_t i = 0; i < whole.final_state.size(); i += 2)
    EXPECT_NEAR(resumed.final_state[i], whole.final_state[i], 1e-5) << "cell " << i / 2;
  fs::remove_all(dir);
}

// A signal in a piston bed's start-up (which can take minutes for a stiff bed) stops it at
// the next right-hand side, before anything is written: exit 4 and what to do.
TEST(Interrupt, ASignalInTheStartUpStopsBeforeAnythingIsWritten) {
  const fs::path dir = temp_dir("startup");
  request_interrupt(SIGTERM);
  const CliRun r = run({"twofluid", "--set", "twofluid.cells=32", "--set", "twofluid.end_time=0.01",
                        "--set", "twofluid.output_interval=0.01", "--out", dir.string()});
  clear_interrupt();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(
      r.err.find("twofluid: stopped by SIGTERM in the start-up (the piston bed's steady state), "
                 "before anything was written"),
      std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "fields.csv"));
  EXPECT_FALSE(fs::exists(dir / "twofluid.ckpt"));
  fs::remove_all(dir);
}

TEST(DemCheckpoint, DamagedFilesAreRefusedNamingTheFile) {
  // 64 beads, no settle phase, 0.002 s (1250 steps): a checkpoint at the end.
  const fs::path dir = temp_dir("dem");
  const fs::path scene = dir / "bed.toml", copy = dir / "damaged.ckpt";
  fs::create_directories(dir);
  put(scene,
      "[particles]\ncount = 64\n[channel]\nwidth = 0.01\n[base]\namplitude = 1.5e-3\nfrequency = "
      "15.0\n"
      "[dem]\ncontainer_height = 0.03\nsettle = false\nduration = 0.002\nsnapshot_interval = 0\n"
      "png_interval = 0\nstatistics_interval = 0.001\ncheckpoint_interval = 0.001\nthreads = 1\n");
  const std::vector<std::string> dem{"dem", scene.string(), "--out", dir.string()};
  ASSERT_EQ(run(dem).code, 0);
  const std::string good = slurp(dir / "dem.ckpt");
  fs::copy_file(dir / "dem.ckpt.json", dir / "damaged.ckpt.json");
  std::string magic = good, version = good;
  magic[0] = 'X';
  version[8] = 7;
  const struct {
    const char* what;
    std::string bytes;
    std::string fragment;
  } cases[] = {
      {"truncated to half", good.substr(0, good.size() / 2), "truncated"},
      {"last byte lost", good.substr(0, good.size() - 1), "truncated"},
      {"empty", "", "corrupt or incomplete checkpoint (truncated)"},
      {"other magic", magic, "is not a voidwave DEM checkpoint"},
      {"other version", version, "format version 7, this build reads 1 to 4"},
  };
  for (const auto& c : cases) {
    put(copy, c.bytes);
    const CliRun r = run(with(dem, {"--restart", copy.string()}));
    EXPECT_EQ(r.code, 2) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(copy.string()), std::string::npos) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.what << ": " << r.err;
  }
  fs::remove_all(dir);
}

// Known gap, for dem/ (not edited here): the DEM checkpoint has no checksum, so a flipped
// bit in the particle arrays is read as valid state. Enable once dem/src/checkpoint.cpp
// checks one.
TEST(DemCheckpoint, FlippedBitIsRefused) {
  const fs::path dir = temp_dir("dem_flip");
  fs::create_directories(dir);
  put(dir / "bed.toml",
      "[particles]\ncount = 64\n[channel]\nwidth = 0.01\n[dem]\ncontainer_height = 0.03\n"
      "settle = false\nduration = 0.001\nsnapshot_interval = 0\npng_interval = 0\nthreads = 1\n");
  const std::vector<std::string> dem{"dem", (dir / "bed.toml").string(), "--out", dir.string()};
  ASSERT_EQ(run(dem).code, 0);
  std::string bytes = slurp(dir / "dem.ckpt");
  bytes[bytes.size() / 2] ^= 0x10;
  put(dir / "dem.ckpt", bytes);
  const CliRun r = run(with(dem, {"--restart", (dir / "dem.ckpt").string()}));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("checksum mismatch (the file is corrupt or truncated)"), std::string::npos)
      << r.err;
  fs::remove_all(dir);
}

TEST(TwofluidGuard, UnstableFixedStepStopsWithTimePlaceAndFix) {
  // ARKODE's explicit method at a fixed 1 ms step on a 64-cell periodic column: the drag
  // relaxation (rate ~ g/V_t ~ 1e2-1e3 1/s) and the 0.8 mm cells need steps far below 1 ms;
  // the solution oscillates cell to cell and leaves [0, phi_max) within 0.01 s. The scene
  // is refused up front since issue 19 (AcceptedScene.ExplicitFixedStepAboveTheStability-
  // BoundIsRefusedUpFront); the run's own guard, for a state that grows stiffer than the
  // initial one, is tested here on the run with the step set past the scene check.
  const std::vector<std::string> keys{"twofluid.boundary=periodic", "twofluid.cells=64",
                                      "twofluid.initial_amplitude=0.02", "twofluid.end_time=0.5",
                                      "twofluid.method=arkode-erk"};
  twofluid::TwoFluidRun unstable = twofluid::twofluid_run_from_scene(Scene::builtin_seed(keys));
  unstable.integrator.fixed_step = 1e-3;
  try {
    twofluid::run_twofluid(unstable, fs::path(), "");
    ADD_FAILURE() << "the 1 ms explicit step ran";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    for (const char* part :
         {"ERKStepEvolve failed", "the last accepted state (t = ", "(cell ",
          "z = ", "with the fixed step twofluid.fixed_step = 0.001 s",
          "lower twofluid.fixed_step (try 0.0001 s) or set it to 0 for adaptive steps"})
      EXPECT_NE(m.find(part), std::string::npos) << part << "\n" << m;
  }
  // Through the command, the same step is refused before any work.
  std::vector<std::string> args{"twofluid", "--out", temp_dir("unstable").string()};
  for (const std::string& k : keys) args.insert(args.end(), {"--set", k});
  args.insert(args.end(), {"--set", "twofluid.fixed_step=1e-3"});
  const CliRun r = run(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("allowed (0, 0.00038] s"), std::string::npos) << r.err;
  // A small enough fixed step runs (0.1 ms: 1000 steps to 0.1 s).
  const CliRun ok =
      run({"twofluid", "--set", "twofluid.boundary=periodic", "--set", "twofluid.cells=64", "--set",
           "twofluid.initial_amplitude=0.02", "--set", "twofluid.end_time=0.1", "--set",
           "twofluid.method=arkode-erk", "--set", "twofluid.fixed_step=1e-4", "--out",
           temp_dir("stable").string(), "--json"});
  EXPECT_EQ(ok.code, 0) << ok.err;
  fs::remove_all(temp_dir("unstable"));
  fs::remove_all(temp_dir("stable"));
}

}  // namespace
}  // namespace voidwave
