// Waveform fit, PHYSICS.md §7: phase-locked averages of phi and v at the probe heights,
// over the forcing cycles after `discard`, against time-integrated twofluid runs of the
// same scene (same initial steady bed, forcing, output times and probes) with trial
// closures. The wave shape and its harmonics carry mu_p, which the linear response hardly
// sees. Both data and model are phase-averaged by the same function (common/spectra.hpp),
// with t = 0 the piston's phase 0 in both.
#include <cmath>
#include <map>

#include "numeric_cost.hpp"
#include "solve.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/spectra.hpp"
#include "voidwave/twofluid/integrator.hpp"

namespace voidwave::fitting {
namespace {

// Phase averages of series sampled at times t (one per probe); error = spread/sqrt(samples per
// bin).
void add_probe(WaveformData& d, double frequency, const std::vector<double>& t,
               const std::vector<double>& phi, const std::vector<double>& v,
               const WaveformFitOptions& o) {
  const PhaseAverage ap = phase_average(t, phi, frequency, o.phase_bins),
                     av = phase_average(t, v, frequency, o.phase_bins);
  const double per_bin = static_cast<double>(t.size()) / o.phase_bins;
  std::vector<double> ep, ev;
  for (int b = 0; b < o.phase_bins; ++b) {
    ep.push_back(ap.spread[b] / std::sqrt(per_bin));
    ev.push_back(av.spread[b] / std::sqrt(per_bin));
  }
  d.solid_fraction.push_back(ap.mean), d.solid_fraction_error.push_back(ep);
  d.particle_velocity.push_back(av.mean), d.particle_velocity_error.push_back(ev);
}

}  // namespace

WaveformData read_waveform_data(const RunDirectory& run, const WaveformFitOptions& o) {
  const std::string scene_file = (run.path / "scene.toml").string();
  if (!run.scene.has_section("base"))
    throw InputError(scene_file +
                     ": no [base]: the run is not forced, there is no phase-locked waveform");
  WaveformData d{twofluid_run_from_scene(run.scene), {}, {}, {}, {}, {}, {}};
  const double f = run.scene.number("base.frequency");
  const std::filesystem::path path = run.path / "probes.csv";
  const CsvTable t = read_csv(path);
  const int ct = t.column("time", path.string()), ch = t.column("probe_height", path.string()),
            cp = t.column("solid_fraction", path.string()),
            cv = t.column("particle_velocity", path.string());
  std::map<double, std::array<std::vector<double>, 3>> by_height;
  for (const auto& r : t.rows)
    if (r[ct] >= o.discard && std::isfinite(r[cp]) && std::isfinite(r[cv])) {
      auto& s = by_height[r[ch]];
      s[0].push_back(r[ct]), s[1].push_back(r[cp]), s[2].push_back(r[cv]);
    }
  for (const auto& [z, s] : by_height) {
    if (s[0].size() < static_cast<std::size_t>(2 * o.phase_bins))
      throw InputError(path.string() + ": probe at " + std::to_string(z) + " m has " +
                       std::to_string(s[0].size()) + " samples after " + std::to_string(o.discard) +
                       " s; need >= 2 per phase bin (" + std::to_string(2 * o.phase_bins) + ")");
    if (d.probe_heights.empty()) d.times = s[0];
    if (s[0] != d.times)
      throw InputError(path.string() + ": the probe at " + std::to_string(z) +
                       " m is sampled at other times than the first probe (the waveform fit needs "
                       "one time base)");
    d.probe_heights.push_back(z);
    add_probe(d, f, s[0], s[1], s[2], o);
  }
  if (d.probe_heights.empty())
    throw InputError(path.string() + ": no probe samples after " + std::to_string(o.discard) +
                     " s");
  // The model is sampled where the data were: the probe heights of probes.csv (a DEM run's
  // dem.probe_heights, a twofluid run's twofluid.probe_heights), both above the mean piston.
  d.run.probe_heights = d.probe_heights;
  if (d.run.column.piston.amplitude == 0.0)
    throw InputError(
        scene_file +
        ": base.amplitude = 0: the run is not forced, there is no phase-locked waveform");
  return d;
}

std::vector<double> output_times(const TwoFluidRun& run, double discard) {
  std::vector<double> t;
  const long n_out = std::lround(run.end_time / run.output_interval);
  for (long k = 0; k <= n_out; ++k) {  // the output times of run_twofluid
    const double time = std::min(k * run.output_interval, run.end_time);
    if (time >= discard) t.push_back(time);
  }
  return t;
}

WaveformData waveform_model(const TwoFluidRun& run, const ClosureFamily& family,
                            const std::vector<double>& p, const std::vector<double>& times,
                            const WaveformFitOptions& o) {
  TwoFluidRun r = run;
  r.column.closures = family.apply(r.column.closures, p.data());
  r.integrator = o.model;
  r.uniform_solid_fraction =
      uniform_solid_fraction(r.column.suspension, r.column.closures, r.column.superficial_velocity);
  const TwoFluidColumn column(r.column);
  const std::vector<double> y0 = initial_state(column, r);
  ColumnIntegrator in(column, y0, 0.0, r.integrator);
  const PistonMotion& piston = r.column.piston;
  const std::size_t probes = r.probe_heights.size();
  std::vector<std::vector<double>> phi(probes), v(probes);
  for (double time : times) {
    if (time > 0.0) in.advance_to(time);
    const double zb = piston.position(time), vb = piston.velocity(time);
    for (std::size_t j = 0; j < probes; ++j) {
      const auto [ph, vel] =
          sample_column(column, time > 0.0 ? in.state() : y0.data(), r.probe_heights[j] - zb);
      phi[j].push_back(ph), v[j].push_back(vel + vb);
    }
  }
  WaveformData d{run, r.probe_heights, times, {}, {}, {}, {}};
  for (std::size_t j = 0; j < probes; ++j) add_probe(d, piston.frequency, times, phi[j], v[j], o);
  return d;
}

FitResult fit_waveform(const std::vector<WaveformData>& data, const ClosureFamily& family,
                       const std::vector<double>& initial, const WaveformFitOptions& o) {
  std::string error;
  if (!o.is_valid(&error)) throw InputError("waveform fit options: " + error);
  if (data.empty()) throw InputError("waveform fit: no data");
  FitResult r = detail::empty_result("waveform", family, initial);
  int m = 0;
  for (const WaveformData& d : data) {
    if (d.probe_heights != d.run.probe_heights)
      throw InputError("waveform fit: the probes of the data (" +
                       std::to_string(d.probe_heights.size()) +
                       ") differ from the scene's twofluid.probe_heights");
    m += 2 * static_cast<int>(d.probe_heights.size()) * o.phase_bins;
  }
  // A noise-free bin (spread 0) gets the floor: 1e-6 in phi, 1e-6 m/s in v, far below any
  // measured spread and above the model's integration error (~1e-8).
  auto sigma = [](double e) { return std::max(e, 1e-6); };
  auto model = [&](const std::vector<double>& p, double* res) {
    int k = 0;
    for (const WaveformData& d : data) {
      const WaveformData w = waveform_model(d.run, family, p, d.times, o);
      for (std::size_t j = 0; j < d.probe_heights.size(); ++j)
        for (int b = 0; b < o.phase_bins; ++b) {
          res[k++] = (w.solid_fraction[j][b] - d.solid_fraction[j][b]) /
                     sigma(d.solid_fraction_error[j][b]);
          res[k++] = (w.particle_velocity[j][b] - d.particle_velocity[j][b]) /
                     sigma(d.particle_velocity_error[j][b]);
        }
    }
  };
  std::vector<double> values = initial;
  const std::vector<double> scaled =
      detail::solve_solver_model(values, m, model, o.relative_step, o.solver, r);
  double ss = 0.0;
  for (double x : scaled) {
    ss += x * x;
    if (std::abs(x) > 3.0) ++r.residuals.outliers;
  }
  r.residuals.rms = std::sqrt(ss / scaled.size());
  r.residuals.scale = 1.0;
  r.residuals.units = "standard errors (phi and v residuals divided by their phase-bin errors)";
  return r;
}

}  // namespace voidwave::fitting
