#pragma once
// Fits of the particle pressure P_p(phi) and viscosity mu_p(phi) (PHYSICS.md §6–§8) with
// Ceres, and what every fit reports: estimates with covariance and correlation (Ceres
// Covariance), a residual summary, identifiability, the physical sanity of the fitted
// model (PHYSICS.md §6) and the provenance of the data.
//   stress    -sigma_zz = P_p(phi) - mu_p(phi) dv/dz over all slabs and times (PHYSICS.md §8),
//             Huber loss, automatic differentiation through closures.hpp;
//   response  amplitude and phase of the forcing harmonic versus height against the
//             twofluid model's global linear response (PHYSICS.md §6): fixes P';
//   waveform  phase-locked waveforms at the probe heights against time-integrated twofluid
//             runs of the same scene (PHYSICS.md §7): brings in mu_p through wave shape.
// Convergence failure is a NumericalError: a fit that did not converge returns nothing, so
// no closures file is ever written from it.
#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "voidwave/common/scene.hpp"
#include "voidwave/fitting/family.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave::fitting {

// --- data ------------------------------------------------------------------------------

// A run directory of `voidwave twofluid` or `voidwave dem`: scene.toml (the resolved
// scene), fields.csv, probes.csv. InputError when scene.toml is missing or invalid.
struct RunDirectory {
  std::filesystem::path path;
  Scene scene;
  static RunDirectory read(const std::filesystem::path& path);
};
// InputError naming both runs and the key when runs of different beads or liquids are
// mixed in one fit (particles.diameter, particles.density, fluid.density, fluid.viscosity).
void require_same_suspension(const std::vector<RunDirectory>& runs);

// --- options ---------------------------------------------------------------------------

struct SolverOptions {
  int max_iterations = 100;
  double function_tolerance = 1e-10;   // relative cost change at convergence [-]
  double parameter_tolerance = 1e-10;  // relative step at convergence [-]
  double gradient_tolerance = 1e-12;   // [-]
  // A parameter is "determined" when its standard error is below this fraction of its
  // value: at 1/3 the 3-sigma interval excludes zero (one significant digit at least).
  double identifiability_limit = 1.0 / 3.0;
  bool verbose = false;
  // A fit that reaches max_iterations before it converges: false, a NumericalError (exit 3);
  // true (voidwave fit --max-iterations N, the user's cap), the last iterate is returned
  // marked converged = false, with a warning.
  bool keep_at_iteration_limit = false;
  // Called after every Ceres iteration, for a progress display; empty: none.
  struct Iteration {
    int number;       // 0: the starting point
    double cost;      // half the sum of squared scaled residuals [-]
    double step;      // norm of the parameter step of the iteration (0 at the start)
    double seconds;   // wall time of the iteration [s]
    bool step_taken;  // false: the trial step was rejected (the trust region shrinks)
  };
  std::function<void(const Iteration&)> on_iteration = {};
  bool is_valid(std::string* error) const;
};

struct StressFitOptions {
  SolverOptions solver;
  double discard = 0.0;              // initial transient left out [s]
  double min_solid_fraction = 0.05;  // slabs more dilute than this are left out [-]
  // ... and slabs denser than this (default 1: none; those at or above the closures'
  // packing are always left out): `fit --max-solid-fraction`, a fit of the interior bed
  // without the packed layer on the piston (results/loop/closures-table.md) [-]
  double max_solid_fraction = 1.0;
  double huber_threshold =
      1.345;  // in robust standard deviations (95 % efficiency for Gaussian noise)
  bool is_valid(std::string* error) const;
};

// Solver-based fits: each iteration costs 2 model solves per parameter, and the model
// carries a noise floor (the steady base state stops at max |v| < 1e-8 m/s: relative
// ~1e-5 in the cost) below which Ceres' steps are rejected at random. They stop when a
// step moves the parameters by less than 1e-4 relative: far below the relative standard
// errors these fits reach (>= 1e-3 in the tests), so the stop costs < 0.1 standard error.
inline const SolverOptions kSolverFitTolerances{100, 1e-6, 1e-4, 1e-10};

