// Waveform fit, PHYSICS.md §7: phase-locked averages of phi and v at the probe heights,
// over the forcing cycles after `discard`, against time-integrated twofluid runs of the
// same scene (same initial steady bed, forcing, output times and probes) with trial
// closures. The wave shape and its harmonics carry mu_p, which the linear response hardly
// sees. Both data and model are phase-averaged by the same function (common/spectra.hpp),
// with t = 0 the piston's phase 0 in both.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "numeric_cost.hpp"
#include "solve.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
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
  nlohmann::json model_scene = run.scene.to_json();
  model_scene.erase("dem");
  WaveformData d{
      twofluid::twofluid_run_from_scene(run.scene), {}, {}, {}, {}, {}, {}, model_scene.dump()};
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

std::vector<double> output_times(const twofluid::TwoFluidRun& run, double discard) {
  std::vector<double> t;
  const long n_out = std::lround(run.end_time / run.output_interval);
  for (long k = 0; k <= n_out; ++k) {  // the output times of run_twofluid
    const double time = std::min(k * run.output_interval, run.end_time);
    if (time >= discard) t.push_back(time);
  }
  return t;
}

namespace {

// The scene's run with the family's closures at p and the fit's model integrator.
twofluid::TwoFluidRun trial_run(const twofluid::TwoFluidRun& run, const ClosureFamily& family,
                                const std::vector<double>& p, const WaveformFitOptions& o) {
  twofluid::TwoFluidRun r = detail::run_with_closures(run, family, p);
  r.integrator = o.model_integrator();
  return r;
}

// The forward-sensitivity problem of the model run at p (twofluid/integrator.hpp): the
// columns at p + δ_i e_i, δ_i = sensitivity_step |p_i|, and the initial steady bed's
// derivatives by central differences at relative_step (the steady bed is itself the end of
// an integration, whose tolerance bounds how small a step it can be differenced at).
struct Tangent {
  std::vector<std::unique_ptr<twofluid::TwoFluidColumn>> columns;
  twofluid::SensitivityProblem problem;
};

std::unique_ptr<Tangent> tangent_problem(const twofluid::TwoFluidRun& run,
                                         const ClosureFamily& family, const std::vector<double>& p,
                                         const WaveformFitOptions& o) {
  auto t = std::make_unique<Tangent>();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double scale = p[i] != 0.0 ? std::abs(p[i]) : 1.0;
    std::vector<double> q = p;
    q[i] = p[i] + o.sensitivity_step * scale;
    t->columns.push_back(
        std::make_unique<twofluid::TwoFluidColumn>(trial_run(run, family, q, o).column));
    auto bed = [&](double step) {
      std::vector<double> b = p;
      b[i] = p[i] + step;
      const twofluid::TwoFluidRun r = trial_run(run, family, b, o);
      return twofluid::initial_state(twofluid::TwoFluidColumn(r.column), r);
    };
    const double h = o.relative_step * scale;
    const std::vector<double> up = bed(h), down = bed(-h);
    std::vector<double> s0(up.size());
    for (std::size_t k = 0; k < s0.size(); ++k) s0[k] = (up[k] - down[k]) / (2.0 * h);
    t->problem.columns.push_back(t->columns.back().get());
    t->problem.steps.push_back(q[i] - p[i]);
    t->problem.initial.push_back(std::move(s0));
    t->problem.scales.push_back(scale);
  }
  return t;
}

}  // namespace

WaveformData waveform_model(const twofluid::TwoFluidRun& run, const ClosureFamily& family,
                            const std::vector<double>& p, const std::vector<double>& times,
                            const WaveformFitOptions& o, std::vector<WaveformData>* tangent) {
  const twofluid::TwoFluidRun r = trial_run(run, family, p, o);
  const twofluid::TwoFluidColumn column(r.column);
  const std::vector<double> y0 = twofluid::initial_state(column, r);
  const std::unique_ptr<Tangent> tp = tangent ? tangent_problem(run, family, p, o) : nullptr;
  twofluid::ColumnIntegrator in(column, y0, 0.0, r.integrator, tp ? &tp->problem : nullptr);
  const PistonMotion& piston = r.column.piston;
  const std::size_t probes = r.probe_heights.size(), n = tangent ? p.size() : 0;
  std::vector<std::vector<double>> phi(probes), v(probes);
  // d phi / d p_i and d v / d p_i at each probe: the sampling is linear in the state.
  std::vector<std::vector<std::vector<double>>> dphi(n, std::vector<std::vector<double>>(probes)),
      dv = dphi;
  for (double time : times) {
    if (time > 0.0) in.advance_to(time);
    const double zb = piston.position(time), vb = piston.velocity(time);
    for (std::size_t j = 0; j < probes; ++j) {
      const double z = r.probe_heights[j] - zb;
      const auto [ph, vel] =
          twofluid::sample_column(column, time > 0.0 ? in.state() : y0.data(), z);
      phi[j].push_back(ph), v[j].push_back(vel + vb);
      for (std::size_t i = 0; i < n; ++i) {
        const double* s =
            time > 0.0 ? in.sensitivity(static_cast<int>(i)) : tp->problem.initial[i].data();
        const auto [dph, dvel] = sample_column(column, s, z);
        dphi[i][j].push_back(dph), dv[i][j].push_back(dvel);
      }
    }
  }
  WaveformData d{run, r.probe_heights, times, {}, {}, {}, {}, {}};
  for (std::size_t j = 0; j < probes; ++j) add_probe(d, piston.frequency, times, phi[j], v[j], o);
  if (tangent) {
    tangent->assign(n, WaveformData{run, r.probe_heights, times, {}, {}, {}, {}, {}});
    for (std::size_t i = 0; i < n;
         ++i)  // the phase means are linear: their derivatives (spreads unused)
      for (std::size_t j = 0; j < probes; ++j)
        add_probe((*tangent)[i], piston.frequency, times, dphi[i][j], dv[i][j], o);
  }
  return d;
}

