#pragma once
// Templated right-hand side of TwoFluidColumn (included by column.hpp).
#include <algorithm>
#include <cmath>

#include "voidwave/common/fluid_forces.hpp"

namespace voidwave::twofluid {

namespace detail {
inline double value_of(double x) { return x; }
template <class T, int N>
double value_of(const ceres::Jet<T, N>& x) {
  return x.a;
}
inline int wrap(int i, int n) { return ((i % n) + n) % n; }

// Cell i of a column of n cells, ghosts included: periodic wrap; else (piston) mirrored about
// z = 0 and z = L.
inline int ghost_cell(int i, int n, bool periodic) {
  if (periodic) return wrap(i, n);
  if (i < 0) return -1 - i;
  if (i >= n) return 2 * n - 1 - i;
  return i;
}

// Padded copies of the state with G ghosts each side (ghost_cell): index k is cell (or face)
// k - G. v is odd about the walls: face -1 at z = 0 and face n-1 at z = L carry v = 0.
template <class T>
void pad_state(const T* y, int n, bool periodic, int G, std::vector<T>& phi, std::vector<T>& vel) {
  phi.resize(n + 2 * G), vel.resize(n + 2 * G);
  for (int i = -G; i < n + G; ++i) {
    phi[i + G] = y[2 * ghost_cell(i, n, periodic)];
    if (periodic) {
      vel[i + G] = y[2 * wrap(i, n) + 1];
    } else if (i == -1 || i == n - 1) {
      vel[i + G] = T(0.0);
    } else if (i < -1) {
      vel[i + G] = -y[2 * (-2 - i) + 1];
    } else if (i > n - 1) {
      vel[i + G] = -y[2 * (2 * (n - 1) - i) + 1];
    } else {
      vel[i + G] = y[2 * i + 1];
    }
  }
}

// The finite-volume stencils on cells of height h (column.hpp): second order, or fourth
// (central4). c: cell averages; f: face values; i: face i lies between cells i and i+1.
struct Stencil {
  bool fourth;
  double h;
  template <class T>
  T at_face(const T* c, int i) const {  // point value at face i
    if (fourth) return (-c[i - 1] + 7.0 * c[i] + 7.0 * c[i + 1] - c[i + 2]) / 12.0;
    return 0.5 * (c[i] + c[i + 1]);
  }
  template <class T>
  T face_gradient(const T* c, int i) const {
    if (fourth) return (c[i - 1] - 15.0 * c[i] + 15.0 * c[i + 1] - c[i + 2]) / (12.0 * h);
    return (c[i + 1] - c[i]) / h;
  }
  template <class T>
  T d1(const T* f, int i) const {
    if (fourth) return (f[i - 2] - 8.0 * f[i - 1] + 8.0 * f[i + 1] - f[i + 2]) / (12.0 * h);
    return (f[i + 1] - f[i - 1]) / (2.0 * h);
  }
  template <class T>
  T d2(const T* f, int i) const {
    if (fourth)
      return (-f[i - 2] + 16.0 * f[i - 1] - 30.0 * f[i] + 16.0 * f[i + 1] - f[i + 2]) /
             (12.0 * h * h);
    return (f[i + 1] - 2.0 * f[i] + f[i - 1]) / (h * h);
  }
};

// Mass flux: van Leer limited slope of the cell averages P at cell j, zero at extrema, so
// that phi stays >= 0 (an empty cell exports nothing). Its kink at a uniform state does not
// matter for linearisations about states at rest (the flux is phi_face v with v = 0 there).
template <class T>
T van_leer_slope(const T* P, int j) {
  const T a = P[j] - P[j - 1], b = P[j + 1] - P[j];
  const T ab = a * b;
  return ab > 0.0 ? 2.0 * ab / (a + b) : T(0.0);
}

// Drag state: smooth van Albada limiter (van Albada et al. 1982) with the threshold
// delta = (0.01)^2: cell-to-cell jumps much below 0.01 in phi are reconstructed with the
// unlimited centred slope (second order, and differentiable, so the Jacobian at a uniform
// state is the linearisation the time integration sees), steep fronts (the bed surface, a
// jump of ~0.4) are limited without oscillation.
template <class T>
T van_albada_slope(const T* P, int j) {
  constexpr double delta = 1e-4;
  const T a = P[j] - P[j - 1], b = P[j + 1] - P[j];
  return ((b * b + delta) * a + (a * a + delta) * b) / (a * a + b * b + 2.0 * delta);
}

// d phi/dt of the n cells, -(F_i - F_{i-1})/h, from the mass fluxes F = phi v at the faces
// (zero at the walls unless periodic); muscl: the limited upwind face value. P, V: padded
// cell averages and face velocities.
template <class T>
void mass_rate(const T* P, const T* V, int n, bool periodic, bool muscl, const Stencil& st,
               T* dphi) {
  auto mass_flux = [&](int i) -> T {
    if (!periodic && (i == -1 || i == n - 1)) return T(0.0);
    if (muscl) {
      // The limited face value lies in [0, 2 phi_upwind] in exact arithmetic; rounding can
      // leave it at -1e-138 beside an empty cell, an outflow from phi = 0 that no step of
      // the phi >= 0 constraint can accept (ARK_CONSTR_FAIL, found by tests/stress).
      const T face = V[i] >= 0.0 ? P[i] + 0.5 * van_leer_slope(P, i)
                                 : P[i + 1] - 0.5 * van_leer_slope(P, i + 1);
      return (face > 0.0 ? face : T(0.0)) * V[i];
    }
    return st.at_face(P, i) * V[i];
  };
  T lower = mass_flux(-1);
  for (int i = 0; i < n; ++i) {
    const T upper = mass_flux(i);
    dphi[i] = -(upper - lower) / st.h;
    lower = upper;
  }
}

}  // namespace detail

// Point values at one face that the momentum equation needs.
template <class T>
struct FaceState {
  T phi, phi_z;    // solid fraction and its gradient [-], [1/m]
  T phi_drag;      // solid fraction at which drag is evaluated (see rhs) [-]
  T v, v_z, v_zz;  // particle velocity and derivatives [m/s], [1/s], [1/(m s)]
  T u, u_z;        // fluid velocity and gradient [m/s], [1/s]
  T phi_t;         // d phi/dt [1/s]
};

// d_t v of PHYSICS.md §5 at one point (see column.hpp for the equation), restricted to
// `part`: relaxation = drag, buoyancy and viscosity (stiff: implicit in IMEX);
// transport = particle pressure and inertia (explicit).
// dilute_floor phi_min: the particle-pressure and viscous forces per particle are divided
// by phi + phi_min instead of phi, which switches them off smoothly where phi << phi_min
// (an exponential atmosphere above the bed far thinner than one bead per cell): there the
// beads fall at their terminal slip instead of expanding like a gas into empty cells.
template <class T>
T momentum_rate(const Suspension& s, const Closures& c, const Drive<T>& d, const FaceState<T>& f,
                RhsPart part, double dilute_floor) {
  const T eps = 1.0 - f.phi;
  const T phi_den = (f.phi > 0.0 ? f.phi : T(0.0)) + dilute_floor;
  // PHYSICS.md §5: ρ_p + Cρ_f/(1−φ) and ρ_f[1 + C/(1−φ)] (common/fluid_forces.hpp).
  const T added = added_mass_density(c.added_mass, s.fluid_density, eps);
  const T rho1 = s.particle_density + added;
  const T rho2f = c.fluid_inertia ? s.fluid_density + added : T(0.0);
  const T mass = rho1 + rho2f * f.phi / eps;
  T r(0.0);
  if (part != RhsPart::transport) {
    const T w = d.flux - f.v;
    r += s.density_difference() * (kGravity * c.normalized_drag(s, f.phi_drag, w) - d.gravity);
    r += (c.viscosity(f.phi) * f.v_zz + c.viscosity_slope(f.phi) * f.phi_z * f.v_z) / phi_den;
  }
  if (part != RhsPart::relaxation) {
    r -= c.pressure_slope(f.phi) * f.phi_z / phi_den;
    r -= rho1 * f.v * f.v_z;
    if (c.fluid_inertia) r += rho2f * (f.u * f.u_z + (d.flux_rate + (f.u - f.v) * f.phi_t) / eps);
  }
  return r / mass;
}

template <class T>
int TwoFluidColumn::rhs(const Drive<T>& d, const T* y, T* ydot, RhsPart part) const {
  const int n = p_.cells;
  const bool periodic = p_.boundary == Boundary::periodic;
  const double h = h_;
  for (int i = 0; i < n; ++i) {
    const double phi = detail::value_of(y[2 * i]), v = detail::value_of(y[2 * i + 1]);
    if (!(phi < p_.closures.packing_fraction) || !std::isfinite(v)) return 1;
  }
  // Padded copies with G ghosts each side (detail::pad_state).
  constexpr int G = 5;
  std::vector<T> phi, vel;
  detail::pad_state(y, n, periodic, G, phi, vel);
  const T* P = phi.data() + G;  // P[i]: cell i, i in [-G, n+G)
  const T* V = vel.data() + G;  // V[i]: face i
  const detail::Stencil st{p_.scheme == Scheme::central4, h};
  // Mass: conservative flux differences, ghosts as the state's.
  std::vector<T> dphi_pad(n + 2 * G, T(0.0));
  T* dphi = dphi_pad.data() + G;
  if (part != RhsPart::relaxation) {
    detail::mass_rate(P, V, n, periodic, p_.scheme == Scheme::muscl, st, dphi);
    for (int i = -G; i < 0; ++i) dphi[i] = dphi[detail::ghost_cell(i, n, periodic)];
    for (int i = n; i < n + G; ++i) dphi[i] = dphi[detail::ghost_cell(i, n, periodic)];
  }
  // Face point values of phi and of the fluid velocity u = (j - phi v)/(1 - phi).
  const bool inertia = p_.closures.fluid_inertia && part != RhsPart::relaxation;
  std::vector<T> phif_pad(n + 2 * G), u_pad(inertia ? n + 2 * G : 0);
  T* PF = phif_pad.data() + G;
  for (int i = -2; i < n + 2; ++i) PF[i] = st.at_face(P, i);
  T* UF = inertia ? u_pad.data() + G : nullptr;
  if (inertia)
    for (int i = -2; i < n + 2; ++i) UF[i] = (d.flux - PF[i] * V[i]) / (1.0 - PF[i]);

  for (int i = 0; i < n; ++i) {
    ydot[2 * i] = dphi[i];
    if (!periodic && i == n - 1) {  // the lid: v = 0
      ydot[2 * i + 1] = T(0.0);
      continue;
    }
    FaceState<T> f;
    f.phi = PF[i];
    f.phi_z = st.face_gradient(P, i);
    // muscl: drag at the state reconstructed from below (limited), upwind for the kinematic
    // waves, which travel up (c_k > 0). With the central average the steady surface layer
    // (thickness P'/(drho g phi0 f_phi) ~ 0.1 mm, below one cell) comes out as an
    // alternating wiggle; the upwind state keeps it monotone and is still second order in
    // smooth regions (it differs from the average by O(h^2) there).
    f.phi_drag = p_.scheme == Scheme::muscl ? P[i] + 0.5 * detail::van_albada_slope(P, i) : PF[i];
    f.v = V[i];
    f.v_z = st.d1(V, i);
    f.v_zz = st.d2(V, i);
    if (inertia) {
      f.u = UF[i];
      f.u_z = st.d1(UF, i);
      f.phi_t = st.at_face(dphi, i);
    } else {
      f.u = f.u_z = f.phi_t = T(0.0);
    }
    ydot[2 * i + 1] = momentum_rate(p_.suspension, p_.closures, d, f, part, p_.dilute_floor);
  }
  for (int i = 0; i < 2 * n; ++i)
    if (!std::isfinite(detail::value_of(ydot[i]))) return 1;
  return 0;
}

}  // namespace voidwave::twofluid
