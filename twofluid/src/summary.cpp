// summary.json of `voidwave twofluid` (run.hpp: run_summary_json).
#include "voidwave/twofluid/run.hpp"

namespace voidwave::twofluid {

nlohmann::json run_summary_json(const TwoFluidRun& run, const TwoFluidResult& r,
                                const std::filesystem::path& dir) {
  const IntegratorStats& s = r.stats;
  return {{"status", r.interrupted ? "interrupted" : "done"},
          {"phi0", run.uniform_solid_fraction},
          {"solid_height", run.solid_height},
          {"length", run.column.length},
          {"cells", run.column.cells},
          {"end_time", run.end_time},
          {"time_reached", r.end_time},
          {"restarted", r.restarted},
          {"restart_time", r.restart_time},
          {"wall_seconds", r.wall_seconds},
          {"particle_volume_drift", r.particle_volume_drift},
          {"outputs", r.outputs},
          {"checkpoints", r.checkpoints},
          {"checkpoint", r.checkpoint.string()},
          {"fields", (dir / "fields.csv").string()},
          {"probes", (dir / "probes.csv").string()},
          {"solver",
           {{"steps", s.steps},
            {"rhs_evaluations", s.rhs_evaluations},
            {"implicit_rhs_evaluations", s.implicit_rhs_evaluations},
            {"jacobian_evaluations", s.jacobian_evaluations},
            {"linear_setups", s.linear_setups},
            {"nonlinear_iterations", s.nonlinear_iterations},
            {"nonlinear_failures", s.nonlinear_failures},
            {"error_test_failures", s.error_test_failures}}}};
}

}  // namespace voidwave::twofluid
