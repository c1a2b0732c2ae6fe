// Forced-response fit, PHYSICS.md §6: the amplitude and phase of the forcing harmonic of phi
// versus height, from small-amplitude runs at several forcing frequencies (and U), against
// the twofluid model's global linear response on the same finite bed (GlobalAnalysis: the
// Jacobian of the same discretised right-hand side at the steady bed). At 1-2 Hz this
// fixes P' (and the drag's slip exponent m, which the Di Felice law fixes here); it hardly
// sees mu_p (PHYSICS.md §6, "Identifiability"), which the fit then reports as not determined.
// Then, by default, the linearisation correction (ResponseFitOptions): a second fit to the
// data minus the time-integrated model's departure from the linear response at the first
// estimate, the shift carried in the standard errors.
#include <omp.h>

#include <cmath>
#include <exception>
#include <map>
#include <numbers>

#include "numeric_cost.hpp"
#include "solve.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/spectra.hpp"
#include "voidwave/stability/global.hpp"
#include "voidwave/twofluid/integrator.hpp"

namespace voidwave::fitting {
namespace {
using C = std::complex<double>;

// Runs that differ only in the forcing share one base state and one linear operator.
bool same_bed(const twofluid::ColumnParameters& a, const twofluid::ColumnParameters& b) {
  return a.superficial_velocity == b.superficial_velocity && a.cells == b.cells &&
         a.length == b.length && a.scheme == b.scheme && a.dilute_floor == b.dilute_floor;
}
}  // namespace

ResponseData read_response_data(const RunDirectory& run, const ResponseFitOptions& o) {
  const std::string scene_file = (run.path / "scene.toml").string();
  if (!run.scene.has_section("base"))
    throw InputError(
        scene_file +
        ": no [base]: the run is not forced, it has no forcing harmonic (the response fit "
        "needs small-amplitude forced runs)");
  ResponseData d{twofluid::twofluid_run_from_scene(run.scene),
                 run.scene.number("base.amplitude"),
                 run.scene.number("base.frequency"),
                 {},
                 {},
                 {}};
  if (d.run.column.boundary != twofluid::Boundary::piston)
    throw InputError(
        scene_file +
        ": twofluid.boundary = \"periodic\": the response fit needs the piston-forced bed");
  const std::filesystem::path path = run.path / "fields.csv";
  const CsvTable t = read_csv(path);
  const int ct = t.column("time", path.string()), ch = t.column("height", path.string()),
            cp = t.column("solid_fraction", path.string());
  std::map<double, std::pair<std::vector<double>, std::vector<double>>> series;
  std::map<double, bool> finite;
  for (const auto& r : t.rows) {
    if (r[ct] < o.discard) continue;
    finite.try_emplace(r[ch], true);
    if (!std::isfinite(r[cp])) finite[r[ch]] = false;
    series[r[ch]].first.push_back(r[ct]);
    series[r[ch]].second.push_back(r[cp]);
    d.record_end = std::max(d.record_end, r[ct]);
  }
  const double bed_height = d.run.solid_height / d.run.uniform_solid_fraction;
  for (const auto& [z, s] : series) {
    if (!finite[z] || z < o.fit_bottom || z > o.fit_top_fraction * bed_height ||
        s.first.size() < 16)
      continue;
    const Harmonic h = fit_harmonic(s.first, s.second, d.frequency);
    d.heights.push_back(z);
    d.harmonic.push_back(h.amplitude);
    d.error.push_back(h.amplitude_error);
  }
  if (d.heights.size() < 3)
    throw InputError(path.string() + ": fewer than 3 heights in [" + std::to_string(o.fit_bottom) +
                     ", " + std::to_string(o.fit_top_fraction * bed_height) + "] m with " +
                     "16 or more finite samples after " + std::to_string(o.discard) + " s");
  return d;
}

namespace {
// Lab-frame harmonics of every data set, one GlobalAnalysis per distinct bed.
std::vector<std::vector<C>> response_models(const std::vector<ResponseData>& data,
                                            const ClosureFamily& family,
                                            const std::vector<double>& p,
                                            const ResponseFitOptions& o) {
  std::vector<std::vector<C>> out(data.size());
  std::vector<bool> done(data.size(), false);
  for (std::size_t a = 0; a < data.size(); ++a) {
    if (done[a]) continue;
    twofluid::ColumnParameters col = data[a].run.column;
    col.closures = family.apply(col.closures, p.data());
    const double phi0 =
        twofluid::uniform_solid_fraction(col.suspension, col.closures, col.superficial_velocity);
    const stability::GlobalAnalysis g(col, phi0, data[a].run.solid_height, o.base_state);
    const twofluid::TwoFluidColumn& c = g.column();
    const std::vector<double>& base = g.base_state();
    for (std::size_t b = a; b < data.size(); ++b) {
      if (done[b] || !same_bed(data[a].run.column, data[b].run.column)) continue;
      const ResponseData& d = data[b];
      const stability::ForcedResponse r = g.forced_response(d.amplitude, d.frequency);
      // Lab height z is piston-frame height z - z_b(t): phi_lab = phi_base(z) + Re[x e^{-iwt}]
      // - phi_base'(z) z_b(t), and z_b = A sin wt = Re[i A e^{-iwt}].
      for (double z : d.heights) {
        const double s = z / c.cell_width() - 0.5;
        const int i = std::clamp(static_cast<int>(std::floor(s)), 0, c.cells() - 2);
        const double w = s - i;
        const C x = (1.0 - w) * r.solid_fraction[i] + w * r.solid_fraction[i + 1];
        const double slope = (base[2 * (i + 1)] - base[2 * i]) / c.cell_width();
        out[b].push_back(x - C(0.0, d.amplitude) * slope);
      }
      done[b] = true;
    }
  }
  return out;
}
}  // namespace

std::vector<C> response_model(const ResponseData& data, const ClosureFamily& family,
                              const std::vector<double>& p, const ResponseFitOptions& o) {
  return response_models({data}, family, p, o).front();
}

namespace {

// One fit of the linear model to `data` (the Ceres solve and the residual summary).
FitResult fit_linear_response(const std::vector<ResponseData>& data, const ClosureFamily& family,
                              const std::vector<double>& initial, const ResponseFitOptions& o) {
  FitResult r = detail::empty_result(FitMethod::response, family, initial);
  int m = 0;
  for (const ResponseData& d : data) m += 2 * static_cast<int>(d.heights.size());
  auto model = [&](const std::vector<double>& p, double* res) {
    const std::vector<std::vector<C>> x = response_models(data, family, p, o);
    int k = 0;
    for (std::size_t b = 0; b < data.size(); ++b)
      for (std::size_t i = 0; i < data[b].heights.size(); ++i) {
        const C diff = (x[b][i] - data[b].harmonic[i]) / data[b].error[i];
        res[k++] = diff.real();
        res[k++] = diff.imag();
      }
  };
  std::vector<double> values = initial;
  const std::vector<double> scaled =
      detail::solve_solver_model(values, m, model, o.relative_step, o.solver, r);
  double ss = 0.0, es = 0.0;
  int k = 0;
  for (const ResponseData& d : data)
    for (double e : d.error) {
      ss += (scaled[k] * scaled[k] + scaled[k + 1] * scaled[k + 1]) * e * e;
      es += e * e;
      if (std::abs(scaled[k]) > 3.0 || std::abs(scaled[k + 1]) > 3.0) ++r.residuals.outliers;
      k += 2;
    }
  r.residuals.rms = std::sqrt(ss / scaled.size());
  r.residuals.scale = std::sqrt(2.0 * es / scaled.size());
  r.residuals.units = "- (solid fraction harmonic)";
  return r;
}

// The forcing harmonic of the time-integrated model at p, at the data's lab heights, over
// the data's record (discard to its end), sampled every output_interval of the run.
std::vector<C> integrated_response(const ResponseData& d, const ClosureFamily& family,
                                   const std::vector<double>& p, const ResponseFitOptions& o,
                                   double absolute_tolerance) {
  twofluid::TwoFluidRun r = detail::run_with_closures(d.run, family, p);
  r.integrator.absolute_tolerance = absolute_tolerance;
  const double end = d.record_end > o.discard ? d.record_end : r.end_time;
  const twofluid::TwoFluidColumn column(r.column);
  const std::vector<double> y0 = twofluid::initial_state(column, r);
  twofluid::ColumnIntegrator in(column, y0, 0.0, r.integrator);
  std::vector<double> times;
  std::vector<std::vector<double>> phi(d.heights.size());
  const long n = std::lround(end / r.output_interval);
  for (long k = 1; k <= n; ++k) {
    const double t = std::min(k * r.output_interval, end);
    in.advance_to(t);
    if (t < o.discard) continue;
    times.push_back(t);
    const double zb = r.column.piston.position(t);
    for (std::size_t j = 0; j < d.heights.size(); ++j)
      phi[j].push_back(twofluid::sample_column(column, in.state(), d.heights[j] - zb).first);
  }
  std::vector<C> x;
  for (const auto& s : phi) x.push_back(fit_harmonic(times, s, d.frequency).amplitude);
  return x;
}

}  // namespace

FitResult fit_response(const std::vector<ResponseData>& data, const ClosureFamily& family,
                       const std::vector<double>& initial, const ResponseFitOptions& o) {
  std::string error;
  if (!o.is_valid(&error)) throw InputError("response fit options: " + error);
  if (data.empty()) throw InputError("response fit: no data");
  for (const ResponseData& d : data)
    for (double e : d.error)
      if (!(e > 0.0))
        throw InputError(
            "response fit: a harmonic with zero standard error (noise-free data need a stated "
            "error)");
  FitResult first = fit_linear_response(data, family, initial, o);
  if (!o.linearisation_correction) return first;
  // delta(z) of every data set at the first fit's closures, the twofluid runs side by side.
  const std::vector<std::vector<C>> linear = response_models(data, family, first.values, o);
  std::vector<std::vector<C>> integrated(data.size());
  std::vector<std::exception_ptr> failed(data.size());
  const int sets = static_cast<int>(data.size());
#pragma omp parallel for num_threads(std::max(1, available_cores())) schedule(dynamic)
  for (int b = 0; b < sets; ++b) {
    // At the scene's tolerance, else at an absolute tolerance of 1e-12: CVODE's error test
    // can fail repeatedly in a nearly empty freeboard (phi ~ -1e-19 to -1e-61) at the
    // default 1e-9 (measured: a 1000-bead bed on 64 cells at A = 0.1 mm fails at 0.31 s
    // and runs at 1e-12; the DEM seed scene at 3 Hz, A = 0.33 mm, fails at 0.12 s).
    try {
      try {
        integrated[b] = integrated_response(data[b], family, first.values, o,
                                            data[b].run.integrator.absolute_tolerance);
      } catch (const NumericalError&) {
        integrated[b] =
            integrated_response(data[b], family, first.values, o,
                                std::min(1e-12, data[b].run.integrator.absolute_tolerance));
      }
    } catch (...) {
      failed[b] = std::current_exception();
    }
  }
  // A time-integrated run that fails (the model, not the data) leaves the first fit, with
  // a warning that its errors do not carry the linearisation bias.
  for (std::size_t b = 0; b < data.size(); ++b) {
    if (!failed[b]) continue;
    std::string why;
    try {
      std::rethrow_exception(failed[b]);
    } catch (const NumericalError& e) {
      why = e.what();
    }
    first.warnings.push_back(
        "linearisation correction not made: the time-integrated model of data set " +
        std::to_string(b + 1) + " failed (" + why +
        "); the standard errors are statistical only and do not carry the linear model's bias");
    return first;
  }
  std::vector<ResponseData> corrected = data;
  double delta_max = 0.0, data_max = 0.0;
  for (std::size_t b = 0; b < data.size(); ++b)
    for (std::size_t i = 0; i < data[b].heights.size(); ++i) {
      const C delta = integrated[b][i] - linear[b][i];
      corrected[b].harmonic[i] -= delta;
      delta_max = std::max(delta_max, std::abs(delta));
      data_max = std::max(data_max, std::abs(data[b].harmonic[i]));
    }
  FitResult r = fit_linear_response(corrected, family, first.values, o);
  if (!first.converged) {  // the first fit stopped at the user's cap: so is the estimate
    r.converged = false;
    for (const std::string& w : first.warnings)
      if (w.starts_with("not converged")) r.warnings.insert(r.warnings.begin(), "first fit: " + w);
  }
  r.uncorrected_values = first.values;
  r.statistical_errors = r.standard_errors;
  for (std::size_t i = 0; i < r.values.size(); ++i) {
    const double c = r.values[i] - first.values[i];
    r.linearisation_correction.push_back(c);
    if (std::isfinite(r.standard_errors[i]))
      r.standard_errors[i] = std::hypot(r.standard_errors[i], c);
  }
  r.report_toml =
      "# the linear model's bias against the time-integrated model at the first fit's closures "
      "(ResponseFitOptions::linearisation_correction): removed from the estimate, carried in "
      "its standard error; statistical_error nan where the parameter is not "
      "determined\n[linearisation]\nuncorrected = " +
      detail::toml_numbers(first.values) +
      "\ncorrection = " + detail::toml_numbers(r.linearisation_correction) +
      "\nstatistical_error = " + detail::toml_numbers(r.statistical_errors) +
      "\nmax_delta = " + detail::toml_float(delta_max) +
      "  # max |X_integrated - X_linear| over the data [-]\nmax_data = " +
      detail::toml_float(data_max) + "  # max |X| of the data [-]\n";
  return r;
}

}  // namespace voidwave::fitting
