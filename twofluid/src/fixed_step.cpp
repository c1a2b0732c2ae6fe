// The up-front refusal of an explicit fixed step above the stability bound (run.hpp:
// require_stable_fixed_step; issue 19).
#include <algorithm>
#include <cmath>
#include <limits>
#include <iomanip>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave {

double gershgorin_radius(const TwoFluidColumn& column, const std::vector<double>& y,
                         RhsPart part) {
  const std::vector<int>& starts = column.jacobian_column_starts();
  const std::vector<int>& rows = column.jacobian_row_indices();
  std::vector<double> values(rows.size());
  if (column.jacobian(0.0, y.data(), values.data(), part) != 0)
    return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> row_sum(column.size(), 0.0);
  for (int j = 0; j + 1 < static_cast<int>(starts.size()); ++j)
    for (int k = starts[j]; k < starts[j + 1]; ++k) row_sum[rows[k]] += std::abs(values[k]);
  return *std::max_element(row_sum.begin(), row_sum.end());
}

void require_stable_fixed_step(const TwoFluidRun& run, const std::string& source) {
  const IntegratorOptions& o = run.integrator;
  if (!(o.fixed_step > 0.0) || o.method == TimeMethod::cvode_bdf) return;
  const TwoFluidColumn column(run.column);
  const std::vector<double> y =
      run.column.boundary == Boundary::periodic
          ? column.cosine_state(run.uniform_solid_fraction, run.initial_amplitude,
                                run.initial_mode)
          : column.bed_state(run.uniform_solid_fraction, run.solid_height);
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

}  // namespace voidwave
