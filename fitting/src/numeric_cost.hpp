#pragma once
// Internal: a Ceres cost function whose residuals come from a solver run (the twofluid
// model's global linear response, or its time integration), differentiated by central
// differences with a step relative to each parameter. Step choice: truncation error
// ~ step^2 relative, round-off ~ (solver tolerance)/step; at step 1e-3..1e-4 and solver
// tolerances 1e-8..1e-9 both stay below 1e-5 of the derivative. A model that fails at a
// trial point (no uniform state, the integrator gives up) makes Evaluate return false, so
// that Ceres rejects the step and retries a shorter one (STYLE.md habit 4); so does a trial
// point with a parameter at or below zero (every family's parameters are positive): that is
// how these fits keep them positive without Ceres bounds (solve_solver_cost); and every
// evaluation after SIGINT or SIGTERM (solve() then throws FitInterrupted).
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "solve.hpp"
#include "voidwave/common/interrupt.hpp"

namespace voidwave::fitting::detail {

using ResidualModel = std::function<void(const std::vector<double>& p, double* residuals)>;

inline bool all_positive(const std::vector<double>& p) {
  return std::all_of(p.begin(), p.end(), [](double x) { return x > 0.0; });
}

// What both cost functions do around their model runs: refuse a point with a parameter at
// or below zero, and every point after a signal; count the trial points whose model run
// failed, for the fit's warning (solve_solver_cost).
class ModelFailures {
 public:
  int failures() const { return failures_; }
  const std::string& last_failure() const { return last_failure_; }

 protected:
  // Ceres' parameter blocks (size 1 each) as one vector.
  static std::vector<double> point(double const* const* parameters, std::size_t n) {
    std::vector<double> p(n);
    for (std::size_t i = 0; i < n; ++i) p[i] = parameters[i][0];
    return p;
  }
  // Evaluate's answer: false for a refused point, or if `evaluate` (the model runs at p)
  // threw.
  template <class F>
  bool evaluate_at(const std::vector<double>& p, F&& evaluate) const {
    if (!all_positive(p) || interrupted()) return false;
    try {
      evaluate();
      return true;
    } catch (const std::exception& e) {
      record_failure(e);
      return false;
    }
  }
  void record_failure(const std::exception& e) const {
    if (interrupted()) return;
    ++failures_;
    last_failure_ = e.what();
  }
  void record_failure(const std::exception_ptr& e) const {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& x) {
      record_failure(x);
    } catch (...) {
    }
  }

 private:
  mutable int failures_ = 0;
  mutable std::string last_failure_;
};

class SolverResidual final : public ceres::CostFunction, public ModelFailures {
 public:
  // threads > 1: the 2n perturbed model runs of a Jacobian go side by side (OpenMP), for a
  // model that is safe to call concurrently (the waveform fit's time integrations).
  SolverResidual(int parameters, int residuals, ResidualModel model, double relative_step,
                 int threads = 1)
      : model_(std::move(model)), step_(relative_step), threads_(threads) {
    for (int i = 0; i < parameters; ++i) mutable_parameter_block_sizes()->push_back(1);
    set_num_residuals(residuals);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = static_cast<int>(parameter_block_sizes().size()), m = num_residuals();
    const std::vector<double> p = point(parameters, static_cast<std::size_t>(n));
    return evaluate_at(p, [&] {
      model_(p, residuals);
      if (!jacobians) return;
      // Run k: parameter k / 2, plus (k even) or minus (k odd) its step.
      std::vector<std::vector<double>> shifted(2 * static_cast<std::size_t>(n));
      std::vector<std::exception_ptr> failed(shifted.size());
#pragma omp parallel for num_threads(threads_) schedule(dynamic)
      for (int k = 0; k < 2 * n; ++k) {
        const int j = k / 2;
        if (!jacobians[j]) continue;
        try {
          std::vector<double> q = p;
          q[j] = p[j] + (k % 2 == 0 ? 1.0 : -1.0) * step_ * std::abs(p[j]);
          shifted[k].resize(m);
          model_(q, shifted[k].data());
        } catch (...) {
          failed[k] = std::current_exception();
        }
      }
      // A column whose run on one side failed (a point next to the edge of what the model
      // can run, which Ceres may well accept: the quick study's response fit) is taken
      // one-sided, to O(step) instead of O(step^2); only both sides failing fails it.
      for (int j = 0; j < n; ++j) {
        if (!jacobians[j]) continue;
        const double h = step_ * std::abs(p[j]);
        const bool up = !failed[2 * j], down = !failed[2 * j + 1];
        if (!up && !down) std::rethrow_exception(failed[2 * j]);
        const double* plus = up ? shifted[2 * j].data() : residuals;
        const double* minus = down ? shifted[2 * j + 1].data() : residuals;
        const double width = (up && down ? 2.0 : 1.0) * h;
        for (int i = 0; i < m; ++i) jacobians[j][i] = (plus[i] - minus[i]) / width;
        if (!up || !down) record_failure(up ? failed[2 * j + 1] : failed[2 * j]);
      }
    });
  }