struct ResponseFitOptions {
  SolverOptions solver = kSolverFitTolerances;
  double discard = 6.0;           // transient left out of the harmonic [s] (waves leave the bed)
  double fit_bottom = 0.005;      // heights below are left out [m] (piston near field)
  double fit_top_fraction = 0.7;  // ... and above this fraction of the mean bed height [-]
  double relative_step = 1e-4;    // central-difference step, relative to each parameter [-]
  twofluid::IntegratorOptions base_state{twofluid::TimeMethod::cvode_bdf, 1e-9,
                                         1e-13};  // steady bed of the model
  // The linear response of the discretised model is not the time-integrated (limited,
  // nonlinear) model's small-amplitude response: on its own model's noise-free data the fit
  // landed 1.9 % from P' while reporting +-0.07 % (issue 16). With the correction (default),
  // the fit is repeated on the data minus delta(z) = X_integrated(z) - X_linear(z), both of
  // the model at the first fit's closures and the data's forcing, heights and record
  // (discard to its end). To first order that is the fit of the integrated model; the
  // shift it makes is reported and carried in the standard errors, in quadrature, as a
  // systematic error of the size of the correction. Costs one twofluid run per data set.
  bool linearisation_correction = true;
  bool is_valid(std::string* error) const;
};

// How the waveform fit differentiates its model. central_differences (default): two model
// runs per parameter. sensitivities (cvode-bdf models): one model run carries the forward
// sensitivities of the discretised model (CVODES, twofluid/integrator.hpp), the initial
// steady bed's by central differences. The sensitivities are the more accurate (the central
// differences carry the model's noise floor over their step: 1e-3 of the derivative at
// the default step, tests/fitting/fitting_verification_test.cpp) but not the cheaper: with the
// exact Jacobian in their right-hand side a run with two of them costs 8x a plain run,
// against 4 more runs for central differences (results/waveform-fit-speed/).
enum class ModelJacobian { central_differences, sensitivities };

struct WaveformFitOptions {
  SolverOptions solver = kSolverFitTolerances;
  double discard = 2.0;  // transient left out of the phase averages [s]
  int phase_bins = 20;   // per forcing cycle
  ModelJacobian jacobian = ModelJacobian::sensitivities;
  // Central-difference step relative to each parameter [-]: of whole model runs
  // (central_differences), of the initial steady bed (sensitivities).
  double relative_step = 1e-3;
  // The sensitivities' directional-difference step relative to each parameter [-]: ~ the
  // square root of double round-off (twofluid/integrator.hpp SensitivityProblem).
  double sensitivity_step = 1e-7;
  // Model runs at once [-]: a Jacobian's perturbed runs (central differences), else the data
  // sets' runs; 0: one per available core. The runs are independent: the result is the
  // same for any value.
  int threads = 0;
  // The model runs' method and limits; their tolerances are model_tolerance's.
  twofluid::IntegratorOptions model{twofluid::TimeMethod::cvode_bdf};
  // The model runs' relative tolerance [-], absolute 1e-3 of it (phi ~ 0.5, v ~ 1e-3 m/s);
  // 0: the Jacobian's own default, 1e-6 with sensitivities (their derivatives are the
  // integrated model's, the tolerance bounds only the integration error: on the quick
  // study the fit at 1e-6 is that at 1e-8 to 1e-3 of its standard errors,
  // results/waveform-fit-speed/), 1e-8 with central differences (their noise is
  // tolerance / relative_step, 1e-5 of a derivative at 1e-8, far below the truncation ~step^2).
  double model_tolerance = 0.0;
  twofluid::IntegratorOptions model_integrator() const;  // model with its tolerances resolved
  bool is_valid(std::string* error) const;
};

