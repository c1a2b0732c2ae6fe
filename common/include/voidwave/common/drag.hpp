#pragma once
// Fluid-particle drag laws, written once for every module (STYLE.md habit 1).
//
// Di Felice (1994), PHYSICS.md §3, per particle with interstitial slip u_r = u_f - v:
//   F_d = (pi d^2/8) rho_f C_D eps^(2-chi) |u_r| u_r,   Re = rho_f d eps |u_r| / mu_f,
//   C_D = (0.63 + 4.8/sqrt(Re))^2,   chi = 3.7 - 0.65 exp[-(1.5 - log10 Re)^2 / 2].
// Continuum form (PHYSICS.md §5): with superficial slip w = (1-phi)(u - v), u_r = w/eps,
//   f(phi, w) = F_d / (eps * drho * g * V_p),  f = 1 in the uniformly fluidized state.
// Richardson-Zaki (linear in the slip): U_eq(phi) = V_t (1-phi)^n, f = w / (V_t eps^n).
//
// Every function is templated on the scalar type so that ceres::Jet can differentiate it.
#include <cmath>
#include <numbers>
#include <variant>

#include "voidwave/common/properties.hpp"

namespace voidwave {

struct DiFeliceDrag final {
  // Drag force on one particle [N] along the slip, for voidage eps and interstitial slip
  // u_r [m/s]. C_D |u_r| is written as (0.63 sqrt|u_r| + 4.8 sqrt(mu_f/(rho_f d eps)))^2,
  // which is the same law and stays finite (Stokes-like) as u_r -> 0.
  template <class T>
  static T particle_force(const Suspension& s, const T& voidage, const T& slip_velocity) {
    using std::abs, std::exp, std::log10, std::pow, std::sqrt;
    const double d = s.particle_diameter;
    const T speed = abs(slip_velocity);
    const T reynolds = s.fluid_density * d * voidage * speed / s.fluid_viscosity;
    T chi = T(3.7);
    if (reynolds > 1e-300) {  // chi -> 3.7 as Re -> 0 (the Gaussian term vanishes)
      const T x = 1.5 - log10(reynolds);
      chi = 3.7 - 0.65 * exp(-0.5 * x * x);
    }
    const T root =
        0.63 * sqrt(speed) + 4.8 * sqrt(s.fluid_viscosity / (s.fluid_density * d * voidage));
    return (std::numbers::pi * d * d / 8.0) * s.fluid_density * root * root *
           pow(voidage, 2.0 - chi) * slip_velocity;
  }

  // Normalised continuum drag f(phi, w) (PHYSICS.md §5), dimensionless.
  template <class T>
  T normalized(const Suspension& s, const T& solid_fraction, const T& superficial_slip) const {
    const T voidage = 1.0 - solid_fraction;
    return particle_force(s, voidage, T(superficial_slip / voidage)) /
           (voidage * s.density_difference() * kGravity * s.particle_volume());
  }
};

struct RichardsonZakiDrag final {
  double terminal_velocity;  // V_t [m/s]
  double exponent;           // n [-]

  template <class T>
  T normalized(const Suspension&, const T& solid_fraction, const T& superficial_slip) const {
    using std::pow;
    return superficial_slip / (terminal_velocity * pow(1.0 - solid_fraction, exponent));
  }
};

using DragLaw = std::variant<DiFeliceDrag, RichardsonZakiDrag>;

// Terminal velocity of one sphere under the Di Felice law (eps = 1) [m/s]: the root of
// F_d(1, V) = drho g V_p, found by Newton from the Stokes estimate (F_d is increasing and
// convex in V, so Newton from below converges monotonically).
// Throws InputError naming the four values unless the beads' weight, Stokes velocity,
// viscous velocity mu_f/(rho_f d) and Archimedes number each lie in [1e-150, 1e150]: the
// range in which the drag law can be evaluated in double precision (physical suspensions
// lie within 1e+-30). suspension_from_scene (properties.hpp) and twofluid's
// uniform_solid_fraction call it.
void require_representable(const Suspension& s);

double difelice_terminal_velocity(const Suspension& s);

// Richardson & Zaki (1954) exponent for a terminal Reynolds number Re_t, without the
// wall correction d/D: n = 4.65 (Re_t < 0.2), 4.35 Re_t^-0.03 (0.2-1), 4.45 Re_t^-0.1
// (1-500), 2.39 (> 500).
double richardson_zaki_exponent(double terminal_reynolds);

}  // namespace voidwave
