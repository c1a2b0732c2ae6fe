// Ensemble statistics of the DEM members, the harmonic-versus-height tables the figures
// draw, and the rule by which a model agrees with CFD-DEM.
#include <algorithm>
#include <complex>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "study_state.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/spectra.hpp"

namespace voidwave::pipeline {

std::string tag(double x) { return fmt(x, 6); }
double number_of(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

std::string number_list(const std::vector<double>& x, const std::string& sep) {
  std::vector<std::string> s;
  for (double v : x) s.push_back(fmt(v));
  return join(s, sep);
}

Wave wave_of(const json& analysis) {
  Wave w;
  if (!analysis.contains("spatial_wave")) return w;
  const json& s = analysis["spatial_wave"];
  w.growth = number_of(s, "spatial_growth_rate"),
  w.growth_error = number_of(s, "spatial_growth_rate_error");
  w.speed = number_of(s, "phase_speed"), w.speed_error = number_of(s, "phase_speed_error");
  return w;
}

json wave_json(const Wave& w) {
  return {{"spatial_growth_rate", number_or_null(w.growth)},
          {"spatial_growth_rate_error", number_or_null(w.growth_error)},
          {"phase_speed", number_or_null(w.speed)},
          {"phase_speed_error", number_or_null(w.speed_error)}};
}

void combine(const std::vector<double>& x, const std::vector<double>& e, double& mean,
             double& error) {
  double sw = 0.0, swx = 0.0;
  std::vector<double> ok;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(e[i]) && e[i] > 0.0)
      sw += 1.0 / (e[i] * e[i]), swx += x[i] / (e[i] * e[i]), ok.push_back(x[i]);
  if (ok.empty()) {
    mean = error = std::nan("");
    return;
  }
  mean = swx / sw, error = std::sqrt(1.0 / sw);
  if (ok.size() > 1) {
    double m = 0.0, v = 0.0;
    for (double y : ok) m += y;
    m /= ok.size();
    for (double y : ok) v += (y - m) * (y - m);
    error = std::max(error, std::sqrt(v / (ok.size() - 1) / ok.size()));
  }
}

Profile read_profile(const fs::path& csv, const std::string& amplitude_column,
                     const std::string& phase_column, const std::string& error_column) {
  const CsvTable t = read_csv(csv);
  const int ch = t.column("height", csv.string()), ca = t.column(amplitude_column, csv.string()),
            cp = t.column(phase_column, csv.string());
  const int ce = error_column.empty() ? -1 : t.column(error_column, csv.string());
  Profile p;
  for (const auto& r : t.rows) {
    p.height.push_back(r[ch]), p.amplitude.push_back(r[ca]), p.phase.push_back(r[cp]);
    p.error.push_back(ce < 0 ? 0.0 : r[ce]);
  }
  return p;
}

namespace {
// Each phase within pi of the one below it (common/spectra.hpp), from its own value.
void unwrap(std::vector<double>& phase) {
  for (std::size_t i = 1; i < phase.size(); ++i) {
    double turns = 0.0;
    phase[i] = unwrap_angle(phase[i], phase[i - 1], turns);
  }
}
}  // namespace

Profile mean_profile(const std::vector<Profile>& members) {
  Profile m = members.front();
  for (std::size_t i = 0; i < m.height.size(); ++i) {
    std::complex<double> x = 0.0;
    double e2 = 0.0;
    for (const Profile& p : members)
      x += std::polar(p.amplitude[i], p.phase[i]), e2 += p.error[i] * p.error[i];
    x /= static_cast<double>(members.size());
    m.amplitude[i] = std::abs(x), m.phase[i] = std::arg(x);
    m.error[i] = std::sqrt(e2) / members.size();
  }
  return m;
}

std::string profile_csv(const Profile& p, const std::string& what) {
  Profile q = p;
  unwrap(q.phase);
  std::ostringstream s;
  s << "# voidwave pipeline: forcing harmonic of the solid fraction versus height, " << what
    << "; phi = mean + Re[X exp(-i 2 pi f t)], phase unwrapped upwards\n"
    << "height,amplitude,phase,amplitude_error\n"
    << std::setprecision(9);
  for (std::size_t i = 0; i < q.height.size(); ++i)
    s << q.height[i] << ',' << q.amplitude[i] << ',' << q.phase[i] << ',' << q.error[i] << '\n';
  return s.str();
}

json fit_json(const FitSummary& f) {
  if (!f.ok) return {{"method", f.method}, {"converged", false}, {"failure", f.failure}};
  return {{"method", f.method},
          {"converged", true},
          {"closures", f.closures.file.string()},
          {"pressure_model", f.closures.pressure_model},
          {"viscosity_model", f.closures.viscosity_model},
          {"pressure_slope", number_or_null(f.closures.pressure_slope)},
          {"pressure_slope_error", number_or_null(f.closures.pressure_slope_error)},
          {"particle_viscosity", number_or_null(f.closures.viscosity)},
          {"particle_viscosity_error", number_or_null(f.closures.viscosity_error)},
          {"reduced_chi_square", number_or_null(f.closures.reduced_chi_square)},
          {"absolute_boundary", number_or_null(f.closures.absolute_boundary)},
          {"wallis_threshold", number_or_null(f.closures.wallis_threshold)},
          {"classification", f.closures.classification},
          {"warnings", f.closures.warnings}};
}

Verdict compare(const Wave& model, const Wave& dem) {
  Verdict v;
  if (!model.valid() || !dem.valid()) return v;
  v.growth_error = (model.growth - dem.growth) / std::abs(dem.growth);
  v.speed_error = (model.speed - dem.speed) / std::abs(dem.speed);
  const double ge = std::isfinite(dem.growth_error) ? dem.growth_error : 0.0;
  const double se = std::isfinite(dem.speed_error) ? dem.speed_error : 0.0;
  v.growth_ok = std::abs(model.growth - dem.growth) <= 2.0 * ge + 0.2 * std::abs(dem.growth);
  v.speed_ok = std::abs(model.speed - dem.speed) <= 2.0 * se + 0.1 * std::abs(dem.speed);
  return v;
}

std::string yes_no(bool ok, bool defined) {
  return !defined ? "n/a" : ok ? "agree" : "**disagree**";
}

}  // namespace voidwave::pipeline
