#include "voidwave/twofluid/integrator.hpp"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include "voidwave/common/enum_names.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"

namespace voidwave::twofluid {

// ARKODE's limit on the step's retries for the phi >= 0 constraint (default 10), raised as
// the error-test limit is below: a step beside an emptying cell may need more (found by
// tests/stress: ARK-IMEX and ERK runs stopped with flag -19, ARK_CONSTR_FAIL).
constexpr int kMaxConstraintFails = 50;

namespace {
constexpr EnumNames<TimeMethod, 3> kTimeMethodNames{{{TimeMethod::cvode_bdf, "cvode-bdf"},
                                                     {TimeMethod::arkode_imex, "arkode-imex"},
                                                     {TimeMethod::arkode_erk, "arkode-erk"}}};
}  // namespace

TimeMethod time_method_from_name(std::string_view name) {
  if (const auto m = value_of(kTimeMethodNames, name)) return *m;
  throw InputError("unknown time method '" + std::string(name) + "'");
}

std::string_view to_string(TimeMethod m) { return name_of(kTimeMethodNames, m); }

struct ColumnIntegrator::Impl {
  const TwoFluidColumn& column;
  IntegratorOptions options;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix jac = nullptr;
  SUNLinearSolver ls = nullptr;
  void* mem = nullptr;
  const SensitivityProblem* sensitivities = nullptr;
  N_Vector constraints = nullptr;  // phi >= 0 (1.0), v free (0.0)
  N_Vector* ys = nullptr;          // the sensitivities (initial, then at t)
  int sensitivity_count = 0;
  double t = 0.0;
  std::exception_ptr pending;  // an exception caught in a callback, rethrown after the call

