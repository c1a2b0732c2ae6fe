#include "voidwave/fitting/family.hpp"

#include <iomanip>
#include <sstream>

#include "voidwave/common/enum_names.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave::fitting {

namespace {
constexpr EnumNames<PressureModel, 4> kPressureNames{
    {{PressureModel::linear, "linear"},
     {PressureModel::contact, "contact"},
     {PressureModel::kinetic, "kinetic"},
     {PressureModel::kinetic_contact, "kinetic-contact"}}};
constexpr EnumNames<ViscosityModel, 2> kViscosityNames{
    {{ViscosityModel::constant, "constant"}, {ViscosityModel::divergent, "divergent"}}};
}  // namespace

ClosureFamily::ClosureFamily(const std::string& p, const std::string& v, double packing)
    : packing_(packing) {
  if (const auto m = value_of(kPressureNames, p))
    pressure_ = *m;
  else
    throw InputError("closures.particle_pressure.model = \"" + p +
                     "\" is not a fit family: choose one of \"linear\", \"contact\", \"kinetic\", "
                     "\"kinetic-contact\"");
  if (const auto m = value_of(kViscosityNames, v))
    viscosity_ = *m;
  else
    throw InputError("closures.particle_viscosity.model = \"" + v +
                     "\" is not a fit family: choose one of \"constant\", \"divergent\"");
  if (!(packing > 0.0 && packing < 1.0)) {
    std::ostringstream m;
    m << "closures.packing_fraction = " << packing << " is out of range: allowed (0, 1)";
    throw InputError(m.str());
  }
}

ClosureFamily ClosureFamily::from_scene(const Scene& scene) {
  return ClosureFamily(scene.string("closures.particle_pressure.model"),
                       scene.string("closures.particle_viscosity.model"),
                       scene.number("closures.packing_fraction"));
}

std::string ClosureFamily::pressure_name() const {
  return std::string(name_of(kPressureNames, pressure_));
}

std::string ClosureFamily::viscosity_name() const {
  return std::string(name_of(kViscosityNames, viscosity_));
}

int ClosureFamily::pressure_parameters() const {
  switch (pressure_) {
    case PressureModel::linear:
    case PressureModel::contact:
      return 1;
    case PressureModel::kinetic:
      return 2;
    case PressureModel::kinetic_contact:
      return 3;
  }
  return 0;
}

int ClosureFamily::size() const {
  return pressure_parameters() + (viscosity_ == ViscosityModel::constant ? 1 : 2);
}

std::vector<std::string> ClosureFamily::parameter_keys() const {
  std::vector<std::string> k;
  switch (pressure_) {
    case PressureModel::linear:
      k = {"closures.particle_pressure.slope"};
      break;
    case PressureModel::contact:
      k = {"closures.particle_pressure.contact_scale"};
      break;
    case PressureModel::kinetic:
      k = {"closures.particle_pressure.scale", "closures.particle_pressure.exponent"};
      break;
    case PressureModel::kinetic_contact:
      k = {"closures.particle_pressure.scale", "closures.particle_pressure.exponent",
           "closures.particle_pressure.contact_scale"};
      break;
  }
  k.push_back("closures.particle_viscosity.value");
  if (viscosity_ == ViscosityModel::divergent) k.push_back("closures.particle_viscosity.exponent");
  return k;
}

std::vector<double> ClosureFamily::values_from_scene(const Scene& scene) const {
  if (scene.string("closures.particle_pressure.model") != pressure_name() ||
      scene.string("closures.particle_viscosity.model") != viscosity_name())
    throw InputError(scene.source() + ": closures.particle_pressure.model = \"" +
                     scene.string("closures.particle_pressure.model") +
                     "\", closures.particle_viscosity.model = \"" +
                     scene.string("closures.particle_viscosity.model") +
                     "\" differ from the fit family (\"" + pressure_name() + "\", \"" +
                     viscosity_name() + "\")");
  std::vector<double> v;
  for (const std::string& key : parameter_keys()) {
    if (scene.has(key))
      v.push_back(scene.number(key));
    else
      v.push_back(key.ends_with("exponent") ? 2.0 : 1.0);  // stated starting values
  }
  return v;
}

double ClosureFamily::pressure_slope(const double* p, double phi) const {
  return apply(twofluid::Closures{}, p).pressure_slope(phi);
}

twofluid::Closures ClosureFamily::apply(twofluid::Closures c, const double* p) const {
  c.packing_fraction = packing_;
  switch (pressure_) {
    case PressureModel::linear:
      c.particle_pressure = twofluid::LinearPressure{p[0]};
      break;
    case PressureModel::contact:
      c.particle_pressure = twofluid::ContactPressure{p[0], packing_};
      break;
    case PressureModel::kinetic:
      c.particle_pressure = twofluid::KineticPressure{p[0], p[1], packing_};
      break;
    case PressureModel::kinetic_contact:
      c.particle_pressure =
          twofluid::KineticContactPressure{{p[0], p[1], packing_}, {p[2], packing_}};
      break;
  }
  const double* q = p + pressure_parameters();
  if (viscosity_ == ViscosityModel::constant)
    c.particle_viscosity = twofluid::ConstantViscosity{q[0]};
  else
    c.particle_viscosity = twofluid::DivergentViscosity{q[0], q[1], packing_};
  return c;
}

std::vector<std::string> ClosureFamily::scene_overrides(const std::vector<double>& p,
                                                        const std::vector<bool>& keep) const {
  std::vector<std::string> o{"closures.particle_pressure.model=\"" + pressure_name() + "\"",
                             "closures.particle_viscosity.model=\"" + viscosity_name() + "\""};
  std::ostringstream pf;
  pf << "closures.packing_fraction=" << std::setprecision(17) << packing_;
  o.push_back(pf.str());
  const std::vector<std::string> keys = parameter_keys();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!keep[i]) continue;
    std::ostringstream s;
    s << keys[i] << '=' << std::setprecision(17) << p[i];
    o.push_back(s.str());
  }
  return o;
}

}  // namespace voidwave::fitting
