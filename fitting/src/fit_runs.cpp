#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "voidwave/common/enum_names.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/fitting/fit.hpp"

namespace voidwave::fitting {

namespace {

// The settled packing a DEM run measured (summary.json settle.solid_fraction), NaN when
// the run has none.
double measured_packing(const RunDirectory& run) {
  std::ifstream in(run.path / "summary.json");
  if (!in) return std::nan("");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& phi = j.at("settle").at("solid_fraction");
    return phi.is_number() ? phi.get<double>() : std::nan("");
  } catch (const std::exception&) {
    return std::nan("");
  }
}

}  // namespace

namespace {
constexpr EnumNames<FitMethod, 3> kFitMethodNames{{{FitMethod::stress, "stress"},
                                                   {FitMethod::response, "response"},
                                                   {FitMethod::waveform, "waveform"}}};
constexpr EnumNames<PackingChoice, 2> kPackingChoiceNames{
    {{PackingChoice::measured, "measured"}, {PackingChoice::scene, "scene"}}};
}  // namespace

std::string to_string(FitMethod m) { return std::string(name_of(kFitMethodNames, m)); }

FitMethod fit_method_from_name(const std::string& name, const std::string& option) {
  if (const auto m = value_of(kFitMethodNames, name)) return *m;
  throw InputError(option + " " + name + ": allowed stress, response, waveform");
}

PackingChoice packing_choice_from_name(const std::string& name) {
  if (const auto p = value_of(kPackingChoiceNames, name)) return *p;
  throw InputError("--packing " + name + ": allowed measured, scene");
}

std::pair<double, std::string> choose_packing_fraction(const std::vector<RunDirectory>& runs,
                                                       PackingChoice mode) {
  const double scene = runs.front().scene.number("closures.packing_fraction");
  std::ostringstream what;
  what.precision(4);
  if (mode == PackingChoice::measured) {
    double sum = 0.0;
    int n = 0;
    for (const RunDirectory& r : runs)
      if (const double phi = measured_packing(r); std::isfinite(phi)) sum += phi, ++n;
    if (n > 0) {
      what << "measured: the settled DEM bed's interior solid fraction, mean of " << n << " of "
           << runs.size() << " run(s) (W-slab definition)";
      return {sum / n, what.str()};
    }
    what << "scene closures.packing_fraction (no run measured a settled packing)";
    return {scene, what.str()};
  }
  what << "scene closures.packing_fraction (--packing scene)";
  return {scene, what.str()};
}

FitResult fit_run_directories(const std::vector<std::filesystem::path>& dirs,
                              const RunFitOptions& o) {
  std::vector<RunDirectory> runs;
  for (const auto& d : dirs) runs.push_back(RunDirectory::read(d));
  require_same_suspension(runs);
  const Scene& first = runs.front().scene;
  const auto [packing, packing_source] = choose_packing_fraction(runs, o.packing);
  const ClosureFamily family(
      o.pressure_model.empty() ? first.string("closures.particle_pressure.model")
                               : o.pressure_model,
      o.viscosity_model.empty() ? first.string("closures.particle_viscosity.model")
                                : o.viscosity_model,
      packing);
  std::vector<double> initial;
  const std::vector<std::string> keys = family.parameter_keys();
  const bool same = first.string("closures.particle_pressure.model") == family.pressure_name() &&
                    first.string("closures.particle_viscosity.model") == family.viscosity_name();
  if (same)
    initial = family.values_from_scene(first);
  else
    for (const std::string& k : keys)
      initial.push_back(k.ends_with("exponent") ? 2.0 : 1.0);  // stated starting values
  for (const std::string& s : o.start) {
    const std::size_t eq = s.find('=');
    const std::string key = s.substr(0, eq);
    std::size_t i = 0;
    while (i < keys.size() && keys[i] != key) ++i;
    if (eq == std::string::npos || i == keys.size()) {
      std::string allowed;
      for (const auto& k : keys) allowed += (allowed.empty() ? "" : ", ") + k;
      throw InputError("--start " + s + ": expected KEY=VALUE with KEY one of " + allowed);
    }
    try {
      initial[i] = std::stod(s.substr(eq + 1));
    } catch (const std::exception&) {
      throw InputError("--start " + s + ": the value is not a number");
    }
  }
  FitResult r = [&] {
    if (o.method == FitMethod::stress) return fit_stress(runs, family, initial, o.stress);
    if (o.method == FitMethod::response) {
      std::vector<ResponseData> data;
      for (const RunDirectory& run : runs) data.push_back(read_response_data(run, o.response));
      return fit_response(data, family, initial, o.response);
    }
    std::vector<WaveformData> data;
    for (const RunDirectory& run : runs) data.push_back(read_waveform_data(run, o.waveform));
    return fit_waveform(data, family, initial, o.waveform);
  }();
  r.packing_source = packing_source;
  if (r.runs.empty()) {
    for (const RunDirectory& run : runs)
      r.runs.push_back(run.path.string()), r.scene_hashes.push_back(run.scene.hash());
    add_physical_sanity(r, runs);
  }
  return r;
}

}  // namespace voidwave::fitting