// Thrown by a fit when SIGINT or SIGTERM arrived (common/interrupt.hpp) after the
// command installed its handlers: the fit stops within one model run, returns nothing and
// writes nothing (`voidwave fit` exits 4; rerun the command to start it over).
class FitInterrupted : public std::runtime_error {
 public:
  explicit FitInterrupted(const std::string& what) : std::runtime_error(what) {}
};

// --- result ----------------------------------------------------------------------------

struct ResidualSummary {
  int count = 0;                    // residuals
  double rms = 0.0;                 // of the unweighted residuals [data units]
  double scale = 0.0;               // noise scale the residuals were divided by (stress: robust)
  double reduced_chi_square = 0.0;  // sum (r/scale)^2 / (count - parameters)
  int outliers = 0;                 // |r| > 3 scale
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  std::string units;
  std::string termination;
};

// Uniform-state sanity of the fitted closures at one superficial velocity (PHYSICS.md §6).
struct PhysicalSanity {
  double superficial_velocity;     // U [m/s]
  double solid_fraction;           // phi0 [-]
  double pressure_slope;           // P'(phi0) of the fit [Pa]
  double pressure_slope_error;     // its standard error [Pa] (NaN when not determined)
  double absolute_boundary;        // P' below which the bed is absolutely unstable [Pa] (NaN: none)
  double wallis_threshold;         // P' below which long waves grow [Pa]
  double hyperbolicity_threshold;  // P' below which the model is ill-posed [Pa]
  bool hyperbolic;
  std::string classification;  // stable, convective, absolute, ill-posed
  std::string verdict;         // one sentence
};

// Hyperbolicity of the fitted model over the solid fractions the data cover (PHYSICS.md
// §6): at each phi, the uniform bed fluidized at phi (U = U_eq(phi)) must have P'(phi) above
// its hyperbolicity threshold rho1 rho2' u0^2/rho_T.
struct HyperbolicityScan {
  bool checked = false;
  double solid_fraction_lo = 0.0, solid_fraction_hi = 0.0;  // range scanned [-]
  double min_margin = 0.0;         // min over the range of P' - threshold [Pa]
  double at_solid_fraction = 0.0;  // where the minimum is [-]
  bool hyperbolic() const { return min_margin >= 0.0; }
};

// The three fits (PHYSICS.md §6–§8), by their command-line names.
enum class FitMethod { stress, response, waveform };
inline constexpr FitMethod kFitMethods[] = {FitMethod::stress, FitMethod::response,
                                            FitMethod::waveform};
std::string to_string(FitMethod m);  // "stress", "response", "waveform"
// InputError "OPTION NAME: allowed stress, response, waveform" for any other name.
FitMethod fit_method_from_name(const std::string& name, const std::string& option = "--method");

struct FitResult {
  FitMethod method = FitMethod::stress;
  ClosureFamily family;
  std::vector<std::string> keys;                         // scene keys of the parameters
  std::vector<double> initial, values, standard_errors;  // standard error NaN: not determined
  std::vector<bool> determined;
  Eigen::MatrixXd covariance, correlation;  // NaN rows and columns for undetermined parameters
  ResidualSummary residuals;
  std::vector<PhysicalSanity> sanity;
  std::vector<std::string> warnings;
  std::vector<std::string> runs, scene_hashes;
  std::string report_toml;  // method-specific tables (e.g. the stress parts) in TOML
  // Solid fractions the data cover (stress fit; else the runs' phi0 only) [-].
  double data_solid_fraction_lo = 0.0, data_solid_fraction_hi = 0.0;
  HyperbolicityScan hyperbolicity;
  std::string packing_source;  // where φ_max came from (RunFitOptions::packing)
  // Response fit with its linearisation correction (ResponseFitOptions): the estimate before
  // the correction, the correction added to it (values = uncorrected + correction) and the
  // statistical part of each standard error (standard_errors also carry |correction|).
  // Empty for the other fits.
  std::vector<double> uncorrected_values, linearisation_correction, statistical_errors;
  bool converged = true;  // false: stopped at a --max-iterations cap (SolverOptions)
};

