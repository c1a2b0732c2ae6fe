// Restart after any kill (issue 9), with the built `voidwave` binary in child processes:
//  - kill -9 at random moments of a short twofluid run and of a short dry DEM run, restart
//    from the last checkpoint (or from scratch when none was written yet), and compare the
//    output files byte for byte with an uninterrupted run;
//  - SIGTERM / SIGINT: the run stops with exit code 4 after writing a final checkpoint and
//    its outputs, and says how to continue; the continuation completes the run;
//  - determinism: the same scene twice gives the same bytes, whatever OMP_NUM_THREADS says.
// The kill moments are drawn from a seed printed on stdout; VOIDWAVE_KILL_SEED=N repeats them.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("voidwave_robust_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A child `voidwave ARGS`, stdout and stderr to files in `log_dir`.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& log_dir,
        const std::vector<std::string>& env = {})
      : out_(log_dir / "stdout.log"), err_(log_dir / "stderr.log") {
    std::vector<std::string> argv{VOIDWAVE_BIN};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    std::vector<std::string> envs = env;
    for (char** e = environ; *e; ++e) envs.emplace_back(*e);
    std::vector<char*> cenv;
    for (auto& e : envs) cenv.push_back(e.data());
    cenv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, VOIDWAVE_BIN, &fa, nullptr, cargv.data(), cenv.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid_ > 0 && !done_) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  bool started() const { return pid_ > 0; }
  bool exited() {  // without waiting
    if (done_) return true;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) record(st);
    return done_;
  }
  void signal(int s) const { ::kill(pid_, s); }
  int wait() {  // exit code, or 128 + signal
    if (!done_) {
      int st = 0;
      ::waitpid(pid_, &st, 0);
      record(st);
    }
    return code_;
  }
  std::string err() const { return slurp(err_); }
  std::string out() const { return slurp(out_); }

 private:
  void record(int st) {
    done_ = true;
    code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  fs::path out_, err_;
  pid_t pid_ = -1;
  bool done_ = false;
  int code_ = -1;
};

struct Finished {
  int code;
  std::string err;
  double seconds;
};

