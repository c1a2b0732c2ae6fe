#pragma once
// The continuum closures of the 1D two-fluid model (PHYSICS.md §5): drag f(phi, w),
// particle pressure P_p(phi), particle viscosity mu_p(phi). The only physics shared by
// twofluid, linear-stability and fitting; everything is templated on the scalar type so
// that ceres::Jet differentiates it (STYLE.md habit 1). SI units.
#include <cmath>
#include <variant>

#include <ceres/jet.h>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/properties.hpp"

namespace voidwave {
class Scene;

// --- particle pressure P_p(phi) [Pa] ---------------------------------------------------

// P_p = P' phi: constant slope, for linear checks only (nothing stops phi passing packing).
struct LinearPressure final {
  double slope;  // P' [Pa]
  template <class T>
  T operator()(const T& phi) const { return slope * phi; }
  template <class T>
  T derivative(const T&) const { return T(slope); }
};

// P_p = scale phi (1 - phi/phi_max)^exponent: a fluctuation ("kinetic") pressure that
// rises with phi and dies as the beads lock at packing; maximum at
// phi = phi_max/(1 + exponent), falling above it (the non-monotonic case).
struct KineticPressure final {
  double scale;     // [Pa]
  double exponent;  // [-]
  double packing;   // phi_max [-]
  template <class T>
  T operator()(const T& phi) const {
    using std::pow;
    return scale * phi * pow(1.0 - phi / packing, exponent);
  }
  template <class T>
  T derivative(const T& phi) const {
    using std::pow;
    const T gap = 1.0 - phi / packing;
    return scale * pow(gap, exponent - 1.0) * (gap - exponent * phi / packing);
  }
};

// P_p = contact_scale phi/(phi_max - phi): a contact pressure that diverges at packing,
// so that nothing passes phi_max in nonlinear runs (PHYSICS.md §5).
struct ContactPressure final {
  double contact_scale;  // [Pa]
  double packing;        // phi_max [-]
  template <class T>
  T operator()(const T& phi) const { return contact_scale * phi / (packing - phi); }
  template <class T>
  T derivative(const T& phi) const {
    const T gap = packing - phi;
    return contact_scale * packing / (gap * gap);
  }
};

// Kinetic part plus the contact part: rises, may fall (kinetic part dying), then diverges.
struct KineticContactPressure final {
  KineticPressure kinetic;
  ContactPressure contact;
  template <class T>
  T operator()(const T& phi) const { return kinetic(phi) + contact(phi); }
  template <class T>
  T derivative(const T& phi) const { return kinetic.derivative(phi) + contact.derivative(phi); }
};

using ParticlePressure =
    std::variant<LinearPressure, KineticPressure, ContactPressure, KineticContactPressure>;

// --- particle viscosity mu_p(phi) [Pa s] -----------------------------------------------

struct ConstantViscosity final {
  double value;  // [Pa s]
  template <class T>
  T operator()(const T&) const { return T(value); }
  template <class T>
  T derivative(const T&) const { return T(0.0); }
};

// mu_p = value (1 - phi/phi_max)^-exponent (exponent 2: Quemada 1977).
struct DivergentViscosity final {
  double value;     // phi -> 0 limit [Pa s]
  double exponent;  // [-]
  double packing;   // phi_max [-]
  template <class T>
  T operator()(const T& phi) const {
    using std::pow;
    return value * pow(1.0 - phi / packing, -exponent);
  }
  template <class T>
  T derivative(const T& phi) const {
    using std::pow;
    return value * exponent / packing * pow(1.0 - phi / packing, -exponent - 1.0);
  }
};

using ParticleViscosity = std::variant<ConstantViscosity, DivergentViscosity>;

// --- the set used by a model run ---------------------------------------------------------

struct Closures {
  DragLaw drag = DiFeliceDrag{};
  ParticlePressure particle_pressure = LinearPressure{3.0};
  ParticleViscosity particle_viscosity = ConstantViscosity{1.0};
  double added_mass = 0.0;     // C [-]
  bool fluid_inertia = true;   // false: rho_2' = 0 (PHYSICS.md §6)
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

Suspension suspension_from_scene(const Scene& scene);
Closures closures_from_scene(const Scene& scene, const Suspension& suspension);

// --- the uniformly fluidized state ---------------------------------------------------------

// phi0(U): the root of f(phi0, U) = 1 (drag balances buoyant weight, PHYSICS.md §3).
// Throws InputError when it does not exist: U at or above the terminal velocity (the bed
// washes out), or phi0 at or above packing (U below minimum fluidization).
double uniform_solid_fraction(const Suspension& s, const Closures& c, double superficial_velocity);

struct DragSlopes {
  double kinematic_wave_speed;  // c_k = -phi0 dU_eq/dphi = phi0 f_phi / f_w [m/s]
  double slip_exponent;         // m = d ln f / d ln w [-]
};
DragSlopes drag_slopes(const Suspension& s, const Closures& c, double phi0,
                       double superficial_velocity);

}  // namespace voidwave
