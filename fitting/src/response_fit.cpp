// Forced-response fit, PHYSICS.md §6: the amplitude and phase of the forcing harmonic of phi
// versus height, from small-amplitude runs at several forcing frequencies (and U), against
// the twofluid model's global linear response on the same finite bed (GlobalAnalysis: the
// Jacobian of the same discretised right-hand side at the steady bed). At 1-2 Hz this
// fixes P' (and the drag's slip exponent m, which the Di Felice law fixes here); it hardly
// sees mu_p (PHYSICS.md §6, "Identifiability"), which the fit then reports as not determined.
#include <cmath>
#include <map>
#include <numbers>

#include "numeric_cost.hpp"
#include "solve.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/spectra.hpp"
#include "voidwave/stability/global.hpp"

namespace voidwave::fitting {
namespace {
using C = std::complex<double>;

// Runs that differ only in the forcing share one base state and one linear operator.
bool same_bed(const ColumnParameters& a, const ColumnParameters& b) {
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
  ResponseData d{twofluid_run_from_scene(run.scene),
                 run.scene.number("base.amplitude"),
                 run.scene.number("base.frequency"),
                 {},
                 {},
                 {}};
  if (d.run.column.boundary != Boundary::piston)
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
    ColumnParameters col = data[a].run.column;
    col.closures = family.apply(col.closures, p.data());
    const double phi0 =
        uniform_solid_fraction(col.suspension, col.closures, col.superficial_velocity);
    const GlobalAnalysis g(col, phi0, data[a].run.solid_height, o.base_state);
    const TwoFluidColumn& c = g.column();
    const std::vector<double>& base = g.base_state();
    for (std::size_t b = a; b < data.size(); ++b) {
      if (done[b] || !same_bed(data[a].run.column, data[b].run.column)) continue;
      const ResponseData& d = data[b];
      const ForcedResponse r = g.forced_response(d.amplitude, d.frequency);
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

FitResult fit_response(const std::vector<ResponseData>& data, const ClosureFamily& family,
                       const std::vector<double>& initial, const ResponseFitOptions& o) {
  std::string error;
  if (!o.is_valid(&error)) throw InputError("response fit options: " + error);
  if (data.empty()) throw InputError("response fit: no data");
  FitResult r = detail::empty_result("response", family, initial);
  int m = 0;
  for (const ResponseData& d : data) m += 2 * static_cast<int>(d.heights.size());
  for (const ResponseData& d : data)
    for (double e : d.error)
      if (!(e > 0.0))
        throw InputError(
            "response fit: a harmonic with zero standard error (noise-free data need a stated "
            "error)");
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

}  // namespace voidwave::fitting