Finished run_to_end(const std::vector<std::string>& args, const fs::path& log_dir,
                    const std::vector<std::string>& env = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  Child c(args, log_dir, env);
  EXPECT_TRUE(c.started());
  const int code = c.wait();
  return {code, c.err(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& extra) {
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

unsigned kill_seed() {
  static const unsigned seed =
      std::getenv("VOIDWAVE_KILL_SEED")
          ? static_cast<unsigned>(std::stoul(std::getenv("VOIDWAVE_KILL_SEED")))
          : static_cast<unsigned>(std::random_device{}());
  return seed;
}

// The uninterrupted run, timed: wall seconds to the first checkpoint and to the end.
struct Reference {
  int code;
  std::string err;
  double first_checkpoint, wall;
};

Reference reference_run(const std::vector<std::string>& args, const fs::path& dir,
                        const std::string& checkpoint) {
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  Child c(with(args, {"--out", dir.string()}), dir);
  EXPECT_TRUE(c.started());
  double first = -1.0;
  while (!c.exited()) {
    if (first < 0.0 && fs::exists(dir / checkpoint)) first = since();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double wall = since();
  return {c.wait(), c.err(), first < 0.0 ? wall : first, wall};
}

struct KillCounts {
  int points = 0, before_checkpoint = 0, mid_run = 0, after_end = 0;
};

// Kills `args` (plus --out DIR) with SIGKILL at `points` random moments, restarts with
// --restart DIR/`checkpoint_name` when the checkpoint exists (else runs it again from
// scratch), and compares `files` with the uninterrupted run in `reference`. One kill in four
// falls anywhere in [0, 1.1 x wall]; the others after the first checkpoint appeared, in the
// first 90 % of the rest of the run (where a restart happens).
void kill_and_restart(const std::string& name, const std::vector<std::string>& args,
                      const fs::path& reference, const Reference& timing,
                      const std::string& checkpoint_name, const std::vector<std::string>& files,
                      int points, KillCounts& n) {
  std::mt19937 rng(kill_seed() + static_cast<unsigned>(name.size()));
  std::uniform_real_distribution<double> anywhere(0.0, 1.1 * timing.wall),
      after_checkpoint(0.0, 0.9 * (timing.wall - timing.first_checkpoint));
  for (int p = 0; p < points; ++p) {
    const fs::path dir = temp_dir(name + "_kill" + std::to_string(p));
    const fs::path ckpt = dir / checkpoint_name;
    const bool late = p % 4 != 0;
    const double delay = late ? after_checkpoint(rng) : anywhere(rng);
    bool finished_first = false;
    {
      Child c(with(args, {"--out", dir.string()}), dir);
      ASSERT_TRUE(c.started());
      while (late && !fs::exists(ckpt) && !c.exited())
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
      finished_first = c.exited();
      c.signal(SIGKILL);
      c.wait();
    }
    ++n.points;
    std::string how;
    if (finished_first) {
      ++n.after_end;
      how = "after the end";
    } else if (!fs::exists(ckpt)) {
      ++n.before_checkpoint;
      how = "before the first checkpoint: run again";
      const Finished again = run_to_end(with(args, {"--out", dir.string()}), dir);
      ASSERT_EQ(again.code, 0) << again.err;
    } else {
      ++n.mid_run;
      how = "mid-run: restart";
      const Finished resumed =
          run_to_end(with(args, {"--out", dir.string(), "--restart", ckpt.string()}), dir);
      ASSERT_EQ(resumed.code, 0) << "kill at " << delay << " s: " << resumed.err;
    }
    std::cout << name << ": kill -9 " << delay << " s after "
              << (late ? "the first checkpoint" : "the start") << " (" << how << ")\n";
    if (how == "mid-run: restart" && name == "twofluid") {  // a killed write's NAME.tmp.PID
      for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
    }
    for (const std::string& f : files)
      EXPECT_TRUE(slurp(dir / f) == slurp(reference / f))
          << name << ": " << f << " differs from the uninterrupted run after a kill at " << delay
          << " s (" << how << ")";
    fs::remove_all(dir);
  }
}

// A forced piston bed of 800 beads on 96 cells for 2 s (output every 0.01 s, checkpoints
// every 0.2 s): about 0.5 s of wall time, 0.3 s of it the steady initial bed.
const std::vector<std::string> kTwofluid{"twofluid",
                                         "--set",
                                         "particles.count=800",
                                         "--set",
                                         "twofluid.cells=96",
                                         "--set",
                                         "twofluid.end_time=2",
                                         "--set",
                                         "twofluid.checkpoint_interval=0.2"};

TEST(Robustness, TwofluidRestartsBitwiseAfterKillMinusNine) {
  std::cout << "kill seed " << kill_seed() << " (VOIDWAVE_KILL_SEED repeats it)\n";
  const fs::path ref = temp_dir("tf_reference");
  const Reference whole = reference_run(kTwofluid, ref, "twofluid.ckpt");
  ASSERT_EQ(whole.code, 0) << whole.err;
  KillCounts n;
  kill_and_restart("twofluid", kTwofluid, ref, whole, "twofluid.ckpt",
                   {"fields.csv", "probes.csv", "twofluid.ckpt"}, 6, n);
  std::cout << "twofluid: " << n.points << " kill points: " << n.mid_run << " mid-run, "
            << n.before_checkpoint << " before the first checkpoint, " << n.after_end
            << " after the end\n";
  EXPECT_EQ(n.points, 6);
  EXPECT_GE(n.mid_run, 1);
  fs::remove_all(ref);
}

// scenes/dry-bed.toml (320 beads, settle phase on) shortened to 0.03 s of shaking with a
// checkpoint every 0.005 s, no PNG (gnuplot output is not ours to compare byte for byte).
std::vector<std::string> dem_args() {
  return {"dem",   VOIDWAVE_SOURCE_DIR "/scenes/dry-bed.toml",
          "--set", "dem.duration=0.03",
          "--set", "dem.checkpoint_interval=0.005",
          "--set", "dem.png_interval=0",
          "--set", "dem.snapshot_interval=0.01",
          "--set", "dem.threads=1"};
}

TEST(Robustness, DryDemRestartsBitwiseAfterKillMinusNine) {
  const fs::path ref = temp_dir("dem_reference");
  const Reference whole = reference_run(dem_args(), ref, "dem.ckpt");
  ASSERT_EQ(whole.code, 0) << whole.err;
  KillCounts n;
  kill_and_restart(
      "dem", dem_args(), ref, whole, "dem.ckpt",
      {"energies.csv", "contacts.csv", "fields.csv", "probes.csv", "particles.pvd", "dem.ckpt",
       "snapshots/snapshot_000000.vtp", "snapshots/snapshot_000003.vtp", "settled.data"},
      5, n);
  std::cout << "dem: " << n.points << " kill points: " << n.mid_run << " mid-run, "
            << n.before_checkpoint << " before the first checkpoint, " << n.after_end
            << " after the end\n";
  EXPECT_EQ(n.points, 5);
  EXPECT_GE(n.mid_run, 1);
  fs::remove_all(ref);
}

// CFD-DEM (issue 5 + 9): the vibrated U = 0.030 seed scene shrunk to 200 beads, a short
// fluidize phase and 0.06 s of shaking with a checkpoint every 0.01 s: the fluid state is in
// the checkpoint, so every output file, the fluid's included, matches byte for byte.
std::vector<std::string> cfd_dem_args() {
  return {"dem",   VOIDWAVE_SOURCE_DIR "/scenes/seed-dem-u030-vibrated.toml",
          "--set", "particles.count=200",
          "--set", "dem.container_height=0.05",
          "--set", "dem.settle_max_time=0.3",
          "--set", "dem.fluidize_time=0.2",
          "--set", "dem.duration=0.06",
          "--set", "dem.checkpoint_interval=0.01",
          "--set", "dem.png_interval=0",
          "--set", "dem.snapshot_interval=0.02",
          "--set", "dem.field_interval=0.005",
          "--set", "dem.probe_heights=[0.005]",
          "--set", "dem.threads=1"};
}

TEST(Robustness, CfdDemRestartsBitwiseAfterKillMinusNine) {
  const fs::path ref = temp_dir("cfd_dem_reference");
  const Reference whole = reference_run(cfd_dem_args(), ref, "dem.ckpt");
  ASSERT_EQ(whole.code, 0) << whole.err;
  KillCounts n;
  kill_and_restart(
      "cfd-dem", cfd_dem_args(), ref, whole, "dem.ckpt",
      {"energies.csv", "fields.csv", "probes.csv", "fluid.csv", "particles.pvd", "fluid.pvd",
       "dem.ckpt", "snapshots/snapshot_000001.vtp", "fluid/snapshot_000001.vti"},
      4, n);
  std::cout << "cfd-dem: " << n.points << " kill points: " << n.mid_run << " mid-run, "
            << n.before_checkpoint << " before the first checkpoint, " << n.after_end
            << " after the end\n";
  EXPECT_EQ(n.points, 4);
  fs::remove_all(ref);
}

// A signal during the settle phase (issue 19): the CFD-DEM scene above with 800 beads
// settling for up to 3 s. SIGTERM half a second into the settle stops the run within a
// second (it used to run on to the end of the settle), with a checkpoint of the settle
// phase; the printed --restart continues it, and the run ends bitwise where the
// uninterrupted run ends (dem.ckpt and every output byte for byte).
TEST(Robustness, DemStopsWithinASecondOfASignalDuringTheSettleAndContinuesBitwise) {
  // N = 50, not the default 20: a settle longer than the 0.5 s waited below (at N = 20 this
  // bed settled before the signal).
  auto args = with(cfd_dem_args(),
                   {"--set", "particles.count=800", "--set", "dem.container_height=0.1", "--set",
                    "dem.settle_max_time=3", "--set", "dem.steps_per_collision=50"});
  const fs::path ref = temp_dir("settle_sig_reference"), dir = temp_dir("settle_sig");
  const Finished whole = run_to_end(with(args, {"--out", ref.string()}), ref);
  ASSERT_EQ(whole.code, 0) << whole.err;
  Child c(with(args, {"--out", dir.string()}), dir);
  ASSERT_TRUE(c.started());
  for (int i = 0; i < 5000 && c.err().find("dem: fresh run") == std::string::npos && !c.exited();
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_FALSE(c.exited()) << c.err();
  const auto t0 = std::chrono::steady_clock::now();
  c.signal(SIGTERM);
  const int code = c.wait();
  const double latency =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string err = c.err();
  ASSERT_EQ(code, 4) << err;
  std::cout << "SIGTERM during the settle: stopped after " << latency << " s\n";
  EXPECT_LT(latency, 1.0);
  EXPECT_NE(slurp(dir / "dem.ckpt.json").find("\"phase\": \"settle\""), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "settled.data"));  // the settle was not over
  const Finished resumed = run_to_end(
      with(args, {"--out", dir.string(), "--restart", (dir / "dem.ckpt").string()}), dir);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  for (const char* f : {"dem.ckpt", "settled.data", "energies.csv", "fields.csv", "fluid.csv",
                        "snapshots/snapshot_000001.vtp"})
    EXPECT_EQ(slurp(dir / f), slurp(ref / f)) << f;
  fs::remove_all(ref);
  fs::remove_all(dir);
}

// Issue 19: 16 of these 42 grid x scheme x boundary combinations of twofluid failed after
// starting (central schemes on the piston bed: CVODE flag -10 at t ~ 3e-6 s; periodic
// central4 on 512 and 800 cells: more than 32 Jacobian colours). Each now runs (0.01 s) or
// is refused before any work (exit 2, an error message, no output directory).
TEST(Robustness, EveryTwofluidGridSchemeAndBoundaryRunsOrIsRefused) {
  int ran = 0, refused = 0;
  for (const char* boundary : {"piston", "periodic"})
    for (const char* scheme : {"muscl", "central2", "central4"})
      for (int cells : {64, 100, 256, 512, 800, 1000, 1024}) {
        const fs::path dir = temp_dir("grid42"), out = dir / "run";
        const std::string what = std::string(boundary) + " " + scheme + " " + std::to_string(cells);
        const Finished r = run_to_end(
            {"twofluid", "--set", std::string("twofluid.boundary=") + boundary, "--set",
             std::string("twofluid.scheme=") + scheme, "--set",
             "twofluid.cells=" + std::to_string(cells), "--set", "twofluid.initial_amplitude=0.01",
             "--set", "twofluid.end_time=0.01", "--out", out.string()},
            dir);
        if (r.code == 0) {
          ++ran;
          EXPECT_NE(slurp(out / "summary.json").find("\"status\": \"done\""), std::string::npos)
              << what;
        } else {
          ++refused;
          EXPECT_EQ(r.code, 2) << what << ": " << r.err;
          EXPECT_NE(r.err.find("error: "), std::string::npos) << what << ": " << r.err;
          EXPECT_FALSE(fs::exists(out)) << what << ": work started";
        }
        fs::remove_all(dir);
      }
  std::cout << ran << " of 42 ran, " << refused << " refused up front\n";
  EXPECT_EQ(ran + refused, 42);
  EXPECT_EQ(refused, 14);  // central2 and central4 on the piston bed, 7 grids each
}

// Max |a - b| over the numeric columns 3 and 4 of two CSV files with the same rows.
double max_difference(const std::string& a, const std::string& b, int& rows) {
  std::istringstream sa(a), sb(b);
  double worst = 0.0;
  rows = 0;
  for (std::string la, lb; std::getline(sa, la) && std::getline(sb, lb);) {
    if (la.empty() || la[0] == '#' || la[0] == 't') continue;
    double x[4], y[4];
    if (std::sscanf(la.c_str(), "%lf,%lf,%lf,%lf", &x[0], &x[1], &x[2], &x[3]) != 4 ||
        std::sscanf(lb.c_str(), "%lf,%lf,%lf,%lf", &y[0], &y[1], &y[2], &y[3]) != 4)
      continue;
    ++rows;
    if (x[0] != y[0]) return INFINITY;
    for (int k = 2; k < 4; ++k)
      if (std::isfinite(x[k])) worst = std::max(worst, std::abs(x[k] - y[k]));
  }
  return worst;
}

TEST(Robustness, TwofluidStopsOnSigtermAndSigintWithACheckpointAndContinues) {
  const fs::path ref = temp_dir("tf_sig_reference");
  const Finished whole = run_to_end(with(kTwofluid, {"--out", ref.string()}), ref);
  ASSERT_EQ(whole.code, 0) << whole.err;
  for (int sig : {SIGTERM, SIGINT}) {
    const std::string name = sig == SIGTERM ? "SIGTERM" : "SIGINT";
    const fs::path dir = temp_dir("tf_" + name);
    Child c(with(kTwofluid, {"--out", dir.string()}), dir);
    ASSERT_TRUE(c.started());
    // After the t = 0 checkpoint (the steady bed is computed), mid-way through the run.
    for (int i = 0; i < 2000 && !fs::exists(dir / "twofluid.ckpt") && !c.exited(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::duration<double>(0.3 * whole.seconds));
    c.signal(sig);
    const int code = c.wait();
    const std::string err = c.err();
    if (code == 0) {  // finished before the signal (a very fast machine): nothing to test
      std::cout << name << ": the run ended before the signal\n";
      continue;
    }
    EXPECT_EQ(code, 4) << err;
    EXPECT_NE(err.find("twofluid: stopped by " + name + " at t = "), std::string::npos) << err;
    const std::string cont = "Continue with:\n  voidwave twofluid --set particles.count=800";
    ASSERT_NE(err.find(cont), std::string::npos) << err;
    EXPECT_NE(err.find("--out " + dir.string() + " --restart " + (dir / "twofluid.ckpt").string()),
              std::string::npos)
        << err;
    EXPECT_NE(slurp(dir / "summary.json").find("\"status\": \"interrupted\""), std::string::npos);
    // What was written is the uninterrupted run's beginning, byte for byte.
    const std::string part = slurp(dir / "probes.csv"), full = slurp(ref / "probes.csv");
    EXPECT_GT(part.size(), 300u);
    EXPECT_EQ(full.substr(0, part.size()), part);
    // The printed command continues the run (the interrupt checkpoint lies at an unscheduled
    // time: equal to the uninterrupted run to the integrator tolerance).
    const Finished resumed = run_to_end(
        with(kTwofluid, {"--out", dir.string(), "--restart", (dir / "twofluid.ckpt").string()}),
        dir);
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    int rows = 0;
    // rtol 1e-6 per step; over the 2 s of the forced bed the restart's different step
    // sequence moves phi and v by < 1e-4 (measured ~1e-6).
    EXPECT_LT(max_difference(slurp(dir / "probes.csv"), full, rows), 1e-4);
    EXPECT_EQ(rows, 201);
    fs::remove_all(dir);
  }
  fs::remove_all(ref);
}

TEST(Robustness, TwofluidIsDeterministicAcrossRunsAndThreadCounts) {
  // twofluid uses no threads; OMP_NUM_THREADS must not matter all the same.
  const std::vector<std::string> args{"twofluid",
                                      "--set",
                                      "twofluid.boundary=periodic",
                                      "--set",
                                      "twofluid.cells=64",
                                      "--set",
                                      "twofluid.initial_amplitude=0.02",
                                      "--set",
                                      "twofluid.end_time=1",
                                      "--set",
                                      "twofluid.checkpoint_interval=0.25"};
  std::vector<fs::path> dirs;
  for (const char* threads : {"OMP_NUM_THREADS=1", "OMP_NUM_THREADS=1", "OMP_NUM_THREADS=2"}) {
    dirs.push_back(temp_dir("tf_det" + std::to_string(dirs.size())));
    const Finished r =
        run_to_end(with(args, {"--out", dirs.back().string()}), dirs.back(), {threads});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  for (const char* f : {"fields.csv", "probes.csv", "twofluid.ckpt", "scene.toml"})
    for (std::size_t i = 1; i < dirs.size(); ++i)
      EXPECT_TRUE(slurp(dirs[0] / f) == slurp(dirs[i] / f)) << f << " differs in run " << i;
  for (const auto& d : dirs) fs::remove_all(d);
}

}  // namespace
