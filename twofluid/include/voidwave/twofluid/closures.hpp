#pragma once
// The continuum closures of the 1D two-fluid model (PHYSICS.md §5): drag f(phi, w),
// particle pressure P_p(phi), particle viscosity mu_p(phi). The only physics shared by
// twofluid, linear-stability and fitting; everything is templated on the scalar type so
// that ceres::Jet differentiates it (STYLE.md habit 1). SI units.
#include <ceres/jet.h>

#include <cmath>
#include <utility>
#include <variant>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/properties.hpp"

namespace voidwave {
class Scene;
}  // namespace voidwave

namespace voidwave::twofluid {

// Each closure family is a template on the type S of its parameters (double in model runs;
// ceres::Jet when fitting/ differentiates a residual with respect to the parameters) and
// its operator() on the type T of phi; the result has the type of S * T.
template <class S, class T>
using ClosureValue = decltype(std::declval<S>() * std::declval<T>());

// --- particle pressure P_p(phi) [Pa] ---------------------------------------------------

// P_p = P' phi: constant slope, for linear checks only (nothing stops phi passing packing).
template <class S = double>
struct BasicLinearPressure final {
  S slope;  // P' [Pa]
  template <class T>
  ClosureValue<S, T> operator()(const T& phi) const {
    return slope * phi;
  }
  template <class T>
  ClosureValue<S, T> derivative(const T&) const {
    return ClosureValue<S, T>(slope);
  }
};

// P_p = scale phi (1 - phi/phi_max)^exponent: a fluctuation ("kinetic") pressure that
// rises with phi and dies as the beads lock at packing; maximum at
// phi = phi_max/(1 + exponent), falling above it (the non-monotonic case).
template <class S = double>
struct BasicKineticPressure final {
  S scale;     // [Pa]
  S exponent;  // [-]
  S packing;   // phi_max [-]
  template <class T>
  ClosureValue<S, T> operator()(const T& phi) const {
    using std::pow;
    return scale * phi * pow(1.0 - phi / packing, exponent);
  }
  template <class T>
  ClosureValue<S, T> derivative(const T& phi) const {
    using std::pow;
    const ClosureValue<S, T> gap = 1.0 - phi / packing;
    return scale * pow(gap, exponent - 1.0) * (gap - exponent * phi / packing);
  }
};

// P_p = contact_scale phi/(phi_max - phi): a contact pressure that diverges at packing,
// so that nothing passes phi_max in nonlinear runs (PHYSICS.md §5).
template <class S = double>
struct BasicContactPressure final {
  S contact_scale;  // [Pa]
  S packing;        // phi_max [-]
  template <class T>
  ClosureValue<S, T> operator()(const T& phi) const {
    return contact_scale * phi / (packing - phi);
  }
  template <class T>
  ClosureValue<S, T> derivative(const T& phi) const {
    const ClosureValue<S, T> gap = packing - phi;
    return contact_scale * packing / (gap * gap);
  }
};

// Kinetic part plus the contact part: rises, may fall (kinetic part dying), then diverges.
template <class S = double>
struct BasicKineticContactPressure final {
  BasicKineticPressure<S> kinetic;
  BasicContactPressure<S> contact;
  template <class T>
  ClosureValue<S, T> operator()(const T& phi) const {
    return kinetic(phi) + contact(phi);
  }
  template <class T>
  ClosureValue<S, T> derivative(const T& phi) const {
    return kinetic.derivative(phi) + contact.derivative(phi);
  }
};

using LinearPressure = BasicLinearPressure<>;
using KineticPressure = BasicKineticPressure<>;
using ContactPressure = BasicContactPressure<>;
using KineticContactPressure = BasicKineticContactPressure<>;
using ParticlePressure =
    std::variant<LinearPressure, KineticPressure, ContactPressure, KineticContactPressure>;

// --- particle viscosity mu_p(phi) [Pa s] -----------------------------------------------

template <class S = double>
struct BasicConstantViscosity final {
  S value;  // [Pa s]
  template <class T>
  ClosureValue<S, T> operator()(const T&) const {
    return ClosureValue<S, T>(value);
  }
  template <class T>
  ClosureValue<S, T> derivative(const T&) const {
    return ClosureValue<S, T>(0.0);
  }
};

// mu_p = value (1 - phi/phi_max)^-exponent (exponent 2: Quemada 1977).
template <class S = double>
struct BasicDivergentViscosity final {
  S value;     // phi -> 0 limit [Pa s]
  S exponent;  // [-]
  S packing;   // phi_max [-]
  template <class T>
  ClosureValue<S, T> operator()(const T& phi) const {
    using std::pow;
    return value * pow(1.0 - phi / packing, -exponent);
  }
  template <class T>
  ClosureValue<S, T> derivative(const T& phi) const {
    using std::pow;
    return value * exponent / packing * pow(1.0 - phi / packing, -exponent - 1.0);
  }
};

using ConstantViscosity = BasicConstantViscosity<>;
using DivergentViscosity = BasicDivergentViscosity<>;
using ParticleViscosity = std::variant<ConstantViscosity, DivergentViscosity>;

// --- the set used by a model run ---------------------------------------------------------

struct Closures {
  DragLaw drag = DiFeliceDrag{};
  ParticlePressure particle_pressure = LinearPressure{3.0};
  ParticleViscosity particle_viscosity = ConstantViscosity{1.0};
  double added_mass = 0.0;         // C [-]
  bool fluid_inertia = true;       // false: rho_2' = 0 (PHYSICS.md §6)
  double packing_fraction = 0.64;  // phi_max [-]

