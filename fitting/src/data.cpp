// Run directories and option checks shared by the three fits.
#include <cmath>
#include <iomanip>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/properties.hpp"
#include "voidwave/fitting/fit.hpp"

namespace voidwave::fitting {
namespace {
std::string number(double x) {
  std::ostringstream s;
  s << std::setprecision(12) << x;
  return s.str();
}

bool check(bool ok, std::string* error, const std::string& field, double value,
           const std::string& rule) {
  if (!ok && error) *error = field + " = " + number(value) + ": " + rule;
  return ok;
}
}  // namespace

RunDirectory RunDirectory::read(const std::filesystem::path& path) {
  if (!std::filesystem::is_directory(path))
    throw InputError(path.string() +
                     ": not a directory (expected a run directory of voidwave twofluid or dem)");
  const std::filesystem::path scene = path / "scene.toml";
  if (!std::filesystem::exists(scene))
    throw InputError(scene.string() +
                     ": missing (a run directory holds the resolved scene.toml beside fields.csv)");
  return RunDirectory{path, Scene::from_file(scene)};
}

void require_same_suspension(const std::vector<RunDirectory>& runs) {
  if (runs.empty()) throw InputError("fit: no run directories given");
  for (const auto& field : kSuspensionFields) {
    const char* key = field.key;
    for (const RunDirectory& r : runs) {
      if (r.scene.has(key) != runs.front().scene.has(key))
        throw InputError(
            (r.path / "scene.toml").string() + ": " + key +
            (r.scene.has(key) ? " is set" : " is absent") + " but not in " +
            (runs.front().path / "scene.toml").string() +
            ": one fit takes runs of one suspension (dry and fluidized runs cannot be mixed)");
      if (!r.scene.has(key)) continue;
      const double a = runs.front().scene.number(key), b = r.scene.number(key);
      if (std::abs(a - b) > 1e-12 * std::abs(a))
        throw InputError((r.path / "scene.toml").string() + ": " + key + " = " + number(b) +
                         " differs from " + number(a) + " in " +
                         (runs.front().path / "scene.toml").string() +
                         ": one fit takes runs of the same beads and liquid (allowed: " + key +
                         " = " + number(a) + " in every run)");
    }
  }
}

bool SolverOptions::is_valid(std::string* error) const {
  return check(max_iterations >= 1, error, "max_iterations", max_iterations, "must be >= 1") &&
         check(function_tolerance > 0.0, error, "function_tolerance", function_tolerance,
               "must be > 0") &&
         check(parameter_tolerance > 0.0, error, "parameter_tolerance", parameter_tolerance,
               "must be > 0") &&
         check(gradient_tolerance > 0.0, error, "gradient_tolerance", gradient_tolerance,
               "must be > 0") &&
         check(identifiability_limit > 0.0, error, "identifiability_limit", identifiability_limit,
               "must be > 0");
}

bool StressFitOptions::is_valid(std::string* error) const {
  return solver.is_valid(error) &&
         check(discard >= 0.0, error, "discard", discard, "must be >= 0 s") &&
         check(min_solid_fraction >= 0.0 && min_solid_fraction < 1.0, error, "min_solid_fraction",
               min_solid_fraction, "allowed [0, 1)") &&
         check(max_solid_fraction > min_solid_fraction && max_solid_fraction <= 1.0, error,
               "max_solid_fraction", max_solid_fraction, "allowed (min_solid_fraction, 1]") &&
         check(huber_threshold > 0.0, error, "huber_threshold", huber_threshold, "must be > 0");
}

bool ResponseFitOptions::is_valid(std::string* error) const {
  return solver.is_valid(error) &&
         check(discard >= 0.0, error, "discard", discard, "must be >= 0 s") &&
         check(fit_bottom >= 0.0, error, "fit_bottom", fit_bottom, "must be >= 0 m") &&
         check(fit_top_fraction > 0.0 && fit_top_fraction <= 1.0, error, "fit_top_fraction",
               fit_top_fraction, "allowed (0, 1]") &&
         check(relative_step > 0.0 && relative_step < 0.1, error, "relative_step", relative_step,
               "allowed (0, 0.1)");
}

twofluid::IntegratorOptions WaveformFitOptions::model_integrator() const {
  twofluid::IntegratorOptions m = model;
  m.relative_tolerance = model_tolerance > 0.0                      ? model_tolerance
                         : jacobian == ModelJacobian::sensitivities ? 1e-6
                                                                    : 1e-8;
  m.absolute_tolerance = 1e-3 * m.relative_tolerance;
  m.stop_on_interrupt = true;  // a signal ends a model run within one step (FitInterrupted)
  return m;
}

bool WaveformFitOptions::is_valid(std::string* error) const {
  if (jacobian == ModelJacobian::sensitivities && model.method != twofluid::TimeMethod::cvode_bdf) {
    if (error)
      *error = "jacobian = sensitivities needs the cvode-bdf model integrator (model.method = " +
               std::string(to_string(model.method)) + "): use central differences";
    return false;
  }
  return solver.is_valid(error) &&
         check(discard >= 0.0, error, "discard", discard, "must be >= 0 s") &&
         check(phase_bins >= 4, error, "phase_bins", phase_bins, "must be >= 4") &&
         check(relative_step > 0.0 && relative_step < 0.1, error, "relative_step", relative_step,
               "allowed (0, 0.1)") &&
         check(sensitivity_step > 0.0 && sensitivity_step < 1e-3, error, "sensitivity_step",
               sensitivity_step, "allowed (0, 1e-3)") &&
         check(threads >= 0 && threads <= 1024, error, "threads", threads, "allowed [0, 1024]") &&
         check(model_tolerance == 0.0 || (model_tolerance >= 1e-12 && model_tolerance <= 1e-3),
               error, "model_tolerance", model_tolerance, "allowed 0 (default) or [1e-12, 1e-3]");
}

}  // namespace voidwave::fitting
