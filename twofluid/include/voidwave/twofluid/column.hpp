#pragma once
// The 1D two-fluid model of PHYSICS.md §5 on a staggered finite-volume grid.
//
//   d_t phi + d_z(phi v) = 0,            u = (j - phi v)/(1 - phi),  w = j - v,
//   M d_t v = drho (g f(phi, w) - g_eff) + [-P_p'(phi) phi_z + d_z(mu_p v_z)]/phi
//             - rho1 v v_z + rho2f [u u_z + (j' + (u - v) phi_t)/(1 - phi)],
//   rho1 = rho_p + C rho_f/(1-phi), rho2f = rho_f (1 + C/(1-phi)) (0 without fluid
//   inertia), M = rho1 + rho2f phi/(1-phi): the momentum equation of §5 solved for d_t v
//   (d_t u = [j' + (u - v) phi_t - phi d_t v]/(1-phi) from the flux constraint).
// Piston frame (PHYSICS.md §4): j(t) = U - dz_b/dt, g_eff = g + d2z_b/dt2, z_b = A sin(2 pi f t).
//
// Grid: N cells of width h; phi_i cell averages, v_i point values at face i+1/2 (the top
// face of cell i); unknowns interleaved y = [phi_0, v_0, phi_1, v_1, ...] so the Jacobian
// is banded (periodic: banded plus corners). Mass is conservative: d phi_i/dt =
// -(F_i - F_{i-1})/h, so the particle volume sum(phi_i) h changes only through boundary
// fluxes, which are zero (periodic, or piston and lid walls): conserved to round-off.
// Schemes: muscl (van Leer-limited upwind mass flux, van Albada-limited upwind drag
// state, 2nd-order central momentum; the
// default, for steep fronts), central2 (the scipy anchor's scheme), central4 (4th-order
// point values from cell averages and 4th-order differences, for smooth problems).
// Boundaries: periodic; or piston (z = 0, no particle flux, v = 0) and a lid at z = L
// (v = 0) far above the free surface of the bed (phi -> 0 above it).
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <string_view>
#include <vector>

#include "voidwave/common/piston.hpp"
#include "voidwave/twofluid/closures.hpp"

namespace voidwave::twofluid {
enum class Boundary { periodic, piston };
enum class Scheme { muscl, central2, central4 };
enum class RhsPart { all, transport, relaxation };  // relaxation = drag + viscosity (IMEX implicit)

Scheme scheme_from_name(std::string_view name);
std::string_view to_string(Scheme s);

// The instantaneous drive of the column: mixture flux j, its rate j', effective gravity.
template <class T>
struct Drive {
  T flux;       // j [m/s]
  T flux_rate;  // dj/dt [m/s^2]
  T gravity;    // g_eff [m/s^2]
};

struct ColumnParameters {
  Suspension suspension;
  Closures closures;
  double superficial_velocity = 0.03;  // U [m/s]
  PistonMotion piston;                 // amplitude 0: fixed base
  Boundary boundary = Boundary::piston;
  Scheme scheme = Scheme::muscl;
  double length = 0.3;  // domain length [m] (period, or piston-to-lid height)
  int cells = 256;
  double dilute_floor = 1e-6;  // phi_min [-] (see momentum_rate)

  Drive<double> drive(double t) const {
    return {superficial_velocity - piston.velocity(t), -piston.acceleration(t),
            kGravity + piston.acceleration(t)};
  }
};

// Optional source terms for verification by manufactured solutions: adds S_phi (cell
// averages) and S_v (face point values) at time t.
using ManufacturedSource = std::function<void(double t, double* s_phi, double* s_v)>;

// Colours of `cells` cells in a row (periodic: a ring) such that cells at most
// `conflict_distance` apart (circularly if periodic) differ: the Jacobian colouring (two
// cells whose columns share a row, i.e. within twice the stencil radius, must differ).
// Open rows: i mod (conflict_distance + 1); rings: the fewest colours for any length.
std::vector<int> band_colouring(int cells, int conflict_distance, bool periodic);

class TwoFluidColumn {
 public:
  explicit TwoFluidColumn(ColumnParameters p);

  const ColumnParameters& parameters() const { return p_; }
  int cells() const { return p_.cells; }
  int size() const { return 2 * p_.cells; }
  double cell_width() const { return h_; }
  double cell_centre(int i) const { return (i + 0.5) * h_; }
  double face(int i) const { return (i + 1) * h_; }  // where v_i lives
  void set_source(ManufacturedSource s) { source_ = std::move(s); }

  // dy/dt at drive d. Returns 0, or 1 (recoverable: phi >= packing, or a non-finite value),
  // never throws. A slightly negative phi (a Newton iterate; the steps themselves keep
  // phi >= 0, integrator.cpp) is evaluated as it is: the closures are smooth there and the
  // forces per particle divide by max(phi, 0) + dilute_floor.
  template <class T>
  int rhs(const Drive<T>& d, const T* y, T* ydot, RhsPart part = RhsPart::all) const;
  int rhs(double t, const double* y, double* ydot, RhsPart part = RhsPart::all) const;

  // Jacobian d(ydot)/dy in compressed sparse column form, by forward-mode automatic
  // differentiation (ceres::Jet) of the same rhs: each Jet component carries one colour
  // (band_colouring), one rhs pass per 32 colours (one pass except central4 on a ring of 17
  // cells: a complete graph of 17 cells, 34 colours).
  const std::vector<int>& jacobian_column_starts() const { return col_ptr_; }
  const std::vector<int>& jacobian_row_indices() const { return row_idx_; }
  int jacobian(double t, const double* y, double* values, RhsPart part = RhsPart::all) const;
  // out[i] = J(t, y) s[i] for i < n, exactly (forward-mode automatic differentiation of the
  // same rhs along the directions s[i]: one rhs pass with jets of width <= 4 per four
  // directions, where jacobian() needs one of width 32). Returns rhs's code.
  int jacobian_times(double t, const double* y, int n, const double* const* s, double* const* out,
                     RhsPart part = RhsPart::all) const;
  // d(ydot)/d(j), d/d(j'), d/d(g_eff) at fixed y: the response to the piston forcing.
  std::array<std::vector<double>, 3> drive_derivatives(double t, const double* y) const;

  double particle_volume(const double* y) const;  // sum phi_i h [m]: per unit cross-section
  // Cell averages of phi0 + amp cos(2 pi n x/L) (exact averages), v = 0 (periodic).
  std::vector<double> cosine_state(double phi0, double amp, int mode) const;
  // A bed of uniform phi0 resting on the piston holding `solid_height` of particles
  // (phi0 times the bed height), exact cell averages, v = 0 (piston).
  std::vector<double> bed_state(double phi0, double solid_height) const;

 private:
  ColumnParameters p_;
  double h_;
  int radius_;               // stencil radius in cells of one row of the Jacobian
  std::vector<int> colour_;  // per unknown
  int colours_;              // Jet components needed: 2 per cell colour
  std::vector<int> col_ptr_, row_idx_;
  ManufacturedSource source_;
};

}  // namespace voidwave::twofluid

#include "voidwave/twofluid/column_impl.hpp"
