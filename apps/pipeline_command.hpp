#pragma once
// `voidwave pipeline [SCENE] [--size smoke|quick|full] [--out DIR]` (issue 8): the whole
// study in one command. CFD-DEM runs of the scene forced at several frequencies (an
// ensemble of members each), `analyze` on each, the three fits of P_p and mu_p on all but
// the held-out frequency (PHYSICS.md §6-§8), twofluid runs and local/global linear
// stability with the fitted closures, the stability map with the DEM points on it, and
// DIR/report.md with PNG figures (gnuplot) and DIR/summary.json (the same numbers).
//
// Every step is one `voidwave` command, run in-process (the DEM runs: side by side as child
// processes, one per core, apps/pipeline_steps.hpp); its outputs go to a directory
// whose name carries the hash of everything the step depends on (the resolved scene of a
// run, the inputs' hashes and options of an analysis or fit), and a step is done when
// that directory holds step.json. A stopped pipeline (SIGINT, kill, a crash) rerun with
// the same command continues: finished steps are read back, a DEM run continues from its
// checkpoint, and a changed input changes the hash, so nothing stale is reused.
//
// With MPI (built when Open MPI is found, run under mpirun) the DEM runs are dealt over
// the ranks round robin; rank 0 then does the rest alone. Each run is deterministic
// (bitwise for any thread count), so the result is the one of a single process. The ranks
// must share the output directory (one machine, or a shared file system).
#include <iosfwd>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace voidwave {

struct PipelineCommand {
  CLI::App* app = nullptr;
  std::string scene_path;  // empty: the built-in CFD-DEM seed scene
  std::vector<std::string> overrides;
  std::string size = "quick";
  std::string out_dir = "pipeline-out";
  std::vector<double> frequencies;  // forcing frequencies [Hz]; empty: the size's
  double held_out = 0.0;            // frequency left out of the fits [Hz]; 0: base.frequency
  std::vector<double> velocities;   // superficial velocities [m/s]; empty: the size's
  int members = 0;                  // ensemble members per (U, f); 0: the size's
  int jobs = 0;                     // DEM runs side by side (child processes); 0: one per core
  std::string closures_from = "response";  // the fit whose closures the models use
  std::string map_x, map_y;  // stability map axes KEY=LO:HI:N; empty: U and f around the study
  bool json = false;
};

void add_pipeline_command(CLI::App& app, PipelineCommand& command);
int run_pipeline_command(const PipelineCommand& command, std::ostream& out, std::ostream& err);

}  // namespace voidwave
