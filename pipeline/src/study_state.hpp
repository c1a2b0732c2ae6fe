#pragma once
// The study's state as its phases (study.cpp) fill it, and the pieces each phase uses:
// the study sizes (size.cpp), MPI ranks (ranks.cpp), ensemble statistics and the
// model-against-DEM rule (ensemble.cpp), figures (figures.cpp), summary and report
// (report.cpp). Private to the pipeline library.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "voidwave/common/scene.hpp"
#include "voidwave/fitting/fit.hpp"
#include "voidwave/pipeline/steps.hpp"
#include "voidwave/pipeline/study.hpp"

namespace voidwave::pipeline {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A number as a TOML/--set value and as a directory-name tag (same digits both ways).
std::string tag(double x);
double number_of(const json& j, const char* key);
// The numbers of X as fmt writes them, SEP between them.
std::string number_list(const std::vector<double>& x, const std::string& sep);

// --- study sizes (size.cpp) ----------------------------------------------------------------

// What --size changes, on top of the scene. The DEM keys shrink the bed and the record; the
// rest are the study's own choices. Stated in the report.
struct StudySize {
  std::vector<std::string> dem_sets;  // --set for every DEM run
  std::vector<double> frequencies;    // forcing frequencies [Hz]
  int members;                        // ensemble members per (U, f)
  bool second_velocity;               // also U = 0.6 U0 (the seed's 0.018 at 0.030)
  double discard;                     // transient left out of analyses and fits [s]
  double fit_bottom;                  // lowest height of the spatial wave fit [m]
  int map_points;                     // stability map resolution per axis
  int fit_iterations;                 // Ceres iteration limit of the response and waveform fits
  std::string description;
};
StudySize study_size(const std::string& size);

// --- MPI: optional, only under mpirun (ranks.cpp) ------------------------------------------

class Ranks {
 public:
  Ranks();
  ~Ranks();
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  // The largest status of all ranks (0: all well), on every rank.
  int max_status(int status) const;

