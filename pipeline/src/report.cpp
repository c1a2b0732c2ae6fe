// The study's outputs: summary.json (every number, for pandas and scripts), report.md
// (the tables and figures a reader looks at) and the console summary.
#include <chrono>
#include <ostream>
#include <sstream>

#include "study_state.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/io.hpp"

namespace voidwave::pipeline {
namespace {

// The command line of this study: every option that is not at its default (--jobs and
// --json change no result and are left out).
std::string reproduce_command(const StudyRequest& c) {
  const StudyRequest d;
  std::string line = "voidwave pipeline";
  if (!c.scene_path.empty()) line += " " + c.scene_path;
  line += " --size " + c.size;
  for (const std::string& o : c.overrides) line += " --set " + o;
  if (!c.frequencies.empty()) line += " --frequencies " + number_list(c.frequencies, ",");
  if (c.held_out > 0.0) line += " --held-out " + fmt(c.held_out);
  if (!c.velocities.empty()) line += " --velocities " + number_list(c.velocities, ",");
  if (c.members > 0) line += " --members " + std::to_string(c.members);
  if (c.closures_from != d.closures_from) line += " --closures-from " + c.closures_from;
  if (!c.map_x.empty()) line += " --map-x " + c.map_x;
  if (!c.map_y.empty()) line += " --map-y " + c.map_y;
  if (c.study == StudyKind::linear) line += " --study linear";
  if (c.linear_swing != d.linear_swing) line += " --linear-swing " + fmt(c.linear_swing, 17);
  if (c.out_dir != d.out_dir) line += " --out " + c.out_dir;
  return line;
}

const char* study_name(StudyKind k) { return k == StudyKind::linear ? "linear" : "standard"; }

json regime_json(const Regime& g) {
  return {{"swing", number_or_null(g.swing)},
          {"lowest_flux", number_or_null(g.lowest_flux)},
          {"minimum_fluidization_velocity", number_or_null(g.minimum_fluidization)},
          {"packing", number_or_null(g.packing)},
          {"linear", g.linear},
          {"verdict", g.verdict}};
}

json summary_json(const Study& s, const Steps& steps, double wall) {
  json jcases = json::array();
  for (const Case& k : s.cases)
    jcases.push_back({{"superficial_velocity", k.velocity},
                      {"frequency", k.frequency},
                      {"held_out", k.held_out},
                      {"members", k.members.size()},
                      {"cycles", k.cycles},
                      {"dem", wave_json(k.dem)},
                      {"twofluid", wave_json(k.twofluid)},
                      {"linear", wave_json(k.linear)},
                      {"classification", k.classification},
                      {"amplitude", k.amplitude},
                      {"regime", regime_json(k.regime)},
                      {"twofluid_agrees",
                       {{"spatial_growth_rate", k.twofluid_verdict.growth_ok},
                        {"phase_speed", k.twofluid_verdict.speed_ok}}},
                      {"linear_agrees",
                       {{"spatial_growth_rate", k.linear_verdict.growth_ok},
                        {"phase_speed", k.linear_verdict.speed_ok}}}});
  json jfits = json::object();
  for (const auto& [m, f] : s.fits) {
    jfits[m] = fit_json(f);
    if (f.ok) jfits[m]["closures"] = fs::relative(f.closures.file, s.root).string();
  }
  json jpred = json::array();
  for (const Prediction& p : s.predictions)
    jpred.push_back({{"closures", p.method},
                     {"model", p.model},
                     {"superficial_velocity", p.k->velocity},
                     {"frequency", p.k->frequency},
                     {"predicted", wave_json(p.w)},
                     {"dem", wave_json(p.k->dem)},
                     {"growth_relative_error", number_or_null(p.v.growth_error)},
                     {"speed_relative_error", number_or_null(p.v.speed_error)},
                     {"growth_within_20_percent",
                      std::isfinite(p.v.growth_error) && std::abs(p.v.growth_error) <= 0.2},
                     {"speed_within_10_percent",
                      std::isfinite(p.v.speed_error) && std::abs(p.v.speed_error) <= 0.1}});
  json jruns = json::array();
  // Paths relative to the output directory: the same study gives the same summary wherever it ran.
  for (const DemRun& r : s.runs)
    jruns.push_back({{"directory", fs::relative(r.dir, s.root).string()},
                     {"scene_hash", r.hash},
                     {"wave", wave_json(wave_of(r.analysis))}});
  // A failure's message names its files relative to the output directory too.
  json failures = json::object();
  const std::string root = s.root.string() + "/";
  for (const auto& [k, v] : s.model_failures) {
    std::string m = v;
    for (auto at = m.find(root); at != std::string::npos; at = m.find(root, at))
      m.erase(at, root.size());
    failures[k] = m;
  }
  const json results{{"scene", s.scene.source()},
                     {"scene_hash", s.scene.hash()},
                     {"size", s.request.size},
                     {"study", study_name(s.request.study)},
                     {"linear_swing", s.request.linear_swing},
                     {"velocities", s.velocities},
                     {"frequencies", s.freqs},
                     {"held_out_frequency", s.held},
                     {"members", s.members},
                     {"closures_from", s.primary->method},
                     {"closures_fallback", s.fallback_note},
                     {"runs", jruns},
                     {"cases", jcases},
                     {"fits", jfits},
                     {"held_out", jpred},
                     {"map", {{"x", s.xaxis}, {"y", s.yaxis}, {"counts", s.map_counts}}},
                     {"model_failures", failures}};
  const json summary{{"command", "pipeline"},
                     {"results", results},
                     {"figures", s.pngs},
                     {"timing",
                      {{"wall_seconds", wall},
                       {"computed_seconds", steps.computed_seconds()},
                       {"ranks", s.ranks.size()},
                       {"steps", steps.timings()}}}};
  return summary;
}

// The title, what was run, and the forcing-harmonic table of every case.
void report_cases(const Study& s, std::ostream& r) {
  r << "# voidwave pipeline report\n\n"
    << "Scene: `" << s.scene.source() << "` (resolved in `scene.toml`, hash " << s.scene.hash()
    << "), size **" << s.request.size << "**: " << s.size.description << ". " << s.runs.size()
    << " CFD-DEM runs: U = " << number_list(s.velocities, ", ")
    << " m/s, f = " << number_list(s.freqs, ", ") << " Hz, " << s.members
    << " member(s) each; analysis and fits leave out the first " << fmt(s.size.discard)
    << " s. The fits use every run except those at the held-out frequency " << fmt(s.held)
    << " Hz; the models "
    << "(twofluid, local and global linear stability) use the **" << s.primary->method
    << "** fit's closures "
    << "(`--closures-from`" << (s.fallback_note.empty() ? "" : "; " + s.fallback_note)
    << "). Every number below is read from the modules' outputs (`summary.json` holds them "
       "all).\n\n";
  r << "## Summary: forcing harmonic of the solid fraction\n\n"
    << "Spatial growth rate −Im k [1/m] (positive: the wave grows as it travels up) and phase "
       "speed [m/s] of the "
       "forcing harmonic, fitted over the bed (`voidwave analyze`); linear: the local downstream "
       "branch k+ (PHYSICS.md §6). "
       "A model *agrees* with CFD-DEM when it is within twice the DEM error plus 20 % (growth) or "
       "10 % (speed) of the DEM value.\n\n"
    << "| U [m/s] | f [Hz] | cycles | DEM −Im k | twofluid | linear | DEM speed | twofluid | "
       "linear | twofluid vs DEM | linear vs DEM | class (linear) |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Case& k : s.cases)
    r << "| " << fmt(k.velocity) << " | " << fmt(k.frequency) << (k.held_out ? " (held out)" : "")
      << " | " << k.cycles << " | " << fmt(k.dem.growth, 3) << " ± " << fmt(k.dem.growth_error, 2)
      << " | " << fmt(k.twofluid.growth, 3) << " | " << fmt(k.linear.growth, 3) << " | "
      << fmt(k.dem.speed, 3) << " ± " << fmt(k.dem.speed_error, 2) << " | "
      << fmt(k.twofluid.speed, 3) << " | " << fmt(k.linear.speed, 3) << " | "
      << yes_no(k.twofluid_verdict.growth_ok, k.twofluid.valid() && k.dem.valid()) << " / "
      << yes_no(k.twofluid_verdict.speed_ok, k.twofluid.valid() && k.dem.valid()) << " | "
      << yes_no(k.linear_verdict.growth_ok, k.linear.valid() && k.dem.valid()) << " / "
      << yes_no(k.linear_verdict.speed_ok, k.linear.valid() && k.dem.valid()) << " | "
      << k.classification << " |\n";
  r << "\n(growth / speed in the two agreement columns.)\n";
}

// Which regime each case's forcing is in (study_state.hpp, Regime).
void report_regime(const Study& s, std::ostream& r) {
  r << "\n## Regime of the forcing\n\n"
    << (s.request.study == StudyKind::linear
            ? "Study **linear** (`--study linear`): every frequency forced at the piston velocity "
              "amplitude 2πfA = " +
                  fmt(s.request.linear_swing, 4) +
                  " U (equal flux swings), on the reference grid (10 mm cells, kernel 4 mm)"
            : "Study **standard**: every run at the scene's amplitude and grid")
    << ". A case is *linear* when 2πfA ≤ " << fmt(s.request.linear_swing, 4)
    << " U (the largest amplitude of the seed bed's ladder whose response scales with A, "
       "results/loop/README.md) and the lowest flux through the bed, U − 2πfA, stays above "
       "U_mf at the DEM's settled packing.\n\n"
    << "| U [m/s] | f [Hz] | A [mm] | 2πfA / U | U − 2πfA [m/s] | U_mf [m/s] (at φ) | regime |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const Case& k : s.cases)
    r << "| " << fmt(k.velocity) << " | " << fmt(k.frequency) << " | " << fmt(1e3 * k.amplitude, 4)
      << " | " << fmt(k.regime.swing, 3) << " | " << fmt(k.regime.lowest_flux, 3) << " | "
      << fmt(k.regime.minimum_fluidization, 3) << " (" << fmt(k.regime.packing, 4) << ") | "
      << (k.regime.linear ? "linear" : "**" + k.regime.verdict + "**") << " |\n";
}

void report_fits(const Study& s, std::ostream& r) {
  r << "\n## Fits (`voidwave fit`, PHYSICS.md §6-§8)\n\n"
    << "| method | P_p, μ_p families | P'(φ0) [Pa] | μ_p [Pa s] | reduced χ² | absolute boundary "
       "[Pa] | Wallis [Pa] | class |\n"
    << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& [m, f] : s.fits) {
    if (!f.ok) {
      r << "| " << m << " | did not converge: " << f.failure << " | | | | | | |\n";
      continue;
    }
    r << "| " << m << (m == s.primary->method ? " (models)" : "") << " | "
      << f.closures.pressure_model << ", " << f.closures.viscosity_model << " | "
      << fmt(f.closures.pressure_slope, 4) << " ± " << fmt(f.closures.pressure_slope_error, 2)
      << " | " << fmt(f.closures.viscosity, 4) << " ± " << fmt(f.closures.viscosity_error, 2)
      << " | " << fmt(f.closures.reduced_chi_square, 3) << " | "
      << fmt(f.closures.absolute_boundary, 4) << " | " << fmt(f.closures.wallis_threshold, 4)
      << " | " << f.closures.classification << " |\n";
  }
  bool any_warning = false;
  for (const auto& [m, f] : s.fits)
    for (const std::string& w : f.closures.warnings)
      r << (any_warning ? "" : "\nFit warnings:\n\n") << "- " << m << ": " << w << "\n",
          any_warning = true;
}

void report_held_out(const Study& s, std::ostream& r) {
  r << "\n## Held-out prediction\n\nClosures fitted without the " << fmt(s.held)
    << " Hz runs predict them. Goal (issue 7): spatial growth rate within 20 %, phase speed within "
       "10 %.\n\n"
    << "| closures | model | U [m/s] | −Im k predicted | DEM | error | speed predicted | DEM | "
       "error | goal met |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Prediction& p : s.predictions) {
    const bool g = std::isfinite(p.v.growth_error) && std::abs(p.v.growth_error) <= 0.2;
    const bool s = std::isfinite(p.v.speed_error) && std::abs(p.v.speed_error) <= 0.1;
    r << "| " << p.method << " | " << p.model << " | " << fmt(p.k->velocity) << " | "
      << fmt(p.w.growth, 3) << " | " << fmt(p.k->dem.growth, 3) << " | "
      << fmt(100.0 * p.v.growth_error, 3) << " % | " << fmt(p.w.speed, 3) << " | "
      << fmt(p.k->dem.speed, 3) << " | " << fmt(100.0 * p.v.speed_error, 3) << " % | "
      << (g && s ? "yes"
          : g    ? "growth only"
          : s    ? "speed only"
                 : "**no**")
      << " |\n";
  }
  if (!s.model_failures.empty()) {
    r << "\nModel steps that failed (their rows show n/a):\n\n";
    for (const auto& [k, v] : s.model_failures) r << "- " << k << ": " << v << "\n";
  }
}

