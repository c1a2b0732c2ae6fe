#pragma once
// Local linear stability of the uniformly fluidized bed, PHYSICS.md §6.
// Perturbations ~ exp[i(kz - omega t)] about phi0, v = 0, u0 = U/(1-phi0) obey (D):
//   rho1 w^2 + rho2'(w - u0 k)^2 - P' k^2 + i(mu_p/phi0) k^2 w + i(m drho g/U)(w - c_k k) = 0,
// divided by rho_T = rho1 + rho2':
//   w^2 - 2a w k + b k^2 + i nu k^2 w + (i/tau)(w - c_k k) = 0,
//   a = rho2' u0/rho_T, b = (rho2' u0^2 - P')/rho_T, nu = mu_p/(phi0 rho_T), tau = rho_T U/(m drho
//   g).
// Temporal problem: k real, quadratic in w; spatial: w real, quadratic in k.
#include <array>
#include <complex>
#include <limits>
#include <string>
#include <string_view>

#include "voidwave/common/properties.hpp"
#include "voidwave/twofluid/closures.hpp"

namespace voidwave::stability {

using complex = std::complex<double>;

// The uniform state and the physical coefficients of (D).
struct UniformBed {
  double solid_fraction;         // phi0 [-]
  double superficial_velocity;   // U [m/s]
  double interstitial_velocity;  // u0 = U/(1-phi0) [m/s]
  double kinematic_wave_speed;   // c_k [m/s]
  double slip_exponent;          // m [-]
  double rho1;                   // rho_p + C rho_f/(1-phi0) [kg/m^3]
  double rho2;            // rho2' = rho_f (1 + C/(1-phi0)) phi0/(1-phi0), 0 without fluid inertia
  double pressure_slope;  // P' = P_p'(phi0) [Pa]
  double particle_viscosity;  // mu_p(phi0) [Pa s]
  double density_difference;  // rho_p - rho_f [kg/m^3]

  double rho_total() const { return rho1 + rho2; }
};

// phi0, c_k, m, rho1, rho2', P', mu_p of a suspension at superficial velocity U. Throws
// InputError when there is no uniform state (uniform_solid_fraction) or its coefficients
// cannot be computed (require_computable).
UniformBed uniform_bed(const Suspension& s, const twofluid::Closures& c,
                       double superficial_velocity);
// Throws InputError, naming the coefficients, unless nu = mu_p/(phi0 rho_T) and the drag
// relaxation time tau are positive normal doubles and c_k, m, P', rho_T, u0 are finite.
void require_computable(const UniformBed& bed);

enum class Classification { stable, convective, absolute, ill_posed };
std::string_view to_string(Classification c);

struct GrowthMaximum {
  double rate;        // max over real k of Im omega [1/s]
  double wavenumber;  // its k [1/m]; +inf when short waves grow (sup is b/nu as k -> inf)
};

struct SpatialMode {
  complex wavenumber;  // k+ (downstream branch) at real forcing omega [1/m]
  bool pinched;        // the continuation met a k+ = k- double root (absolute instability)
  double spatial_growth_rate() const { return -wavenumber.imag(); }  // [1/m]
};

struct AbsoluteMode {
  complex frequency;   // omega0: double root in k with the largest Im [rad/s]
  complex wavenumber;  // k0 [1/m]
};

class LocalDispersion {
 public:
  explicit LocalDispersion(const UniformBed& bed);

  const UniformBed& bed() const { return bed_; }
  double a() const { return a_; }      // [m/s]
  double b() const { return b_; }      // [m^2/s^2]
  double nu() const { return nu_; }    // nu_T [m^2/s]
  double tau() const { return tau_; }  // tau_T [s]

  complex residual(complex omega, complex k) const;         // left side of (D)/rho_T
  std::array<complex, 2> frequencies(complex k) const;      // omega(k), larger Im first
  std::array<complex, 2> wavenumbers(complex omega) const;  // k(omega), larger Im first

  // Hyperbolicity of the inviscid model: a^2 - b >= 0, i.e. P' >= rho1 rho2' u0^2 / rho_T.
  double hyperbolicity_threshold() const;  // [Pa]
  bool hyperbolic() const { return a_ * a_ - b_ >= 0.0; }
  double dynamic_wave_speed_plus() const;   // c+ = a + sqrt(a^2 - b) [m/s] (NaN if not hyperbolic)
  double dynamic_wave_speed_minus() const;  // c- [m/s]
  // Generalised Wallis criterion: long waves are unstable iff P' < this [Pa].
  double wallis_threshold() const;
  // k_c^2 = (c_k/c+ - 1)/(nu tau); NaN when long waves are stable.
  double neutral_wavenumber() const;

  double temporal_growth_rate(double k) const;  // max Im omega(k) over both branches [1/s]
  GrowthMaximum max_temporal_growth() const;

  // Briggs–Bers: k+ is the root in Im k > 0 for Im omega large, followed continuously
  // down to the real forcing frequency omega [rad/s].
  SpatialMode downstream_wavenumber(double omega) const;

  std::array<complex, 3> double_root_frequencies() const;  // roots of disc_k(omega) = 0
  AbsoluteMode absolute_mode() const;
  Classification classify() const;

 private:
  UniformBed bed_;
  double a_, b_, nu_, tau_, ck_;
};

// Roots of c3 z^3 + c2 z^2 + c1 z + c0, largest Im first (Laguerre, deflation, polishing:
// accurate when one root is far larger than the others; a root at infinity when c3 = 0 or
// it overflows is returned as -i inf).
std::array<complex, 3> cubic_roots(complex c3, complex c2, complex c1, complex c0);

// Independent check of the absolute growth rate (slow; for tests and diagnostics):
// min over Im k of max over Re k of Im omega(k), searched on a grid and refined.
double absolute_growth_rate_by_saddle_search(const LocalDispersion& d);

// Every command that works at the uniform state refuses an ill-posed model (PHYSICS.md §6):
// throws InputError, naming SOURCE (the scene), P'(phi0) and the hyperbolicity threshold,
// unless d is hyperbolic.
void require_well_posed(const LocalDispersion& d, const std::string& source);

}  // namespace voidwave::stability
