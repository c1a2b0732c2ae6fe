#include "pipeline_command.hpp"

#include <CLI/CLI.hpp>
#include <map>
#include <ostream>
#include <string>

#include "cli.hpp"

namespace voidwave {

void add_pipeline_command(CLI::App& app, PipelineCommand& command) {
  PipelineCommand* cmd = &command;
  pipeline::StudyRequest* c = &command.request;
  cmd->app = app.add_subcommand("pipeline",
                                "the whole study: CFD-DEM forced runs, analysis, the three fits, "
                                "twofluid and linear stability "
                                "with the fitted closures, stability map, report.md (issue 8)");
  cmd->app->add_option("scene", c->scene_path,
                       "CFD-DEM scene (TOML); default: the built-in seed case");
  cmd->app->add_option("--set", c->overrides, "override a scene key of every run")
      ->take_all()
      ->allow_extra_args(false);
  cmd->app
      ->add_option("--size", c->size,
                   "smoke (CI, ~2 min), quick (default, < 10 min on 2 cores), full (the "
                   "experiment's ensemble)")
      ->check(CLI::IsMember({"smoke", "quick", "full"}));
  cmd->app->add_flag_callback(
      "--quick", [c] { c->size = "quick"; }, "same as --size quick (the default)");
  cmd->app->add_flag_callback(
      "--full", [c] { c->size = "full"; }, "same as --size full");
  cmd->app->add_option(
      "--out", c->out_dir,
      "output directory (default pipeline-out); rerun to continue a stopped pipeline");
  // A list option: values separated by commas or given one by one.
  const auto list = [cmd](const char* name, std::vector<double>& values, const char* help) {
    cmd->app->add_option(name, values, help)->delimiter(',');
  };
  list("--frequencies", c->frequencies, "forcing frequencies [Hz] (default: the size's, 1,2,3)");
  cmd->app->add_option(
      "--held-out", c->held_out,
      "frequency left out of the fits and predicted [Hz] (default base.frequency)");
  list("--velocities", c->velocities,
       "superficial velocities [m/s] (default: the scene's; full adds 0.6 U)");
  cmd->app->add_option("--members", c->members,
                       "ensemble members per (U, f) (default: the size's)");
  cmd->app
      ->add_option(
          "--jobs", c->jobs,
          "CFD-DEM runs side by side, each a child process on cores/jobs threads (default: one per "
          "core, at most the runs; 1: one after another in this process, on all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->app->add_option(
      "--closures-from", c->closures_from,
      "the fit whose closures the models use: stress, response (default), waveform");
  cmd->app->add_option(
      "--map-x", c->map_x,
      "stability map x axis KEY=LO:HI:N (default fluid.superficial_velocity around the study)");
  cmd->app->add_option(
      "--map-y", c->map_y,
      "stability map y axis KEY=LO:HI:N (default base.frequency up to twice the highest)");
  cmd->app
      ->add_option(
          "--study", c->study,
          "standard (default: the scene's amplitude and grid) or linear (issue 17: every "
          "frequency at the piston velocity amplitude --linear-swing x U, on the reference "
          "grid; the report says which regime each case is in)")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, pipeline::StudyKind>{{"standard", pipeline::StudyKind::standard},
                                                     {"linear", pipeline::StudyKind::linear}},
          CLI::ignore_case));
  cmd->app->add_option("--linear-swing", c->linear_swing,
                       "2 pi f A / U of the linear study, and the linear limit the report applies "
                       "(default pi/15 = 0.209: A = 0.5 mm at 2 Hz, U = 0.030 m/s, the seed "
                       "ladder's largest linear case; allowed (0, 1))");
  cmd->app->add_flag("--json", c->json, "print the summary as JSON on stdout");
  // The macro is the pipeline library's (private): ask it.
  cmd->app->footer(
      pipeline::built_with_mpi()
          ? "MPI: yes (mpirun -np N voidwave pipeline ... deals the CFD-DEM runs over the ranks)"
          : "MPI: no (built without Open MPI: one process)");
}

int run_pipeline_command(const PipelineCommand& c, std::ostream& out, std::ostream& err) {
  return pipeline::run_study(c.request, run_cli, out, err);
}

}  // namespace voidwave