// Physical sanity at every distinct superficial velocity of the runs; adds a warning per
// velocity where the fitted P' is outside the convective window (absolute boundary,
// Wallis threshold) or the model is not hyperbolic; and, when the data cover a range of
// solid fractions, the hyperbolicity scan over it (a warning where it fails).
void add_physical_sanity(FitResult& result, const std::vector<RunDirectory>& runs);

// closures.toml: [closures] with the determined parameters only (a fit never claims more
// than it found), then [fit] (estimates, covariance, correlation, residuals, warnings),
// [[sanity]] and [provenance].
std::string closures_toml(const FitResult& result);
void write_closures_file(const std::filesystem::path& path, const FitResult& result);
// The [closures] table of a closures.toml as scene overrides (key=TOML value), for
// `--closures FILE`: the scene's closures keys are replaced by the file's.
std::vector<std::string> closures_file_overrides(const std::filesystem::path& path);

// What a closures.toml says, read back from the file (so that a report of a cached fit is
// exactly that of a fresh one): the families, the reduced χ², the warnings, the first
// velocity's [[sanity]] entry and the [fit.curves] (NaN / empty where the file has none).
struct ClosuresFileSummary {
  std::filesystem::path file;
  std::string pressure_model, viscosity_model;
  double reduced_chi_square = std::nan("");
  bool converged = true;  // [fit] converged (absent in files before it: true)
  std::vector<std::string> warnings;
  double pressure_slope = std::nan(""), pressure_slope_error = std::nan("");  // P'(φ0) [Pa]
  std::string classification, verdict;
  double absolute_boundary = std::nan(""), wallis_threshold = std::nan("");  // [Pa]
  // [fit.curves]: φ, P_p [Pa], μ_p [Pa s] and their standard errors.
  std::vector<double> solid_fraction, particle_pressure, particle_pressure_error,
      particle_viscosity, particle_viscosity_error;
  // μ_p at the middle of the curves' φ range (of the constant family: its value).
  double viscosity = std::nan(""), viscosity_error = std::nan("");
};
ClosuresFileSummary read_closures_file(const std::filesystem::path& path);

// --- stress fit (PHYSICS.md §8) ----------------------------------------------------------

struct StressData {
  std::vector<double> solid_fraction;     // phi [-]
  std::vector<double> velocity_gradient;  // dv/dz [1/s], central differences in height
  std::vector<double> kinetic_pressure;   // -sigma_zz kinetic part [Pa]
  std::vector<double> contact_pressure;   // -sigma_zz contact part [Pa]
  std::size_t size() const { return solid_fraction.size(); }
};
// fields.csv columns time,height,solid_fraction,particle_velocity,stress_zz_kinetic,
// stress_zz_contact (any others ignored); InputError naming the file and the missing column.
StressData read_stress_data(const RunDirectory& run, const StressFitOptions& options);
FitResult fit_stress(const StressData& data, const ClosureFamily& family,
                     const std::vector<double>& initial, const StressFitOptions& options);
FitResult fit_stress(const std::vector<RunDirectory>& runs, const ClosureFamily& family,
                     const std::vector<double>& initial, const StressFitOptions& options);

// --- forced-response fit (PHYSICS.md §6) -----------------------------------------------

struct ResponseData {
  twofluid::TwoFluidRun run;                   // the run's scene as the twofluid model reads it
  double amplitude, frequency;                 // piston A [m], f [Hz]
  std::vector<double> heights;                 // lab frame [m]
  std::vector<std::complex<double>> harmonic;  // X: phi = mean + Re[X exp(-i 2 pi f t)]
  std::vector<double> error;                   // standard error of each component of X [-]
  double record_end = 0.0;  // last sample time [s] (0: run.end_time), for the correction
};
ResponseData read_response_data(const RunDirectory& run, const ResponseFitOptions& options);
// The model's lab-frame harmonic at the data heights (global linear response).
std::vector<std::complex<double>> response_model(const ResponseData& data,
                                                 const ClosureFamily& family,
                                                 const std::vector<double>& p,
                                                 const ResponseFitOptions& options);
