// Stress fit, PHYSICS.md §8: -sigma_zz = P_p(phi) - mu_p(phi) dv/dz over all slabs and
// times, one residual per slab and time, differentiated automatically (ceres::Jet) through
// the closures of twofluid/closures.hpp. Two stages: plain least squares, then the robust
// noise scale s = 1.4826 MAD of its residuals (the Gaussian-consistent median absolute
// deviation) and a Huber loss at huber_threshold * s, so that a few bad slabs (a contact
// spike, a slab cut by the surface) do not pull the closures.
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "solve.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"

namespace voidwave::fitting {
namespace {

constexpr int kMaxParameters = 8;

struct StressResidual {
  const ClosureFamily* family;
  double phi, velocity_gradient, pressure, scale;
  template <class T>
  bool operator()(T const* const* p, T* r) const {
    T q[kMaxParameters];
    for (int i = 0; i < family->size(); ++i) q[i] = p[i][0];
    r[0] = (family->pressure(q, phi) - family->viscosity(q, phi) * velocity_gradient - pressure) /
           scale;
    return true;
  }
};

int required_column(const CsvTable& t, const std::string& name, const std::string& file,
                    const char* why) {
  for (std::size_t i = 0; i < t.columns.size(); ++i)
    if (t.columns[i] == name) return static_cast<int>(i);
  std::string have;
  for (const std::string& c : t.columns) have += (have.empty() ? "" : ",") + c;
  throw InputError(file + ": no column '" + name + "' (" + why + "; the file has " + have + ")");
}

double median(std::vector<double> x) {
  const auto mid = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  return *mid;
}

void build(ceres::Problem& problem, std::vector<double>& values, const StressData& d,
           const ClosureFamily& family, double scale, ceres::LossFunction* loss) {
  detail::add_parameter_blocks(problem, values);
  std::vector<double*> blocks;
  for (double& v : values) blocks.push_back(&v);
  for (std::size_t i = 0; i < d.size(); ++i) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<StressResidual, 4>(
        new StressResidual{&family, d.solid_fraction[i], d.velocity_gradient[i],
                           d.kinetic_pressure[i] + d.contact_pressure[i], scale});
    for (std::size_t k = 0; k < values.size(); ++k) cost->AddParameterBlock(1);
    cost->SetNumResiduals(1);
    problem.AddResidualBlock(cost, loss, blocks);
  }
}

}  // namespace

StressData read_stress_data(const RunDirectory& run, const StressFitOptions& o) {
  const std::filesystem::path path = run.path / "fields.csv";
  const std::string file = path.string();
  const CsvTable t = read_csv(path);
  const char* fields = "fields.csv of a run directory";
  const char* stress =
      "the stress fit needs the coarse-grained DEM stress, PHYSICS.md §8: columns "
      "stress_zz_kinetic, "
      "stress_zz_contact [Pa]; twofluid runs do not carry them";
  const int ct = required_column(t, "time", file, fields),
            ch = required_column(t, "height", file, fields),
            cp = required_column(t, "solid_fraction", file, fields),
            cv = required_column(t, "particle_velocity", file, fields),
            ck = required_column(t, "stress_zz_kinetic", file, stress),
            cc = required_column(t, "stress_zz_contact", file, stress);
  StressData d;
  const auto& rows = t.rows;
  for (std::size_t i = 1; i + 1 < rows.size(); ++i) {
    const auto &a = rows[i - 1], &b = rows[i], &c = rows[i + 1];
    if (a[ct] != b[ct] || c[ct] != b[ct] || b[ct] < o.discard) continue;  // slabs of one time only
    bool finite = true;
    for (const auto* r : {&a, &b, &c})
      for (int col : {ch, cp, cv}) finite = finite && std::isfinite((*r)[col]);
    if (!finite || !std::isfinite(b[ck]) || !std::isfinite(b[cc]) || b[cp] < o.min_solid_fraction ||
        b[cp] > o.max_solid_fraction)
      continue;
    // dv/dz by the three-point formula on a possibly uneven grid (exact for quadratics).
    const double h1 = b[ch] - a[ch], h2 = c[ch] - b[ch];
    if (!(h1 > 0.0 && h2 > 0.0))
      throw InputError(file + ": heights must increase within one time (time " +
                       std::to_string(b[ct]) + " s)");
    const double dvdz =
        (h1 * h1 * c[cv] - h2 * h2 * a[cv] + (h2 * h2 - h1 * h1) * b[cv]) / (h1 * h2 * (h1 + h2));
    d.solid_fraction.push_back(b[cp]);
    d.velocity_gradient.push_back(dvdz);
    d.kinetic_pressure.push_back(-b[ck]);
    d.contact_pressure.push_back(-b[cc]);
  }
  if (d.size() < 10)
    throw InputError(
        file + ": only " + std::to_string(d.size()) +
        " slab samples with min_solid_fraction = " + std::to_string(o.min_solid_fraction) +
        " <= phi <= max_solid_fraction = " + std::to_string(o.max_solid_fraction) + " after " +
        std::to_string(o.discard) + " s (need >= 10 interior slabs with finite values)");
  return d;
}

