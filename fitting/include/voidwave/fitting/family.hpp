#pragma once
// The closure families a fit adjusts (PHYSICS.md §5): P_p(phi) and mu_p(phi) of
// twofluid/closures.hpp with their parameters as one vector, so that the same closures
// every model runs are evaluated with ceres::Jet parameters (STYLE.md habit 1: the physics
// is written once, in closures.hpp; this file only maps a vector onto it).
//
// Parameter order (scene keys below [closures]):
//   pressure  linear           particle_pressure.slope                  [Pa]
//             contact          particle_pressure.contact_scale          [Pa]
//             kinetic          particle_pressure.scale, .exponent       [Pa], [-]
//             kinetic-contact  particle_pressure.scale, .exponent, .contact_scale
//   viscosity constant         particle_viscosity.value                 [Pa s]
//             divergent        particle_viscosity.value, .exponent      [Pa s], [-]
// The packing fraction phi_max is not fitted: it is the scene's closures.packing_fraction.
#include <string>
#include <vector>

#include "voidwave/twofluid/closures.hpp"

namespace voidwave {
class Scene;

namespace fitting {

enum class PressureModel { linear, contact, kinetic, kinetic_contact };
enum class ViscosityModel { constant, divergent };

class ClosureFamily {
 public:
  // Names as in the scene ("linear", "kinetic-contact", "constant", ...); InputError otherwise.
  ClosureFamily(const std::string& pressure_model, const std::string& viscosity_model,
                double packing_fraction);
  // The scene's own models and packing fraction.
  static ClosureFamily from_scene(const Scene& scene);

  PressureModel pressure_model() const { return pressure_; }
  ViscosityModel viscosity_model() const { return viscosity_; }
  std::string pressure_name() const;
  std::string viscosity_name() const;
  double packing_fraction() const { return packing_; }

  int pressure_parameters() const;  // leading entries of the vector
  int size() const;                 // all parameters
  // Scene keys of the parameters, e.g. "closures.particle_pressure.contact_scale".
  std::vector<std::string> parameter_keys() const;
  // Values from a scene using this family (keys without a default in the scene: a
  // stated starting value, 1 for scales and 2 for exponents). InputError if the scene's
  // models differ from the family's.
  std::vector<double> values_from_scene(const Scene& scene) const;

  // P_p(phi) [Pa] and mu_p(phi) [Pa s] with parameters p (S = double or ceres::Jet).
  template <class S, class T>
  twofluid::ClosureValue<S, T> pressure(const S* p, const T& phi) const {
    const S pm(packing_);
    switch (pressure_) {
      case PressureModel::linear:
        return twofluid::BasicLinearPressure<S>{p[0]}(phi);
      case PressureModel::contact:
        return twofluid::BasicContactPressure<S>{p[0], pm}(phi);
      case PressureModel::kinetic:
        return twofluid::BasicKineticPressure<S>{p[0], p[1], pm}(phi);
      case PressureModel::kinetic_contact:
        return twofluid::BasicKineticContactPressure<S>{{p[0], p[1], pm}, {p[2], pm}}(phi);
    }
    return twofluid::ClosureValue<S, T>(0.0);
  }
  template <class S, class T>
  twofluid::ClosureValue<S, T> viscosity(const S* p, const T& phi) const {
    const S* q = p + pressure_parameters();
    const S pm(packing_);
    switch (viscosity_) {
      case ViscosityModel::constant:
        return twofluid::BasicConstantViscosity<S>{q[0]}(phi);
      case ViscosityModel::divergent:
        return twofluid::BasicDivergentViscosity<S>{q[0], q[1], pm}(phi);
    }
    return twofluid::ClosureValue<S, T>(0.0);
  }
  // dP_p/dphi [Pa] (closed form of the family, as the 1D model uses it).
  double pressure_slope(const double* p, double phi) const;

  // `base` with P_p, mu_p and phi_max replaced by this family at parameters p.
  twofluid::Closures apply(twofluid::Closures base, const double* p) const;
  // Scene overrides ("closures.particle_pressure.model=\"contact\"", ...) that select this
  // family with parameters p; keys where `keep[i]` is false are left out.
  std::vector<std::string> scene_overrides(const std::vector<double>& p,
                                           const std::vector<bool>& keep) const;

 private:
  PressureModel pressure_;
  ViscosityModel viscosity_;
  double packing_;
};

}  // namespace fitting
}  // namespace voidwave
