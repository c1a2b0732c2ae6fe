#pragma once
// `voidwave pipeline` as a library call (issue 8; DESIGN.md "The command"): the whole study
// of a CFD-DEM scene in one call. CFD-DEM runs of the scene forced at several frequencies
// (an ensemble of members each), `analyze` on each, the three fits of P_p and μ_p on all but
// the held-out frequency (PHYSICS.md §6-§8), twofluid runs and local/global linear stability
// with the fitted closures, the stability map with the DEM points on it, and OUT/report.md
// with PNG figures (gnuplot) and OUT/summary.json (the same numbers).
//
// The study is a sequence of named phases (src/study.cpp): DEM ensemble, analysis, fits,
// models, map, figures, report. Every step is one `voidwave` command line (recorded in its
// step.log's first line, so any step can be rerun by hand), run in-process by the caller's
// CommandRunner (the DEM runs: side by side as child processes, one per core, steps.hpp);
// its outputs go to a directory whose name carries the hash of everything the step depends
// on (the resolved scene of a run, the inputs' hashes and options of an analysis or fit),
// and a step is done when that directory holds step.json. A stopped study (SIGINT, kill, a
// crash) called again with the same request continues: finished steps are read back, a DEM
// run continues from its checkpoint, and a changed input changes the hash, so nothing stale
// is reused.
//
// The runs of one member at several frequencies share its settle and fluidize phases (one
// dem.duration = 0 run whose checkpoint each begins from: src/dem_phase.cpp).
//
// With MPI (built when Open MPI is found, run under mpirun) the DEM runs are dealt over
// the ranks round robin (a member's runs that share a start together); rank 0 then does the
// rest alone. Each run is deterministic (bitwise for any thread count), so the result is the
// one of a single process. The ranks must share the output directory (one machine, or a
// shared file system).
#include <iosfwd>
#include <numbers>
#include <string>
#include <vector>

#include "voidwave/pipeline/steps.hpp"

namespace voidwave::pipeline {

// standard: every run at the scene's forcing amplitude and grid (the seed's A = 1.5 mm is
// nonlinear: its upstroke flux falls toward U_mf, results/loop/README.md). linear: the loop
// inside the measured linear regime (issue 17): every frequency f forced at the same piston
// velocity amplitude 2 pi f A = linear_swing U (equal flux swings), on the reference grid
// (the seed's 10 mm cells, kernel 4 mm: results/seed/README.md). Both say in the report
// which regime each case is in.
enum class StudyKind { standard, linear };

struct StudyRequest {
  std::string scene_path;              // empty: the built-in CFD-DEM seed scene
  std::vector<std::string> overrides;  // KEY=VALUE for every run (--set)
  std::string size = "quick";          // smoke, quick, full (study_size in src/size.cpp)
  std::string out_dir = "pipeline-out";
  std::vector<double> frequencies;  // forcing frequencies [Hz]; empty: the size's
  double held_out = 0.0;            // frequency left out of the fits [Hz]; 0: base.frequency
  std::vector<double> velocities;   // superficial velocities [m/s]; empty: the size's
  int members = 0;                  // ensemble members per (U, f); 0: the size's
  int jobs = 0;                     // DEM runs side by side (child processes); 0: one per core
  std::string closures_from = "response";  // the fit whose closures the models use
  std::string map_x, map_y;  // stability map axes KEY=LO:HI:N; empty: U and f around the study
  StudyKind study = StudyKind::standard;
  // 2 pi f A / U of the linear study: pi/15 = 2 pi (2 Hz)(0.5 mm) / (0.030 m/s), the largest
  // amplitude of the seed bed's ladder whose response scales with A (results/loop/README.md,
  // "Where is the linear regime?"). Also the limit by which the report calls a case linear.
  double linear_swing = std::numbers::pi / 15.0;
  bool json = false;  // the summary as JSON on OUT (else a short text summary)
};

// Runs (or continues) the study; the exit code (0 done, 2 bad input, 3 numerical failure,
// kExitInterrupted stopped by a signal), a failure's message on ERR.
int run_study(const StudyRequest& request, const CommandRunner& runner, std::ostream& out,
              std::ostream& err);

// Whether this build deals the DEM runs over mpirun ranks (Open MPI found at configure time).
bool built_with_mpi();

}  // namespace voidwave::pipeline