FitResult fit_response(const std::vector<ResponseData>& data, const ClosureFamily& family,
                       const std::vector<double>& initial, const ResponseFitOptions& options);

// --- waveform fit (PHYSICS.md §7) --------------------------------------------------------

struct WaveformData {
  twofluid::TwoFluidRun run;          // scene of the run (forcing, probes, closures)
  std::vector<double> probe_heights;  // [m]
  // Sample times after the discard [s], the same for every probe; the model is sampled at
  // exactly these times, so that data and model fall into the same phase bins.
  std::vector<double> times;
  // Per probe, per phase bin: phase-locked mean and its standard error, of phi [-] and v [m/s].
  std::vector<std::vector<double>> solid_fraction, solid_fraction_error;
  std::vector<std::vector<double>> particle_velocity, particle_velocity_error;
  // What the model run depends on: the run's scene without its [dem] section (which the
  // twofluid model does not read). Data sets with the same key and times share one model
  // run in fit_waveform (the members of one ensemble: they differ only in dem.seed).
  std::string model_key;
};
WaveformData read_waveform_data(const RunDirectory& run, const WaveformFitOptions& options);
// Phase averages of the time-integrated twofluid model with parameters p sampled at `times`
// (errors zero). With `tangent`, also their derivatives d/dp_i, one WaveformData per
// parameter (its means; its errors mean nothing), from the model run's forward sensitivities.
WaveformData waveform_model(const twofluid::TwoFluidRun& run, const ClosureFamily& family,
                            const std::vector<double>& p, const std::vector<double>& times,
                            const WaveformFitOptions& options,
                            std::vector<WaveformData>* tangent = nullptr);
// The sample times of a twofluid run of `run`: every output_interval from `discard` on.
std::vector<double> output_times(const twofluid::TwoFluidRun& run, double discard);
FitResult fit_waveform(const std::vector<WaveformData>& data, const ClosureFamily& family,
                       const std::vector<double>& initial, const WaveformFitOptions& options);

}  // namespace voidwave::fitting

namespace voidwave::fitting {

// --- run directories to closures (what `voidwave fit` calls) ----------------------------

// Where φ_max of the fitted closures comes from (RunFitOptions::packing).
enum class PackingChoice { measured, scene };
PackingChoice packing_choice_from_name(const std::string& name);  // InputError naming the choices

struct RunFitOptions {
  FitMethod method = FitMethod::stress;
  std::string pressure_model;      // empty: the first run's scene's
  std::string viscosity_model;     // empty: the first run's scene's
  std::vector<std::string> start;  // "closures.particle_pressure.slope=3": starting values
  // φ_max of the fitted closures (PHYSICS.md §4 "One definition of φ"): "measured" (the
  // default) takes the DEM runs' own settled packing (summary.json settle.solid_fraction,
  // the mean over the runs, in the W-slab definition of their fields) and falls back to the
  // scene's closures.packing_fraction for runs without one (twofluid, no settle phase);
  // "scene" always takes the scene's.
  PackingChoice packing = PackingChoice::measured;
  StressFitOptions stress;
  ResponseFitOptions response;
  WaveformFitOptions waveform;
};
// φ_max for a fit of `runs` (RunFitOptions::packing) and a sentence saying where it came
// from (closures.toml [provenance] packing_fraction).
std::pair<double, std::string> choose_packing_fraction(const std::vector<RunDirectory>& runs,
                                                       PackingChoice mode);
// Reads the runs (one suspension), fits, adds provenance and physical sanity.
FitResult fit_run_directories(const std::vector<std::filesystem::path>& dirs,
                              const RunFitOptions& options);

}  // namespace voidwave::fitting
