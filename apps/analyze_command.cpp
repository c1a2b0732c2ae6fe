#include "analyze_command.hpp"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"

namespace voidwave {

void add_analyze_command(CLI::App& app, AnalyzeCommand& command) {
  AnalyzeCommand* a = &command;
  CLI::App* an = a->app = app.add_subcommand(
      "analyze",
      "spectra, phase-locked averages, forcing harmonic versus height of run directories "
      "(several: the members of an ensemble)");
  an->add_option("runs", a->run_dirs,
                 "run directories (fields.csv, probes.csv, scene.toml); several: each is analysed, "
                 "then combined as an ensemble")
      ->required();
  an->add_option("--noise", a->noise_run,
                 "a still bed's run directory (the same scene without [base]): the noise reference "
                 "of the \"not above noise\" verdict");
  an->add_option(
      "--ensemble-out", a->ensemble_out,
      "where ensemble_summary.json and ensemble_harmonic_vs_height.csv go (default, with "
      "several runs: DIR/ensemble beside the first run, DIR its parent directory)");
  an->add_option("--cycles-per-block", a->options.statistics.cycles_per_block,
                 "whole forcing cycles per block of the block bootstrap (default 2)");
  an->add_option("--resamples", a->options.statistics.resamples,
                 "block-bootstrap resamples (default 200)");
  an->add_option("--discard", a->options.discard, "initial transient left out [s] (default 2)");
  an->add_option("--bins", a->options.phase_bins, "phase bins per forcing cycle (default 20)");
  an->add_option("--frequency", a->options.frequency,
                 "reference frequency [Hz] (default: base.frequency; needed for a still bed)");
  an->add_option(
      "--fit-bottom", a->options.fit_bottom,
      "lowest height of the spatial wave fit [m] (default 0.02: above the piston's near field)");
  an->add_option(
      "--dispersion-lags", a->options.dispersion_min_lag,
      "shortest lag of the dispersion fit [s] (default 1; the longest is a third of the record)");
  an->add_option(
      "--frames", a->frames,
      "START:STEP:COUNT: write the snapshots nearest to these times (s after the first) as "
      "analysis/frame_K.csv, for figures");
  an->add_flag("--json", a->json, "print the summary as JSON");
}

int run_analyze_command(const AnalyzeCommand& c, std::ostream& out) {
  AnalysisOptions ao = c.options;
  const std::string& frames = c.frames;
  if (!frames.empty()) {
    char c1 = 0, c2 = 0;
    std::istringstream fs(frames);
    if (!(fs >> ao.frames_start >> c1 >> ao.frames_step >> c2 >> ao.frames_count) || c1 != ':' ||
        c2 != ':' || ao.frames_count < 1 || !(ao.frames_step > 0.0) || ao.frames_start < 0.0)
      throw InputError("--frames " + frames +
                       ": expected START:STEP:COUNT with START >= 0 s, STEP > 0 s, COUNT >= 1");
  }
  if (ao.frequency < 0.0)
    throw InputError("--frequency " + std::to_string(ao.frequency) + ": must be > 0 Hz");
  std::string why;
  if (!ao.statistics.is_valid(&why)) {
    if (why.starts_with("cycles_per_block")) throw InputError("--cycles-per-block: " + why);
    if (why.starts_with("resamples")) throw InputError("--resamples: " + why);
    throw InputError(why);
  }
  ao.noise_run = c.noise_run;
  std::vector<std::filesystem::path> dirs(c.run_dirs.begin(), c.run_dirs.end());
  // Nothing is written unless every run succeeds.
  const std::vector<nlohmann::json> summaries = analyze_runs(dirs, ao);
  const bool ensemble = dirs.size() > 1 || !c.ensemble_out.empty();
  std::filesystem::path ensemble_dir = c.ensemble_out;
  if (ensemble && ensemble_dir.empty()) {
    const std::filesystem::path first = std::filesystem::absolute(dirs.front()).lexically_normal();
    ensemble_dir = (first.has_filename() ? first : first.parent_path()).parent_path() / "ensemble";
  }
  const nlohmann::json e =
      ensemble ? analyze_ensemble(dirs, summaries, ensemble_dir) : nlohmann::json();
  if (c.json) {
    out << (ensemble ? e : summaries.front()).dump(2) << "\n";
    return 0;
  }
  auto num = [](const nlohmann::json& v, int precision = 6) {
    return v.is_number() ? fmt(v.get<double>(), precision) : std::string("n/a");
  };
  for (std::size_t m = 0; m < dirs.size(); ++m) {
    const nlohmann::json& j = summaries[m];
    if (dirs.size() > 1) out << dirs[m].string() << ":\n";
    for (const auto& p : j["probes"])
      out << "probe " << fmt(p["height"]) << " m: peak frequency "
          << fmt(p["peak_frequency_solid_fraction"]) << " Hz (solid fraction), "
          << fmt(p["peak_frequency_particle_velocity"]) << " Hz (velocity), "
          << p["cycles_averaged"].get<int>() << " cycles averaged\n";
    if (j.contains("spatial_wave")) {
      const auto& w = j["spatial_wave"];
      out << "forcing harmonic vs height over [" << num(w["fit_range"][0]) << ", "
          << num(w["fit_range"][1]) << "] m: -Im k = " << num(w["spatial_growth_rate"]) << " +- "
          << num(w["spatial_growth_rate_error"], 2) << " 1/m, phase speed " << num(w["phase_speed"])
          << " +- " << num(w["phase_speed_error"], 2) << " m/s ("
          << w["error_method"].get<std::string>() << "; formal +- "
          << num(w["formal_spatial_growth_rate_error"], 2) << " 1/m, +- "
          << num(w["formal_phase_speed_error"], 2) << " m/s); band speed " << num(w["band_speed"])
          << " +- " << num(w["band_speed_error"], 2) << " m/s\n";
      if (w["near_field_top"].is_number())
        out << "piston near field up to " << num(w["near_field_top"]) << " m\n";
    }
    out << "noise: " << j["noise"]["verdict"].get<std::string>() << "\n";
    if (j.contains("dispersion") && j["dispersion"].contains("skipped"))
      out << "warning: dispersion skipped: " << j["dispersion"]["skipped"].get<std::string>()
          << "\n";
    out << "wrote " << (dirs[m] / "analysis").string() << "/\n";
  }
  if (ensemble) {
    out << "ensemble of " << dirs.size() << " (" << e["error_method"].get<std::string>()
        << "): -Im k = " << num(e["spatial_growth_rate"]) << " +- "
        << num(e["spatial_growth_rate_error"], 2) << " 1/m, phase speed " << num(e["phase_speed"])
        << " +- " << num(e["phase_speed_error"], 2) << " m/s, band speed " << num(e["band_speed"])
        << " +- " << num(e["band_speed_error"], 2) << " m/s\n"
        << "wrote " << ensemble_dir.string() << "/\n";
  }
  return 0;
}

}  // namespace voidwave
