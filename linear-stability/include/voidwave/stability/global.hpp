#pragma once
// Global linear analysis of the finite, piston-forced bed (PHYSICS.md §6, "Beyond the local
// analysis"): the Jacobian of the discretised twofluid right-hand side (the same code and
// the same exact Jacobian the integrator uses) at the steady, unforced base state is the
// global linear operator J. Its eigenvalues lambda give the global modes (omega = i lambda,
// growth Re lambda); (-i omega I - J) x = A b, with b the derivative of the right-hand side
// with respect to the piston forcing, gives the forced response at the forcing frequency:
// y = y_base + Re[x exp(-i omega t)], amplitude |x| and phase arg x of the forcing harmonic
// at every height — what DEM and the time-integrated model measure.
#include <complex>
#include <vector>

#include "voidwave/twofluid/column.hpp"
#include "voidwave/twofluid/integrator.hpp"

namespace voidwave::stability {

struct ForcedResponse {
  double frequency;                                     // f [Hz]
  double amplitude;                                     // A [m]
  std::vector<std::complex<double>> solid_fraction;     // x_phi at cell centres
  std::vector<std::complex<double>> particle_velocity;  // x_v at faces (piston frame) [m/s]
};

struct GlobalMode {
  std::complex<double> frequency;  // omega = i lambda [rad/s]; growth = Im omega
  double bed_fraction;             // share of |phi|^2 of the mode inside the bed
};

class GlobalAnalysis {
 public:
  // p.boundary must be piston; p.piston is ignored for the base state.
  GlobalAnalysis(const twofluid::ColumnParameters& p, double phi0, double solid_height,
                 const twofluid::IntegratorOptions& base_options = {});

  const twofluid::TwoFluidColumn& column() const { return column_; }
  const std::vector<double>& base_state() const { return base_; }
  double base_residual() const { return residual_; }  // max |rhs(base)| over the v rows [m/s^2]

  ForcedResponse forced_response(double amplitude, double frequency) const;
  // The `count` least stable modes of the bed (largest growth): eigenvalues of the operator
  // restricted to the bed and 4 cells above its surface (the empty cells above only carry
  // falling isolated beads), excluding neutral modes (|lambda| < 1e-8 1/s, mass
  // conservation) and modes with less than 90 % of their |phi|^2 inside the bed.
  std::vector<GlobalMode> leading_modes(int count) const;

 private:
  twofluid::TwoFluidColumn column_;
  std::vector<double> base_;
  std::vector<double> jacobian_;  // CSC values of the column's pattern
  double residual_ = 0.0;
};

}  // namespace voidwave::stability