// Figures, run times, and the command that reproduces the study.
void report_tail(const Study& s, const Steps& steps, double wall, std::ostream& r) {
  r << "\n## Figures\n\n";
  for (const std::string& p : s.pngs) r << "![" << p << "](figures/" << p << ")\n\n";
  if (s.pngs.empty()) r << "(no gnuplot: the figures' data and scripts are in figures/)\n\n";
  if (!s.map_counts.is_null())
    r << "Stability map (" << s.primary->method << " closures): " << s.xaxis << " by " << s.yaxis
      << ": " << s.map_counts.dump() << ".\n\n";
  r << "## Run times\n\n"
    << "Pipeline wall time " << fmt(wall, 4) << " s on " << s.ranks.size()
    << " rank(s); steps computed in this invocation: " << fmt(steps.computed_seconds(), 4)
    << " s (cached steps keep the time of the run that computed them).\n\n"
    << "| step | seconds | cached |\n|---|---|---|\n";
  for (const json& t : steps.timings())
    r << "| " << t["step"].get<std::string>() << " | " << fmt(t["seconds"].get<double>(), 4)
      << " | " << (t["cached"].get<bool>() ? "yes" : "") << " |\n";
  r << "\nReproduce: `" << reproduce_command(s.request)
    << "` (rerun to continue a stopped pipeline).\n";
}

}  // namespace