 private:
  int rank_ = 0, size_ = 1;
  bool owner_ = false;
};

// --- ensemble statistics and the agree rule (ensemble.cpp) -------------------------------

struct Wave {  // spatial growth and phase speed of the forcing harmonic
  double growth = std::nan(""), growth_error = std::nan("");
  double speed = std::nan(""), speed_error = std::nan("");
  bool valid() const { return std::isfinite(growth) && std::isfinite(speed); }
};
Wave wave_of(const json& analysis);  // from `voidwave analyze --json`
json wave_json(const Wave& w);

// Inverse-variance mean of the members, its error no smaller than the members' scatter / sqrt(n).
void combine(const std::vector<double>& x, const std::vector<double>& e, double& mean,
             double& error);

// A harmonic-versus-height table: height, amplitude, unwrapped phase (upwards from the
// lowest height), amplitude error.
struct Profile {
  std::vector<double> height, amplitude, phase, error;
};
Profile read_profile(const fs::path& csv, const std::string& amplitude_column,
                     const std::string& phase_column, const std::string& error_column);
// The members' complex mean at each height (the heights agree: one scene geometry).
Profile mean_profile(const std::vector<Profile>& members);
std::string profile_csv(const Profile& p, const std::string& what);

// Model against DEM: agree when the difference is within twice the DEM's error plus the
// issue's goal (20 % of the growth rate, 10 % of the phase speed).
struct Verdict {
  double growth_error = std::nan(""), speed_error = std::nan("");  // relative to DEM
  bool growth_ok = false, speed_ok = false;
};
Verdict compare(const Wave& model, const Wave& dem);
std::string yes_no(bool ok, bool defined);

// --- the study's state ---------------------------------------------------------------------

// A fit step's outcome: the closures file's summary when it converged.
struct FitSummary {
  std::string method;
  bool ok = false;
  std::string failure;
  fitting::ClosuresFileSummary closures;
};
json fit_json(const FitSummary& f);

struct DemRun {
  double velocity, frequency, amplitude;  // U [m/s], f [Hz], A [m]
  int member;
  std::string label, hash;
  fs::path dir;
  std::vector<std::string> sets;
  json analysis;
  int start = -1;  // its shared settle and fluidize run in Study::starts (-1: its own)
  int unit = 0;    // the runs of one unit (a start and its runs) go to one MPI rank
};

// Which regime a case's forcing is in: the piston velocity amplitude V = 2 pi f A against
// U (linear when V <= linear_swing U, the measured linear range) and the lowest flux through
// the bed in the piston frame, U - V, against U_mf at the DEM's settled packing (below it
// the bed defluidizes on each upstroke: a nonlinear forcing).
struct Regime {
  double swing = std::nan("");                 // V / U [-]
  double lowest_flux = std::nan("");           // U - V [m/s]
  double minimum_fluidization = std::nan("");  // U_mf [m/s]
  double packing = std::nan("");               // the solid fraction U_mf is taken at [-]
  bool linear = false;
  std::string verdict;
};

struct Case {  // one (U, f): its members and the ensemble
  double velocity, frequency, amplitude;
  bool held_out;
  Regime regime;
  std::vector<DemRun*> members;
  Wave dem;
  int cycles = 0;
  fs::path profile;  // ensemble harmonic versus height (figures/)
  Wave twofluid, linear;
  Verdict twofluid_verdict, linear_verdict;
  std::string classification;
  fs::path twofluid_profile, global_profile, dem_spectrum, twofluid_spectrum;
};

struct Prediction {  // a converged fit's closures predicting a held-out case
  std::string method, model;
  const Case* k;
  Wave w;
  Verdict v;
};

struct Study {
  Study(const StudyRequest& request, const Ranks& ranks, StudySize size, Scene scene)
      : request(request), ranks(ranks), size(std::move(size)), scene(std::move(scene)) {}
  const StudyRequest& request;
  const Ranks& ranks;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  StudySize size;
  // The resolved study scene and what the study reads of it.
  Scene scene;
  double u0 = 0.0, held = 0.0, duration = 0.0;
  std::vector<double> velocities, freqs, probes;
  int members = 0;
  std::int64_t seed0 = 0;
  std::string probe_list;  // the probe heights as a TOML array
  std::string freq_list;   // the frequencies as --frequencies takes them
  fs::path root, scene_file, figures;
  // Filled by the phases, in order.
  std::vector<DemRun> runs;
  std::vector<DemRun> starts;  // settle and fluidize runs (dem.duration = 0) runs share
  std::vector<std::string> analysis_opts;
  std::string analysis_key;
  std::vector<Case> cases;  // not resized after the analysis phase (Prediction points in)
  std::map<std::string, FitSummary> fits;
  std::string fallback_note;
  const FitSummary* primary = nullptr;  // the fit the models use
  std::map<std::string, std::string> model_failures;
  std::map<double, json> primary_local, primary_global;
  std::vector<Prediction> predictions;
  std::string xaxis, yaxis;
  bool map_has_cases = false;
  json map_counts;
  fs::path map_csv;
  std::vector<std::string> pngs;
};

// --- the study's command lines and cases (study.cpp) ---------------------------------------
// ARGS followed by --set S for every S of SETS.
std::vector<std::string> with_sets(std::vector<std::string> args,
                                   const std::vector<std::string>& sets);
// The piston amplitude of the case (U, f) [m].
double case_amplitude(const Study& s, double u, double f);

// --- phase 1, the DEM ensemble (dem_phase.cpp) ------------------------------------------------
// Study::runs and Study::starts, with the DEM steps counted in STEPS' plan.
void plan_dem_runs(Study& s, Steps& steps, std::ostream& err);
// This rank's DEM runs, side by side: 0 when all are done, else the first failure's exit
// code (kExitInterrupted on a signal); FAILURE names the first failed run and its error.
int run_dem_phase(const Study& s, Steps& steps, std::string& failure, std::ostream& err);

// --- figures (figures.cpp): gnuplot scripts written beside their data, then run ------------
void draw_figures(Study& s, std::ostream& err);

// --- summary.json, report.md and the console summary (report.cpp) ---------------------------
void write_summary_and_report(const Study& s, Steps& steps, std::ostream& out);

}  // namespace voidwave::pipeline