FitResult fit_waveform(const std::vector<WaveformData>& data, const ClosureFamily& family,
                       const std::vector<double>& initial, const WaveformFitOptions& o) {
  std::string error;
  if (!o.is_valid(&error)) throw InputError("waveform fit options: " + error);
  if (data.empty()) throw InputError("waveform fit: no data");
  FitResult r = detail::empty_result(FitMethod::waveform, family, initial);
  int m = 0;
  for (const WaveformData& d : data) {
    if (d.probe_heights != d.run.probe_heights)
      throw InputError("waveform fit: the probes of the data (" +
                       std::to_string(d.probe_heights.size()) +
                       ") differ from the scene's twofluid.probe_heights");
    m += 2 * static_cast<int>(d.probe_heights.size()) * o.phase_bins;
  }
  // A noise-free bin (spread 0) gets the floor: 1e-6 in phi, 1e-6 m/s in v, far below any
  // measured spread and at or above the model's integration error (model_tolerance).
  auto sigma = [](double e) { return std::max(e, 1e-6); };
  // Residual k of data set d, probe j, bin b: (model - data) / error, phi then v.
  // Model runs side by side (OpenMP, dynamic: they differ in length), a failure rethrown
  // after all have ended: the central differences' 2n perturbed runs, and in each the data
  // sets' runs (one thread each inside a Jacobian's parallel region).
  const int threads = std::max(1, o.threads > 0 ? o.threads : available_cores());
  // The model runs: one per distinct (model_key, times); model_of[s] is data set s's. The
  // model is deterministic, so a shared run is the run each set would have had, bit for bit.
  std::vector<int> model_of(data.size()), distinct;
  for (std::size_t s = 0; s < data.size(); ++s) {
    model_of[s] = static_cast<int>(distinct.size());
    for (std::size_t u = 0; u < distinct.size(); ++u) {
      const WaveformData& e = data[distinct[u]];
      if (!data[s].model_key.empty() && e.model_key == data[s].model_key &&
          e.times == data[s].times) {
        model_of[s] = static_cast<int>(u);
        break;
      }
    }
    if (model_of[s] == static_cast<int>(distinct.size())) distinct.push_back(static_cast<int>(s));
  }
  auto model = [&](const std::vector<double>& p, double* res, double* const* jac) {
    const int runs_needed = static_cast<int>(distinct.size());
    std::vector<WaveformData> runs(distinct.size());
    std::vector<std::vector<WaveformData>> tangents(distinct.size());
    std::vector<std::exception_ptr> failed(distinct.size());
    // The first run that fails cancels the others (the evaluation has failed): failed[]
    // holds the failures only, a cancelled run leaves nothing, and the first is rethrown.
    std::atomic<bool> cancel{false};
    WaveformFitOptions oc = o;
    oc.model.cancel = &cancel;
#pragma omp parallel for num_threads(omp_in_parallel() ? 1 : threads) schedule(dynamic)
    for (int u = 0; u < runs_needed; ++u) {
      if (cancel) continue;  // not started yet
      const WaveformData& d = data[distinct[u]];
      try {
        runs[u] = waveform_model(d.run, family, p, d.times, oc, jac ? &tangents[u] : nullptr);
      } catch (const twofluid::IntegrationCancelled&) {
      } catch (...) {
        failed[u] = std::current_exception();
        cancel = true;
      }
    }
    for (const std::exception_ptr& e : failed)
      if (e) std::rethrow_exception(e);
    int k = 0;
    for (std::size_t s = 0; s < data.size(); ++s) {
      const WaveformData& d = data[s];
      const WaveformData& w = runs[model_of[s]];
      const std::vector<WaveformData>& tangent = tangents[model_of[s]];
      for (std::size_t j = 0; j < d.probe_heights.size(); ++j)
        for (int b = 0; b < o.phase_bins; ++b) {
          const double sp = sigma(d.solid_fraction_error[j][b]),
                       sv = sigma(d.particle_velocity_error[j][b]);
          for (std::size_t i = 0; jac && i < p.size(); ++i)
            if (jac[i]) {
              jac[i][k] = tangent[i].solid_fraction[j][b] / sp;
              jac[i][k + 1] = tangent[i].particle_velocity[j][b] / sv;
            }
          res[k++] = (w.solid_fraction[j][b] - d.solid_fraction[j][b]) / sp;
          res[k++] = (w.particle_velocity[j][b] - d.particle_velocity[j][b]) / sv;
        }
    }
  };
  std::vector<double> values = initial;
  const std::vector<double> scaled =
      o.jacobian == ModelJacobian::sensitivities
          ? detail::solve_solver_cost(
                values, new detail::TangentResidual(static_cast<int>(values.size()), m, model),
                o.solver, r)
          : detail::solve_solver_model(
                values, m,
                [&](const std::vector<double>& p, double* res) { model(p, res, nullptr); },
                o.relative_step, o.solver, r, threads);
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
