#pragma once
// `voidwave analyze`: the quantities the seed paper reports, from a run directory's CSV
// outputs (fields.csv: time,height,solid_fraction,particle_velocity; probes.csv:
// time,probe_height,solid_fraction,particle_velocity; scene.toml), so that DEM and twofluid
// runs are analysed on identical definitions (issue 6).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "voidwave/common/spectra.hpp"

namespace voidwave {

struct AnalysisOptions {
  double discard = 2.0;         // initial transient left out [s]
  int phase_bins = 20;          // bins per forcing cycle
  double fit_bottom = 0.02;     // height range of the spatial wave fit [m]
  double fit_top_fraction = 0.8;  // ... up to this fraction of the mean bed height
  double frequency = 0.0;       // reference frequency [Hz]; 0: base.frequency (unforced
                                // runs need one: the 2 Hz content of a still bed is its noise)
  // DEM runs with snapshots (particles.pvd): particle dispersion, the mean-square
  // displacement relative to the bed's centre of mass, D fitted over lags in
  // [dispersion_min_lag, dispersion_max_lag] (0: a third of the record after discard).
  double dispersion_min_lag = 1.0, dispersion_max_lag = 0.0;  // [s]
  // Frames for figures: the snapshots nearest to start + k step, k < count, written as
  // analysis/frame_K.csv (id, x, z, velocity_x, velocity_z); count 0: none.
  double frames_start = 0.0, frames_step = 0.05;
  int frames_count = 0;
};

// Reads RUN_DIR, writes analysis/ inside it (spectra, phase averages, harmonic versus
// height, the space-time field of the solid fraction, and for DEM runs with snapshots the
// dispersion and figure frames, as CSV) and returns the summary (peak frequencies, cycles
// averaged, rms and forcing harmonic at each probe, spatial growth rate and phase speed with
// errors, dispersion coefficients). Throws InputError naming the missing file or column.
// The height tag of a probe's files in analysis/ (spectrum_<tag>m.csv,
// phase_average_<tag>m.csv): the height in m with three decimals, "0.050".
std::string probe_tag(double height);

nlohmann::json analyze_run(const std::filesystem::path& run_dir, const AnalysisOptions& options);

// The particle part of analyze_run for a run directory with particles.pvd (DEM): the
// frames and the dispersion (analysis/dispersion.csv); adds "dispersion" to `summary`.
void analyze_particles(const std::filesystem::path& run_dir, const AnalysisOptions& options,
                       nlohmann::json& summary);

// A CSV with '#' comments and one header line, as voidwave writes them.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name, const std::string& file) const;  // throws InputError
};
CsvTable read_csv(const std::filesystem::path& path);

}  // namespace voidwave
