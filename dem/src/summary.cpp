// summary.json of `voidwave dem` (summary.hpp).
#include "voidwave/dem/summary.hpp"

#include <cmath>

namespace voidwave::dem {

nlohmann::json run_summary_json(const DemScene& ds, const ContactConstants& k, const RunReport& r,
                                const std::filesystem::path& dir) {
  const double t_end = static_cast<double>(r.end_step) * k.time_step;
  nlohmann::json j{{"status", "done"},
                   {"derived", nlohmann::json(k)},
                   {"particles", r.particles},
                   {"settle",
                    {{"enabled", ds.settle},
                     {"settled", r.settle.settled},
                     {"steps", r.settle.steps},
                     {"kinetic_energy", r.settle.kinetic_energy},
                     {"solid_fraction", std::isfinite(r.settled_solid_fraction)
                                            ? nlohmann::json(r.settled_solid_fraction)
                                            : nlohmann::json()}}},
                   {"restarted", r.restarted},
                   {"restart_step", r.restart_step},
                   {"production_start_step", r.production_start_step},
                   {"end_step", r.end_step},
                   {"end_time", t_end},
                   {"wall_seconds", r.wall_seconds},
                   {"particle_steps_per_second", r.particle_steps_per_second},
                   {"final",
                    {{"translational_energy", r.energies.translational},
                     {"rotational_energy", r.energies.rotational},
                     {"gravitational_energy", r.energies.gravitational},
                     {"normal_elastic_energy", r.energies.normal_elastic},
                     {"tangential_elastic_energy", r.energies.tangential_elastic},
                     {"particle_contacts", r.contacts.particle_contacts},
                     {"coordination", r.contacts.coordination},
                     {"max_overlap", r.contacts.max_overlap},
                     {"mean_overlap", r.contacts.mean_overlap},
                     {"bed_top", r.contacts.bed_top},
                     {"base_force", r.contacts.base_force}}},
                   {"outputs",
                    {{"directory", dir.string()},
                     {"pvd", (dir / "particles.pvd").string()},
                     {"energies", (dir / "energies.csv").string()},
                     {"contacts", (dir / "contacts.csv").string()},
                     {"checkpoint", r.checkpoint.string()},
                     {"snapshots", r.snapshots},
                     {"statistics_rows", r.statistics_rows},
                     {"pngs", r.pngs},
                     {"checkpoints", r.checkpoints},
                     {"gnuplot_found", r.gnuplot_found}}},
                   {"simulated_seconds_per_wall_second", r.simulated_seconds_per_wall_second},
                   {"warnings", r.warnings}};
  if (r.fluid)
    j["fluid"] = {{"cells_x", r.fluid_cells_x},
                  {"cells_z", r.fluid_cells_z},
                  {"fluid_time_step", r.fluid_time_step},
                  {"substeps", r.substeps},
                  {"fluidize_steps", r.fluidize_steps},
                  {"fluid_steps", r.fluid_steps},
                  {"wall_seconds_dem", r.timers.dem},
                  {"wall_seconds_fluid", r.timers.fluid},
                  {"wall_seconds_coupling", r.timers.coupling},
                  {"max_drag_stability_number", r.max_drag_stability_number},
                  {"drag_on_particles_z", r.momentum_balance.particles_z},
                  {"drag_reaction_on_fluid_z", r.momentum_balance.fluid_z},
                  {"pressure_force_on_particles_z", r.momentum_balance.pressure_z},
                  {"fluid_mass_residual", r.fluid_mass_residual},
                  {"fluid_csv", (dir / "fluid.csv").string()},
                  {"fluid_pvd", (dir / "fluid.pvd").string()}};
  if (r.fluid && (r.momentum_balance.extra_particles_z != 0.0 ||
                  r.momentum_balance.implicit_added_mass_z != 0.0)) {
    j["fluid"]["optional_forces_on_particles_z"] = r.momentum_balance.extra_particles_z;
    j["fluid"]["implicit_added_mass_rate_z"] = r.momentum_balance.implicit_added_mass_z;
    j["fluid"]["optional_forces_source_on_fluid_z"] = r.momentum_balance.extra_fluid_z;
  }
  return j;
}

}  // namespace voidwave::dem
