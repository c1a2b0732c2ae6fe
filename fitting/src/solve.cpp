#include "solve.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"

namespace voidwave::fitting::detail {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string number(double x) {
  std::ostringstream s;
  s << std::setprecision(4) << x;
  return s.str();
}

// Parameters along the (numerically) null directions of the scaled Jacobian: what the
// data cannot fix at all (Ceres Covariance refuses a rank-deficient problem).
std::vector<bool> null_space_parameters(ceres::Problem& problem, const std::vector<double*>& blocks,
                                        const std::vector<double>& values) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) j(row, crs.cols[k]) = crs.values[k];
  for (int c = 0; c < j.cols(); ++c)
    j.col(c) *= std::abs(values[c]) > 0.0 ? std::abs(values[c]) : 1.0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  std::vector<bool> null(values.size(), false);
  for (int i = 0; i < s.size(); ++i)
    if (!(s[i] > 1e-8 * s[0]))  // cond > 1e8: below double-precision covariance accuracy
      for (int c = 0; c < j.cols(); ++c)
        if (std::abs(svd.matrixV()(c, i)) > 0.1) null[c] = true;
  return null;
}
// SolverOptions::on_iteration (when set) as a Ceres iteration callback; it stops the solve
// only on SIGINT or SIGTERM (solve() then throws FitInterrupted).
class IterationReport final : public ceres::IterationCallback {
 public:
  explicit IterationReport(const std::function<void(const SolverOptions::Iteration&)>& report)
      : report_(report) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (report_)
      report_(
          {s.iteration, s.cost, s.step_norm, s.iteration_time_in_seconds, s.step_is_successful});
    return interrupted() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<void(const SolverOptions::Iteration&)>& report_;
};
}  // namespace

void check_options(const SolverOptions& o) {
  std::string error;
  if (!o.is_valid(&error)) throw InputError(error);
}

void check_initial(const ClosureFamily& family, const std::vector<double>& initial) {
  const std::vector<std::string> keys = family.parameter_keys();
  if (initial.size() != keys.size())
    throw InputError("fit: " + std::to_string(initial.size()) + " starting values for the " +
                     std::to_string(keys.size()) + " parameters of the family (" +
                     family.pressure_name() + ", " + family.viscosity_name() + ")");
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (!(initial[i] > 0.0) || !std::isfinite(initial[i]))
      throw InputError("fit: starting value " + keys[i] + " = " + number(initial[i]) +
                       " is out of range: allowed (0, inf)");
}

FitResult empty_result(FitMethod method, const ClosureFamily& family,
                       const std::vector<double>& initial) {
  check_initial(family, initial);
  FitResult r{method,  family,  family.parameter_keys(),
              initial, initial, {},
              {},      {},      {},
              {},      {},      {},
              {},      {},      {},
              0.0,     0.0,     {},
              {},      {},      {},
              {}};
  return r;
}

void add_parameter_blocks(ceres::Problem& problem, std::vector<double>& values) {
  for (double& v : values) {
    problem.AddParameterBlock(&v, 1);
    // Strictly positive: every family's parameters are, and a relative finite-difference
    // step needs a non-zero value. 1e-6 of the start is far below any plausible value.
    problem.SetParameterLowerBound(&v, 0, 1e-6 * v);
  }
}

namespace {

// Ceres on the problem; the iterations and the termination into r. NumericalError unless it
// converged (or stopped at the iteration limit with o.keep_at_iteration_limit: a warning).
void solve(ceres::Problem& problem, const SolverOptions& o, FitResult& r) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.minimizer_progress_to_stdout = o.verbose;
  so.logging_type = o.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  so.num_threads = 1;
  IterationReport report(o.on_iteration);
  so.callbacks.push_back(&report);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (interrupted())
    throw FitInterrupted("the " + to_string(r.method) + " fit was stopped by " +
                         interrupt_signal_name() + " after " +
                         std::to_string(summary.iterations.size() - 1) +
                         " iterations; nothing written: run the same command again to start "
                         "it over");
  r.residuals.iterations = static_cast<int>(summary.iterations.size()) - 1;
  r.residuals.initial_cost = summary.initial_cost;
  r.residuals.final_cost = summary.final_cost;
  r.residuals.termination = ceres::TerminationTypeToString(summary.termination_type);
  if (summary.termination_type == ceres::NO_CONVERGENCE && o.keep_at_iteration_limit) {
    r.converged = false;
    r.warnings.push_back("not converged: stopped at the iteration limit of " +
                         std::to_string(o.max_iterations) + " (--max-iterations) with cost " +
                         number(summary.final_cost) + " (from " + number(summary.initial_cost) +
                         "): the values are the last iterate, not a minimum; raise the limit");
  } else if (summary.termination_type != ceres::CONVERGENCE) {
    std::ostringstream m;
    m << "the " << to_string(r.method) << " fit did not converge (" << r.residuals.termination
      << " after " << r.residuals.iterations << " iterations, cost " << summary.initial_cost
      << " -> " << summary.final_cost << "): " << summary.message
      << "; no closures file written. Check the starting values and the family, or raise the "
         "iteration limit";
    throw NumericalError(m.str());
  }
}

