// The solver fits' Ceres cost functions (fitting/src/numeric_cost.hpp): a trial point with a
// parameter at or below zero is a failed evaluation that never reaches the model, and a
// trial step into a region where the model cannot be run costs one evaluation (no Ceres
// bounds, so no projected line search: issue 18's waveform fit spent > 15 min in one); and
// a signal stops a fit at once (FitInterrupted), which a fit of whole model runs needs.
#include "numeric_cost.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <stdexcept>
#include <vector>

#include "voidwave/common/interrupt.hpp"
#include "voidwave/fitting/fit.hpp"

namespace voidwave::fitting {
namespace {

// r = (p0 - 3, p1 - 0.5): the least-squares point is (3, 0.5), but the "model" cannot be run
// beyond p0 = 2.5 (it throws, as a twofluid run that jams against the piston does).
constexpr double kRunnable = 2.5;
void model(const std::vector<double>& p, double* r, double* const* jac, int& runs) {
  ++runs;
  if (p[0] > kRunnable) throw std::runtime_error("the model cannot be run here");
  r[0] = p[0] - 3.0, r[1] = p[1] - 0.5;
  if (jac) {
    if (jac[0]) jac[0][0] = 1.0, jac[0][1] = 0.0;
    if (jac[1]) jac[1][0] = 0.0, jac[1][1] = 1.0;
  }
}

TEST(NumericCost, NonPositiveTrialPointsFailWithoutRunningTheModel) {
  int runs = 0;
  detail::TangentResidual tangent(
      2, 2,
      [&](const std::vector<double>& p, double* r, double* const* j) { model(p, r, j, runs); });
  detail::SolverResidual differences(
      2, 2, [&](const std::vector<double>& p, double* r) { model(p, r, nullptr, runs); }, 1e-3);
  double residuals[2];
  for (const std::vector<double>& p :
       {std::vector<double>{1.0, 0.0}, {1.0, -0.2}, {0.0, 0.3}, {-1.0, 0.3}}) {
    const double* blocks[] = {&p[0], &p[1]};
    EXPECT_FALSE(tangent.Evaluate(blocks, residuals, nullptr));
    EXPECT_FALSE(differences.Evaluate(blocks, residuals, nullptr));
  }
  EXPECT_EQ(runs, 0);
  const std::vector<double> p{1.0, 0.3};
  const double* blocks[] = {&p[0], &p[1]};
  ASSERT_TRUE(tangent.Evaluate(blocks, residuals, nullptr));
  EXPECT_DOUBLE_EQ(residuals[0], -2.0);
  EXPECT_DOUBLE_EQ(residuals[1], 0.3 - 0.5);
  ASSERT_TRUE(differences.Evaluate(blocks, residuals, nullptr));
  EXPECT_EQ(runs, 2);  // one each
}

// Central differences at a point whose upper neighbour the model cannot run: that column is
// taken one-sided (exact here: the model is linear), the failure counted.
TEST(NumericCost, ADifferenceAcrossTheModelsEdgeIsTakenOneSided) {
  int runs = 0;
  detail::SolverResidual differences(
      2, 2, [&](const std::vector<double>& p, double* r) { model(p, r, nullptr, runs); }, 1e-3);
  const std::vector<double> p{kRunnable * (1.0 - 1e-4), 0.3};
  const double* blocks[] = {&p[0], &p[1]};
  double residuals[2], d0[2], d1[2];
  double* jacobians[] = {d0, d1};
  ASSERT_TRUE(differences.Evaluate(blocks, residuals, jacobians));
  EXPECT_NEAR(d0[0], 1.0, 1e-9);
  EXPECT_NEAR(d0[1], 0.0, 1e-12);
  EXPECT_NEAR(d1[0], 0.0, 1e-12);
  EXPECT_NEAR(d1[1], 1.0, 1e-9);
  EXPECT_EQ(differences.failures(), 1);
  EXPECT_EQ(differences.last_failure(), "the model cannot be run here");
}

TEST(NumericCost, AFailedTrialStepCostsOneModelRun) {
  int runs = 0;
  std::vector<double> values{1.0, 1.0};
  FitResult r =
      detail::empty_result(FitMethod::waveform, ClosureFamily("linear", "constant", 0.6), values);
  SolverOptions o = kSolverFitTolerances;
  int iterations = 0;
  o.on_iteration = [&](const SolverOptions::Iteration&) { ++iterations; };
  detail::solve_solver_cost(
      values,
      new detail::TangentResidual(2, 2,
                                  [&](const std::vector<double>& p, double* res, double* const* j) {
                                    model(p, res, j, runs);
                                  }),
      o, r);
  // The fit ends at the edge of the runnable region, to the parameter tolerance (1e-4
  // relative step): the trust region shrinks after each failed trial (and with it the step
  // in p1, which Levenberg-Marquardt scales alike: p1 stops short of 0.5).
  EXPECT_GT(values[0], kRunnable * (1.0 - 1e-3));
  EXPECT_LE(values[0], kRunnable);
  EXPECT_GT(values[1], 0.5);
  EXPECT_LT(values[1], 0.7);
  // One model run per reported iteration (the start, then each trial point; an accepted
  // point's Jacobian comes from the same run), one for the last trial, which stops the fit
  // unreported, and one at the solution for the covariance when that trial was elsewhere.
  // With Ceres bounds, a projected line search adds runs to every iteration whose full step
  // fails (this problem: 20 runs in 3 reported iterations).
  EXPECT_LE(runs, iterations + 2);
  // ... and the fit says that it stopped at the model's edge.
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("could not be run by the model (the last: the model cannot "
                                   "be run here)"),
            std::string::npos)
      << r.warnings.back();
}

TEST(NumericCost, ASignalStopsTheFitWithoutAnotherModelRun) {
  int runs = 0;
  std::vector<double> values;
  FitResult r = detail::empty_result(FitMethod::response, ClosureFamily("linear", "constant", 0.6),
                                     {1.0, 1.0});
  auto fit = [&](const SolverOptions& o) {
    values = {1.0, 1.0};
    detail::solve_solver_model(
        values, 2, [&](const std::vector<double>& p, double* res) { model(p, res, nullptr, runs); },
        1e-3, o, r);
  };
  request_interrupt(SIGINT);  // before the fit: not one model run
  EXPECT_THROW(fit(kSolverFitTolerances), FitInterrupted);
  clear_interrupt();
  EXPECT_EQ(runs, 0);
  EXPECT_EQ(values, (std::vector<double>{1.0, 1.0}));
  // During the fit, after its first iteration: no model run after the signal.
  SolverOptions o = kSolverFitTolerances;
  int runs_at_signal = -1;
  o.on_iteration = [&](const SolverOptions::Iteration& i) {
    if (i.number == 1) request_interrupt(SIGTERM), runs_at_signal = runs;
  };
  EXPECT_THROW(fit(o), FitInterrupted);
  clear_interrupt();
  EXPECT_GT(runs_at_signal, 0);
  EXPECT_EQ(runs, runs_at_signal);
}

}  // namespace
}  // namespace voidwave::fitting
