#include "pipeline_command.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <sstream>
#include <sys/ioctl.h>
#include <toml++/toml.h>
#include <unistd.h>

#include "cli.hpp"
#include "format.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/dem/run.hpp"
#include "voidwave/fitting/fit.hpp"
#include "voidwave/twofluid/run.hpp"
#include "pipeline_steps.hpp"

#ifdef VOIDWAVE_HAVE_MPI
#include <mpi.h>
#endif

namespace voidwave {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using pipeline::PipelineStop;
using pipeline::require_done;
using pipeline::StepOutcome;
using pipeline::Steps;
using pipeline::StepSpec;

// A number as a TOML/--set value and as a directory-name tag (same digits both ways).
std::string tag(double x) { return fmt(x, 6); }
double number_of(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}


// A step key from its command line, without the output directory in it: the same study
// run into another (or a moved) directory has the same keys.
std::string key_of(const std::vector<std::string>& args, const std::filesystem::path& root) {
  std::string line = join(args, " ");
  const std::string r = root.string();
  for (std::size_t at; !r.empty() && (at = line.find(r)) != std::string::npos;) line.erase(at, r.size());
  return fnv1a_hex(line);
}

// --- study sizes -------------------------------------------------------------------------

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

StudySize study_size(const std::string& size) {
  const std::vector<std::string> lean{"dem.png_interval=0", "dem.snapshot_interval=0",
                                      "dem.statistics_interval=0.01"};
  if (size == "smoke") {
    std::vector<std::string> s{"particles.count=300",        "dem.container_height=0.06",
                               "dem.settle_max_time=0.5",    "dem.fluidize_time=0.5",
                               "dem.duration=2.0",           "dem.probe_heights=[0.004, 0.008, 0.012]",
                               "dem.checkpoint_interval=0.5"};
    s.insert(s.end(), lean.begin(), lean.end());
    return {s, {2.0, 3.0, 4.0}, 1, false, 0.5, 0.003, 16, 2,
            "smoke (CI): 300 beads (a 2 cm bed), 0.5 s fluidize, 2 s forced, one member per "
            "frequency, the solver fits capped at 2 iterations; checks the plumbing, not the physics"};
  }
  if (size == "quick") {
    std::vector<std::string> s{"particles.count=1000", "dem.container_height=0.12",
                               "dem.fluidize_time=2.0", "dem.duration=6.0",
                               "dem.probe_heights=[0.01, 0.02, 0.03, 0.04]"};
    s.insert(s.end(), lean.begin(), lean.end());
    return {s, {1.0, 2.0, 3.0}, 1, false, 1.0, 0.01, 60, 25,
            "quick: 1000 beads (a 6 cm bed), 2 s fluidize, 6 s forced, one member per "
            "frequency (4-14 whole cycles at 1-3 Hz after the 1 s discard)"};
  }
  if (size == "full")
    return {lean, {1.0, 2.0, 3.0}, 6, true, 1.0, 0.02, 100, 100,
            "full: the scene's bed (the seed: 2500 beads, 10 s forced), six members per (U, f) "
            "(120 cycles at 2 Hz, the experiment's ensemble), at U0 and 0.6 U0"};
  throw InputError("--size " + size + ": allowed smoke, quick, full");
}

// --- MPI: optional, only under mpirun ---------------------------------------------------------

[[maybe_unused]] bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

class Ranks {
 public:
  Ranks() {
#ifdef VOIDWAVE_HAVE_MPI
    if (launched_by_mpirun()) {
      int initialised = 0;
      MPI_Initialized(&initialised);
      if (!initialised) MPI_Init(nullptr, nullptr), owner_ = true;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
      MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
#else
    const char* n = std::getenv("OMPI_COMM_WORLD_SIZE");
    if (n && std::atoi(n) > 1)
      throw InputError("voidwave was built without MPI (Open MPI not found at configure time): "
                       "under mpirun -np " + std::string(n) + " every process would run the whole "
                       "pipeline into the same directory; install libopenmpi-dev and rebuild, or "
                       "run without mpirun");
#endif
  }
  ~Ranks() {
#ifdef VOIDWAVE_HAVE_MPI
    if (owner_) MPI_Finalize();
#endif
  }
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  // The largest status of all ranks (0: all well), on every rank.
  int max_status(int status) const {
#ifdef VOIDWAVE_HAVE_MPI
    if (size_ > 1) {
      int out = status;
      MPI_Allreduce(&status, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
      return out;
    }
#endif
    return status;
  }

 private:
  int rank_ = 0, size_ = 1;
  bool owner_ = false;
};

// --- data --------------------------------------------------------------------------------------

struct Wave {  // spatial growth and phase speed of the forcing harmonic
  double growth = std::nan(""), growth_error = std::nan("");
  double speed = std::nan(""), speed_error = std::nan("");
  bool valid() const { return std::isfinite(growth) && std::isfinite(speed); }
};

Wave wave_of(const json& analysis) {
  Wave w;
  if (!analysis.contains("spatial_wave")) return w;
  const json& s = analysis["spatial_wave"];
  w.growth = number_of(s, "spatial_growth_rate"), w.growth_error = number_of(s, "spatial_growth_rate_error");
  w.speed = number_of(s, "phase_speed"), w.speed_error = number_of(s, "phase_speed_error");
  return w;
}

json wave_json(const Wave& w) {
  return {{"spatial_growth_rate", number_or_null(w.growth)},
          {"spatial_growth_rate_error", number_or_null(w.growth_error)},
          {"phase_speed", number_or_null(w.speed)},
          {"phase_speed_error", number_or_null(w.speed_error)}};
}

// Inverse-variance mean of the members, its error no smaller than the members' scatter / sqrt(n).
void combine(const std::vector<double>& x, const std::vector<double>& e, double& mean, double& error) {
  double sw = 0.0, swx = 0.0;
  std::vector<double> ok;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(e[i]) && e[i] > 0.0) sw += 1.0 / (e[i] * e[i]), swx += x[i] / (e[i] * e[i]), ok.push_back(x[i]);
  if (ok.empty()) {
    mean = error = std::nan("");
    return;
  }
  mean = swx / sw, error = std::sqrt(1.0 / sw);
  if (ok.size() > 1) {
    double m = 0.0, v = 0.0;
    for (double y : ok) m += y;
    m /= ok.size();
    for (double y : ok) v += (y - m) * (y - m);
    error = std::max(error, std::sqrt(v / (ok.size() - 1) / ok.size()));
  }
}

// A harmonic-versus-height table: height, amplitude, unwrapped phase (upwards from the
// lowest height), amplitude error.
struct Profile {
  std::vector<double> height, amplitude, phase, error;
};

Profile read_profile(const fs::path& csv, const std::string& amplitude_column, const std::string& phase_column,
                     const std::string& error_column) {
  const CsvTable t = read_csv(csv);
  const int ch = t.column("height", csv.string()), ca = t.column(amplitude_column, csv.string()),
            cp = t.column(phase_column, csv.string());
  const int ce = error_column.empty() ? -1 : t.column(error_column, csv.string());
  Profile p;
  for (const auto& r : t.rows) {
    p.height.push_back(r[ch]), p.amplitude.push_back(r[ca]), p.phase.push_back(r[cp]);
    p.error.push_back(ce < 0 ? 0.0 : r[ce]);
  }
  return p;
}

void unwrap(std::vector<double>& phase) {
  for (std::size_t i = 1; i < phase.size(); ++i) {
    while (phase[i] - phase[i - 1] > std::numbers::pi) phase[i] -= 2.0 * std::numbers::pi;
    while (phase[i] - phase[i - 1] < -std::numbers::pi) phase[i] += 2.0 * std::numbers::pi;
  }
}

// The members' complex mean at each height (the heights agree: one scene geometry).
Profile mean_profile(const std::vector<Profile>& members) {
  Profile m = members.front();
  for (std::size_t i = 0; i < m.height.size(); ++i) {
    std::complex<double> x = 0.0;
    double e2 = 0.0;
    for (const Profile& p : members) x += std::polar(p.amplitude[i], p.phase[i]), e2 += p.error[i] * p.error[i];
    x /= static_cast<double>(members.size());
    m.amplitude[i] = std::abs(x), m.phase[i] = std::arg(x);
    m.error[i] = std::sqrt(e2) / members.size();
  }
  return m;
}

std::string profile_csv(const Profile& p, const std::string& what) {
  Profile q = p;
  unwrap(q.phase);
  std::ostringstream s;
  s << "# voidwave pipeline: forcing harmonic of the solid fraction versus height, " << what
    << "; phi = mean + Re[X exp(-i 2 pi f t)], phase unwrapped upwards\n"
    << "height,amplitude,phase,amplitude_error\n" << std::setprecision(9);
  for (std::size_t i = 0; i < q.height.size(); ++i)
    s << q.height[i] << ',' << q.amplitude[i] << ',' << q.phase[i] << ',' << q.error[i] << '\n';
  return s.str();
}

// What a closures.toml from `voidwave fit` says (read back from the file, so a cached fit
// reports exactly what a fresh one did).
struct FitSummary {
  std::string method;
  bool ok = false;
  std::string failure;
  fs::path file;
  double pressure_slope = std::nan(""), pressure_slope_error = std::nan("");
  double viscosity = std::nan(""), viscosity_error = std::nan("");
  double reduced_chi_square = std::nan("");
  std::string classification, verdict, pressure_model, viscosity_model;
  double absolute_boundary = std::nan(""), wallis_threshold = std::nan("");
  std::vector<std::string> warnings;
  std::vector<double> phi, pp, pp_err, mu, mu_err;  // [fit.curves]
};

std::vector<double> doubles(const toml::node_view<const toml::node>& n) {
  std::vector<double> v;
  if (const toml::array* a = n.as_array())
    for (const toml::node& e : *a) v.push_back(e.value<double>().value_or(std::nan("")));
  return v;
}

FitSummary read_fit(const std::string& method, const fs::path& file) {
  FitSummary f;
  f.method = method, f.file = file, f.ok = true;
  const toml::table t = toml::parse_file(file.string());
  f.pressure_model = t["fit"]["pressure_model"].value_or(std::string());
  f.viscosity_model = t["fit"]["viscosity_model"].value_or(std::string());
  f.reduced_chi_square = t["fit"]["residuals"]["reduced_chi_square"].value_or(std::nan(""));
  if (const toml::array* w = t["fit"]["warnings"].as_array())
    for (const toml::node& e : *w) f.warnings.push_back(e.value_or(std::string()));
  if (const toml::array* s = t["sanity"].as_array(); s && !s->empty()) {
    const toml::table& s0 = *s->front().as_table();
    f.pressure_slope = s0["pressure_slope"].value_or(std::nan(""));
    f.pressure_slope_error = s0["pressure_slope_error"].value_or(std::nan(""));
    f.classification = s0["classification"].value_or(std::string());
    f.verdict = s0["verdict"].value_or(std::string());
    f.absolute_boundary = s0["absolute_boundary"].value_or(std::nan(""));
    f.wallis_threshold = s0["wallis_threshold"].value_or(std::nan(""));
  }
  const auto c = t["fit"]["curves"];
  f.phi = doubles(c["solid_fraction"]), f.pp = doubles(c["particle_pressure"]);
  f.pp_err = doubles(c["particle_pressure_error"]), f.mu = doubles(c["particle_viscosity"]);
  f.mu_err = doubles(c["particle_viscosity_error"]);
  // mu_p at the middle of the data range (the constant family: its value).
  if (!f.mu.empty()) f.viscosity = f.mu[f.mu.size() / 2], f.viscosity_error = f.mu_err[f.mu.size() / 2];
  return f;
}

json fit_json(const FitSummary& f) {
  if (!f.ok) return {{"method", f.method}, {"converged", false}, {"failure", f.failure}};
  return {{"method", f.method},
          {"converged", true},
          {"closures", f.file.string()},
          {"pressure_model", f.pressure_model},
          {"viscosity_model", f.viscosity_model},
          {"pressure_slope", number_or_null(f.pressure_slope)},
          {"pressure_slope_error", number_or_null(f.pressure_slope_error)},
          {"particle_viscosity", number_or_null(f.viscosity)},
          {"particle_viscosity_error", number_or_null(f.viscosity_error)},
          {"reduced_chi_square", number_or_null(f.reduced_chi_square)},
          {"absolute_boundary", number_or_null(f.absolute_boundary)},
          {"wallis_threshold", number_or_null(f.wallis_threshold)},
          {"classification", f.classification},
          {"warnings", f.warnings}};
}

// Model against DEM: agree when the difference is within twice the DEM's error plus the
// issue's goal (20 % of the growth rate, 10 % of the phase speed).
struct Verdict {
  double growth_error = std::nan(""), speed_error = std::nan("");  // relative to DEM
  bool growth_ok = false, speed_ok = false;
};

Verdict compare(const Wave& model, const Wave& dem) {
  Verdict v;
  if (!model.valid() || !dem.valid()) return v;
  v.growth_error = (model.growth - dem.growth) / std::abs(dem.growth);
  v.speed_error = (model.speed - dem.speed) / std::abs(dem.speed);
  const double ge = std::isfinite(dem.growth_error) ? dem.growth_error : 0.0;
  const double se = std::isfinite(dem.speed_error) ? dem.speed_error : 0.0;
  v.growth_ok = std::abs(model.growth - dem.growth) <= 2.0 * ge + 0.2 * std::abs(dem.growth);
  v.speed_ok = std::abs(model.speed - dem.speed) <= 2.0 * se + 0.1 * std::abs(dem.speed);
  return v;
}

std::string yes_no(bool ok, bool defined) { return !defined ? "n/a" : ok ? "agree" : "**disagree**"; }

// --- figures (gnuplot scripts written beside their data, then run) ---------------------------

bool run_gnuplot(const fs::path& script, std::ostream& err) {
  if (!dem::on_path("gnuplot")) return false;
  const std::string cmd = "cd '" + script.parent_path().string() + "' && gnuplot '" + script.filename().string() + "' 2>gnuplot.log";
  if (std::system(cmd.c_str()) != 0) {
    err << "pipeline: warning: gnuplot failed on " << script.string() << " (see gnuplot.log beside it)\n";
    return false;
  }
  return true;
}

// --- the study ---------------------------------------------------------------------------------

struct DemRun {
  double velocity, frequency;
  int member;
  std::string label, hash;
  fs::path dir;
  std::vector<std::string> sets;
  json analysis;
};

struct Case {  // one (U, f): its members and the ensemble
  double velocity, frequency;
  bool held_out;
  std::vector<DemRun*> members;
  Wave dem;
  int cycles = 0;
  fs::path profile;  // ensemble harmonic versus height (figures/)
  Wave twofluid, linear;
  Verdict twofluid_verdict, linear_verdict;
  std::string classification;
  fs::path twofluid_profile, global_profile, dem_spectrum, twofluid_spectrum;
};

std::vector<std::string> with_sets(std::vector<std::string> args, const std::vector<std::string>& sets) {
  for (const std::string& s : sets) args.push_back("--set"), args.push_back(s);
  return args;
}


// 1. This rank's DEM runs (dealt round robin), side by side: this rank's share of the
// cores, one member per core when there are as many members as cores (a 2500-bead member
// runs 1.6x more members per hour that way than one multithreaded member at a time,
// results/ensemble-throughput/), the cores split over the members otherwise. dem.threads
// changes no result (bitwise), so it is not part of a run's hash.
struct DemPhase {
  int status = 0;       // 0: all done; else the first failure's exit code, or kExitInterrupted
  std::string failure;  // the first failed run and its error
};

DemPhase run_dem_phase(const std::vector<DemRun>& runs, const Ranks& ranks, int jobs_option, const fs::path& scene_file,
                       double duration, Steps& steps, std::ostream& err) {
  std::vector<StepSpec> mine;
  std::vector<std::size_t> mine_index;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (static_cast<int>(i % ranks.size()) != ranks.rank()) continue;
    mine_index.push_back(i);
    mine.push_back({runs[i].label, runs[i].dir, runs[i].hash, {}});
  }
  const int share = std::max(1, available_cores() / ranks.size());
  const int jobs = std::max(1, std::min(jobs_option > 0 ? jobs_option : share, static_cast<int>(mine.size())));
  const int threads = std::max(1, share / jobs);
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const DemRun& r = runs[mine_index[k]];
    std::vector<std::string> args = with_sets({"dem", scene_file.string()}, r.sets);
    args.insert(args.end(), {"--set", "dem.threads=" + std::to_string(threads)});
    if (fs::exists(r.dir / "dem.ckpt") && !fs::exists(r.dir / "step.json"))
      args.push_back("--restart"), args.push_back((r.dir / "dem.ckpt").string());
    args.insert(args.end(), {"--out", r.dir.string(), "--json"});
    mine[k].args = args;
  }
  const std::string said = steps.prefix();
  err << said << mine.size()
      << " CFD-DEM run(s) here, " << jobs << " side by side on " << threads << " thread(s) each (" << share
      << " core(s); --jobs)\n";
  const auto dem_start = std::chrono::steady_clock::now();
  const std::vector<StepOutcome> dem_outcomes = steps.run_side_by_side(mine, jobs, false);
  const double dem_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - dem_start).count();
  DemPhase phase;
  int computed_members = 0;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const StepOutcome& o = dem_outcomes[k];
    computed_members += !o.cached && !o.skipped && o.code == 0;
    if (o.skipped || o.code == 0 || phase.status != 0) continue;
    phase.status = o.code;
    phase.failure = mine[k].label + ": " + o.last_error + " (log " + (mine[k].dir / "step.log").string() + ")";
  }
  if (interrupted()) phase.status = kExitInterrupted;
  // Members per hour is what the statistics cost (issue 18): the DEM phase's rate.
  if (computed_members > 0)
    err << said << "DEM phase: "
        << computed_members << " member(s) in " << fmt(dem_wall, 3) << " s wall, "
        << fmt(computed_members * duration / dem_wall, 3) << " member-simulated s per wall s\n";
  return phase;
}