// The residuals at the solution without the loss function, their count and reduced chi^2
// into r; `factor`: the covariance's inflation, chi^2/dof when `inflate` (at least 1).
std::vector<double> final_residuals(ceres::Problem& problem, const std::vector<double*>& blocks,
                                    bool inflate, FitResult& r, double& factor) {
  const int n = static_cast<int>(blocks.size());
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = false;
  std::vector<double> residuals;
  problem.Evaluate(eo, nullptr, &residuals, nullptr, nullptr);
  double chi2 = 0.0;
  for (double x : residuals) chi2 += x * x;
  const int dof = std::max<int>(1, static_cast<int>(residuals.size()) - n);
  r.residuals.count = static_cast<int>(residuals.size());
  r.residuals.reduced_chi_square = chi2 / dof;
  factor = inflate ? std::max(1.0, r.residuals.reduced_chi_square) : 1.0;
  // Fits with stated data errors: chi^2/dof > 4 is beyond any noise fluctuation for dof >= 10
  // (its spread is sqrt(2/dof)): the model does not describe the data within their errors.
  if (inflate && r.residuals.reduced_chi_square > 4.0)
    r.warnings.push_back(
        "reduced chi^2 = " + number(r.residuals.reduced_chi_square) +
        ": the model misses the data by more than their errors (systematic misfit); the standard "
        "errors are inflated by sqrt(chi^2) but do not bound a model error");

  return residuals;
}

// The values, which of them the data determine, their covariance (times `factor`),
// standard errors and correlations into r.
void estimate_errors(ceres::Problem& problem, const std::vector<double*>& blocks,
                     const std::vector<double>& values, double factor, const SolverOptions& o,
                     FitResult& r) {
  const int n = static_cast<int>(values.size());
  r.values = values;
  r.determined.assign(n, true);
  for (int i = 0; i < n; ++i)
    if (!(values[i] > 1.000001e-6 * r.initial[i])) {
      r.determined[i] = false;
      r.warnings.push_back(
          r.keys[i] +
          " ended at its lower bound (1e-6 of the start): not determined by these data");
    }
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = 0;  // a rank-deficient problem fails, it is not silently truncated
  std::vector<const double*> free;
  auto compute = [&](std::vector<bool>& usable, Eigen::MatrixXd& cov) {
    free.clear();
    for (int i = 0; i < n; ++i) {
      if (usable[i])
        free.push_back(blocks[i]);
      else
        problem.SetParameterBlockConstant(blocks[i]);
    }
    ceres::Covariance covariance(co);
    if (free.empty() || !covariance.Compute(free, &problem)) return false;
    Eigen::MatrixXd c(free.size(), free.size());
    covariance.GetCovarianceMatrixInTangentSpace(free, c.data());
    cov = Eigen::MatrixXd::Constant(n, n, kNaN);
    for (int a = 0, ia = 0; a < n; ++a) {
      if (!usable[a]) continue;
      for (int b = 0, ib = 0; b < n; ++b) {
        if (!usable[b]) continue;
        cov(a, b) = c(ia, ib) * factor;
        ++ib;
      }
      ++ia;
    }
    return true;
  };
  // Null directions first (Ceres Covariance refuses a rank-deficient problem), then the
  // covariance of the rest.
  std::vector<bool> usable = r.determined;
  const std::vector<bool> null = null_space_parameters(problem, blocks, values);
  for (int i = 0; i < n; ++i)
    if (null[i] && usable[i]) {
      usable[i] = false;
      r.warnings.push_back(
          r.keys[i] +
          " is not determined: it lies along a null direction of the Jacobian (the "
          "data do not constrain it, or only in a fixed combination with another parameter)");
    }
  Eigen::MatrixXd cov;
  if (!compute(usable, cov)) {
    for (int i = 0; i < n; ++i) usable[i] = false;
    cov = Eigen::MatrixXd::Constant(n, n, kNaN);
    r.warnings.push_back("Ceres Covariance failed: no parameter has a reliable uncertainty");
  }
  for (double* b : blocks) problem.SetParameterBlockVariable(b);
  r.covariance = cov;
  r.standard_errors.assign(n, kNaN);
  r.correlation = Eigen::MatrixXd::Constant(n, n, kNaN);
  for (int i = 0; i < n; ++i) {
    r.determined[i] = usable[i];
    if (!usable[i]) continue;
    r.standard_errors[i] = std::sqrt(cov(i, i));
    if (!(r.standard_errors[i] < o.identifiability_limit * std::abs(values[i]))) {
      r.determined[i] = false;
      r.warnings.push_back(r.keys[i] + " is not determined: standard error " +
                           number(r.standard_errors[i]) + " exceeds " +
                           number(o.identifiability_limit) + " of its value " + number(values[i]));
    }
  }
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if (usable[a] && usable[b])
        r.correlation(a, b) = cov(a, b) / std::sqrt(cov(a, a) * cov(b, b));
}

}  // namespace

std::vector<double> solve_and_estimate(ceres::Problem& problem, std::vector<double>& values,
                                       const SolverOptions& o, bool inflate, FitResult& r) {
  solve(problem, o, r);
  std::vector<double*> blocks;
  for (double& v : values) blocks.push_back(&v);
  double factor = 1.0;
  std::vector<double> residuals = final_residuals(problem, blocks, inflate, r, factor);
  estimate_errors(problem, blocks, values, factor, o, r);
  return residuals;
}

twofluid::TwoFluidRun run_with_closures(const twofluid::TwoFluidRun& run,
                                        const ClosureFamily& family, const std::vector<double>& p) {
  twofluid::TwoFluidRun r = run;
  r.column.closures = family.apply(r.column.closures, p.data());
  r.uniform_solid_fraction = twofluid::uniform_solid_fraction(
      r.column.suspension, r.column.closures, r.column.superficial_velocity);
  return r;
}

}  // namespace voidwave::fitting::detail
