#pragma once
// Time integration of TwoFluidColumn with SUNDIALS (SUNDIALS examples are the model):
// CVODE BDF (from the CVODES library, which can also carry forward sensitivities) with the
// KLU sparse direct solver and the exact (automatic-differentiation) Jacobian; ARKODE ARKStep IMEX
// (transport explicit, drag/buoyancy/viscosity implicit); ARKODE ERKStep (explicit, for
// comparison). SUNDIALS objects live in RAII wrappers; C++ exceptions never cross the C boundary:
// callbacks catch them, return -1, and the integrator rethrows after the SUNDIALS call. Every
// SUNDIALS call is checked.
#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "voidwave/twofluid/column.hpp"

namespace voidwave::twofluid {

enum class TimeMethod { cvode_bdf, arkode_imex, arkode_erk };
TimeMethod time_method_from_name(std::string_view name);
std::string_view to_string(TimeMethod m);

struct IntegratorOptions {
  TimeMethod method = TimeMethod::cvode_bdf;
  double relative_tolerance = 1e-6;  // [-]
  double absolute_tolerance = 1e-9;  // [same units as phi and v]
  long max_steps = 10'000'000;       // per advance_to call
  // Smallest step [s] before the integrator gives up: the fastest physics here is ~1e-5 s
  // and BDF/IMEX step over stiff relaxation; a sharp initial front (the surface of a bed
  // started as a step) needs ~1e-12 s at tight tolerances. Steps below 1e-14 s mean the
  // solution is heading for an unphysical state (phi -> phi_max) rather than resolving physics.
  double min_step = 1e-14;
  double fixed_step = 0.0;  // ARKODE only: > 0 fixes the step [s] (order studies)
  int arkode_order = 0;     // ARKODE method order; 0: SUNDIALS default
  // true: every right-hand side evaluation polls interrupted() (common/interrupt.hpp) and
  // advance_to throws IntegrationInterrupted at the first after a signal, so that a run
  // stops within one evaluation however long its output interval (run_twofluid).
  bool stop_on_interrupt = false;
  // Set (by another thread) to stop this integration at its next right-hand side: advance_to
  // then throws IntegrationCancelled. The waveform fit ends an evaluation's other model runs
  // once one has failed (the evaluation has failed already). nullptr: never.
  const std::atomic<bool>* cancel = nullptr;
};

// Thrown by advance_to when IntegratorOptions::cancel was set.
class IntegrationCancelled : public std::runtime_error {
 public:
  IntegrationCancelled() : std::runtime_error("integration cancelled") {}
};

// Thrown by advance_to when stop_on_interrupt is set and SIGINT/SIGTERM arrived; the
// integrator is then at an arbitrary step, not at the target: use the last output.
class IntegrationInterrupted : public std::runtime_error {
 public:
  IntegrationInterrupted() : std::runtime_error("integration interrupted by a signal") {}
};

struct IntegratorStats {
  long steps = 0, rhs_evaluations = 0, implicit_rhs_evaluations = 0, jacobian_evaluations = 0,
       linear_setups = 0, nonlinear_iterations = 0, nonlinear_failures = 0, error_test_failures = 0;
};

// Forward sensitivities s_i = dy/dp_i of a cvode-bdf run with respect to n model parameters
// (CVODES, staggered corrector; the steps are chosen for the state alone, the sensitivities'
// error weights are those of |p_i|): columns[i] is the column at p + steps[i] e_i (the same
// run otherwise), initial[i] = dy0/dp_i, scales[i] = |p_i| (or 1 where p_i = 0). The problem
// must outlive the integrator. The sensitivity right-hand side is J(t, y) s_i + df/dp_i: J s_i
// exactly, by automatic differentiation along s_i (TwoFluidColumn::jacobian_times, one rhs
// pass with narrow jets), and df/dp_i by the forward difference (f_{p + δ_i e_i} - f_p) / δ_i,
// δ_i ~ 1e-7 |p_i| (the square root of double round-off: truncation and round-off both near
// 1e-7). A run with two sensitivities costs ~2.2 plain runs (results/waveform-fit-speed/); the
// full coloured Jacobian per (t, y) instead cost 8, and a directional difference
// (f_{p + δ e_i}(y + δ s_i) - f_p(y)) / δ for J s_i stalled the staggered corrector.
struct SensitivityProblem {
  std::vector<const TwoFluidColumn*> columns;
  std::vector<double> steps;
  std::vector<std::vector<double>> initial;
  std::vector<double> scales;
};

class ColumnIntegrator {
 public:
  ColumnIntegrator(const TwoFluidColumn& column, const std::vector<double>& y0, double t0,
                   const IntegratorOptions& options,
                   const SensitivityProblem* sensitivities = nullptr);
  ~ColumnIntegrator();
  ColumnIntegrator(const ColumnIntegrator&) = delete;
  ColumnIntegrator& operator=(const ColumnIntegrator&) = delete;

  // Integrates to t (interpolated output). Throws NumericalError naming the SUNDIALS
  // function, its flag, the time reached and the likely cause.
  void advance_to(double t);
  double time() const;
  const double* state() const;
  std::vector<double> state_copy() const;
  // s_i at time(), with sensitivities (the state()'s layout).
  const double* sensitivity(int i) const;
  IntegratorStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace voidwave::twofluid
