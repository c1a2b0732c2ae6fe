#include "fit_command.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <iomanip>
#include <map>
#include <optional>
#include <ostream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/fitting/fit.hpp"

namespace voidwave {

void add_fit_command(CLI::App& app, FitCommand& command) {
  FitCommand* c = &command;
  c->app = app.add_subcommand(
      "fit",
      "fit P_p(phi) and mu_p(phi) to run directories (PHYSICS.md §6–§8), write closures.toml");
  c->app->add_option("runs", c->runs, "run directories (scene.toml, fields.csv, probes.csv)")
      ->required();
  c->app
      ->add_option("--method", c->method,
                   "stress (DEM stress, §8), response (forced harmonic, §6), waveform (§7)")
      ->check(CLI::IsMember({"stress", "response", "waveform"}));
  c->app->add_option("--out", c->out, "closures file to write (default closures.toml)");
  c->app->add_option(
      "--pressure", c->options.pressure_model,
      "P_p family: linear, contact, kinetic, kinetic-contact (default: the scene's)");
  c->app->add_option("--viscosity", c->options.viscosity_model,
                     "mu_p family: constant, divergent (default: the scene's)");
  c->app
      ->add_option("--start", c->options.start,
                   "starting value KEY=VALUE, e.g. closures.particle_pressure.slope=3")
      ->allow_extra_args(false);
  c->app
      ->add_option("--packing", c->packing,
                   "phi_max of the closures: measured (default: the DEM runs' settled packing, "
                   "PHYSICS.md §4) or scene (closures.packing_fraction)")
      ->check(CLI::IsMember({"measured", "scene"}));
  c->app->add_option("--discard", c->options.stress.discard,
                     "initial transient left out [s] (stress 0, response 6, waveform 2)");
  c->app
      ->add_option("--max-solid-fraction", c->options.stress.max_solid_fraction,
                   "stress: slabs denser than this are left out, e.g. the packed layer on the "
                   "piston (default 1: none; those at or above phi_max always are)")
      ->check(CLI::Range(0.0, 1.0));
  c->app->add_option("--max-iterations", c->options.stress.solver.max_iterations,
                     "Ceres iteration limit (default 100; a fit stopped by a limit given here "
                     "is written with converged = false and a warning, without it exit 3)");
  c->app
      ->add_option("--jacobian", c->options.waveform.jacobian,
                   "waveform: how the model is differentiated: sensitivities (default: the forward "
                   "sensitivities of one model run, exact to its tolerance) or central (two model "
                   "runs per parameter)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, fitting::ModelJacobian>{
          {"sensitivities", fitting::ModelJacobian::sensitivities},
          {"central", fitting::ModelJacobian::central_differences}}));
  c->app
      ->add_option("--model-tolerance", c->options.waveform.model_tolerance,
                   "waveform: the model runs' relative tolerance, the absolute 1e-3 of it "
                   "(default 1e-6 with sensitivities, 1e-8 with central differences)")
      ->check(CLI::Range(1e-12, 1e-3));
  c->app->add_flag("--print", c->print, "also print the written closures.toml on stdout");
}

int run_fit_command(const FitCommand& c, std::ostream& out, std::ostream& err) {
  fitting::RunFitOptions o = c.options;
  o.method = fitting::fit_method_from_name(c.method);
  o.packing = fitting::packing_choice_from_name(c.packing);
  // One --discard and --max-iterations for whichever method runs.
  if (c.app->count("--discard")) o.response.discard = o.waveform.discard = o.stress.discard;
  o.response.solver.max_iterations = o.waveform.solver.max_iterations =
      o.stress.solver.max_iterations;
  // The user's cap: a fit stopped by it is written, marked converged = false.
  o.stress.solver.keep_at_iteration_limit = o.response.solver.keep_at_iteration_limit =
      o.waveform.solver.keep_at_iteration_limit = c.app->count("--max-iterations") > 0;
  // Progress on stderr, one line per Ceres iteration (the pipeline shows these too).
  o.stress.solver.on_iteration = [&err](const fitting::SolverOptions::Iteration& i) {
    err << "  iteration " << i.number << ", cost " << fmt(i.cost) << ", step " << fmt(i.step, 3)
        << (i.step_taken || i.number == 0 ? "" : " (rejected)") << ", " << fmt(i.seconds, 3)
        << " s\n"
        << std::flush;
  };
  o.response.solver.on_iteration = o.waveform.solver.on_iteration = o.stress.solver.on_iteration;
  err << "fit: method " << to_string(o.method) << ", " << c.runs.size() << " run(s)\n";
  install_interrupt_handlers();
  std::optional<fitting::FitResult> fitted;
  try {
    fitted = fitting::fit_run_directories({c.runs.begin(), c.runs.end()}, o);
  } catch (const fitting::FitInterrupted& e) {
    err << "fit: " << e.what() << "\n";
    return kExitInterrupted;
  }
  const fitting::FitResult& r = *fitted;
  fitting::write_closures_file(c.out, r);
  if (c.print) {
    out << fitting::closures_toml(r);
    return 0;
  }
  out << "voidwave fit (" << to_string(r.method) << "): " << r.family.pressure_name() << " P_p, "
      << r.family.viscosity_name() << " mu_p; " << r.residuals.count << " residuals, "
      << r.residuals.iterations << " iterations, reduced chi^2 " << std::setprecision(4)
      << r.residuals.reduced_chi_square << "\n";
  for (std::size_t i = 0; i < r.values.size(); ++i)
    out << "  " << std::left << std::setw(42) << r.keys[i] << std::setprecision(6) << r.values[i]
        << " +- " << std::setprecision(3) << r.standard_errors[i]
        << (r.determined[i] ? "" : "  (not determined)") << "\n";
  for (const fitting::PhysicalSanity& p : r.sanity)
    out << "  sanity at U = " << p.superficial_velocity << " m/s: " << p.verdict << "\n";
  for (const std::string& w : r.warnings) out << "  warning: " << w << "\n";
  out << "wrote " << c.out << "\n";
  return 0;
}

}  // namespace voidwave