 private:
  ResidualModel model_;
  double step_;
  int threads_;
};

// A model that gives its own derivatives: residuals at p and, where jacobians[j] is not
// null, d residuals / d p_j into it (the waveform fit's forward sensitivities).
using TangentModel =
    std::function<void(const std::vector<double>& p, double* residuals, double* const* jacobians)>;

// Ceres asks for the residuals alone at a trial point and, once the step is accepted, for
// the residuals and Jacobian at the same point again. A tangent model gives both from one
// run (the sensitivities cost ~1.2 plain runs more, results/waveform-fit-speed/), so every
// evaluation computes both and the last is kept: an accepted step's Jacobian (and the
// covariance's, at the end) is then free, and every cost Ceres compares comes from the same
// kind of run (a run with sensitivities may take other steps than a plain one).
class TangentResidual final : public ceres::CostFunction, public ModelFailures {
 public:
  TangentResidual(int parameters, int residuals, TangentModel model) : model_(std::move(model)) {
    for (int i = 0; i < parameters; ++i) mutable_parameter_block_sizes()->push_back(1);
    set_num_residuals(residuals);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t n = parameter_block_sizes().size(),
                      m = static_cast<std::size_t>(num_residuals());
    const std::vector<double> p = point(parameters, n);
    return evaluate_at(p, [&] {
      if (p != cached_p_) {
        cached_p_.clear();
        cached_residuals_.resize(m);
        cached_jacobian_.assign(n, std::vector<double>(m));
        std::vector<double*> columns;
        for (auto& c : cached_jacobian_) columns.push_back(c.data());
        model_(p, cached_residuals_.data(), columns.data());
        cached_p_ = p;
      }
      std::copy(cached_residuals_.begin(), cached_residuals_.end(), residuals);
      for (std::size_t j = 0; jacobians && j < n; ++j)
        if (jacobians[j])
          std::copy(cached_jacobian_[j].begin(), cached_jacobian_[j].end(), jacobians[j]);
    });
  }

 private:
  TangentModel model_;
  // The last evaluation (Ceres calls a cost function from one thread at a time here: one
  // residual block).
  mutable std::vector<double> cached_p_, cached_residuals_;
  mutable std::vector<std::vector<double>> cached_jacobian_;
};

// The fits whose model is a solver (response, waveform): one residual block `cost` over
// `values`, then solve_and_estimate (solve.hpp) with the covariance inflated by the misfit.
// Returns the scaled residuals; `values` holds the fit. No Ceres bounds: on a bounded
// problem Ceres runs a projected line search every iteration, up to 20 cost evaluations,
// here whole model runs (the full study's waveform fit spent > 15 min in one, on points no
// better than the iterate, issue 18), for a bound (1e-6 of the start) that never binds; the
// cost functions refuse non-positive points instead, and a worse or failed trial step costs
// one evaluation and shrinks the trust region.
// A fit during which trial points failed in the model gets a warning: near the solution that
// means the fit sits at the edge of the parameters the model can run (the full study's
// waveform fit: the U = 0.018 m/s, 3 Hz bed jams at phi_max against the piston below a
// contact scale, issue 18), where the cost need not have a minimum.
template <class Cost>
std::vector<double> solve_solver_cost(std::vector<double>& values, Cost* cost,
                                      const SolverOptions& solver, FitResult& r) {
  ceres::Problem problem;
  for (double& v : values) problem.AddParameterBlock(&v, 1);
  std::vector<double*> blocks;
  for (double& v : values) blocks.push_back(&v);
  problem.AddResidualBlock(cost, nullptr, blocks);  // the problem owns it
  std::vector<double> residuals = solve_and_estimate(problem, values, solver, true, r);
  if (cost->failures() > 0)
    r.warnings.push_back(
        std::to_string(cost->failures()) +
        " trial point(s) of the fit could not be run by the model (the last: " +
        cost->last_failure() +
        "); if they lie next to the solution, the fit stops at the edge of the parameters the "
        "model can run rather than at a minimum of the cost, and the standard errors do not "
        "describe the side beyond it");
  return residuals;
}

// ... with central differences of `model`.
inline std::vector<double> solve_solver_model(std::vector<double>& values, int residuals,
                                              ResidualModel model, double relative_step,
                                              const SolverOptions& solver, FitResult& r,
                                              int threads = 1) {
  return solve_solver_cost(values,
                           new SolverResidual(static_cast<int>(values.size()), residuals,
                                              std::move(model), relative_step, threads),
                           solver, r);
}

}  // namespace voidwave::fitting::detail
