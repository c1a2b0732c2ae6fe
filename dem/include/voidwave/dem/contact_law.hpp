// The contact kernel: linear spring-dashpot normal force, tangential spring on the
// accumulated tangential displacement plus tangential dashpot, Coulomb cap with
// cohesion. PHYSICS.md §2 (seed eq. 3–6, Cundall & Strack 1979).
//
// Frame: n is the unit normal from particle i towards its partner j (or the wall),
// t = (−n_z, n_x) the unit tangent of the x–z plane. Motion is planar, so the tangent
// "plane" is the line along t and the accumulated tangential displacement is the scalar
// ξ = δ_t·t. Keeping ξ along the current t rotates δ_t with the contact exactly, with
// its magnitude preserved (LAMMPS projects the 3D vector instead; same to O(Δθ²)).
//
// Sign conventions: overlap δ > 0 in contact; approach_rate v_n = v_r·n (> 0 when
// approaching); slip_rate v_t = v_r·t with v_r the velocity of i's contact point
// relative to j's. The returned components are the force on i along n and t:
//   f_n = −(k_n δ + η_n v_n),  f_t = −(k_t ξ + η_t v_t),  |f_t| <= μ|f_n| + c.
// When the cap is exceeded f_t is scaled back to it and ξ is reset so that the spring
// plus dashpot give exactly the capped force (Cundall & Strack slip; identical to the
// LAMMPS gran/hooke/history rescaling). The force on the partner is the opposite; the
// torque about y on either sphere is −R f_t (R its radius).
#pragma once

#include <cmath>

namespace voidwave::dem {

template <class T>
struct SpringDashpotLaw {
  T normal_stiffness;      // k_n [N/m]
  T normal_damping;        // η_n [kg/s]
  T tangential_stiffness;  // k_t [N/m]
  T tangential_damping;    // η_t [kg/s]
  T friction_coefficient;  // μ = tan φ [-]
  T cohesion;              // c [N]
};

template <class T>
struct ContactForce {
  T normal;      // f_n: force on i along n [N] (negative: repulsive)
  T tangential;  // f_t: force on i along t [N]
};

// kTangential = false: frictionless and cohesionless, no history (ξ untouched).
// kCohesion = false: c = 0 is not added. Both are compile-time so that absent physics
// costs nothing in the hot loop (STYLE.md habit 2).
template <bool kTangential, bool kCohesion, class T>
inline ContactForce<T> spring_dashpot_force(const SpringDashpotLaw<T>& law, T overlap,
                                            T approach_rate, T slip_rate, T time_step,
                                            T& tangential_displacement) {
  using std::abs;
  const T f_n = -(law.normal_stiffness * overlap + law.normal_damping * approach_rate);
  if constexpr (!kTangential) {
    return {f_n, T(0)};
  } else {
    T& xi = tangential_displacement;
    xi += slip_rate * time_step;
    T f_t = -(law.tangential_stiffness * xi + law.tangential_damping * slip_rate);
    T cap = law.friction_coefficient * abs(f_n);
    if constexpr (kCohesion) cap += law.cohesion;
    if (abs(f_t) > cap) {
      f_t = f_t > T(0) ? cap : -cap;
      xi = -(f_t + law.tangential_damping * slip_rate) / law.tangential_stiffness;
    }
    return {f_n, f_t};
  }
}

}  // namespace voidwave::dem