  explicit Impl(const TwoFluidColumn& c, const IntegratorOptions& o) : column(c), options(o) {}
  ~Impl() {
    if (mem) {
      if (options.method == TimeMethod::cvode_bdf)
        CVodeFree(&mem);
      else if (options.method == TimeMethod::arkode_imex)
        ARKStepFree(&mem);
      else
        ERKStepFree(&mem);
    }
    if (ys) N_VDestroyVectorArray(ys, sensitivity_count);
    if (ls) SUNLinSolFree(ls);
    if (jac) SUNMatDestroy(jac);
    if (constraints) N_VDestroy(constraints);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  void check(int flag, const char* function) const {
    if (flag >= 0) return;
    std::ostringstream m;
    m << function << " failed with flag " << flag << " at t = " << t << " s";
    throw NumericalError(m.str());
  }

  template <class F>
  int guarded(F&& f) {
    try {
      return f();
    } catch (...) {
      pending = std::current_exception();
      return -1;
    }
  }

  int rhs(double tt, N_Vector yy, N_Vector ydot, RhsPart part) {
    if (options.stop_on_interrupt && interrupted()) {
      pending = std::make_exception_ptr(IntegrationInterrupted());
      return -1;  // unrecoverable: SUNDIALS returns at once
    }
    if (options.cancel && options.cancel->load(std::memory_order_relaxed)) {
      pending = std::make_exception_ptr(IntegrationCancelled());
      return -1;
    }
    return guarded(
        [&] { return column.rhs(tt, N_VGetArrayPointer(yy), N_VGetArrayPointer(ydot), part); });
  }

  // SensitivityProblem's right-hand sides, all n at once: J(t, y) s_i exactly by narrow jets
  // (TwoFluidColumn::jacobian_times), plus df/dp_i = (f_{p + δ_i e_i}(t, y) - f_p(t, y)) / δ_i.
  // The staggered corrector calls this several times at one (t, y) with new s_i: df/dp is
  // kept for it.
  std::vector<double> cached_y, parameter_rates;
  double cached_t = std::nan("");
  std::vector<const double*> directions;  // s_i of the current call (kept: no allocation)
  std::vector<double*> products;          // where J s_i + df/dp_i go
  int sensitivity_rhs(int n, double tt, N_Vector yy, N_Vector ydot, N_Vector* yS, N_Vector* ySdot) {
    return guarded([&] {
      const std::size_t size = static_cast<std::size_t>(N_VGetLength(yy));
      const double* y0 = N_VGetArrayPointer(yy);
      const double* f0 = N_VGetArrayPointer(ydot);
      if (!(tt == cached_t) || cached_y.size() != size ||
          !std::equal(y0, y0 + size, cached_y.begin())) {
        parameter_rates.resize(size * static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
          double* rate = parameter_rates.data() + size * static_cast<std::size_t>(i);
          const int flag =
              sensitivities->columns[static_cast<std::size_t>(i)]->rhs(tt, y0, rate, RhsPart::all);
          if (flag != 0) return flag;
          const double d = sensitivities->steps[static_cast<std::size_t>(i)];
          for (std::size_t k = 0; k < size; ++k) rate[k] = (rate[k] - f0[k]) / d;
        }
        cached_y.assign(y0, y0 + size), cached_t = tt;
      }
      directions.resize(static_cast<std::size_t>(n));
      products.resize(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        directions[static_cast<std::size_t>(i)] = N_VGetArrayPointer(yS[i]);
        products[static_cast<std::size_t>(i)] = N_VGetArrayPointer(ySdot[i]);
      }
      const int flag =
          column.jacobian_times(tt, y0, n, directions.data(), products.data(), RhsPart::all);
      if (flag != 0) return flag;
      for (int i = 0; i < n; ++i) {
        const double* rate = parameter_rates.data() + size * static_cast<std::size_t>(i);
        double* o = products[static_cast<std::size_t>(i)];
        for (std::size_t k = 0; k < size; ++k) o[k] += rate[k];
      }
      return 0;
    });
  }

  int jacobian(double tt, N_Vector yy, SUNMatrix J, RhsPart part) {
    return guarded([&] {
      const auto& cp = column.jacobian_column_starts();
      const auto& ri = column.jacobian_row_indices();
      sunindextype* ptr = SUNSparseMatrix_IndexPointers(J);
      sunindextype* idx = SUNSparseMatrix_IndexValues(J);
      for (std::size_t k = 0; k < cp.size(); ++k) ptr[k] = cp[k];
      for (std::size_t k = 0; k < ri.size(); ++k) idx[k] = ri[k];
      return column.jacobian(tt, N_VGetArrayPointer(yy), SUNSparseMatrix_Data(J), part);
    });
  }
};

namespace {
using Impl = ColumnIntegrator::Impl;

// Where the last accepted state is extreme, for failure messages: the smallest and largest
// phi and the largest |v| with their cells and heights (piston frame), or the first
// non-finite value.
std::string state_summary(const TwoFluidColumn& c, const double* y, double t) {
  std::ostringstream m;
  int lo = 0, hi = 0, fast = 0;
  for (int i = 0; i < c.cells(); ++i) {
    for (int q = 0; q < 2; ++q)
      if (!std::isfinite(y[2 * i + q])) {
        m << "the state at t = " << t << " s has " << (q == 0 ? "phi" : "v") << " = "
          << y[2 * i + q] << " in cell " << i << " (z = " << (q == 0 ? c.cell_centre(i) : c.face(i))
          << " m)";
        return m.str();
      }
    if (y[2 * i] < y[2 * lo]) lo = i;
    if (y[2 * i] > y[2 * hi]) hi = i;
    if (std::abs(y[2 * i + 1]) > std::abs(y[2 * fast + 1])) fast = i;
  }
  m << "the last accepted state (t = " << t << " s) has phi from " << y[2 * lo] << " (cell " << lo
    << ", z = " << c.cell_centre(lo) << " m) to " << y[2 * hi] << " (cell " << hi
    << ", z = " << c.cell_centre(hi) << " m) and its largest |v| = " << std::abs(y[2 * fast + 1])
    << " m/s at z = " << c.face(fast) << " m";
  return m.str();
}
// A step the phi >= 0 constraint could not accept (ARK_CONSTR_FAIL, CV_CONSTR_FAIL): the cell
// that the rate at the last accepted state empties fastest, phi / (-dphi/dt).
std::string fastest_emptying(const TwoFluidColumn& c, const double* y, double t) {
  std::vector<double> rate(static_cast<std::size_t>(c.size()));
  if (c.rhs(t, y, rate.data()) != 0) return "";
  int worst = -1;
  double shortest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < c.cells(); ++i)
    if (rate[2 * i] < 0.0 && y[2 * i] / -rate[2 * i] < shortest)
      shortest = y[2 * i] / -rate[2 * i], worst = i;
  if (worst < 0) return "";
  std::ostringstream m;
  m << "; the rate there empties cell " << worst << " (z = " << c.cell_centre(worst)
    << " m, phi = " << y[2 * worst] << ", dphi/dt = " << rate[2 * worst]
    << " 1/s, v below and above " << (worst > 0 ? y[2 * worst - 1] : 0.0) << " and "
    << y[2 * worst + 1] << " m/s) in " << shortest << " s";
  return m.str();
}

// CVODE's step that failed its error test (CV_ERR_FAILURE): the component with the largest
// weighted local error estimate (the one the test failed on), for failure messages.
std::string worst_local_error(const Impl& s) {
  const sunindextype n = s.column.size();
  N_Vector e = N_VNew_Serial(n, s.ctx), w = N_VNew_Serial(n, s.ctx);
  std::ostringstream m;
  if (e && w && CVodeGetEstLocalErrors(s.mem, e) == CV_SUCCESS &&
      CVodeGetErrWeights(s.mem, w) == CV_SUCCESS) {
    const double *ep = N_VGetArrayPointer(e), *wp = N_VGetArrayPointer(w),
                 *y = N_VGetArrayPointer(s.y);
    sunindextype worst = 0;
    for (sunindextype k = 1; k < n; ++k)
      if (std::abs(ep[k] * wp[k]) > std::abs(ep[worst] * wp[worst])) worst = k;
    const int i = static_cast<int>(worst / 2);
    const bool phi = worst % 2 == 0;
    m << "; the largest weighted local error (" << std::abs(ep[worst] * wp[worst])
      << " of the tolerance) is in " << (phi ? "phi" : "v") << " of cell " << i
      << " (z = " << (phi ? s.column.cell_centre(i) : s.column.face(i)) << " m, value " << y[worst]
      << ", error estimate " << ep[worst] << ")";
  }
  if (e) N_VDestroy(e);
  if (w) N_VDestroy(w);
  return m.str();
}
int rhs_all(double t, N_Vector y, N_Vector yd, void* u) {
  return static_cast<Impl*>(u)->rhs(t, y, yd, RhsPart::all);
}
int rhs_transport(double t, N_Vector y, N_Vector yd, void* u) {
  return static_cast<Impl*>(u)->rhs(t, y, yd, RhsPart::transport);
}
int rhs_relaxation(double t, N_Vector y, N_Vector yd, void* u) {
  return static_cast<Impl*>(u)->rhs(t, y, yd, RhsPart::relaxation);
}
int rhs_sensitivities(int n, double t, N_Vector y, N_Vector yd, N_Vector* yS, N_Vector* ySd,
                      void* u, N_Vector, N_Vector) {
  return static_cast<Impl*>(u)->sensitivity_rhs(n, t, y, yd, yS, ySd);
}
int jac_all(double t, N_Vector y, N_Vector, SUNMatrix J, void* u, N_Vector, N_Vector, N_Vector) {
  return static_cast<Impl*>(u)->jacobian(t, y, J, RhsPart::all);
}
int jac_relaxation(double t, N_Vector y, N_Vector, SUNMatrix J, void* u, N_Vector, N_Vector,
                   N_Vector) {
  return static_cast<Impl*>(u)->jacobian(t, y, J, RhsPart::relaxation);
}
}  // namespace

namespace {
void add_sensitivities(Impl& s, const SensitivityProblem& p) {
  const int n = static_cast<int>(p.columns.size());
  if (p.steps.size() != p.columns.size() || p.initial.size() != p.columns.size() ||
      p.scales.size() != p.columns.size() || n == 0)
    throw std::logic_error(
        "ColumnIntegrator: a sensitivity problem needs columns, steps, initial and scales of one "
        "size");
  s.sensitivities = &p;
  s.sensitivity_count = n;
  s.ys = N_VCloneVectorArray(n, s.y);
  if (!s.ys) throw NumericalError("N_VCloneVectorArray failed");
  for (int i = 0; i < n; ++i) {
    const std::vector<double>& s0 = p.initial[static_cast<std::size_t>(i)];
    if (static_cast<sunindextype>(s0.size()) != N_VGetLength(s.y))
      throw std::logic_error("ColumnIntegrator: sensitivity size");
    std::copy(s0.begin(), s0.end(), N_VGetArrayPointer(s.ys[i]));
  }
  s.check(CVodeSensInit(s.mem, n, CV_STAGGERED, rhs_sensitivities, s.ys), "CVodeSensInit");
  std::vector<double> scales = p.scales;
  s.check(CVodeSetSensParams(s.mem, nullptr, scales.data(), nullptr), "CVodeSetSensParams");
  s.check(CVodeSensEEtolerances(s.mem), "CVodeSensEEtolerances");
  // The steps are chosen for the state alone: with the sensitivities in the error test too
  // they come out the same to 1e-5 of each derivative and cost 1.8x (the waveform test).
  s.check(CVodeSetSensErrCon(s.mem, SUNFALSE), "CVodeSetSensErrCon");
}
}  // namespace

namespace {

// The options the three SUNDIALS steppers share, set through each package's own functions
// (nullptr: the package has no such option).
struct Stepper {
  const char* name;  // the functions' prefix, for the error messages
  int (*tolerances)(void*, sunrealtype, sunrealtype);
  int (*user_data)(void*, void*);
  int (*max_steps)(void*, long int);
  int (*min_step)(void*, sunrealtype);
  int (*constraints)(void*, N_Vector);
  int (*max_constraint_fails)(void*, int);
  int (*order)(void*, int);
  int (*fixed_step)(void*, sunrealtype);
  // The implicit steppers' (CVODE, ARKStep's implicit part).
  int (*linear_solver)(void*, SUNLinearSolver, SUNMatrix);
  int (*jacobian)(void*, CVLsJacFn);
  int (*max_error_test_fails)(void*, int);
};
constexpr Stepper kCvode{
    "CVode",         CVodeSStolerances,    CVodeSetUserData, CVodeSetMaxNumSteps,
    CVodeSetMinStep, CVodeSetConstraints,  nullptr,          nullptr,
    nullptr,         CVodeSetLinearSolver, CVodeSetJacFn,    CVodeSetMaxErrTestFails};
constexpr Stepper kArkStep{"ARKStep",
                           ARKStepSStolerances,
                           ARKStepSetUserData,
                           ARKStepSetMaxNumSteps,
                           ARKStepSetMinStep,
                           ARKStepSetConstraints,
                           ARKStepSetMaxNumConstrFails,
                           ARKStepSetOrder,
                           ARKStepSetFixedStep,
                           ARKStepSetLinearSolver,
                           ARKStepSetJacFn,
                           ARKStepSetMaxErrTestFails};
constexpr Stepper kErkStep{"ERKStep",
                           ERKStepSStolerances,
                           ERKStepSetUserData,
                           ERKStepSetMaxNumSteps,
                           ERKStepSetMinStep,
                           ERKStepSetConstraints,
                           ERKStepSetMaxNumConstrFails,
                           ERKStepSetOrder,
                           ERKStepSetFixedStep,
                           nullptr,
                           nullptr,
                           nullptr};

void configure(Impl& s, const Stepper& api, const IntegratorOptions& o, CVLsJacFn jacobian) {
  const auto set = [&](int flag, const char* option) {
    s.check(flag, (std::string(api.name) + option).c_str());
  };
  set(api.tolerances(s.mem, o.relative_tolerance, o.absolute_tolerance), "SStolerances");
  set(api.user_data(s.mem, &s), "SetUserData");
  if (api.linear_solver) {
    set(api.linear_solver(s.mem, s.ls, s.jac), "SetLinearSolver");
    set(api.jacobian(s.mem, jacobian), "SetJacFn");
    // Above a piston bed the viscous diffusivity mu_p / (rho_p (phi + dilute_floor)) reaches
    // ~400 m^2/s (seed closures, floor 1e-6): the implicit stages damp it, but the error
    // estimate does not, and a step may need more than SUNDIALS' default 7 error-test
    // failures to shrink to what it accepts (arkode-imex: the seed bed stopped at t = 0.09 s
    // with flag -3; cvode-bdf: the muscl piston bed of
    // AcceptedScene.CvodeRecoversFromTheFreeboardsErrorTestFailures at t = 0.31 s, the seed
    // DEM scene with its response closures at 0.16 s; issue 19). 50 lets it recover (ARK-IMEX
    // then runs the seed bed at ~10x the cost of cvode-bdf: 8707 steps against 857 over
    // 0.5 s, 256 cells). Only a step that would have failed reaches the limit: other runs are
    // unchanged bit for bit.
    set(api.max_error_test_fails(s.mem, 50), "SetMaxErrTestFails");
  }
  set(api.max_steps(s.mem, o.max_steps), "SetMaxNumSteps");
  if (api.order && o.arkode_order > 0) set(api.order(s.mem, o.arkode_order), "SetOrder");
  if (api.fixed_step && o.fixed_step > 0.0) {
    // A fixed step cannot be redone smaller: SUNDIALS refuses constraints with it.
    set(api.fixed_step(s.mem, o.fixed_step), "SetFixedStep");
    return;
  }
  set(api.min_step(s.mem, o.min_step), "SetMinStep");
  set(api.constraints(s.mem, s.constraints), "SetConstraints");
  if (api.max_constraint_fails)
    set(api.max_constraint_fails(s.mem, kMaxConstraintFails), "SetMaxNumConstrFails");
}

}  // namespace

ColumnIntegrator::ColumnIntegrator(const TwoFluidColumn& column, const std::vector<double>& y0,
                                   double t0, const IntegratorOptions& o,
                                   const SensitivityProblem* sens)
    : impl_(std::make_unique<Impl>(column, o)) {
  Impl& s = *impl_;
  s.t = t0;
  const sunindextype n = column.size();
  if (static_cast<sunindextype>(y0.size()) != n)
    throw std::logic_error("ColumnIntegrator: state size");
  if (SUNContext_Create(nullptr, &s.ctx) != 0) throw NumericalError("SUNContext_Create failed");
  s.y = N_VNew_Serial(n, s.ctx);
  if (!s.y) throw NumericalError("N_VNew_Serial failed");
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(s.y));
  // phi >= 0 at every step (SUNDIALS' inequality constraints: a step whose solution breaks
  // one is redone with a smaller step). Without it BDF and RK steps accepted phi below zero
  // by up to the absolute tolerance above a piston bed, where the right-hand side then
  // refused phi < -1e-8 (issue 19: 7 of 1000 stress draws stopped with phi at -1e-8 to
  // -4e-8, 3 wrote phi down to -4e-9). The constraint needs a start that
  // holds it: a negative initial phi (the start-up's steady bed, a checkpoint written from
  // an interpolated output, both within the tolerance of zero) starts at 0.
  s.constraints = N_VNew_Serial(n, s.ctx);
  if (!s.constraints) throw NumericalError("N_VNew_Serial failed");
  {
    double* yy = N_VGetArrayPointer(s.y);
    double* c = N_VGetArrayPointer(s.constraints);
    for (sunindextype i = 0; i < n; ++i) {
      c[i] = i % 2 == 0 ? 1.0 : 0.0;  // 1: >= 0; 0: free
      if (i % 2 == 0 && yy[i] < 0.0) yy[i] = 0.0;
    }
  }
  const sunindextype nnz = static_cast<sunindextype>(column.jacobian_row_indices().size());
  if (o.method != TimeMethod::arkode_erk) {
    s.jac = SUNSparseMatrix(n, n, nnz, CSC_MAT, s.ctx);
    s.ls = SUNLinSol_KLU(s.y, s.jac, s.ctx);
    if (!s.jac || !s.ls) throw NumericalError("SUNSparseMatrix / SUNLinSol_KLU failed");
  }
  if (sens && o.method != TimeMethod::cvode_bdf)
    throw std::logic_error("ColumnIntegrator: sensitivities need cvode-bdf");
  switch (o.method) {
    case TimeMethod::cvode_bdf:
      s.mem = CVodeCreate(CV_BDF, s.ctx);
      if (!s.mem) throw NumericalError("CVodeCreate failed");
      s.check(CVodeInit(s.mem, rhs_all, t0, s.y), "CVodeInit");
      configure(s, kCvode, o, jac_all);
      if (sens) add_sensitivities(s, *sens);
      break;
    case TimeMethod::arkode_imex:
      s.mem = ARKStepCreate(rhs_transport, rhs_relaxation, t0, s.y, s.ctx);
      if (!s.mem) throw NumericalError("ARKStepCreate failed");
      configure(s, kArkStep, o, jac_relaxation);
      if (o.fixed_step > 0.0) {
        // No step-size adaptivity to fall back on: solve each stage to convergence with a
        // fresh Jacobian.
        s.check(ARKStepSetMaxNonlinIters(s.mem, 20), "ARKStepSetMaxNonlinIters");
        s.check(ARKStepSetLSetupFrequency(s.mem, 1), "ARKStepSetLSetupFrequency");
      }
      break;
    case TimeMethod::arkode_erk:
      s.mem = ERKStepCreate(rhs_all, t0, s.y, s.ctx);
      if (!s.mem) throw NumericalError("ERKStepCreate failed");
      configure(s, kErkStep, o, nullptr);
      break;
  }
}

