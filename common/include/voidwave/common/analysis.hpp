#pragma once
// `voidwave analyze`: the quantities the seed paper reports, from a run directory's CSV
// outputs (fields.csv: time,height,solid_fraction,particle_velocity; probes.csv:
// time,probe_height,solid_fraction,particle_velocity; scene.toml), so that DEM and twofluid
// runs are analysed on identical definitions (issue 6).
#include <cstddef>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "voidwave/common/spectra.hpp"
#include "voidwave/common/wave_statistics.hpp"

namespace voidwave {

struct AnalysisOptions {
  double discard = 2.0;           // initial transient left out [s]
  int phase_bins = 20;            // bins per forcing cycle
  double fit_bottom = 0.02;       // height range of the spatial wave fit [m]
  double fit_top_fraction = 0.8;  // ... up to this fraction of the mean bed height
  double frequency = 0.0;         // reference frequency [Hz]; 0: base.frequency (unforced
                                  // runs need one: the 2 Hz content of a still bed is its noise)
  // DEM runs with snapshots (particles.pvd): particle dispersion, the mean-square
  // displacement relative to the bed's centre of mass, D fitted over lags in
  // [dispersion_min_lag, dispersion_max_lag] (0: a third of the record after discard).
  double dispersion_min_lag = 1.0, dispersion_max_lag = 0.0;  // [s]
  // Frames for figures: the snapshots nearest to start + k step, k < count, written as
  // analysis/frame_K.csv (id, x, z, velocity_x, velocity_z); count 0: none.
  double frames_start = 0.0, frames_step = 0.05;
  int frames_count = 0;
  // The wave's statistics (wave_statistics.hpp): block bootstrap over whole cycles, the
  // near-field criterion that starts the fit window above fit_bottom, band tracking, noise.
  WaveStatisticsOptions statistics;
  // A still bed's run directory (the same scene without [base]), analysed at the forcing
  // frequency as the noise reference of the "not above noise" verdict; empty: none.
  std::filesystem::path noise_run;
};

// Reads RUN_DIR, writes analysis/ inside it (spectra, phase averages, harmonic versus
// height, the space-time field of the solid fraction, and for DEM runs with snapshots the
// dispersion and figure frames, as CSV) and returns the summary (peak frequencies, cycles
// averaged, rms and forcing harmonic at each probe, spatial growth rate and phase speed with
// errors, dispersion coefficients). Throws InputError naming the missing file or column.
// The height tag of a probe's files in analysis/ (spectrum_<tag>m.csv,
// phase_average_<tag>m.csv): the height in m with three decimals, "0.050".
std::string probe_tag(double height);

// The wave (issue 16): "spatial_wave" holds the weighted fit (wave_statistics.hpp) over
// "fit_range" (the near-field criterion's start, at or above fit_bottom, to 0.8 of the bed
// height) with "spatial_growth_rate", "wavenumber", "phase_speed", their "*_error" (the block
// bootstrap's standard deviations; "error_method" says when too few blocks left the formal
// ones), "formal_*_error", "band_speed" +- "band_speed_error", the near field and the
// bootstrap's settings; "noise" the verdict against options.noise_run. Columns of
// analysis/harmonic_vs_height.csv: height, mean_solid_fraction, amplitude, phase,
// amplitude_error (formal), then block_amplitude_error, coherence, noise_amplitude,
// above_noise (1, 0; -1 unknown or no reference), in_fit_window (1, 0), valid_blocks.
// Nothing is written unless the whole analysis succeeds.
nlohmann::json analyze_run(const std::filesystem::path& run_dir, const AnalysisOptions& options);
// analyze_run of every run, all computed before any is written: a refusal of one run
// leaves every analysis/ as it was.
std::vector<nlohmann::json> analyze_runs(const std::vector<std::filesystem::path>& run_dirs,
                                         const AnalysisOptions& options);

// The files an analysis writes (path, contents), written once it has all succeeded.
using AnalysisFiles = std::vector<std::pair<std::filesystem::path, std::string>>;

// The particle part of analyze_run for a run directory with particles.pvd (DEM): the
// frames and the dispersion (analysis/dispersion.csv) into `files`; adds "dispersion" to
// `summary`.
void analyze_particles(const std::filesystem::path& run_dir, const AnalysisOptions& options,
                       nlohmann::json& summary, AnalysisFiles& files);

// fields.csv of a run directory as phi(z, t) from `discard` on, the heights with at least
// `min_samples` finite solid fractions (fewer: left out). Throws InputError naming the file.
SpaceTimeField read_space_time_field(const std::filesystem::path& fields_csv, double discard,
                                     std::size_t min_samples = 16);

// An ensemble of analysed runs (each after analyze_run; `summaries` its returned summary):
// writes out_dir/ensemble_summary.json (growth, phase speed and band speed as mean +- error,
// combine_members; "error_method": "member-scatter" with two members or more,
// "block-bootstrap" with one) and out_dir/ensemble_harmonic_vs_height.csv (the complex mean
// profile, combine_profiles, from each run's analysis/harmonic_vs_height.csv); returns the
// summary.
nlohmann::json analyze_ensemble(const std::vector<std::filesystem::path>& run_dirs,
                                const std::vector<nlohmann::json>& summaries,
                                const std::filesystem::path& out_dir);

// A CSV with '#' comments and one header line, as voidwave writes them.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name, const std::string& file) const;  // throws InputError
};
CsvTable read_csv(const std::filesystem::path& path);

}  // namespace voidwave
