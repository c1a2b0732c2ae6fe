#pragma once
// The pipeline's steps (issue 8; side by side, issue 18). A step is one `voidwave ARGS`
// whose outputs go to its directory DIR; it is done when DIR/step.json holds its KEY (the
// hash of everything it depends on), and then it is read back, not run. stderr goes to
// DIR/step.log as it comes, stdout to DIR/step.out.
//
// Steps run in-process one at a time (run), or several side by side as child processes
// of the voidwave executable (run_side_by_side: the DEM members, one core each, instead of
// one multithreaded member at a time). A child stops when its parent dies (it gets SIGTERM,
// and a DEM run checkpoints); DIR/step.lock is held by whoever writes DIR, so a rerun after
// a kill waits for a child still writing its checkpoint instead of racing it.
//
// On the console: a line when a step starts and one when it ends, the steps' own progress
// lines (the DEM's simulated time, the fits' iterations) and the whole study's progress
// (steps done of those planned, elapsed time, ETA). On a terminal the progress is one bar
// redrawn with \r; otherwise plain lines ("pipeline: study: ...", "pipeline: LABEL: t = ...").
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace voidwave::pipeline {

// Stops the pipeline on an interrupt or a failed step that everything after it needs.
struct PipelineStop {
  int code;
  std::string message;
};

struct StepOutcome {
  int code = 0;           // exit code of the command (0: done)
  bool cached = false;    // read back from an earlier pipeline run
  bool skipped = false;   // not started (an earlier side-by-side step failed or a signal came)
  double seconds = 0.0;   // wall time (of the run that computed it)
  nlohmann::json output;  // the command's --json output (null if it printed none)
  std::string last_error;
};

// One step: LABEL for the console (its first word is its kind: dem, analyze, fit, ...),
// DIR for its outputs, KEY its inputs' hash, ARGS the voidwave command line.
struct StepSpec {
  std::string label;
  std::filesystem::path dir;
  std::string key;
  std::vector<std::string> args;
};

// The throws of a step that everything after it needs: PipelineStop unless it is done.
void require_done(const StepOutcome& o, const std::string& label, const std::filesystem::path& dir);

// Runs one `voidwave ARGS` in-process (apps passes its run_cli): the exit code, the
// --json output on OUT, messages on ERR.
using CommandRunner =
    std::function<int(const std::vector<std::string>& args, std::ostream& out, std::ostream& err)>;

// The voidwave executable side-by-side steps run (main() sets it from /proc/self/exe;
// empty in a binary that calls run_cli itself: then every step runs in-process).
void set_voidwave_executable(std::string path);
const std::string& voidwave_executable();

class Steps {
 public:
  using Clock = std::chrono::steady_clock;
  Steps(CommandRunner runner, std::ostream& err, int rank);

  // COUNT more steps of KIND are to come: the whole-study progress counts them. An upper
  // bound where a step may be skipped (the analysis of a failed model run).
  void plan(const std::string& kind, int count) { kinds_[kind].planned += count; }

  // Whether STEP is done (DIR/step.json holds its key and exit 0): run would read it back.
  static bool done(const StepSpec& step);

  // keep_failure: a failed step is read back as failed (the same inputs fail the same way);
  // false for the DEM runs, which a rerun tries again (from their checkpoint).
  StepOutcome run(const StepSpec& step, bool keep_failure = true);

  // STEPS side by side, at most JOBS at once, each a child process (in-process one after
  // another when JOBS is 1 or there is no executable); the outcomes in STEPS' order. After
  // a failure or a signal no more start (those are `skipped`); a signal is passed on to
  // the running children, which checkpoint and stop; the running ones are waited for.
  std::vector<StepOutcome> run_side_by_side(const std::vector<StepSpec>& steps, int jobs,
                                            bool keep_failure);

  // The study's last progress line (the plan is an upper bound: it may end short of it).
  void finish();

  // After the DEM phase (whose ranks must all reach the status exchange), a signal stops
  // the pipeline before its next step.
  void stop_on_interrupt() { stop_on_interrupt_ = true; }
  const nlohmann::json& timings() const { return timings_; }
  // "pipeline: " on rank 0, "pipeline[rank R]: " on the others: every console line's start.
  std::string prefix() const;
  double computed_seconds() const { return computed_; }

 private:
  struct Kind {
    int planned = 0, done = 0,
        computed = 0;      // steps planned, finished (computed or read back), computed here
    double seconds = 0.0;  // wall time of the computed ones [s]
    int side_by_side = 1;  // how many of its steps run at once
  };
  struct Active {  // a running step
    std::string label;
    Clock::time_point start;
    double fraction = std::nan("");  // from its progress lines
  };
  bool read_back(const StepSpec& step, bool keep_failure, StepOutcome& o);
  void starting(const StepSpec& step);
  StepOutcome conclude(const StepSpec& step, int code, double seconds, bool keep_failure);
  void record(const std::string& label, const StepOutcome& o);
  std::string study_progress() const;
  void show_progress(std::size_t active, const std::string& line);
  void draw_bar(const std::string& what);

  CommandRunner runner_;
  std::ostream& err_;
  int rank_;
  bool tty_;
  Clock::time_point start_, last_draw_;
  std::vector<Active> active_;
  std::map<std::string, Kind> kinds_;  // by a label's first word
  bool stop_on_interrupt_ = false;
  nlohmann::json timings_ = nlohmann::json::array();
  double computed_ = 0.0;
};

}  // namespace voidwave::pipeline
