#pragma once
// Internal: the one Ceres solve and uncertainty estimate all three fits share.
#include <ceres/ceres.h>

#include <vector>

#include "voidwave/fitting/fit.hpp"

namespace voidwave::fitting::detail {

// `values[i]` is parameter block i (size 1) of `problem`; residuals are already divided by
// their noise scale. Solves; throws NumericalError (naming the method and Ceres' report)
// unless Ceres converged; fills r.values, standard errors, covariance and correlation (Ceres
// Covariance, times max(1, reduced chi^2) when `inflate` — the noise scale was an
// estimate), determined flags with a warning per undetermined parameter, and the
// iteration and cost fields of r.residuals. Returns the raw (loss-free) scaled residuals.
std::vector<double> solve_and_estimate(ceres::Problem& problem, std::vector<double>& values,
                                       const SolverOptions& options, bool inflate, FitResult& r);

// Lower bound 1e-6 x the starting value on every parameter (every family's are positive): the
// stress fit's. The solver fits have no bounds (a bounded problem costs them a projected line
// search of whole model runs); their cost functions refuse non-positive points
// (numeric_cost.hpp).
void add_parameter_blocks(ceres::Problem& problem, std::vector<double>& values);

FitResult empty_result(FitMethod method, const ClosureFamily& family,
                       const std::vector<double>& initial);

void check_options(const SolverOptions& o);

// A TOML float and an array of them, the shortest text that reads back as each (result.cpp).
std::string toml_float(double x);
std::string toml_numbers(const std::vector<double>& v);

// The run with the family's closures at p and its uniform phi0 at U (the solver-based fits'
// trial model).
twofluid::TwoFluidRun run_with_closures(const twofluid::TwoFluidRun& run,
                                        const ClosureFamily& family, const std::vector<double>& p);
void check_initial(const ClosureFamily& family, const std::vector<double>& initial);

}  // namespace voidwave::fitting::detail