ColumnIntegrator::~ColumnIntegrator() = default;

void ColumnIntegrator::advance_to(double tout) {
  Impl& s = *impl_;
  int flag = 0;
  const char* name = "";
  switch (s.options.method) {
    case TimeMethod::cvode_bdf:
      flag = CVode(s.mem, tout, s.y, &s.t, CV_NORMAL), name = "CVode";
      if (flag >= 0 && s.ys) {
        double ts = 0.0;
        flag = CVodeGetSens(s.mem, &ts, s.ys), name = "CVodeGetSens";
      }
      break;
    case TimeMethod::arkode_imex:
      flag = ARKStepEvolve(s.mem, tout, s.y, &s.t, ARK_NORMAL);
      name = "ARKStepEvolve";
      break;
    case TimeMethod::arkode_erk:
      flag = ERKStepEvolve(s.mem, tout, s.y, &s.t, ARK_NORMAL);
      name = "ERKStepEvolve";
      break;
  }
  if (s.pending) {
    std::exception_ptr e = s.pending;
    s.pending = nullptr;
    std::rethrow_exception(e);
  }
  if (flag < 0) {
    std::ostringstream m;
    m << name << " failed with flag " << flag << " at t = " << s.t << " s (target " << tout
      << " s)";
    if (flag == -3 || flag == -4 || flag == -8 || flag == -9 || flag == -10)
      m << ": repeated failures, usually an unphysical state (phi < 0 or phi reaching "
           "closures.packing_fraction: with a linear particle pressure nothing stops phi passing "
           "packing, use a diverging family) or too coarse a grid for the gradients";
    if (flag == -1) m << ": more than max_steps steps (stiff or very long run)";
    m << "; " << state_summary(s.column, N_VGetArrayPointer(s.y), s.t);
    if (flag == ARK_CONSTR_FAIL || flag == CV_CONSTR_FAIL)
      m << fastest_emptying(s.column, N_VGetArrayPointer(s.y), s.t);
    if (s.options.method == TimeMethod::cvode_bdf && flag == CV_ERR_FAILURE)
      m << worst_local_error(s);
    if (s.options.fixed_step > 0.0)
      m << "; with the fixed step twofluid.fixed_step = " << s.options.fixed_step
        << " s nothing can shrink the step to recover: it is probably above the stability limit of "
           "the explicit method; lower twofluid.fixed_step (try "
        << s.options.fixed_step / 10.0 << " s) or set it to 0 for adaptive steps";
    throw NumericalError(m.str());
  }
  // The steps keep phi >= 0 (the constraint), but the output at tout is the integrator's
  // interpolating polynomial between two steps, which may dip below zero by its
  // interpolation error (measured: -1.7e-15 on a 1000-cell piston bed). The output's phi is
  // max(phi, 0) where the dip is within the absolute tolerance; a larger negative (a fixed
  // step, which has no constraint) is left for the caller to see. The integration continues
  // from its own history, not from this output.
  double* y = N_VGetArrayPointer(s.y);
  for (sunindextype i = 0; i < s.column.size(); i += 2)
    if (y[i] < 0.0 && y[i] >= -s.options.absolute_tolerance) y[i] = 0.0;
}

