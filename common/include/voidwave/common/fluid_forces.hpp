#pragma once
// The optional fluid forces of PHYSICS.md §3 beyond drag and the pressure gradient, written
// once for every module (STYLE.md habit 1): added mass and Saffman lift.
//
// Added mass. PHYSICS.md §5 writes the added-mass force per unit mixture volume as
//   φ C ρ_f/(1 − φ) (D_f u − D_p v)
// (C the scene's closures.added_mass; 0.5 for an isolated sphere), i.e. per unit particle
// volume the density C ρ_f/ε. A bead of volume V_p therefore carries the added mass
//   m_a = C ρ_f V_p / ε_p,   F_am = m_a (D_f u/Dt − dv/dt),
// with ε_p the voidage at the bead: the CFD-DEM and the 1D model (twofluid, the linear
// stability's ρ1 and ρ2') use the same C and the same 1/ε.
//
// Saffman lift with Mei's correction, for a bead with interstitial slip u_r = u_f − v in a
// fluid of vorticity ω = ∇ × u_f (Saffman 1965, J. Fluid Mech. 22:385, and its 1968
// corrigendum; Mei 1992, Int. J. Multiphase Flow 18:145, eq. 10, as quoted by Crowe,
// Sommerfeld & Tsuji, "Multiphase flows with droplets and particles", 1998, §4.5):
//   F_L = 1.615 d² (ρ_f μ_f)^(1/2) |ω|^(−1/2) (u_r × ω) · f(Re_s, β),
//   Re_s = ρ_f d |u_r| / μ_f,  β = d |ω| / (2 |u_r|),
//   f = (1 − 0.3314 β^(1/2)) exp(−Re_s/10) + 0.3314 β^(1/2)   (Re_s ≤ 40),
//   f = 0.0524 (β Re_s)^(1/2)                                   (Re_s > 40).
// The single-sphere law with the interstitial slip (no voidage correction: none is
// established for dense suspensions). In the x–z plane of the 2D CFD-DEM ω = ω_y ŷ with
// ω_y = ∂u_x/∂z − ∂u_z/∂x, and u_r × ω = (−u_rz ω_y, 0, u_rx ω_y): a bead that lags the
// fluid drifts towards the faster fluid. The 1D models have no lateral direction, so the
// lift has no counterpart there.
#include <cmath>

#include "voidwave/common/properties.hpp"

namespace voidwave {

// C ρ_f / ε [kg/m³ of particle volume]: m_a = V_p × this (templated for ceres::Jet).
template <class T>
T added_mass_density(double coefficient, double fluid_density, const T& voidage) {
  return coefficient * fluid_density / voidage;
}

struct PlaneForce {
  double x = 0.0, z = 0.0;  // [N]
};

// Saffman–Mei lift on one bead in the x–z plane [N]; zero without slip or vorticity.
inline PlaneForce saffman_mei_lift(const Suspension& s, double slip_x, double slip_z,
                                   double vorticity_y) {
  const double slip = std::hypot(slip_x, slip_z), omega = std::abs(vorticity_y);
  if (!(slip > 0.0) || !(omega > 0.0)) return {};
  const double d = s.particle_diameter;
  const double re = s.fluid_density * d * slip / s.fluid_viscosity;
  const double beta = d * omega / (2.0 * slip);
  const double mei =
      re <= 40.0 ? (1.0 - 0.3314 * std::sqrt(beta)) * std::exp(-0.1 * re) + 0.3314 * std::sqrt(beta)
                 : 0.0524 * std::sqrt(beta * re);
  const double k = 1.615 * d * d * std::sqrt(s.fluid_density * s.fluid_viscosity / omega) * mei;
  return {-k * slip_z * vorticity_y, k * slip_x * vorticity_y};
}

}  // namespace voidwave
