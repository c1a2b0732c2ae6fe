// The up-front refusals read from the Jacobian at the initial state (run.hpp:
// require_stable_fixed_step, require_resolvable_rates; issue 19).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave::twofluid {

double gershgorin_radius(const TwoFluidColumn& column, const std::vector<double>& y, RhsPart part,
                         int* row) {
  const std::vector<int>& starts = column.jacobian_column_starts();
  const std::vector<int>& rows = column.jacobian_row_indices();
  std::vector<double> values(rows.size());
  if (column.jacobian(0.0, y.data(), values.data(), part) != 0)
    return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> row_sum(column.size(), 0.0);
  for (int j = 0; j + 1 < static_cast<int>(starts.size()); ++j)
    for (int k = starts[j]; k < starts[j + 1]; ++k) row_sum[rows[k]] += std::abs(values[k]);
  const auto largest = std::max_element(row_sum.begin(), row_sum.end());
  if (row) *row = static_cast<int>(largest - row_sum.begin());
  return *largest;
}

namespace {
std::vector<double> initial_column_state(const TwoFluidColumn& column, const TwoFluidRun& run) {
  return run.column.boundary == Boundary::periodic
             ? column.cosine_state(run.uniform_solid_fraction, run.initial_amplitude,
                                   run.initial_mode)
             : column.bed_state(run.uniform_solid_fraction, run.solid_height);
}
}  // namespace

void require_resolvable_rates(const TwoFluidRun& run, const std::string& source) {
  const TwoFluidColumn column(run.column);
  const std::vector<double> y = initial_column_state(column, run);
  int row = 0;
  const double radius = gershgorin_radius(column, y, RhsPart::all, &row);
  const double limit = 1.0 / run.integrator.min_step;
  if (!(radius > limit)) return;
  const int cell = row / 2;
  const double phi = y[2 * cell];
  const Closures& c = run.column.closures;
  std::ostringstream m;
  m << std::setprecision(3) << source << ": the model's fastest rate at the initial state is up to "
    << radius << " 1/s (the Jacobian's Gershgorin radius, largest in "
    << (row % 2 == 0 ? "phi" : "v") << " of cell " << cell << ", phi = " << phi
    << " at z = " << column.cell_centre(cell) << " m), beyond 1/min_step = " << limit
    << " 1/s: no step of at least " << run.integrator.min_step
    << " s can follow it, and the start from a sharp bed excites it. ";
  if (phi < 1e-3)
    m << "It is the viscous diffusion of the empty cells, mu_p(0) / (rho_p (phi + dilute_floor)) / "
         "h^2 = "
      << c.viscosity(0.0) << " Pa s / (" << run.column.suspension.particle_density << " kg/m^3 x "
      << run.column.dilute_floor << ") / (" << column.cell_width()
      << " m)^2: raise twofluid.dilute_floor (default 1e-6) or use fewer twofluid.cells (the rate "
         "goes as 1/h^2)";
  else
    m << "In the bed mu_p(phi) = " << c.viscosity(phi)
      << " Pa s and P_p'(phi) = " << c.pressure_slope(phi) << " Pa at phi = " << phi
      << " (closures.packing_fraction = " << c.packing_fraction
      << "): lower closures.particle_viscosity or closures.particle_pressure (a divergent family's "
         "exponent near packing), or use fewer twofluid.cells (the rate goes as 1/h^2)";
  throw InputError(m.str());
}

void require_stable_fixed_step(const TwoFluidRun& run, const std::string& source) {
  const IntegratorOptions& o = run.integrator;
  if (!(o.fixed_step > 0.0) || o.method == TimeMethod::cvode_bdf) return;
  const TwoFluidColumn column(run.column);
  const std::vector<double> y = initial_column_state(column, run);
  // ARK-IMEX treats drag and viscosity implicitly: only the transport is explicit.
  const RhsPart part = o.method == TimeMethod::arkode_imex ? RhsPart::transport : RhsPart::all;
  const double radius = gershgorin_radius(column, y, part);
  if (!(o.fixed_step * radius > kExplicitStabilityLimit)) return;
  std::ostringstream m;
  m << std::setprecision(3) << source << ": twofluid.fixed_step = " << o.fixed_step
    << " s is above the stability bound of the explicit "
    << (o.method == TimeMethod::arkode_imex ? "part of arkode-imex (the transport)"
                                            : "method arkode-erk")
    << " on this grid: the Jacobian's Gershgorin radius at the initial state is " << radius
    << " 1/s, and h times it must stay below " << kExplicitStabilityLimit
    << " (the real stability interval of explicit Runge-Kutta methods of order <= 2; "
       "higher orders reach 2.5-2.8); allowed (0, "
    << kExplicitStabilityLimit / radius
    << "] s, or 0 for adaptive steps (recommended unless you study the order)";
  throw InputError(m.str());
}

}  // namespace voidwave::twofluid