double ColumnIntegrator::time() const { return impl_->t; }
const double* ColumnIntegrator::state() const { return N_VGetArrayPointer(impl_->y); }
const double* ColumnIntegrator::sensitivity(int i) const {
  if (!impl_->ys || i < 0 || i >= impl_->sensitivity_count)
    throw std::logic_error("ColumnIntegrator: no such sensitivity");
  return N_VGetArrayPointer(impl_->ys[i]);
}
std::vector<double> ColumnIntegrator::state_copy() const {
  return std::vector<double>(state(), state() + impl_->column.size());
}

namespace {

// The counters CVODE and ARKStep share, read by each one's getters (same signatures).
template <auto steps, auto jacobians, auto setups, auto iterations, auto failures,
          auto error_failures>
void implicit_stats(void* mem, IntegratorStats& st) {
  steps(mem, &st.steps);
  jacobians(mem, &st.jacobian_evaluations);
  setups(mem, &st.linear_setups);
  iterations(mem, &st.nonlinear_iterations);
  failures(mem, &st.nonlinear_failures);
  error_failures(mem, &st.error_test_failures);
}

}  // namespace

IntegratorStats ColumnIntegrator::stats() const {
  const Impl& s = *impl_;
  IntegratorStats st;
  switch (s.options.method) {
    case TimeMethod::cvode_bdf:
      implicit_stats<CVodeGetNumSteps, CVodeGetNumJacEvals, CVodeGetNumLinSolvSetups,
                     CVodeGetNumNonlinSolvIters, CVodeGetNumNonlinSolvConvFails,
                     CVodeGetNumErrTestFails>(s.mem, st);
      CVodeGetNumRhsEvals(s.mem, &st.rhs_evaluations);
      break;
    case TimeMethod::arkode_imex:
      implicit_stats<ARKStepGetNumSteps, ARKStepGetNumJacEvals, ARKStepGetNumLinSolvSetups,
                     ARKStepGetNumNonlinSolvIters, ARKStepGetNumNonlinSolvConvFails,
                     ARKStepGetNumErrTestFails>(s.mem, st);
      ARKStepGetNumRhsEvals(s.mem, &st.rhs_evaluations, &st.implicit_rhs_evaluations);
      break;
    case TimeMethod::arkode_erk:
      ERKStepGetNumSteps(s.mem, &st.steps);
      ERKStepGetNumRhsEvals(s.mem, &st.rhs_evaluations);
      ERKStepGetNumErrTestFails(s.mem, &st.error_test_failures);
      break;
  }
  return st;
}

}  // namespace voidwave::twofluid
