// What every fit reports: physical sanity (PHYSICS.md §6) and the closures.toml file.
#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "solve.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/fitting/fit.hpp"
#include "voidwave/stability/local.hpp"

namespace voidwave::fitting {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string toml_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  const auto end =
      std::to_chars(buf, buf + sizeof buf, x).ptr;  // shortest text that reads back as x
  std::string t(buf, end);
  if (t.find_first_of(".eE") == std::string::npos) t += ".0";  // a TOML float, not an integer
  return t;
}

std::string toml_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

template <class F>
std::string toml_array(std::size_t n, F&& item) {
  std::string o = "[";
  for (std::size_t i = 0; i < n; ++i) o += (i ? ", " : "") + item(i);
  return o + "]";
}

std::string fmt(double x) {
  std::ostringstream s;
  s << std::setprecision(4) << x;
  return s.str();
}

// P' below which the uniform bed is absolutely unstable (Im omega0 > 0), by bisection on P'
// with the local analysis' own absolute mode; NaN when no P' above the hyperbolicity
// threshold is absolutely unstable.
double absolute_boundary(stability::UniformBed bed) {
  auto absolute_growth = [&](double p) {
    bed.pressure_slope = p;
    return stability::LocalDispersion(bed).absolute_mode().frequency.imag();
  };
  const stability::LocalDispersion d(bed);
  double lo = std::max(d.hyperbolicity_threshold() * (1.0 + 1e-9), 1e-9),
         hi = std::max(d.wallis_threshold(), 2.0 * lo);
  if (!(absolute_growth(lo) > 0.0)) return kNaN;
  for (int i = 0; i < 60 && absolute_growth(hi) > 0.0; ++i) hi *= 2.0;
  for (int i = 0; i < 100 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (absolute_growth(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
// The superficial velocity that fluidizes the bed uniformly at solid fraction phi:
// f(phi, U) = 1, f increasing in the slip (bisection on a doubling bracket).
double fluidizing_velocity(const Suspension& s, const twofluid::Closures& c, double phi) {
  double lo = 0.0, hi = 1e-3;
  for (int i = 0; i < 60 && c.normalized_drag(s, phi, hi) < 1.0; ++i) lo = hi, hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (c.normalized_drag(s, phi, mid) < 1.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void scan_hyperbolicity(FitResult& r, const Suspension& s, const twofluid::Closures& c) {
  HyperbolicityScan& h = r.hyperbolicity;
  h.solid_fraction_lo = r.data_solid_fraction_lo;
  h.solid_fraction_hi = std::min(r.data_solid_fraction_hi, 0.999 * c.packing_fraction);
  h.min_margin = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 40; ++k) {
    const double phi = h.solid_fraction_lo + (h.solid_fraction_hi - h.solid_fraction_lo) * k / 40.0;
    try {
      const stability::LocalDispersion d(
          stability::uniform_bed(s, c, fluidizing_velocity(s, c, phi)));
      const double margin = d.bed().pressure_slope - d.hyperbolicity_threshold();
      if (margin < h.min_margin)
        h.min_margin = margin, h.at_solid_fraction = d.bed().solid_fraction;
      h.checked = true;
    } catch (const InputError&) {  // no uniform state at this phi: nothing to check
    }
  }
  if (h.checked && !h.hyperbolic())
    r.warnings.push_back(
        "the fitted model is not hyperbolic inside the data's range of solid fraction: at phi = " +
        fmt(h.at_solid_fraction) + " P' is " + fmt(-h.min_margin) +
        " Pa below the hyperbolicity threshold (PHYSICS.md §6)");
}

}  // namespace

std::string detail::toml_float(double x) { return toml_number(x); }

std::string detail::toml_numbers(const std::vector<double>& v) {
  return toml_array(v.size(), [&](std::size_t i) { return toml_number(v[i]); });
}

void add_physical_sanity(FitResult& r, const std::vector<RunDirectory>& runs) {
  std::map<double, const RunDirectory*> by_velocity;
  for (const RunDirectory& run : runs)
    if (run.scene.has_section("fluid"))
      by_velocity.emplace(run.scene.number("fluid.superficial_velocity"), &run);
  if (by_velocity.empty()) {
    r.warnings.push_back(
        "no run has a [fluid] section: no uniform fluidized state, physical sanity not checked");
    return;
  }
  const int np = r.family.pressure_parameters();
  if (r.data_solid_fraction_hi > r.data_solid_fraction_lo) {
    const Scene& scene = by_velocity.begin()->second->scene;
    const Suspension s = suspension_from_scene(scene);
    scan_hyperbolicity(r, s,
                       r.family.apply(twofluid::closures_from_scene(scene, s), r.values.data()));
  }
  for (const auto& [U, run] : by_velocity) {
    const Suspension s = suspension_from_scene(run->scene);
    const twofluid::Closures c =
        r.family.apply(twofluid::closures_from_scene(run->scene, s), r.values.data());
    PhysicalSanity p{};
    p.superficial_velocity = U;
    stability::UniformBed bed{};
    try {
      bed = stability::uniform_bed(s, c, U);
    } catch (const InputError& e) {
      r.warnings.push_back(std::string("physical sanity not checked: ") + e.what());
      continue;
    }
    const stability::LocalDispersion d(bed);
    p.solid_fraction = bed.solid_fraction;
    p.pressure_slope = bed.pressure_slope;
    // Delta method: var P' = g^T C g over the pressure parameters (central differences of
    // the family's closed-form slope, relative step 1e-6: truncation ~1e-12).
    double var = 0.0;
    bool known = true;
    std::vector<double> g(np);
    for (int i = 0; i < np; ++i) {
      known = known && r.determined[i];
      std::vector<double> a = r.values, b = r.values;
      const double h = 1e-6 * std::abs(r.values[i]) + 1e-300;
      a[i] += h, b[i] -= h;
      g[i] = (r.family.pressure_slope(a.data(), p.solid_fraction) -
              r.family.pressure_slope(b.data(), p.solid_fraction)) /
             (2.0 * h);
    }
    for (int i = 0; i < np && known; ++i)
      for (int j = 0; j < np; ++j) var += g[i] * r.covariance(i, j) * g[j];
    p.pressure_slope_error = known ? std::sqrt(var) : kNaN;
    p.wallis_threshold = d.wallis_threshold();
    p.hyperbolicity_threshold = d.hyperbolicity_threshold();
    p.hyperbolic = d.hyperbolic();
    p.absolute_boundary = p.hyperbolic ? absolute_boundary(bed) : kNaN;
    p.classification = std::string(to_string(d.classify()));
    const std::string at = "at U = " + fmt(U) + " m/s (phi0 = " + fmt(p.solid_fraction) +
                           "): P' = " + fmt(p.pressure_slope) + " Pa";
    if (!p.hyperbolic) {
      p.verdict = "ill-posed: P' is below the hyperbolicity threshold " +
                  fmt(p.hyperbolicity_threshold) + " Pa";
      r.warnings.push_back("the fitted model is not hyperbolic " + at + " < " +
                           fmt(p.hyperbolicity_threshold) +
                           " Pa (PHYSICS.md §6): it cannot describe a real bed");
    } else if (p.pressure_slope < p.absolute_boundary) {
      p.verdict = "absolutely unstable: P' is below the absolute/convective boundary " +
                  fmt(p.absolute_boundary) + " Pa; a convective bed needs P' in (" +
                  fmt(p.absolute_boundary) + ", " + fmt(p.wallis_threshold) + ") Pa";
      r.warnings.push_back("the fitted model is absolutely unstable " + at + " < " +
                           fmt(p.absolute_boundary) +
                           " Pa: observed beds are convective (PHYSICS.md §6), check the fit");
    } else if (p.pressure_slope < p.wallis_threshold) {
      p.verdict = "convective: P' lies between the absolute boundary " +
                  (std::isnan(p.absolute_boundary) ? std::string("(none)")
                                                   : fmt(p.absolute_boundary) + " Pa") +
                  " and the Wallis threshold " + fmt(p.wallis_threshold) + " Pa";
    } else {
      p.verdict = "stable: P' is above the Wallis threshold " + fmt(p.wallis_threshold) +
                  " Pa (long waves decay)";
    }
    r.sanity.push_back(p);
  }
}

namespace {

// closures.toml's sections (closures_toml), each written onto o.
// The header and [closures]: the determined parameters of each family.
void closures_section(std::ostream& o, const FitResult& r) {
  const std::size_t n = r.values.size();
  const int np = r.family.pressure_parameters();
  o << "# voidwave fit --method " << to_string(r.method)
    << ": fitted closures P_p(phi), mu_p(phi) (PHYSICS.md §5)\n"
    << "# [closures] holds only the parameters these data determine (see [fit].warnings); read it "
       "with\n"
    << "# `voidwave twofluid|stability --closures FILE`: it replaces the scene's closures keys.\n\n"
    << "[closures]\npacking_fraction = " << toml_number(r.family.packing_fraction()) << "\n";
  auto family_table = [&](const char* name, const std::string& model, std::size_t from,
                          std::size_t to) {
    bool any = false;
    for (std::size_t i = from; i < to; ++i) any = any || r.determined[i];
    if (!any) {
      o << "# closures." << name << ": nothing determined; the scene's model and values apply\n";
      return;
    }
    o << "\n[closures." << name << "]\nmodel = " << toml_string(model) << "\n";
    for (std::size_t i = from; i < to; ++i) {
      const std::string key = r.keys[i].substr(r.keys[i].rfind('.') + 1);
      if (r.determined[i])
        o << key << " = " << toml_number(r.values[i]) << "  # +- " << fmt(r.standard_errors[i])
          << "\n";
      else
        o << "# " << key << ": not determined (fit value " << fmt(r.values[i])
          << "); the scene's value applies\n";
    }
  };
  family_table("particle_pressure", r.family.pressure_name(), 0, np);
  family_table("particle_viscosity", r.family.viscosity_name(), np, n);
}

// [fit] and [fit.residuals]: the fit's values, errors, covariance and residual statistics.
void fit_section(std::ostream& o, const FitResult& r) {
  const std::size_t n = r.values.size();
  auto row = [&](const Eigen::MatrixXd& m, std::size_t i) {
    return toml_array(n, [&](std::size_t j) { return toml_number(m(i, j)); });
  };
  o << "\n[fit]\nmethod = " << toml_string(to_string(r.method))
    << "\nconverged = " << (r.converged ? "true" : "false")
    << "\npressure_model = " << toml_string(r.family.pressure_name())
    << "\nviscosity_model = " << toml_string(r.family.viscosity_name())
    << "\nparameters = " << toml_array(n, [&](std::size_t i) { return toml_string(r.keys[i]); })
    << "\ninitial = " << toml_array(n, [&](std::size_t i) { return toml_number(r.initial[i]); })
    << "\nvalues = " << toml_array(n, [&](std::size_t i) { return toml_number(r.values[i]); })
    << "\nstandard_errors = "
    << toml_array(n, [&](std::size_t i) { return toml_number(r.standard_errors[i]); })
    << "\ndetermined = "
    << toml_array(n, [&](std::size_t i) { return std::string(r.determined[i] ? "true" : "false"); })
    << "\ncovariance = " << toml_array(n, [&](std::size_t i) { return row(r.covariance, i); })
    << "\ncorrelation = " << toml_array(n, [&](std::size_t i) { return row(r.correlation, i); })
    << "\nwarnings = "
    << toml_array(r.warnings.size(), [&](std::size_t i) { return toml_string(r.warnings[i]); })
    << "\n\n[fit.residuals]\ncount = " << r.residuals.count
    << "\nunits = " << toml_string(r.residuals.units) << "\nrms = " << toml_number(r.residuals.rms)
    << "\nscale = " << toml_number(r.residuals.scale)
    << "\nreduced_chi_square = " << toml_number(r.residuals.reduced_chi_square)
    << "\noutliers = " << r.residuals.outliers
    << "\ninitial_cost = " << toml_number(r.residuals.initial_cost)
    << "\nfinal_cost = " << toml_number(r.residuals.final_cost)
    << "\niterations = " << r.residuals.iterations
    << "\ntermination = " << toml_string(r.residuals.termination) << "\n";
}

// [fit.curves]: P_p(phi), mu_p(phi) with their standard errors.
void curves_section(std::ostream& o, const FitResult& r) {
  const std::size_t n = r.values.size();
  // P_p(phi), mu_p(phi) with standard errors by the delta method (var = g^T C g, g by
  // central differences of relative step 1e-6) for plots with uncertainty bands.
  std::vector<double> grid, pp, pe, mu, me;
  for (int k = 0; k <= 40; ++k) {
    const double phi = 0.05 + (0.95 * r.family.packing_fraction() - 0.05) * k / 40.0;
    auto band = [&](auto&& f, std::vector<double>& value, std::vector<double>& error) {
      value.push_back(f(r.values.data()));
      std::vector<double> g(n);
      bool known = true;
      for (std::size_t i = 0; i < n; ++i) {
        std::vector<double> a = r.values, b = r.values;
        const double h = 1e-6 * std::abs(r.values[i]) + 1e-300;
        a[i] += h, b[i] -= h;
        g[i] = (f(a.data()) - f(b.data())) / (2.0 * h);
        known = known && (r.determined[i] || g[i] == 0.0);
      }
      double var = 0.0;
      for (std::size_t i = 0; i < n && known; ++i)
        for (std::size_t j = 0; j < n; ++j)
          if (g[i] != 0.0 && g[j] != 0.0) var += g[i] * r.covariance(i, j) * g[j];
      error.push_back(known ? std::sqrt(var) : kNaN);
    };
    grid.push_back(phi);
    band([&](const double* q) { return r.family.pressure(q, phi); }, pp, pe);
    band([&](const double* q) { return r.family.viscosity(q, phi); }, mu, me);
  }
  const auto list = detail::toml_numbers;
  o << "\n# fitted P_p(phi) [Pa] and mu_p(phi) [Pa s] with standard errors (delta method; nan: not "
       "determined)\n"
    << "[fit.curves]\nsolid_fraction = " << list(grid) << "\nparticle_pressure = " << list(pp)
    << "\nparticle_pressure_error = " << list(pe) << "\nparticle_viscosity = " << list(mu)
    << "\nparticle_viscosity_error = " << list(me) << "\n";
}

// [fit.hyperbolicity] and [[sanity]]: the fitted model's checks.
void checks_section(std::ostream& o, const FitResult& r) {
  if (r.hyperbolicity.checked) {
    const HyperbolicityScan& h = r.hyperbolicity;
    o << "\n# hyperbolicity over the data's solid fractions: min of P'(phi) - rho1 rho2' "
         "u0^2/rho_T [Pa]\n"
      << "[fit.hyperbolicity]\nsolid_fraction_range = [" << toml_number(h.solid_fraction_lo) << ", "
      << toml_number(h.solid_fraction_hi) << "]\nmin_margin = " << toml_number(h.min_margin)
      << "\nat_solid_fraction = " << toml_number(h.at_solid_fraction)
      << "\nhyperbolic = " << (h.hyperbolic() ? "true" : "false") << "\n";
  }
  if (!r.sanity.empty())
    o << "\n# [[sanity]]: the fitted model at each run's U; not defined (nan): "
         "pressure_slope_error "
         "when a P_p parameter is not determined, absolute_boundary when the model is not "
         "hyperbolic or no P' makes it absolutely unstable\n";
  for (const PhysicalSanity& p : r.sanity)
    o << "\n[[sanity]]\nsuperficial_velocity = " << toml_number(p.superficial_velocity)
      << "\nsolid_fraction = " << toml_number(p.solid_fraction)
      << "\npressure_slope = " << toml_number(p.pressure_slope)
      << "\npressure_slope_error = " << toml_number(p.pressure_slope_error)
      << "\nabsolute_boundary = " << toml_number(p.absolute_boundary)
      << "\nwallis_threshold = " << toml_number(p.wallis_threshold)
      << "\nhyperbolicity_threshold = " << toml_number(p.hyperbolicity_threshold)
      << "\nhyperbolic = " << (p.hyperbolic ? "true" : "false")
      << "\nclassification = " << toml_string(p.classification)
      << "\nverdict = " << toml_string(p.verdict) << "\n";
}

// [provenance]: the runs and scenes the fit read.
void provenance_section(std::ostream& o, const FitResult& r) {
  o << "\n[provenance]\nruns = "
    << toml_array(r.runs.size(), [&](std::size_t i) { return toml_string(r.runs[i]); })
    << "\nscene_hashes = "
    << toml_array(r.scene_hashes.size(),
                  [&](std::size_t i) { return toml_string(r.scene_hashes[i]); })
    << "\n";
  if (!r.packing_source.empty())
    o << "packing_fraction = " << toml_string(r.packing_source) << "\n";
  if (!r.report_toml.empty()) o << "\n" << r.report_toml;
}

}  // namespace

std::string closures_toml(const FitResult& r) {
  std::ostringstream o;
  closures_section(o, r);
  fit_section(o, r);
  curves_section(o, r);
  checks_section(o, r);
  provenance_section(o, r);
  return o.str();
}

void write_closures_file(const std::filesystem::path& path, const FitResult& r) {
  write_file_atomically(path, closures_toml(r));
}

namespace {
toml::table parse_closures_file(const std::filesystem::path& path) {
  try {
    return toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(path.string() + ":" + std::to_string(e.source().begin.line) +
                     ": malformed TOML: " + std::string(e.description()));
  }
}

std::vector<double> doubles(const toml::node_view<const toml::node>& n) {
  std::vector<double> v;
  if (const toml::array* a = n.as_array())
    for (const toml::node& e : *a) v.push_back(e.value<double>().value_or(kNaN));
  return v;
}
}  // namespace

ClosuresFileSummary read_closures_file(const std::filesystem::path& path) {
  const toml::table t = parse_closures_file(path);
  ClosuresFileSummary f;
  f.file = path;
  f.pressure_model = t["fit"]["pressure_model"].value_or(std::string());
  f.viscosity_model = t["fit"]["viscosity_model"].value_or(std::string());
  f.reduced_chi_square = t["fit"]["residuals"]["reduced_chi_square"].value_or(kNaN);
  f.converged = t["fit"]["converged"].value_or(true);
  if (const toml::array* w = t["fit"]["warnings"].as_array())
    for (const toml::node& e : *w) f.warnings.push_back(e.value_or(std::string()));
  if (const toml::array* s = t["sanity"].as_array(); s && !s->empty()) {
    const toml::table& s0 = *s->front().as_table();
    f.pressure_slope = s0["pressure_slope"].value_or(kNaN);
    f.pressure_slope_error = s0["pressure_slope_error"].value_or(kNaN);
    f.classification = s0["classification"].value_or(std::string());
    f.verdict = s0["verdict"].value_or(std::string());
    f.absolute_boundary = s0["absolute_boundary"].value_or(kNaN);
    f.wallis_threshold = s0["wallis_threshold"].value_or(kNaN);
  }
  const auto c = t["fit"]["curves"];
  f.solid_fraction = doubles(c["solid_fraction"]);
  f.particle_pressure = doubles(c["particle_pressure"]);
  f.particle_pressure_error = doubles(c["particle_pressure_error"]);
  f.particle_viscosity = doubles(c["particle_viscosity"]);
  f.particle_viscosity_error = doubles(c["particle_viscosity_error"]);
  if (const std::size_t n = f.particle_viscosity.size();
      n > 0 && f.particle_viscosity_error.size() == n)
    f.viscosity = f.particle_viscosity[n / 2],
    f.viscosity_error = f.particle_viscosity_error[n / 2];
  return f;
}

std::vector<std::string> closures_file_overrides(const std::filesystem::path& path) {
  const toml::table t = parse_closures_file(path);
  const toml::table* c = t["closures"].as_table();
  if (!c)
    throw InputError(path.string() +
                     ": no [closures] table (is this a closures.toml from voidwave fit?)");
  std::vector<std::string> out;
  // Selectors first so that a model change drops the old model's keys before the new ones.
  std::vector<std::string> rest;
  std::function<void(const toml::table&, const std::string&)> flatten =
      [&](const toml::table& table, const std::string& prefix) {
        for (auto&& [k, v] : table) {
          const std::string key = prefix + "." + std::string(k.str());
          if (const toml::table* sub = v.as_table()) {
            flatten(*sub, key);
            continue;
          }
          if (!find_key(key))
            throw InputError(path.string() + ":" + std::to_string(v.source().begin.line) +
                             ": unknown closures key '" + key + "'");
          std::string value;
          if (v.is_string())
            value = toml_string(*v.value<std::string>());
          else if (v.is_boolean())
            value = *v.value<bool>() ? "true" : "false";
          else if (v.is_number())
            value = toml_number(*v.value<double>());
          else
            throw InputError(path.string() + ": closures key '" + key +
                             "' must be a number, string or boolean");
          (key.ends_with(".model") || key == "closures.drag" ? out : rest)
              .push_back(key + "=" + value);
        }
      };
  flatten(*c, "closures");
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

}  // namespace voidwave::fitting