int run_study(const PipelineCommand& c, std::ostream& out, std::ostream& err) {
  const auto start = std::chrono::steady_clock::now();
  const Ranks ranks;
  const StudySize size = study_size(c.size);
  if (c.closures_from != "stress" && c.closures_from != "response" && c.closures_from != "waveform")
    throw InputError("--closures-from " + c.closures_from + ": allowed stress, response, waveform");
  // The base scene: the user's (or the built-in CFD-DEM seed), the size's keys, --set last.
  std::vector<std::string> base_sets = size.dem_sets;
  base_sets.insert(base_sets.end(), c.overrides.begin(), c.overrides.end());
  auto resolve = [&](const std::vector<std::string>& sets) {
    return c.scene_path.empty() ? Scene::builtin_seed_dem(sets) : Scene::from_file(c.scene_path, sets);
  };
  Scene base = resolve(base_sets);
  // The fits' and models' twofluid grid: cells of about one bead over the domain (twice the
  // bed), as twofluid.cells' default is for the seed bed; a smaller DEM bed would otherwise
  // get cells of a fraction of a bead and a stiff, slow model. --set twofluid.cells wins.
  const bool cells_set = std::any_of(c.overrides.begin(), c.overrides.end(),
                                     [](const std::string& o) { return o.rfind("twofluid.cells", 0) == 0; });
  if (!cells_set && base.has_section("dem") && base.has_section("fluid")) {
    const TwoFluidRun tf = twofluid_run_from_scene(base);
    const long cells = std::max(32L, std::lround(tf.column.length / base.number("particles.diameter")));
    base_sets.insert(base_sets.begin(), "twofluid.cells=" + std::to_string(cells));
    base = resolve(base_sets);
  }
  if (!base.has_section("dem") || !base.has_section("fluid") || !base.has_section("base"))
    throw InputError(base.source() + ": the pipeline needs a CFD-DEM scene with a vibrated piston: [dem], [fluid] "
                     "and [base] sections (e.g. scenes/seed-dem-u030-vibrated.toml)");
  const double u0 = base.number("fluid.superficial_velocity");
  std::vector<double> velocities = c.velocities.empty() ? std::vector<double>{u0} : c.velocities;
  if (c.velocities.empty() && size.second_velocity) velocities.push_back(0.6 * u0);
  const std::vector<double> freqs = c.frequencies.empty() ? size.frequencies : c.frequencies;
  const double held = c.held_out > 0.0 ? c.held_out : base.number("base.frequency");
  if (std::find(freqs.begin(), freqs.end(), held) == freqs.end())
    throw InputError("--held-out " + fmt(held) + " Hz is not among the forcing frequencies " +
                     join([&] { std::vector<std::string> s; for (double f : freqs) s.push_back(fmt(f)); return s; }(), ",") +
                     " Hz: the held-out check predicts one of the study's DEM runs");
  if (freqs.size() < 2)
    throw InputError("--frequencies: need at least two (one held out, the others fitted)");
  for (double f : freqs)
    if (!(f > 0.0)) throw InputError("--frequencies: " + fmt(f) + " Hz is out of range: allowed (0, inf)");
  for (double u : velocities)
    if (!(u > 0.0)) throw InputError("--velocities: " + fmt(u) + " m/s is out of range: allowed (0, inf)");
  const int members = c.members > 0 ? c.members : size.members;
  const std::int64_t seed0 = base.integer("dem.seed");
  const double duration = base.number("dem.duration");
  const std::vector<double> probes = base.numbers("dem.probe_heights");
  std::string probe_list = "[";
  for (std::size_t i = 0; i < probes.size(); ++i) probe_list += (i ? ", " : "") + tag(probes[i]);
  probe_list += "]";

  const fs::path root(c.out_dir);
  const fs::path scene_file = root / "scene.toml";
  const fs::path figures = root / "figures";
  if (ranks.rank() == 0) {
    fs::create_directories(figures);
    write_file_atomically(scene_file, "# voidwave pipeline: resolved base scene (" + base.source() + ", --size " + c.size +
                                          ", hash " + base.hash() + ")\n" + base.to_toml() + "\n");
  }
  ranks.max_status(0);  // the scene file exists before any rank reads it
  install_interrupt_handlers();
  Steps steps(err, ranks.rank());

  // 1. DEM runs, dealt over the ranks.
  std::vector<DemRun> runs;
  for (double u : velocities)
    for (double f : freqs)
      for (int m = 0; m < members; ++m) {
        DemRun r{u, f, m, "", "", {}, {}, json()};
        r.sets = {"fluid.superficial_velocity=" + tag(u), "base.frequency=" + tag(f),
                  "dem.seed=" + std::to_string(seed0 + m)};
        r.hash = Scene::from_file(scene_file, r.sets).hash();
        r.label = "dem U=" + tag(u) + " f=" + tag(f) + " member " + std::to_string(m);
        std::string name = "U";
        name += tag(u) + "-f" + tag(f) + "-m" + std::to_string(m) + "-" + r.hash;
        r.dir = root / "dem" / name;
        runs.push_back(r);
      }
  if (ranks.rank() == 0)
    err << "pipeline: " << runs.size() << " CFD-DEM runs (" << velocities.size() << " U x " << freqs.size()
        << " f x " << members << " members) of " << base.source() << ", size " << c.size << ", " << ranks.size()
        << " rank(s); output in " << root.string() << "\n";
  // The study's steps, for its progress line: this rank's DEM runs; on rank 0 everything
  // after them, with the held-out case's models for the two other fits (an upper bound: a
  // failed fit or model run skips its own).
  {
    int mine = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) mine += static_cast<int>(i % ranks.size()) == ranks.rank();
    steps.plan("dem", mine);
    if (ranks.rank() == 0) {
      const int cases = static_cast<int>(velocities.size() * freqs.size()), held = static_cast<int>(velocities.size());
      steps.plan("analyze", static_cast<int>(runs.size()) + cases + 2 * held);
      steps.plan("fit", 3);
      steps.plan("twofluid", cases + 2 * held);
      steps.plan("stability", 2 * held + 1 + 2 * held);  // local and global per U, the map, held-out locals
    }
  }
  const auto [status, failure] = run_dem_phase(runs, ranks, c.jobs, scene_file, duration, steps, err);
  const int all = ranks.max_status(status);
  if (ranks.rank() != 0) return status;
  if (all != 0) {
    if (all == kExitInterrupted)
      err << "pipeline: stopped; the finished steps and the DEM checkpoints are kept: run the same command again to continue\n";
    else
      err << "pipeline: a DEM run failed" << (failure.empty() ? " on another rank (see its step.log)" : ": " + failure) << "\n";
    return all;
  }

  steps.stop_on_interrupt();
  // 2. Analysis of every member, the ensemble of every (U, f).
  const std::vector<std::string> analysis_opts{"--discard", tag(size.discard), "--fit-bottom", tag(size.fit_bottom), "--json"};
  const std::string analysis_key = join(analysis_opts, " ");
  for (DemRun& r : runs) {
    const fs::path dir = r.dir / "analysis";
    std::vector<std::string> args{"analyze", r.dir.string()};
    args.insert(args.end(), analysis_opts.begin(), analysis_opts.end());
    const StepOutcome o = steps.run({"analyze " + r.label, dir, fnv1a_hex(r.hash + analysis_key), args});
    require_done(o, "analyze " + r.label, dir);
    r.analysis = o.output;
  }
  std::vector<Case> cases;
  for (double u : velocities)
    for (double f : freqs) {
      Case k{u, f, f == held, {}, {}, 0, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
      std::vector<double> g, ge, s, se;
      std::vector<Profile> profiles;
      for (DemRun& r : runs)
        if (r.velocity == u && r.frequency == f) {
          k.members.push_back(&r);
          const Wave w = wave_of(r.analysis);
          g.push_back(w.growth), ge.push_back(w.growth_error), s.push_back(w.speed), se.push_back(w.speed_error);
          if (!r.analysis["probes"].empty()) k.cycles += r.analysis["probes"][0].value("cycles_averaged", 0);
          profiles.push_back(read_profile(r.dir / "analysis" / "harmonic_vs_height.csv", "amplitude", "phase", "amplitude_error"));
        }
      combine(g, ge, k.dem.growth, k.dem.growth_error);
      combine(s, se, k.dem.speed, k.dem.speed_error);
      k.profile = figures / ("dem-U" + tag(u) + "-f" + tag(f) + ".csv");
      write_file_atomically(k.profile, profile_csv(mean_profile(profiles), "CFD-DEM ensemble of " + std::to_string(profiles.size()) + " member(s)"));
      k.dem_spectrum = k.members.front()->dir / "analysis" / ("spectrum_" + probe_tag(probes.front()) + "m.csv");
      cases.push_back(k);
    }

  // 3. The three fits on every run not at the held-out frequency.
  std::vector<std::string> fit_dirs, fit_hashes;
  for (const DemRun& r : runs)
    if (r.frequency != held) fit_dirs.push_back(r.dir.string()), fit_hashes.push_back(r.hash);
  std::map<std::string, FitSummary> fits;
  for (const std::string method : {"stress", "response", "waveform"}) {
    const std::string key = fnv1a_hex(method + join(fit_hashes, ",") + tag(size.discard) + "contact,constant" +
                                      std::to_string(std::string(method) == "stress" ? 100 : size.fit_iterations));
    const fs::path dir = root / "fits" / (method + "-" + key);
    std::vector<std::string> args{"fit"};
    args.insert(args.end(), fit_dirs.begin(), fit_dirs.end());
    // P_p = c phi/(phi_max - phi): a family that diverges at packing, which the nonlinear
    // twofluid runs of the forced bed need (PHYSICS.md §5; a linear P_p lets phi pass packing).
    // The solver fits (each iteration integrates the model) are capped by the size; the
    // stress fit (automatic differentiation, milliseconds) keeps fit's own limit.
    const int iterations = std::string(method) == "stress" ? 100 : size.fit_iterations;
    args.insert(args.end(), {"--method", method, "--pressure", "contact", "--viscosity", "constant", "--discard",
                             tag(size.discard), "--max-iterations", std::to_string(iterations),
                             "--out", (dir / "closures.toml").string()});
    const StepOutcome o = steps.run({"fit " + method, dir, key, args});
    if (o.code == kExitInterrupted) require_done(o, "fit " + method, dir);
    FitSummary f;
    f.method = method;
    if (o.code == 0) {
      f = read_fit(method, dir / "closures.toml");
    } else {
      f.failure = o.last_error;
    }
    fits[method] = f;
  }
  // The models use the --closures-from fit; if it failed, the first converged of stress,
  // response, waveform (the report says so).
  std::string used = c.closures_from, fallback_note;
  if (!fits[used].ok) {
    for (const std::string m : {"stress", "response", "waveform"})
      if (fits[m].ok) {
        fallback_note = "the " + used + " fit (--closures-from) failed (" + fits[used].failure + "); the models use the " + m + " fit instead";
        used = m;
        break;
      }
    if (fallback_note.empty())
      throw PipelineStop{kExitNumericalError, "no fit converged (" + c.closures_from + ": " + fits[c.closures_from].failure +
                                                  "): nothing to run the models with; see the fits' step.log under " + (root / "fits").string()};
    err << "pipeline: " << fallback_note << "\n";
  }
  const FitSummary& primary = fits[used];

  // 4. Models with the fitted closures: twofluid runs (analysed like the DEM), local and
  //    global linear stability, at every (U, f) with the primary closures and at the held-out
  //    (U, f) with every converged fit.
  auto case_sets = [](double u, double f) {
    return std::vector<std::string>{"fluid.superficial_velocity=" + tag(u), "base.frequency=" + tag(f)};
  };
  const std::vector<std::string> tf_sets{"twofluid.end_time=" + tag(duration), "twofluid.probe_heights=" + probe_list};
  std::map<std::string, std::string> model_failures;
  // Returns false (and records why) when the model cannot be run with these closures.
  auto twofluid_of = [&](const FitSummary& fit, const Case& k, Wave& w, fs::path& run_dir) {
    std::vector<std::string> sets = tf_sets;
    for (const std::string& x : case_sets(k.velocity, k.frequency)) sets.push_back(x);
    std::vector<std::string> resolved = fitting::closures_file_overrides(fit.file);
    resolved.insert(resolved.end(), sets.begin(), sets.end());
    const std::string hash = Scene::from_file(scene_file, resolved).hash();
    const std::string label = "twofluid (" + fit.method + " closures) U=" + tag(k.velocity) + " f=" + tag(k.frequency);
    run_dir = root / "twofluid" / (fit.method + "-U" + tag(k.velocity) + "-f" + tag(k.frequency) + "-" + hash);
    std::vector<std::string> args = with_sets({"twofluid", scene_file.string(), "--closures", fit.file.string()}, sets);
    args.insert(args.end(), {"--out", run_dir.string(), "--json"});
    StepOutcome o = steps.run({label, run_dir, hash, args});
    if (o.code == kExitInterrupted) require_done(o, label, run_dir);
    if (o.code != 0) return model_failures[label] = o.last_error, false;
    std::vector<std::string> an{"analyze", run_dir.string()};
    an.insert(an.end(), analysis_opts.begin(), analysis_opts.end());
    o = steps.run({"analyze " + label, run_dir / "analysis", fnv1a_hex(hash + analysis_key), an});
    if (o.code == kExitInterrupted) require_done(o, "analyze " + label, run_dir / "analysis");
    if (o.code != 0) return model_failures["analyze " + label] = o.last_error, false;
    w = wave_of(o.output);
    return true;
  };
  // Local stability (PHYSICS.md §6) at U for all frequencies: k+ per frequency, classification.
  std::string fl;  // the frequencies as --frequencies takes them
  for (double f : freqs) fl += (fl.empty() ? "" : ",") + tag(f);
  auto local_of = [&](const FitSummary& fit, double u, json& result) {
    std::vector<std::string> args{"stability", scene_file.string(), "--closures", fit.file.string(),
                                  "--set", "fluid.superficial_velocity=" + tag(u), "--frequencies", fl, "--json"};
    const std::string key = fnv1a_hex(key_of(args, root) + base.hash());  // with the fit's key (its directory)
    const fs::path dir = root / "stability" / (fit.method + "-U" + tag(u) + "-" + key);
    const std::string label = "stability (" + fit.method + " closures) U=" + tag(u);
    const StepOutcome o = steps.run({label, dir, key, args});
    if (o.code == kExitInterrupted) require_done(o, label, dir);
    if (o.code != 0) return model_failures[label] = o.last_error, false;
    result = o.output;
    return true;
  };
  auto local_wave = [](const json& st, double f) {
    Wave w;
    if (st.is_null()) return w;
    for (const json& x : st["forcing"])
      if (std::abs(x.value("frequency", 0.0) - f) < 1e-12)
        w.growth = number_of(x, "spatial_growth_rate"), w.speed = number_of(x, "phase_speed");
    return w;
  };
  std::map<double, json> primary_local;
  for (double u : velocities) {
    json st;
    if (local_of(primary, u, st)) primary_local[u] = st;
  }
  // Global forced response of the finite bed (PHYSICS.md §6), primary closures.
  std::map<double, json> primary_global;
  for (double u : velocities) {
    const std::string key = fnv1a_hex("global" + tag(u) + fl + primary.file.parent_path().filename().string() + base.hash());
    const fs::path dir = root / "global" / (primary.method + "-U" + tag(u) + "-" + key);
    const std::vector<std::string> args{"stability", "global", scene_file.string(), "--closures", primary.file.string(),
                                        "--set", "fluid.superficial_velocity=" + tag(u), "--frequencies", fl,
                                        "--modes", "0", "--out", dir.string(), "--json"};
    const std::string label = "stability global (" + primary.method + " closures) U=" + tag(u);
    const StepOutcome o = steps.run({label, dir, key, args});
    if (o.code == kExitInterrupted) require_done(o, label, dir);
    if (o.code == 0) primary_global[u] = o.output;
    else model_failures[label] = o.last_error;
  }
  for (Case& k : cases) {
    fs::path tf_dir;
    if (twofluid_of(primary, k, k.twofluid, tf_dir)) {
      k.twofluid_profile = figures / ("twofluid-U" + tag(k.velocity) + "-f" + tag(k.frequency) + ".csv");
      write_file_atomically(k.twofluid_profile, profile_csv(read_profile(tf_dir / "analysis" / "harmonic_vs_height.csv", "amplitude", "phase", "amplitude_error"),
                                                            "twofluid model, " + primary.method + " closures"));
      k.twofluid_spectrum = tf_dir / "analysis" / ("spectrum_" + probe_tag(probes.front()) + "m.csv");
    }
    if (primary_local.count(k.velocity)) {
      k.linear = local_wave(primary_local[k.velocity], k.frequency);
      k.classification = primary_local[k.velocity].value("classification", "");
    }
    if (primary_global.count(k.velocity))
      for (const json& g : primary_global[k.velocity]["forced"])
        if (std::abs(g.value("frequency", 0.0) - k.frequency) < 1e-12) {
          k.global_profile = figures / ("global-U" + tag(k.velocity) + "-f" + tag(k.frequency) + ".csv");
          write_file_atomically(k.global_profile, profile_csv(read_profile(g["csv"].get<std::string>(), "amplitude", "phase", ""),
                                                              "global linear response, " + primary.method + " closures"));
        }
    k.twofluid_verdict = compare(k.twofluid, k.dem);
    k.linear_verdict = compare(k.linear, k.dem);
  }
  // Held-out: every converged fit predicts the held-out (U, f) runs.
  struct Prediction {
    std::string method, model;
    const Case* k;
    Wave w;
    Verdict v;
  };
  std::vector<Prediction> predictions;
  for (const Case& k : cases) {
    if (!k.held_out) continue;
    for (const auto& [method, fit] : fits) {
      if (!fit.ok) continue;
      Wave tw = k.twofluid, lw = k.linear;
      if (method != primary.method) {
        fs::path dir;
        tw = Wave{};
        twofluid_of(fit, k, tw, dir);
        json st;
        lw = local_of(fit, k.velocity, st) ? local_wave(st, k.frequency) : Wave{};
      }
      predictions.push_back({method, "twofluid", &k, tw, compare(tw, k.dem)});
      predictions.push_back({method, "linear (local k+)", &k, lw, compare(lw, k.dem)});
    }
  }

  // 5. The stability map over (U, f) from the primary closures, the DEM cases on it.
  const double fmax = *std::max_element(freqs.begin(), freqs.end());
  const std::string xaxis = !c.map_x.empty() ? c.map_x
                            : "fluid.superficial_velocity=" + tag(0.4 * u0) + ":" + tag(1.8 * u0) + ":" + std::to_string(size.map_points);
  const std::string yaxis = !c.map_y.empty() ? c.map_y
                            : "base.frequency=" + tag(0.25) + ":" + tag(2.0 * fmax) + ":" + std::to_string(size.map_points);
  // The DEM cases go on the map when its axes are U and f.
  const bool map_has_cases = xaxis.rfind("fluid.superficial_velocity=", 0) == 0 && yaxis.rfind("base.frequency=", 0) == 0;
  json map_counts;
  fs::path map_csv;
  {
    const std::vector<std::string> args0{"stability", "map", scene_file.string(), "--closures", primary.file.string(),
                                         "--x", xaxis, "--y", yaxis};
    const std::string key = fnv1a_hex(key_of(args0, root) + base.hash());
    const fs::path dir = root / "map" / (primary.method + "-" + key);
    std::vector<std::string> args = args0;
    args.insert(args.end(), {"--out", dir.string(), "--json"});
    const StepOutcome o = steps.run({"stability map (" + primary.method + " closures)", dir, key, args});
    if (o.code == kExitInterrupted) require_done(o, "stability map", dir);
    if (o.code == 0) map_counts = o.output.value("counts", json()), map_csv = dir / "map.csv";
    else model_failures["stability map"] = o.last_error;
  }
  {
    std::ostringstream pts;
    pts << "# voidwave pipeline: the CFD-DEM cases on the stability map; agree: linear theory's -Im k+ within "
           "2 DEM errors + 20 % of the DEM growth rate\nU,f,dem_growth,linear_growth,agree\n" << std::setprecision(9);
    for (const Case& k : cases)
      pts << k.velocity << ',' << k.frequency << ',' << k.dem.growth << ',' << k.linear.growth << ','
          << (k.linear_verdict.growth_ok ? 1 : 0) << '\n';
    write_file_atomically(figures / "map-points.csv", pts.str());
  }

  // 6. Figures.
  const bool gnuplot = dem::on_path("gnuplot");
  std::vector<std::string> pngs;
  if (!gnuplot) err << "pipeline: warning: gnuplot not found: the figures' data are in " << figures.string() << ", no PNG drawn\n";
  auto rel = [&](const fs::path& p) { return fs::relative(p, figures).string(); };
  double bed_top = 0.0;  // 1.1 x the highest mean bed height of the DEM runs [m]
  for (const DemRun& r : runs) bed_top = std::max(bed_top, 1.1 * r.analysis.value("mean_bed_height", 0.0));
  std::vector<const Case*> u0_cases;
  for (const Case& k : cases)
    if (k.velocity == velocities.front()) u0_cases.push_back(&k);
  {
    std::ostringstream g;
    g << "# voidwave pipeline: forcing harmonic versus height, CFD-DEM against the models\n"
         "set terminal pngcairo size 1300," << 330 * u0_cases.size() + 80 << " font 'DejaVu Sans,10'\n"
         "set output 'harmonic.png'\nset datafile separator ','\nset datafile columnheaders\n"
         "set multiplot layout " << u0_cases.size() << ",2 title 'forcing harmonic of the solid fraction, U = "
      << fmt(velocities.front()) << " m/s (DEM: ensemble mean +- error; models: " << primary.method << " closures)'\n"
      << "set key top right\nset xlabel 'height above the mean piston [m]'\n"
      // The bed only (above it the models' dilute layer has amplitudes of 1e-100), and
      // the amplitude down to 1e-5 (the DEM's noise floor is ~1e-3).
      << "set xrange [0:" << bed_top << "]\nset yrange [*:*]\n";
    for (const Case* k : u0_cases) {
      const std::string t = fmt(k->frequency) + " Hz" + (k->held_out ? " (held out of the fits)" : "");
      g << "set logscale y\nset format y '10^{%T}'\nset yrange [1e-5:1]\nset ylabel 'amplitude |X|'\nset title '" << t << "'\nplot '" << rel(k->profile)
        << "' using 1:2:4 with yerrorbars pt 7 ps 0.5 lc rgb '#303030' title 'CFD-DEM'";
      if (!k->twofluid_profile.empty()) g << ", '" << rel(k->twofluid_profile) << "' using 1:2 with lines lw 2 lc rgb '#d95f02' title 'twofluid'";
      if (!k->global_profile.empty()) g << ", '" << rel(k->global_profile) << "' using 1:2 with lines lw 2 dt 2 lc rgb '#1b9e77' title 'global linear'";
      g << "\nunset logscale y\nset format y '%g'\nset yrange [*:*]\nset ylabel 'phase [rad]'\nplot '" << rel(k->profile) << "' using 1:3 with points pt 7 ps 0.5 lc rgb '#303030' title 'CFD-DEM'";
      if (!k->twofluid_profile.empty()) g << ", '" << rel(k->twofluid_profile) << "' using 1:3 with lines lw 2 lc rgb '#d95f02' title 'twofluid'";
      if (!k->global_profile.empty()) g << ", '" << rel(k->global_profile) << "' using 1:3 with lines lw 2 dt 2 lc rgb '#1b9e77' title 'global linear'";
      g << "\n";
    }
    g << "unset multiplot\n";
    write_file_atomically(figures / "harmonic.gp", g.str());
    if (gnuplot && run_gnuplot(figures / "harmonic.gp", err)) pngs.push_back("harmonic.png");
  }
  const Case* held_case = nullptr;
  for (const Case* k : u0_cases)
    if (k->held_out) held_case = k;
  if (held_case) {
    std::ostringstream g;
    g << "# voidwave pipeline: spectra of the solid fraction at the lowest probe, held-out case\n"
         "set terminal pngcairo size 900,500 font 'DejaVu Sans,10'\nset output 'spectra.png'\n"
         "set datafile separator ','\nset datafile columnheaders\nset logscale y\nset xrange [0:"
      << 3.0 * fmax << "]\nset xlabel 'frequency [Hz]'\nset ylabel 'PSD of the solid fraction [1/Hz]'\n"
      << "set title 'Welch spectra at " << fmt(probes.front()) << " m, U = " << fmt(held_case->velocity) << " m/s, forced at "
      << fmt(held_case->frequency) << " Hz'\nplot '" << rel(held_case->dem_spectrum)
      << "' using 1:2 with linespoints pt 7 ps 0.4 lc rgb '#303030' title 'CFD-DEM (member 0)'";
    if (!held_case->twofluid_spectrum.empty())
      g << ", '" << rel(held_case->twofluid_spectrum) << "' using 1:2 with lines lw 2 lc rgb '#d95f02' title 'twofluid (" << primary.method << ")'";
    g << "\n";
    write_file_atomically(figures / "spectra.gp", g.str());
    if (gnuplot && run_gnuplot(figures / "spectra.gp", err)) pngs.push_back("spectra.png");
  }
  {
    std::ostringstream g;
    g << "# voidwave pipeline: the fitted closures with 1-sigma bands (delta method on the Ceres covariance)\n"
         "set terminal pngcairo size 1200,480 font 'DejaVu Sans,10'\nset output 'closures.png'\n"
         "set datafile separator ','\nset datafile columnheaders\nset multiplot layout 1,2 title 'fitted closures "
         "on the CFD-DEM runs (held-out frequency excluded)'\nset xlabel 'solid fraction {/Symbol f}'\nset key top left\n";
    const char* colour[] = {"#1b9e77", "#d95f02", "#7570b3"};
    std::string pp, mu;
    int i = 0;
    for (const auto& [method, fit] : fits) {
      if (!fit.ok || fit.phi.empty()) continue;
      std::ostringstream csv;
      csv << "# voidwave pipeline: " << method << " fit, P_p [Pa] and mu_p [Pa s] with standard errors\n"
          << "solid_fraction,particle_pressure,particle_pressure_error,particle_viscosity,particle_viscosity_error\n"
          << std::setprecision(9);
      for (std::size_t j = 0; j < fit.phi.size(); ++j)
        csv << fit.phi[j] << ',' << fit.pp[j] << ',' << fit.pp_err[j] << ',' << fit.mu[j] << ',' << fit.mu_err[j] << '\n';
      write_file_atomically(figures / ("closures-" + method + ".csv"), csv.str());
      const std::string f = "'closures-" + method + ".csv'", col = std::string("'") + colour[i++ % 3] + "'";
      pp += (pp.empty() ? "" : ", ") + f + " using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.25 lc rgb " + col +
            " notitle, " + f + " using 1:2 with lines lw 2 lc rgb " + col + " title '" + method + "'";
      mu += (mu.empty() ? "" : ", ") + f + " using 1:($4-$5):($4+$5) with filledcurves fs transparent solid 0.25 lc rgb " + col +
            " notitle, " + f + " using 1:4 with lines lw 2 lc rgb " + col + " title '" + method + "'";
    }
    if (!pp.empty()) {
      g << "set ylabel 'P_p [Pa]'\nset title 'particle pressure'\nplot " << pp << "\nset ylabel '{/Symbol m}_p [Pa s]'\n"
        << "set title 'particle viscosity'\nplot " << mu << "\nunset multiplot\n";
      write_file_atomically(figures / "closures.gp", g.str());
      if (gnuplot && run_gnuplot(figures / "closures.gp", err)) pngs.push_back("closures.png");
    }
  }
  if (!map_csv.empty()) {
    std::ostringstream g;
    g << "# voidwave pipeline: stability map of the fitted model with the CFD-DEM cases\n"
         "set terminal pngcairo size 1400,560 font 'DejaVu Sans,10'\nset output 'map.png'\n"
         "set datafile separator ','\nset datafile missing 'nan'\nset datafile columnheaders\n"
         "set multiplot layout 1,2 title 'stability of the uniform bed, " << primary.method << " closures; "
         "DEM cases: circle = agree, cross = disagree (linear -Im k+ against DEM)'\n"
         "set xlabel '" << xaxis.substr(0, xaxis.find('=')) << "' noenhanced\nset ylabel '" << yaxis.substr(0, yaxis.find('='))
      << "' noenhanced\nset view map\n"
         "stats '" << rel(map_csv) << "' using 6 nooutput\nlim = STATS_max > 0 ? 1.5 * STATS_max : abs(STATS_min)\n"
         "stats '" << rel(map_csv) << "' using 1:2 nooutput\nset xrange [STATS_min_x:STATS_max_x]\nset yrange [STATS_min_y:STATS_max_y]\n"
         "set title 'classification'\nset palette maxcolors 5\n"
         "set palette defined (0 '#9ecae1', 1 '#9ecae1', 1 '#fdae6b', 2 '#fdae6b', 2 '#de2d26', 3 '#de2d26', 3 '#969696', 4 '#969696', 4 '#ffffff', 5 '#ffffff')\n"
         "set cbrange [-0.5:4.5]\nset cbtics ('stable' 0, 'convective' 1, 'absolute' 2, 'ill-posed' 3, 'no uniform state' 4)\n"
         "plot '" << rel(map_csv) << "' using 1:2:3 with image notitle"
      << (map_has_cases ? ", 'map-points.csv' using 1:($5 > 0 ? $2 : 1/0) with points pt 6 ps 2 lw 2 lc rgb 'black' title 'agree', "
                          "'map-points.csv' using 1:($5 > 0 ? 1/0 : $2) with points pt 2 ps 2 lw 2 lc rgb 'black' title 'disagree'"
                        : "")
      << "\n"
         "set title 'spatial growth rate -Im k_+ [1/m] of the forced wave'\nset palette maxcolors 0\n"
         "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\nunset cbtics\nset cbtics auto\n"
         "set cbrange [-lim:lim]\n"
         "plot '" << rel(map_csv) << "' using 1:2:($6 < -lim ? -lim : $6) with image notitle"
      << (map_has_cases ? ", 'map-points.csv' using 1:2:(sprintf('%.3g', $3)) with labels offset 0,1 notitle, "
                          "'map-points.csv' using 1:2 with points pt 7 ps 1 lc rgb 'black' title 'DEM case (label: DEM -Im k [1/m])'"
                        : "")
      << "\nunset multiplot\n";
    write_file_atomically(figures / "map.gp", g.str());
    if (gnuplot && run_gnuplot(figures / "map.gp", err)) pngs.push_back("map.png");
  }

  // 7. summary.json and report.md.
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  json jcases = json::array();
  for (const Case& k : cases)
    jcases.push_back({{"superficial_velocity", k.velocity}, {"frequency", k.frequency}, {"held_out", k.held_out},
                      {"members", k.members.size()}, {"cycles", k.cycles}, {"dem", wave_json(k.dem)},
                      {"twofluid", wave_json(k.twofluid)}, {"linear", wave_json(k.linear)},
                      {"classification", k.classification},
                      {"twofluid_agrees", {{"spatial_growth_rate", k.twofluid_verdict.growth_ok}, {"phase_speed", k.twofluid_verdict.speed_ok}}},
                      {"linear_agrees", {{"spatial_growth_rate", k.linear_verdict.growth_ok}, {"phase_speed", k.linear_verdict.speed_ok}}}});
  json jfits = json::object();
  for (const auto& [m, f] : fits) {
    jfits[m] = fit_json(f);
    if (f.ok) jfits[m]["closures"] = fs::relative(f.file, root).string();
  }
  json jpred = json::array();
  for (const Prediction& p : predictions)
    jpred.push_back({{"closures", p.method}, {"model", p.model}, {"superficial_velocity", p.k->velocity}, {"frequency", p.k->frequency},
                     {"predicted", wave_json(p.w)}, {"dem", wave_json(p.k->dem)},
                     {"growth_relative_error", number_or_null(p.v.growth_error)}, {"speed_relative_error", number_or_null(p.v.speed_error)},
                     {"growth_within_20_percent", std::isfinite(p.v.growth_error) && std::abs(p.v.growth_error) <= 0.2},
                     {"speed_within_10_percent", std::isfinite(p.v.speed_error) && std::abs(p.v.speed_error) <= 0.1}});
  json jruns = json::array();
  // Paths relative to the output directory: the same study gives the same summary wherever it ran.
  for (const DemRun& r : runs)
    jruns.push_back({{"directory", fs::relative(r.dir, root).string()}, {"scene_hash", r.hash}, {"wave", wave_json(wave_of(r.analysis))}});
  json failures = json::object();
  for (const auto& [k, v] : model_failures) failures[k] = v;
  const json results{{"scene", base.source()}, {"scene_hash", base.hash()}, {"size", c.size},
                     {"velocities", velocities}, {"frequencies", freqs}, {"held_out_frequency", held},
                     {"members", members}, {"closures_from", primary.method}, {"closures_fallback", fallback_note}, {"runs", jruns}, {"cases", jcases},
                     {"fits", jfits}, {"held_out", jpred}, {"map", {{"x", xaxis}, {"y", yaxis}, {"counts", map_counts}}},
                     {"model_failures", failures}};
  const json summary{{"command", "pipeline"}, {"results", results}, {"figures", pngs},
                     {"timing", {{"wall_seconds", wall}, {"computed_seconds", steps.computed_seconds()},
                                 {"ranks", ranks.size()}, {"steps", steps.timings()}}}};
  write_file_atomically(root / "summary.json", summary.dump(2) + "\n");

  std::ostringstream r;
  r << "# voidwave pipeline report\n\n"
    << "Scene: `" << base.source() << "` (resolved in `scene.toml`, hash " << base.hash() << "), size **" << c.size
    << "**: " << size.description << ". " << runs.size() << " CFD-DEM runs: U = "
    << join([&] { std::vector<std::string> s; for (double u : velocities) s.push_back(fmt(u)); return s; }(), ", ")
    << " m/s, f = " << join([&] { std::vector<std::string> s; for (double f : freqs) s.push_back(fmt(f)); return s; }(), ", ")
    << " Hz, " << members << " member(s) each; analysis and fits leave out the first " << fmt(size.discard)
    << " s. The fits use every run except those at the held-out frequency " << fmt(held) << " Hz; the models "
    << "(twofluid, local and global linear stability) use the **" << primary.method << "** fit's closures "
    << "(`--closures-from`" << (fallback_note.empty() ? "" : "; " + fallback_note) << "). Every number below is read from the modules' outputs (`summary.json` holds them all).\n\n";
  r << "## Summary: forcing harmonic of the solid fraction\n\n"
    << "Spatial growth rate −Im k [1/m] (positive: the wave grows as it travels up) and phase speed [m/s] of the "
       "forcing harmonic, fitted over the bed (`voidwave analyze`); linear: the local downstream branch k+ (PHYSICS.md §6). "
       "A model *agrees* with CFD-DEM when it is within twice the DEM error plus 20 % (growth) or 10 % (speed) of the DEM value.\n\n"
    << "| U [m/s] | f [Hz] | cycles | DEM −Im k | twofluid | linear | DEM speed | twofluid | linear | twofluid vs DEM | linear vs DEM | class (linear) |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Case& k : cases)
    r << "| " << fmt(k.velocity) << " | " << fmt(k.frequency) << (k.held_out ? " (held out)" : "") << " | " << k.cycles << " | "
      << fmt(k.dem.growth, 3) << " ± " << fmt(k.dem.growth_error, 2) << " | " << fmt(k.twofluid.growth, 3) << " | "
      << fmt(k.linear.growth, 3) << " | " << fmt(k.dem.speed, 3) << " ± " << fmt(k.dem.speed_error, 2) << " | "
      << fmt(k.twofluid.speed, 3) << " | " << fmt(k.linear.speed, 3) << " | "
      << yes_no(k.twofluid_verdict.growth_ok, k.twofluid.valid() && k.dem.valid()) << " / "
      << yes_no(k.twofluid_verdict.speed_ok, k.twofluid.valid() && k.dem.valid()) << " | "
      << yes_no(k.linear_verdict.growth_ok, k.linear.valid() && k.dem.valid()) << " / "
      << yes_no(k.linear_verdict.speed_ok, k.linear.valid() && k.dem.valid()) << " | " << k.classification << " |\n";
  r << "\n(growth / speed in the two agreement columns.)\n\n## Fits (`voidwave fit`, PHYSICS.md §6-§8)\n\n"
    << "| method | P_p, μ_p families | P'(φ0) [Pa] | μ_p [Pa s] | reduced χ² | absolute boundary [Pa] | Wallis [Pa] | class |\n"
    << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& [m, f] : fits) {
    if (!f.ok) {
      r << "| " << m << " | did not converge: " << f.failure << " | | | | | | |\n";
      continue;
    }
    r << "| " << m << (m == primary.method ? " (models)" : "") << " | " << f.pressure_model << ", " << f.viscosity_model << " | "
      << fmt(f.pressure_slope, 4) << " ± " << fmt(f.pressure_slope_error, 2) << " | " << fmt(f.viscosity, 4) << " ± "
      << fmt(f.viscosity_error, 2) << " | " << fmt(f.reduced_chi_square, 3) << " | " << fmt(f.absolute_boundary, 4) << " | "
      << fmt(f.wallis_threshold, 4) << " | " << f.classification << " |\n";
  }
  bool any_warning = false;
  for (const auto& [m, f] : fits)
    for (const std::string& w : f.warnings) r << (any_warning ? "" : "\nFit warnings:\n\n") << "- " << m << ": " << w << "\n", any_warning = true;
  r << "\n## Held-out prediction\n\nClosures fitted without the " << fmt(held)
    << " Hz runs predict them. Goal (issue 7): spatial growth rate within 20 %, phase speed within 10 %.\n\n"
    << "| closures | model | U [m/s] | −Im k predicted | DEM | error | speed predicted | DEM | error | goal met |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Prediction& p : predictions) {
    const bool g = std::isfinite(p.v.growth_error) && std::abs(p.v.growth_error) <= 0.2;
    const bool s = std::isfinite(p.v.speed_error) && std::abs(p.v.speed_error) <= 0.1;
    r << "| " << p.method << " | " << p.model << " | " << fmt(p.k->velocity) << " | " << fmt(p.w.growth, 3) << " | "
      << fmt(p.k->dem.growth, 3) << " | " << fmt(100.0 * p.v.growth_error, 3) << " % | " << fmt(p.w.speed, 3) << " | "
      << fmt(p.k->dem.speed, 3) << " | " << fmt(100.0 * p.v.speed_error, 3) << " % | " << (g && s ? "yes" : g ? "growth only" : s ? "speed only" : "**no**")
      << " |\n";
  }
  if (!model_failures.empty()) {
    r << "\nModel steps that failed (their rows show n/a):\n\n";
    for (const auto& [k, v] : model_failures) r << "- " << k << ": " << v << "\n";
  }
  r << "\n## Figures\n\n";
  for (const std::string& p : pngs) r << "![" << p << "](figures/" << p << ")\n\n";
  if (pngs.empty()) r << "(no gnuplot: the figures' data and scripts are in figures/)\n\n";
  if (!map_counts.is_null())
    r << "Stability map (" << primary.method << " closures): " << xaxis << " by " << yaxis << ": " << map_counts.dump() << ".\n\n";
  r << "## Run times\n\n" << "Pipeline wall time " << fmt(wall, 4) << " s on " << ranks.size() << " rank(s); steps computed in this invocation: "
    << fmt(steps.computed_seconds(), 4) << " s (cached steps keep the time of the run that computed them).\n\n"
    << "| step | seconds | cached |\n|---|---|---|\n";
  for (const json& t : steps.timings())
    r << "| " << t["step"].get<std::string>() << " | " << fmt(t["seconds"].get<double>(), 4) << " | " << (t["cached"].get<bool>() ? "yes" : "") << " |\n";
  r << "\nReproduce: `voidwave pipeline" << (c.scene_path.empty() ? "" : " " + c.scene_path) << " --size " << c.size
    << (c.out_dir == "pipeline-out" ? "" : " --out " + c.out_dir) << "` (rerun to continue a stopped pipeline).\n";
  write_file_atomically(root / "report.md", r.str());
  steps.finish();

  if (c.json) {
    out << summary.dump(2) << "\n";
  } else {
    out << "voidwave pipeline (" << c.size << "): " << runs.size() << " CFD-DEM runs, " << fits.size() << " fits, "
        << fmt(wall, 4) << " s\n";
    for (const Case& k : cases)
      out << "  U = " << fmt(k.velocity) << " m/s, f = " << fmt(k.frequency) << " Hz" << (k.held_out ? " (held out)" : "")
          << ": -Im k DEM " << fmt(k.dem.growth, 3) << ", twofluid " << fmt(k.twofluid.growth, 3) << ", linear "
          << fmt(k.linear.growth, 3) << " 1/m\n";
    out << "wrote " << (root / "report.md").string() << "\n";
  }
  return 0;
}

}  // namespace