void write_summary_and_report(const Study& s, Steps& steps, std::ostream& out) {
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - s.start).count();
  const json summary = summary_json(s, steps, wall);
  write_file_atomically(s.root / "summary.json", summary.dump(2) + "\n");
  std::ostringstream r;
  report_cases(s, r);
  report_regime(s, r);
  report_fits(s, r);
  report_held_out(s, r);
  report_tail(s, steps, wall, r);
  write_file_atomically(s.root / "report.md", r.str());
  steps.finish();

  if (s.request.json) {
    out << summary.dump(2) << "\n";
  } else {
    out << "voidwave pipeline (" << s.request.size << "): " << s.runs.size() << " CFD-DEM runs, "
        << s.fits.size() << " fits, " << fmt(wall, 4) << " s\n";
    for (const Case& k : s.cases)
      out << "  U = " << fmt(k.velocity) << " m/s, f = " << fmt(k.frequency) << " Hz"
          << (k.held_out ? " (held out)" : "") << ": -Im k DEM " << fmt(k.dem.growth, 3)
          << ", twofluid " << fmt(k.twofluid.growth, 3) << ", linear " << fmt(k.linear.growth, 3)
          << " 1/m\n";
    out << "wrote " << (s.root / "report.md").string() << "\n";
  }
}

}  // namespace voidwave::pipeline
