#pragma once
// Internal: a Ceres cost function whose residuals come from a solver run (the twofluid
// model's global linear response, or its time integration), differentiated by central
// differences with a step relative to each parameter. Step choice: truncation error
// ~ step^2 relative, round-off ~ (solver tolerance)/step; at step 1e-3..1e-4 and solver
// tolerances 1e-8..1e-9 both stay below 1e-5 of the derivative. A model that fails at a
// trial point (no uniform state, the integrator gives up) makes Evaluate return false, so
// that Ceres rejects the step and retries a shorter one (STYLE.md habit 4).
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <vector>

#include "solve.hpp"

namespace voidwave::fitting::detail {

using ResidualModel = std::function<void(const std::vector<double>& p, double* residuals)>;

class SolverResidual final : public ceres::CostFunction {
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
    std::vector<double> p(n);
    for (int i = 0; i < n; ++i) p[i] = parameters[i][0];
    try {
      model_(p, residuals);
      if (!jacobians) return true;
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
      for (const std::exception_ptr& e : failed)
        if (e) std::rethrow_exception(e);
      for (int j = 0; j < n; ++j) {
        if (!jacobians[j]) continue;
        const double h = step_ * std::abs(p[j]);
        for (int i = 0; i < m; ++i)
          jacobians[j][i] = (shifted[2 * j][i] - shifted[2 * j + 1][i]) / (2.0 * h);
      }
      return true;
    } catch (const std::exception&) {
      return false;
    }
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
class TangentResidual final : public ceres::CostFunction {
 public:
  TangentResidual(int parameters, int residuals, TangentModel model) : model_(std::move(model)) {
    for (int i = 0; i < parameters; ++i) mutable_parameter_block_sizes()->push_back(1);
    set_num_residuals(residuals);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t n = parameter_block_sizes().size(),
                      m = static_cast<std::size_t>(num_residuals());
    std::vector<double> p(n);
    for (std::size_t i = 0; i < n; ++i) p[i] = parameters[i][0];
    try {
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
      return true;
    } catch (const std::exception&) {
      return false;
    }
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
// Returns the scaled residuals; `values` holds the fit.
inline std::vector<double> solve_solver_cost(std::vector<double>& values, ceres::CostFunction* cost,
                                             const SolverOptions& solver, FitResult& r) {
  ceres::Problem problem;
  add_parameter_blocks(problem, values);
  std::vector<double*> blocks;
  for (double& v : values) blocks.push_back(&v);
  problem.AddResidualBlock(cost, nullptr, blocks);
  return solve_and_estimate(problem, values, solver, true, r);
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