void add_pipeline_command(CLI::App& app, PipelineCommand& command) {
  PipelineCommand* c = &command;
  c->app = app.add_subcommand(
      "pipeline",
      "the whole study: CFD-DEM forced runs, analysis, the three fits, twofluid and linear stability "
      "with the fitted closures, stability map, report.md (issue 8)");
  c->app->add_option("scene", c->scene_path, "CFD-DEM scene (TOML); default: the built-in seed case");
  c->app->add_option("--set", c->overrides, "override a scene key of every run")->take_all()->allow_extra_args(false);
  c->app->add_option("--size", c->size, "smoke (CI, ~2 min), quick (default, < 10 min on 2 cores), full (the experiment's ensemble)")
      ->check(CLI::IsMember({"smoke", "quick", "full"}));
  c->app->add_flag_callback("--quick", [c] { c->size = "quick"; }, "same as --size quick (the default)");
  c->app->add_flag_callback("--full", [c] { c->size = "full"; }, "same as --size full");
  c->app->add_option("--out", c->out_dir, "output directory (default pipeline-out); rerun to continue a stopped pipeline");
  c->app->add_option("--frequencies", c->frequencies, "forcing frequencies [Hz] (default: the size's, 1,2,3)")->delimiter(',');
  c->app->add_option("--held-out", c->held_out, "frequency left out of the fits and predicted [Hz] (default base.frequency)");
  c->app->add_option("--velocities", c->velocities, "superficial velocities [m/s] (default: the scene's; full adds 0.6 U)")->delimiter(',');
  c->app->add_option("--members", c->members, "ensemble members per (U, f) (default: the size's)");
  c->app->add_option("--jobs", c->jobs,
                     "CFD-DEM runs side by side, each a child process on cores/jobs threads (default: one per "
                     "core, at most the runs; 1: one after another in this process, on all cores)")
      ->check(CLI::Range(1, 1024));
  c->app->add_option("--closures-from", c->closures_from, "the fit whose closures the models use: stress, response (default), waveform");
  c->app->add_option("--map-x", c->map_x, "stability map x axis KEY=LO:HI:N (default fluid.superficial_velocity around the study)");
  c->app->add_option("--map-y", c->map_y, "stability map y axis KEY=LO:HI:N (default base.frequency up to twice the highest)");
  c->app->add_flag("--json", c->json, "print the summary as JSON on stdout");
#ifdef VOIDWAVE_HAVE_MPI
  c->app->footer("MPI: yes (mpirun -np N voidwave pipeline ... deals the CFD-DEM runs over the ranks)");
#else
  c->app->footer("MPI: no (built without Open MPI: one process)");
#endif
}

int run_pipeline_command(const PipelineCommand& c, std::ostream& out, std::ostream& err) {
  try {
    return run_study(c, out, err);
  } catch (const PipelineStop& s) {
    err << "pipeline: " << s.message << "\n";
    return s.code;
  }
}

}  // namespace voidwave