  template <class T>
  T normalized_drag(const Suspension& s, const T& phi, const T& w) const {
    return std::visit([&](const auto& law) { return law.normalized(s, phi, w); }, drag);
  }
  template <class T>
  T pressure(const T& phi) const {
    return std::visit([&](const auto& p) { return p(phi); }, particle_pressure);
  }
  template <class T>
  T viscosity(const T& phi) const {
    return std::visit([&](const auto& mu) { return mu(phi); }, particle_viscosity);
  }
  template <class T>
  T pressure_slope(const T& phi) const {  // dP_p/dphi [Pa], closed form of each family
    return std::visit([&](const auto& p) { return p.derivative(phi); }, particle_pressure);
  }
  template <class T>
  T viscosity_slope(const T& phi) const {  // dmu_p/dphi [Pa s]
    return std::visit([&](const auto& mu) { return mu.derivative(phi); }, particle_viscosity);
  }
};

// The scene's [closures] for this suspension (suspension_from_scene: common/properties.hpp).
Closures closures_from_scene(const Scene& scene, const Suspension& suspension);

// --- the uniformly fluidized state ---------------------------------------------------------

// phi0(U): the root of f(phi0, U) = 1 (drag balances buoyant weight, PHYSICS.md §3).
// Throws InputError when it does not exist: U at or above the terminal velocity (the bed
// washes out), or phi0 at or above packing (U below minimum fluidization).
double uniform_solid_fraction(const Suspension& s, const Closures& c, double superficial_velocity);

// U_mf: the superficial velocity at which a bed packed at solid fraction `packing` is just
// fluidized, f(packing, U_mf) = 1 (PHYSICS.md §3; the drag increases with the slip). Below
// it the drag cannot carry the packed bed. Throws InputError unless 0 < packing < 1.
double minimum_fluidization_velocity(const Suspension& s, const Closures& c, double packing);

struct DragSlopes {
  double kinematic_wave_speed;  // c_k = -phi0 dU_eq/dphi = phi0 f_phi / f_w [m/s]
  double slip_exponent;         // m = d ln f / d ln w [-]
};
DragSlopes drag_slopes(const Suspension& s, const Closures& c, double phi0,
                       double superficial_velocity);

}  // namespace voidwave::twofluid