FitResult fit_stress(const StressData& d, const ClosureFamily& family,
                     const std::vector<double>& initial, const StressFitOptions& o) {
  std::string error;
  if (!o.is_valid(&error)) throw InputError("stress fit options: " + error);
  FitResult r = detail::empty_result(FitMethod::stress, family, initial);
  if (d.size() <= static_cast<std::size_t>(family.size()))
    throw InputError("stress fit: " + std::to_string(d.size()) + " samples for " +
                     std::to_string(family.size()) + " parameters");
  // Stage 1: least squares in Pa from the starting values.
  std::vector<double> values = initial;
  {
    ceres::Problem problem;
    build(problem, values, d, family, 1.0, nullptr);
    FitResult stage = r;
    detail::solve_and_estimate(problem, values, o.solver, false, stage);
  }
  std::vector<double> raw(d.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    raw[i] = family.pressure(values.data(), d.solid_fraction[i]) -
             family.viscosity(values.data(), d.solid_fraction[i]) * d.velocity_gradient[i] -
             (d.kinetic_pressure[i] + d.contact_pressure[i]);
  const double m = median(raw);
  std::vector<double> dev(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) dev[i] = std::abs(raw[i] - m);
  double scale = 1.4826 * median(dev);
  if (!(scale > 0.0)) scale = 1e-12;  // exact data: any positive scale; Huber is then quadratic
  // Stage 2: residuals in robust standard deviations, Huber loss.
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::HuberLoss huber(o.huber_threshold);
  ceres::Problem problem(po);
  build(problem, values, d, family, scale, &huber);
  const std::vector<double> scaled =
      detail::solve_and_estimate(problem, values, o.solver, false, r);
  double ss = 0.0;
  for (double x : scaled) {
    ss += x * x * scale * scale;
    if (std::abs(x) > 3.0) ++r.residuals.outliers;
  }
  r.residuals.rms = std::sqrt(ss / scaled.size());
  r.residuals.scale = scale;
  r.residuals.units = "Pa";

  // The kinetic and contact parts apart, by solid-fraction bin (PHYSICS.md §8).
  const auto [lo, hi] = std::minmax_element(d.solid_fraction.begin(), d.solid_fraction.end());
  r.data_solid_fraction_lo = *lo;
  r.data_solid_fraction_hi = *hi;
  const int bins = 10;
  std::vector<double> kin(bins, 0.0), con(bins, 0.0), phi(bins, 0.0);
  std::vector<int> count(bins, 0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const int b = std::min(
        bins - 1, static_cast<int>(bins * (d.solid_fraction[i] - *lo) / (*hi - *lo + 1e-300)));
    kin[b] += d.kinetic_pressure[i], con[b] += d.contact_pressure[i], phi[b] += d.solid_fraction[i],
        ++count[b];
  }
  std::ostringstream t;
  t << std::setprecision(8)
    << "# -sigma_zz by solid-fraction bin: mean kinetic (-sum m v'v'/V) and contact (virial) parts "
       "[Pa], PHYSICS.md §8\n"
       "[stress_parts]\n";
  std::ostringstream sp, sk, sc, sn;
  for (int b = 0; b < bins; ++b) {
    if (count[b] == 0) continue;
    const char* sep = sn.str().empty() ? "" : ", ";
    sp << sep << phi[b] / count[b];
    sk << sep << kin[b] / count[b];
    sc << sep << con[b] / count[b];
    sn << sep << count[b];
  }
  t << "solid_fraction = [" << sp.str() << "]\nkinetic = [" << sk.str() << "]\ncontact = ["
    << sc.str() << "]\nsamples = [" << sn.str() << "]\n";
  r.report_toml = t.str();
  return r;
}

FitResult fit_stress(const std::vector<RunDirectory>& runs, const ClosureFamily& family,
                     const std::vector<double>& initial, const StressFitOptions& o) {
  require_same_suspension(runs);
  StressData all;
  // Slab samples at or above the closures' packing (a diverging P_p is negative there; a
  // 2 mm slab of a fluidized bed touches the settled packing only in a passing dense band)
  // are left out, and counted in a warning.
  const double limit = family.packing_fraction();
  std::size_t dropped = 0;
  for (const RunDirectory& run : runs) {
    const StressData d = read_stress_data(run, o);
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!(d.solid_fraction[i] < limit)) {
        ++dropped;
        continue;
      }
      all.solid_fraction.push_back(d.solid_fraction[i]);
      all.velocity_gradient.push_back(d.velocity_gradient[i]);
      all.kinetic_pressure.push_back(d.kinetic_pressure[i]);
      all.contact_pressure.push_back(d.contact_pressure[i]);
    }
  }
  FitResult r = fit_stress(all, family, initial, o);
  if (dropped > 0)
    r.warnings.push_back(std::to_string(dropped) + " slab sample(s) at or above the packing " +
                         "fraction " + std::to_string(limit) + " left out of the stress fit");
  if (o.max_solid_fraction < 1.0)
    r.warnings.push_back(
        "slab samples with phi > max_solid_fraction = " + std::to_string(o.max_solid_fraction) +
        " left out (--max-solid-fraction): the fit describes the bed below it only");
  for (const RunDirectory& run : runs)
    r.runs.push_back(run.path.string()), r.scene_hashes.push_back(run.scene.hash());
  add_physical_sanity(r, runs);
  return r;
}

}  // namespace voidwave::fitting
