#pragma once
// Templated right-hand side of TwoFluidColumn (included by column.hpp).
#include <algorithm>
#include <cmath>

namespace voidwave {

namespace detail {
inline double value_of(double x) { return x; }
template <class T, int N>
double value_of(const ceres::Jet<T, N>& x) { return x.a; }
inline int wrap(int i, int n) { return ((i % n) + n) % n; }
}  // namespace detail

// Point values at one face that the momentum equation needs.
template <class T>
struct FaceState {
  T phi, phi_z;          // solid fraction and its gradient [-], [1/m]
  T v, v_z, v_zz;        // particle velocity and derivatives [m/s], [1/s], [1/(m s)]
  T u, u_z;              // fluid velocity and gradient [m/s], [1/s]
  T phi_t;               // d phi/dt [1/s]
};

// d_t v of PHYSICS.md §5 at one point (see column.hpp for the equation), restricted to
// `part`: relaxation = drag, buoyancy and viscosity (stiff: implicit in IMEX);
// transport = particle pressure and inertia (explicit).
template <class T>
T momentum_rate(const Suspension& s, const Closures& c, const Drive<T>& d, const FaceState<T>& f,
                RhsPart part) {
  constexpr double kDiluteFloor = 1e-12;  // phi in denominators: exact zero only above the bed
  const T eps = 1.0 - f.phi;
  const T phi_den = f.phi > kDiluteFloor ? f.phi : T(kDiluteFloor);
  const T rho1 = s.particle_density + c.added_mass * s.fluid_density / eps;
  const T rho2f = c.fluid_inertia ? s.fluid_density * (1.0 + c.added_mass / eps) : T(0.0);
  const T mass = rho1 + rho2f * f.phi / eps;
  T r(0.0);
  if (part != RhsPart::transport) {
    const T w = d.flux - f.v;
    r += s.density_difference() * (kGravity * c.normalized_drag(s, f.phi, w) - d.gravity);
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
    if (!(phi > -1e-8) || !(phi < p_.closures.packing_fraction) || !std::isfinite(v)) return 1;
  }
  // Ghosts: periodic wrap; piston: cells mirrored about z = 0 and z = L, v odd about the
  // walls (face -1 at z = 0 and face n-1 at z = L carry v = 0).
  auto cell_index = [&](int i) {
    if (periodic) return detail::wrap(i, n);
    if (i < 0) return -1 - i;
    if (i >= n) return 2 * n - 1 - i;
    return i;
  };
  auto phi = [&](int i) -> T { return y[2 * cell_index(i)]; };
  auto vel = [&](int i) -> T {
    if (periodic) return y[2 * detail::wrap(i, n) + 1];
    if (i == -1 || i == n - 1) return T(0.0);
    if (i < -1) return -y[2 * (-2 - i) + 1];
    if (i > n - 1) return -y[2 * (2 * (n - 1) - i) + 1];
    return y[2 * i + 1];
  };
  const bool fourth = p_.scheme == Scheme::central4;
  // Point value at face i from cell averages (2nd or 4th order), for momentum.
  auto at_face = [&](auto&& cellv, int i) -> T {
    if (fourth) return (-cellv(i - 1) + 7.0 * cellv(i) + 7.0 * cellv(i + 1) - cellv(i + 2)) / 12.0;
    return 0.5 * (cellv(i) + cellv(i + 1));
  };
  auto face_gradient = [&](auto&& cellv, int i) -> T {
    if (fourth) return (cellv(i - 1) - 15.0 * cellv(i) + 15.0 * cellv(i + 1) - cellv(i + 2)) / (12.0 * h);
    return (cellv(i + 1) - cellv(i)) / h;
  };
  auto d1 = [&](auto&& facev, int i) -> T {
    if (fourth) return (facev(i - 2) - 8.0 * facev(i - 1) + 8.0 * facev(i + 1) - facev(i + 2)) / (12.0 * h);
    return (facev(i + 1) - facev(i - 1)) / (2.0 * h);
  };
  auto d2 = [&](auto&& facev, int i) -> T {
    if (fourth)
      return (-facev(i - 2) + 16.0 * facev(i - 1) - 30.0 * facev(i) + 16.0 * facev(i + 1) - facev(i + 2)) /
             (12.0 * h * h);
    return (facev(i + 1) - 2.0 * facev(i) + facev(i - 1)) / (h * h);
  };
  // Mass flux phi v at face i.
  auto flux_phi = [&](int i) -> T {
    if (p_.scheme == Scheme::muscl) {
      auto slope = [&](int j) -> T {  // van Leer limited slope of cell j
        const T a = phi(j) - phi(j - 1), b = phi(j + 1) - phi(j);
        const T ab = a * b;
        return ab > 0.0 ? 2.0 * ab / (a + b) : T(0.0);
      };
      return vel(i) >= 0.0 ? phi(i) + 0.5 * slope(i) : phi(i + 1) - 0.5 * slope(i + 1);
    }
    return at_face(phi, i);
  };
  auto mass_flux = [&](int i) -> T {
    if (!periodic && (i == -1 || i == n - 1)) return T(0.0);
    return flux_phi(i) * vel(i);
  };

  std::vector<T> dphi(n);
  if (part != RhsPart::relaxation) {
    T lower = mass_flux(-1);
    for (int i = 0; i < n; ++i) {
      const T upper = mass_flux(i);
      dphi[i] = -(upper - lower) / h;
      lower = upper;
    }
  } else {
    std::fill(dphi.begin(), dphi.end(), T(0.0));
  }
  auto dphi_cell = [&](int i) -> T { return dphi[cell_index(i)]; };
  auto fluid_vel = [&](int i) -> T {
    const T pf = at_face(phi, i);
    return (d.flux - pf * vel(i)) / (1.0 - pf);
  };

  for (int i = 0; i < n; ++i) {
    ydot[2 * i] = dphi[i];
    if (!periodic && i == n - 1) {  // the lid: v = 0
      ydot[2 * i + 1] = T(0.0);
      continue;
    }
    FaceState<T> f;
    f.phi = at_face(phi, i);
    f.phi_z = face_gradient(phi, i);
    f.v = vel(i);
    f.v_z = d1(vel, i);
    f.v_zz = d2(vel, i);
    if (p_.closures.fluid_inertia && part != RhsPart::relaxation) {
      f.u = (d.flux - f.phi * f.v) / (1.0 - f.phi);
      f.u_z = d1(fluid_vel, i);
      f.phi_t = at_face(dphi_cell, i);
    } else {
      f.u = f.u_z = f.phi_t = T(0.0);
    }
    ydot[2 * i + 1] = momentum_rate(p_.suspension, p_.closures, d, f, part);
  }
  for (int i = 0; i < 2 * n; ++i)
    if (!std::isfinite(detail::value_of(ydot[i]))) return 1;
  return 0;
}

}  // namespace voidwave
