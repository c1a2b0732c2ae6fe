// The study's phases in order (study.hpp): resolve the scene, the DEM ensemble, the
// analysis, the fits, the models with the fitted closures, the stability map, the figures
// and the report. Each step is one `voidwave` command line run through steps.hpp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <ostream>
#include <sstream>

#include "study_state.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/twofluid/closures.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave::pipeline {

std::vector<std::string> with_sets(std::vector<std::string> args,
                                   const std::vector<std::string>& sets) {
  for (const std::string& s : sets) args.push_back("--set"), args.push_back(s);
  return args;
}

// The piston amplitude of the case (U, f) [m]: the scene's, or in the linear study the one
// that gives every frequency the piston velocity amplitude linear_swing U (to the digits of
// its --set, so that the runs and the report agree).
double case_amplitude(const Study& s, double u, double f) {
  if (s.request.study != StudyKind::linear) return s.scene.number("base.amplitude");
  return std::stod(tag(s.request.linear_swing * u / (2.0 * std::numbers::pi * f)));
}

namespace {

// A step key from its command line, without the output directory in it: the same study
// run into another (or a moved) directory has the same keys.
std::string key_of(const std::vector<std::string>& args, const fs::path& root) {
  std::string line = join(args, " ");
  const std::string r = root.string();
  for (std::size_t at; !r.empty() && (at = line.find(r)) != std::string::npos;)
    line.erase(at, r.size());
  return fnv1a_hex(line);
}

// --- phase 0: the study scene and the study's lists ------------------------------------------

// The study scene: the user's (or the built-in CFD-DEM seed), the size's keys, --set last.
Scene study_scene(const StudyRequest& c, const StudySize& size) {
  fitting::fit_method_from_name(c.closures_from, "--closures-from");  // refuses any other name
  if (c.study == StudyKind::linear && !(c.linear_swing > 0.0 && c.linear_swing < 1.0))
    throw InputError("--linear-swing " + fmt(c.linear_swing) +
                     " is out of range: allowed (0, 1) (the piston velocity amplitude over U; at 1 "
                     "the flux through the bed stops on every upstroke)");
  std::vector<std::string> scene_sets = size.dem_sets;
  if (c.study == StudyKind::linear)  // the reference grid (results/seed/README.md); --set wins
    scene_sets.insert(scene_sets.end(), {"fluid.cell_size=0.01", "fluid.cell_height=0.01",
                                         "fluid.smoothing_width=0.004"});
  scene_sets.insert(scene_sets.end(), c.overrides.begin(), c.overrides.end());
  auto resolve = [&](const std::vector<std::string>& sets) {
    return c.scene_path.empty() ? Scene::builtin_seed_dem(sets)
                                : Scene::from_file(c.scene_path, sets);
  };
  Scene scene = resolve(scene_sets);
  // The fits' and models' twofluid grid: cells of about one bead over the domain (twice the
  // bed), as twofluid.cells' default is for the seed bed; a smaller DEM bed would otherwise
  // get cells of a fraction of a bead and a stiff, slow model. --set twofluid.cells wins.
  const bool cells_set =
      std::any_of(c.overrides.begin(), c.overrides.end(),
                  [](const std::string& o) { return o.rfind("twofluid.cells", 0) == 0; });
  if (!cells_set && scene.has_section("dem") && scene.has_section("fluid")) {
    const twofluid::TwoFluidRun tf = twofluid::twofluid_run_from_scene(scene);
    const long cells =
        std::max(32L, std::lround(tf.column.length / scene.number("particles.diameter")));
    scene_sets.insert(scene_sets.begin(), "twofluid.cells=" + std::to_string(cells));
    scene = resolve(scene_sets);
  }
  if (!scene.has_section("dem") || !scene.has_section("fluid") || !scene.has_section("base"))
    throw InputError(scene.source() +
                     ": the pipeline needs a CFD-DEM scene with a vibrated piston: [dem], [fluid] "
                     "and [base] sections (e.g. scenes/seed-dem-u030-vibrated.toml)");
  return scene;
}

// What the study reads of the study scene and the request: its velocities, frequencies,
// members, probes and output paths.
void resolve_study(Study& s) {
  const StudyRequest& c = s.request;
  s.u0 = s.scene.number("fluid.superficial_velocity");
  s.velocities = c.velocities.empty() ? std::vector<double>{s.u0} : c.velocities;
  if (c.velocities.empty() && s.size.second_velocity) s.velocities.push_back(0.6 * s.u0);
  s.freqs = c.frequencies.empty() ? s.size.frequencies : c.frequencies;
  s.held = c.held_out > 0.0 ? c.held_out : s.scene.number("base.frequency");
  if (std::find(s.freqs.begin(), s.freqs.end(), s.held) == s.freqs.end())
    throw InputError("--held-out " + fmt(s.held) + " Hz is not among the forcing frequencies " +
                     number_list(s.freqs, ",") +
                     " Hz: the held-out check predicts one of the study's DEM runs");
  if (s.freqs.size() < 2)
    throw InputError("--frequencies: need at least two (one held out, the others fitted)");
  for (double f : s.freqs)
    if (!(f > 0.0))
      throw InputError("--frequencies: " + fmt(f) + " Hz is out of range: allowed (0, inf)");
  for (double u : s.velocities)
    if (!(u > 0.0))
      throw InputError("--velocities: " + fmt(u) + " m/s is out of range: allowed (0, inf)");
  s.members = c.members > 0 ? c.members : s.size.members;
  s.seed0 = s.scene.integer("dem.seed");
  s.duration = s.scene.number("dem.duration");
  s.probes = s.scene.numbers("dem.probe_heights");
  s.probe_list = "[";
  for (std::size_t i = 0; i < s.probes.size(); ++i)
    s.probe_list += (i ? ", " : "") + tag(s.probes[i]);
  s.probe_list += "]";
  for (double f : s.freqs) s.freq_list += (s.freq_list.empty() ? "" : ",") + tag(f);
  s.root = fs::path(c.out_dir);
  s.scene_file = s.root / "scene.toml";
  s.figures = s.root / "figures";
}

// --- phase 2: analysis of every member, the ensemble of every (U, f) ---------------------

// The case's regime (study_state.hpp): U_mf at the members' settled packing (the fits'
// "measured" packing: summary.json settle.solid_fraction, the W-slab definition of their
// fields, PHYSICS.md §4), or at the scene's closures.packing_fraction when none settled.
Regime regime_of(const Study& s, const Case& k) {
  Regime g;
  std::vector<fitting::RunDirectory> runs;
  for (const DemRun* r : k.members) runs.push_back(fitting::RunDirectory::read(r->dir));
  g.packing = fitting::choose_packing_fraction(runs, fitting::PackingChoice::measured).first;
  const Suspension su = suspension_from_scene(s.scene);
  g.minimum_fluidization = twofluid::minimum_fluidization_velocity(
      su, twofluid::closures_from_scene(s.scene, su), g.packing);
  const double v = 2.0 * std::numbers::pi * k.frequency * k.amplitude;
  g.swing = v / k.velocity;
  g.lowest_flux = k.velocity - v;
  const bool in_range = g.swing <= s.request.linear_swing * (1.0 + 1e-6);  // tag's 6 digits
  const bool fluidized = g.lowest_flux > g.minimum_fluidization;
  g.linear = in_range && fluidized;
  g.verdict = g.linear     ? "linear"
              : !fluidized ? "nonlinear: the upstroke flux falls below U_mf"
                           : "outside the measured linear range";
  return g;
}

void analysis_phase(Study& s, Steps& steps) {
  s.analysis_opts = {"--discard", tag(s.size.discard), "--fit-bottom", tag(s.size.fit_bottom),
                     "--json"};
  s.analysis_key = join(s.analysis_opts, " ");
  for (DemRun& r : s.runs) {
    const fs::path dir = r.dir / "analysis";
    std::vector<std::string> args{"analyze", r.dir.string()};
    args.insert(args.end(), s.analysis_opts.begin(), s.analysis_opts.end());
    const StepOutcome o =
        steps.run({"analyze " + r.label, dir, fnv1a_hex(r.hash + s.analysis_key), args});
    require_done(o, "analyze " + r.label, dir);
    r.analysis = o.output;
  }
  for (double u : s.velocities)
    for (double f : s.freqs) {
      Case k{};
      k.velocity = u, k.frequency = f, k.amplitude = case_amplitude(s, u, f);
      k.held_out = f == s.held;
      std::vector<double> g, ge, sp, se;
      std::vector<Profile> profiles;
      for (DemRun& r : s.runs)
        if (r.velocity == u && r.frequency == f) {
          k.members.push_back(&r);
          const Wave w = wave_of(r.analysis);
          g.push_back(w.growth), ge.push_back(w.growth_error), sp.push_back(w.speed),
              se.push_back(w.speed_error);
          if (!r.analysis["probes"].empty())
            k.cycles += r.analysis["probes"][0].value("cycles_averaged", 0);
          profiles.push_back(read_profile(r.dir / "analysis" / "harmonic_vs_height.csv",
                                          "amplitude", "phase", "amplitude_error"));
        }
      combine(g, ge, k.dem.growth, k.dem.growth_error);
      combine(sp, se, k.dem.speed, k.dem.speed_error);
      k.profile = s.figures / ("dem-U" + tag(u) + "-f" + tag(f) + ".csv");
      write_file_atomically(
          k.profile,
          profile_csv(mean_profile(profiles),
                      "CFD-DEM ensemble of " + std::to_string(profiles.size()) + " member(s)"));
      k.dem_spectrum = k.members.front()->dir / "analysis" /
                       ("spectrum_" + probe_tag(s.probes.front()) + "m.csv");
      k.regime = regime_of(s, k);
      s.cases.push_back(k);
    }
}

// --- phase 3: the three fits on every run not at the held-out frequency --------------------

void fit_phase(Study& s, Steps& steps, std::ostream& err) {
  std::vector<std::string> fit_dirs, fit_hashes;
  for (const DemRun& r : s.runs)
    if (r.frequency != s.held) fit_dirs.push_back(r.dir.string()), fit_hashes.push_back(r.hash);
  for (const fitting::FitMethod m : fitting::kFitMethods) {
    const std::string method = to_string(m);  // the step's, the file's and the report's name
    // The solver fits (each iteration integrates the model) are capped by the size; the
    // stress fit (automatic differentiation, milliseconds) keeps fit's own limit.
    const int iterations = m == fitting::FitMethod::stress ? 100 : s.size.fit_iterations;
    const std::string key = fnv1a_hex(method + join(fit_hashes, ",") + tag(s.size.discard) +
                                      "contact,constant" + std::to_string(iterations));
    const fs::path dir = s.root / "fits" / (method + "-" + key);
    std::vector<std::string> args{"fit"};
    args.insert(args.end(), fit_dirs.begin(), fit_dirs.end());
    // P_p = c phi/(phi_max - phi): a family that diverges at packing, which the nonlinear
    // twofluid runs of the forced bed need (PHYSICS.md §5; a linear P_p lets phi pass packing).
    args.insert(args.end(),
                {"--method", method, "--pressure", "contact", "--viscosity", "constant",
                 "--discard", tag(s.size.discard), "--max-iterations", std::to_string(iterations),
                 "--out", (dir / "closures.toml").string()});
    const StepOutcome o = steps.run({"fit " + method, dir, key, args});
    if (o.code == kExitInterrupted) require_done(o, "fit " + method, dir);
    FitSummary f;
    f.method = method;
    if (o.code == 0) {
      f.closures = fitting::read_closures_file(dir / "closures.toml");
      f.ok = f.closures.converged;  // a fit stopped at the size's iteration cap failed
      if (!f.ok)
        f.failure = "the " + method + " fit did not converge within " + std::to_string(iterations) +
                    " iterations (its closures.toml: converged = false)";
    } else {
      f.failure = o.last_error;
    }
    s.fits[method] = f;
  }
  // The models use the --closures-from fit; if it failed, the first converged of stress,
  // response, waveform (the report says so).
  std::string used = s.request.closures_from;
  if (!s.fits[used].ok) {
    for (const fitting::FitMethod fm : fitting::kFitMethods)
      if (const std::string m = to_string(fm); s.fits[m].ok) {
        s.fallback_note = "the " + used + " fit (--closures-from) failed (" + s.fits[used].failure +
                          "); the models use the " + m + " fit instead";
        used = m;
        break;
      }
    if (s.fallback_note.empty())
      throw PipelineStop{kExitNumericalError,
                         "no fit converged (" + s.request.closures_from + ": " +
                             s.fits[s.request.closures_from].failure +
                             "): nothing to run the models with; see the fits' step.log under " +
                             (s.root / "fits").string()};
    err << "pipeline: " << s.fallback_note << "\n";
  }
  s.primary = &s.fits[used];
}

// --- phase 4: the models with the fitted closures ---------------------------------------------

// `voidwave COMMAND... SCENE --closures FILE`: a model of the study scene with FIT's closures.
std::vector<std::string> with_closures(std::vector<std::string> command, const Study& s,
                                       const FitSummary& fit) {
  command.insert(command.end(), {s.scene_file.string(), "--closures", fit.closures.file.string()});
  return command;
}

// A twofluid run of case K with FIT's closures, analysed like the DEM. False (and the
// failure recorded) when the model cannot be run with these closures.
bool run_twofluid(Study& s, Steps& steps, const FitSummary& fit, const Case& k, Wave& w,
                  fs::path& run_dir) {
  std::vector<std::string> sets{
      "twofluid.end_time=" + tag(s.duration), "twofluid.probe_heights=" + s.probe_list,
      "fluid.superficial_velocity=" + tag(k.velocity), "base.frequency=" + tag(k.frequency)};
  if (s.request.study == StudyKind::linear) sets.push_back("base.amplitude=" + tag(k.amplitude));
  std::vector<std::string> resolved = fitting::closures_file_overrides(fit.closures.file);
  resolved.insert(resolved.end(), sets.begin(), sets.end());
  const std::string hash = Scene::from_file(s.scene_file, resolved).hash();
  const std::string label =
      "twofluid (" + fit.method + " closures) U=" + tag(k.velocity) + " f=" + tag(k.frequency);
  run_dir = s.root / "twofluid" /
            (fit.method + "-U" + tag(k.velocity) + "-f" + tag(k.frequency) + "-" + hash);
  std::vector<std::string> args = with_sets(with_closures({"twofluid"}, s, fit), sets);
  args.insert(args.end(), {"--out", run_dir.string(), "--json"});
  StepOutcome o = steps.run({label, run_dir, hash, args});
  if (o.code == kExitInterrupted) require_done(o, label, run_dir);
  if (o.code != 0) return s.model_failures[label] = o.last_error, false;
  std::vector<std::string> an{"analyze", run_dir.string()};
  an.insert(an.end(), s.analysis_opts.begin(), s.analysis_opts.end());
  o = steps.run({"analyze " + label, run_dir / "analysis", fnv1a_hex(hash + s.analysis_key), an});
  if (o.code == kExitInterrupted) require_done(o, "analyze " + label, run_dir / "analysis");
  if (o.code != 0) return s.model_failures["analyze " + label] = o.last_error, false;
  w = wave_of(o.output);
  return true;
}

// Local stability (PHYSICS.md §6) at U for all frequencies: k+ per frequency, classification.
bool run_local(Study& s, Steps& steps, const FitSummary& fit, double u, json& result) {
  std::vector<std::string> args = with_closures({"stability"}, s, fit);
  args.insert(args.end(), {"--set", "fluid.superficial_velocity=" + tag(u), "--frequencies",
                           s.freq_list, "--json"});
  const std::string key =
      fnv1a_hex(key_of(args, s.root) + s.scene.hash());  // with the fit's key (its directory)
  const fs::path dir = s.root / "stability" / (fit.method + "-U" + tag(u) + "-" + key);
  const std::string label = "stability (" + fit.method + " closures) U=" + tag(u);
  const StepOutcome o = steps.run({label, dir, key, args});
  if (o.code == kExitInterrupted) require_done(o, label, dir);
  if (o.code != 0) return s.model_failures[label] = o.last_error, false;
  result = o.output;
  return true;
}

Wave local_wave(const json& st, double f) {
  Wave w;
  if (st.is_null()) return w;
  for (const json& x : st["forcing"])
    if (std::abs(x.value("frequency", 0.0) - f) < 1e-12)
      w.growth = number_of(x, "spatial_growth_rate"), w.speed = number_of(x, "phase_speed");
  return w;
}

// Global forced response of the finite bed (PHYSICS.md §6), primary closures.
void run_global(Study& s, Steps& steps) {
  const FitSummary& primary = *s.primary;
  for (double u : s.velocities) {
    const std::string key =
        fnv1a_hex("global" + tag(u) + s.freq_list +
                  primary.closures.file.parent_path().filename().string() + s.scene.hash());
    const fs::path dir = s.root / "global" / (primary.method + "-U" + tag(u) + "-" + key);
    std::vector<std::string> args = with_closures({"stability", "global"}, s, primary);
    args.insert(args.end(), {"--set", "fluid.superficial_velocity=" + tag(u), "--frequencies",
                             s.freq_list, "--modes", "0", "--out", dir.string(), "--json"});
    const std::string label = "stability global (" + primary.method + " closures) U=" + tag(u);
    const StepOutcome o = steps.run({label, dir, key, args});
    if (o.code == kExitInterrupted) require_done(o, label, dir);
    if (o.code == 0)
      s.primary_global[u] = o.output;
    else
      s.model_failures[label] = o.last_error;
  }
}

// Twofluid runs, local and global linear stability at every (U, f) with the primary
// closures, their profiles for the figures, and the verdicts against the DEM.
void model_phase(Study& s, Steps& steps) {
  const FitSummary& primary = *s.primary;
  for (double u : s.velocities) {
    json st;
    if (run_local(s, steps, primary, u, st)) s.primary_local[u] = st;
  }
  run_global(s, steps);
  for (Case& k : s.cases) {
    const std::string at = "-U" + tag(k.velocity) + "-f" + tag(k.frequency) + ".csv";
    fs::path tf_dir;
    if (run_twofluid(s, steps, primary, k, k.twofluid, tf_dir)) {
      k.twofluid_profile = s.figures / ("twofluid" + at);
      write_file_atomically(k.twofluid_profile,
                            profile_csv(read_profile(tf_dir / "analysis" / "harmonic_vs_height.csv",
                                                     "amplitude", "phase", "amplitude_error"),
                                        "twofluid model, " + primary.method + " closures"));
      k.twofluid_spectrum =
          tf_dir / "analysis" / ("spectrum_" + probe_tag(s.probes.front()) + "m.csv");
    }
    if (s.primary_local.count(k.velocity)) {
      k.linear = local_wave(s.primary_local[k.velocity], k.frequency);
      k.classification = s.primary_local[k.velocity].value("classification", "");
    }
    if (s.primary_global.count(k.velocity))
      for (const json& g : s.primary_global[k.velocity]["forced"])
        if (std::abs(g.value("frequency", 0.0) - k.frequency) < 1e-12) {
          k.global_profile = s.figures / ("global" + at);
          write_file_atomically(
              k.global_profile,
              profile_csv(read_profile(g["csv"].get<std::string>(), "amplitude", "phase", ""),
                          "global linear response, " + primary.method + " closures"));
        }
    k.twofluid_verdict = compare(k.twofluid, k.dem);
    k.linear_verdict = compare(k.linear, k.dem);
  }
}

// Held-out: every converged fit predicts the held-out (U, f) runs.
void held_out_phase(Study& s, Steps& steps) {
  for (const Case& k : s.cases) {
    if (!k.held_out) continue;
    for (const auto& [method, fit] : s.fits) {
      if (!fit.ok) continue;
      Wave tw = k.twofluid, lw = k.linear;
      if (method != s.primary->method) {
        fs::path dir;
        tw = Wave{};
        run_twofluid(s, steps, fit, k, tw, dir);
        json st;
        lw = run_local(s, steps, fit, k.velocity, st) ? local_wave(st, k.frequency) : Wave{};
      }
      s.predictions.push_back({method, "twofluid", &k, tw, compare(tw, k.dem)});
      s.predictions.push_back({method, "linear (local k+)", &k, lw, compare(lw, k.dem)});
    }
  }
}

// --- phase 5: the stability map over (U, f) from the primary closures, the DEM cases on it --

void map_phase(Study& s, Steps& steps) {
  const FitSummary& primary = *s.primary;
  const double fmax = *std::max_element(s.freqs.begin(), s.freqs.end());
  s.xaxis = !s.request.map_x.empty()
                ? s.request.map_x
                : "fluid.superficial_velocity=" + tag(0.4 * s.u0) + ":" + tag(1.8 * s.u0) + ":" +
                      std::to_string(s.size.map_points);
  s.yaxis = !s.request.map_y.empty() ? s.request.map_y
                                     : "base.frequency=" + tag(0.25) + ":" + tag(2.0 * fmax) + ":" +
                                           std::to_string(s.size.map_points);
  // The DEM cases go on the map when its axes are U and f.
  s.map_has_cases = s.xaxis.rfind("fluid.superficial_velocity=", 0) == 0 &&
                    s.yaxis.rfind("base.frequency=", 0) == 0;
  std::vector<std::string> args0 = with_closures({"stability", "map"}, s, primary);
  args0.insert(args0.end(), {"--x", s.xaxis, "--y", s.yaxis});
  const std::string key = fnv1a_hex(key_of(args0, s.root) + s.scene.hash());
  const fs::path dir = s.root / "map" / (primary.method + "-" + key);
  std::vector<std::string> args = args0;
  args.insert(args.end(), {"--out", dir.string(), "--json"});
  const StepOutcome o =
      steps.run({"stability map (" + primary.method + " closures)", dir, key, args});
  if (o.code == kExitInterrupted) require_done(o, "stability map", dir);
  if (o.code == 0)
    s.map_counts = o.output.value("counts", json()), s.map_csv = dir / "map.csv";
  else
    s.model_failures["stability map"] = o.last_error;
  std::ostringstream pts;
  pts << "# voidwave pipeline: the CFD-DEM cases on the stability map; agree: linear theory's -Im "
         "k+ within "
         "2 DEM errors + 20 % of the DEM growth rate\nU,f,dem_growth,linear_growth,agree\n"
      << std::setprecision(9);
  for (const Case& k : s.cases)
    pts << k.velocity << ',' << k.frequency << ',' << k.dem.growth << ',' << k.linear.growth << ','
        << (k.linear_verdict.growth_ok ? 1 : 0) << '\n';
  write_file_atomically(s.figures / "map-points.csv", pts.str());
}

int study(const StudyRequest& request, const CommandRunner& runner, std::ostream& out,
          std::ostream& err) {
  const Ranks ranks;
  StudySize size = study_size(request.size);
  Scene scene = study_scene(request, size);
  Study s(request, ranks, std::move(size), std::move(scene));
  resolve_study(s);
  if (ranks.rank() == 0) {
    fs::create_directories(s.figures);
    write_file_atomically(s.scene_file, "# voidwave pipeline: resolved study scene (" +
                                            s.scene.source() + ", --size " + request.size +
                                            ", hash " + s.scene.hash() + ")\n" + s.scene.to_toml() +
                                            "\n");
  }
  ranks.max_status(0);  // the scene file exists before any rank reads it
  install_interrupt_handlers();
  Steps steps(runner, err, ranks.rank());

  plan_dem_runs(s, steps, err);
  std::string failure;
  const int status = run_dem_phase(s, steps, failure, err);
  const int all = ranks.max_status(status);
  if (ranks.rank() != 0) return status;
  if (all != 0) {
    if (all == kExitInterrupted)
      err << "pipeline: stopped; the finished steps and the DEM checkpoints are kept: run the same "
             "command again to continue\n";
    else
      err << "pipeline: a DEM run failed"
          << (failure.empty() ? " on another rank (see its step.log)" : ": " + failure) << "\n";
    return all;
  }
  steps.stop_on_interrupt();
  analysis_phase(s, steps);
  fit_phase(s, steps, err);
  model_phase(s, steps);
  held_out_phase(s, steps);
  map_phase(s, steps);
  draw_figures(s, err);
  write_summary_and_report(s, steps, out);
  return 0;
}

}  // namespace

int run_study(const StudyRequest& request, const CommandRunner& runner, std::ostream& out,
              std::ostream& err) {
  try {
    return study(request, runner, out, err);
  } catch (const PipelineStop& s) {
    err << "pipeline: " << s.message << "\n";
    return s.code;
  }
}

}  // namespace voidwave::pipeline
