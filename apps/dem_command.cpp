#include "dem_command.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/run.hpp"
#include "voidwave/dem/scene.hpp"

namespace voidwave {
namespace {

std::string fmt(double x, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << x;
  return s.str();
}

nlohmann::json constants_json(const dem::ContactConstants& k) {
  return {{"normal_stiffness", k.normal_stiffness},
          {"tangential_stiffness", k.tangential_stiffness},
          {"damping_ratio", k.damping_ratio},
          {"normal_damping_particle", k.normal_damping_particle},
          {"normal_damping_wall", k.normal_damping_wall},
          {"tangential_damping_particle", k.tangential_damping_particle},
          {"tangential_damping_wall", k.tangential_damping_wall},
          {"collision_time_particle", k.collision_time_particle},
          {"collision_time_wall", k.collision_time_wall},
          {"time_step", k.time_step},
          {"steps_per_collision", k.steps_per_collision},
          {"warnings", k.warnings}};
}

}  // namespace

int dem_command(const Scene& scene, const std::string& out_dir,
                const std::string& restart_checkpoint, bool json, std::ostream& out,
                std::ostream& err) {
  dem::require_dem_scene(scene);
  const dem::DemScene ds = dem::dem_scene_from_scene(scene);
  const dem::ContactConstants k = dem::derive_contact_constants(ds.parameters);  // validated above
  const std::filesystem::path dir =
      out_dir.empty() ? std::filesystem::path("dem-out") : std::filesystem::path(out_dir);

  err << "dem: " << ds.count << " particles, derived contact constants (PHYSICS.md §2):\n"
      << dem::describe(k);
  std::string derived_comment;
  std::istringstream derived_lines(dem::describe(k));
  for (std::string line; std::getline(derived_lines, line);) derived_comment += "# " + line + "\n";
  const std::string provenance =
      "voidwave dem, scene " + scene.source() + " (hash " + scene.hash() + ")";
  if (restart_checkpoint.empty()) {  // refused before anything is written
    try {
      dem::check_fresh_run(ds);
    } catch (const InputError& e) {
      throw InputError(scene.source() + ": " + e.what());
    }
  }
  write_file_atomically(dir / "scene.toml", "# resolved scene: " + scene.source() + " (hash " +
                                                scene.hash() + ")\n# derived by voidwave dem:\n" +
                                                derived_comment + scene.to_toml() + "\n");
  if (ds.fluid) {
    const dem::CouplingParameters cp =
        dem::coupling_parameters(ds.parameters, k.time_step, ds.coupling);
    const Suspension& su = cp.fluid.suspension;  // the liquid and the bed's beads
    const double vt = difelice_terminal_velocity(su);
    err << "dem: CFD-DEM (dem/coupling.hpp): U = " << fmt(ds.coupling.superficial_velocity)
        << " m/s, fluid grid " << cp.fluid.cells_x << " x " << cp.fluid.cells_z << " cells of "
        << fmt(cp.fluid.cell_width * 1e3) << " mm from z = " << fmt(cp.grid_bottom * 1e3)
        << " mm, kernel sigma " << fmt(cp.smoothing_width * 1e3) << " mm, slab W = "
        << fmt(cp.slab_depth * 1e3) << " mm, fluid step " << fmt(cp.fluid.time_step, 6) << " s = "
        << cp.substeps << " DEM steps (coupling bound m_p/beta_p = "
        << fmt(dem::coupling_time_step_bound(su, ds.coupling.superficial_velocity), 3)
        << " s), Di Felice V_t = " << fmt(vt) << " m/s\n";
    if (const std::string w = dem::wash_out_warning(su, ds.coupling.superficial_velocity,
                                                    ds.parameters.container.height);
        !w.empty())
      err << "warning: " << w << "\n";
  }
  err << "dem: "
      << (restart_checkpoint.empty() ? "fresh run" : "restart from " + restart_checkpoint) << ", "
      << (ds.settle && restart_checkpoint.empty() ? "settle, then " : "")
      << (ds.fluid && restart_checkpoint.empty() ? "fluidize " + fmt(ds.fluidize_time) + " s, then " : "")
      << (ds.parameters.piston.amplitude > 0 ? "piston on" : "fixed base") << " for " << ds.duration
      << " s; output in " << dir.string() << "\n";

  const bool tty = &err == &std::cerr && ::isatty(2);
  using clock = std::chrono::steady_clock;
  std::optional<clock::time_point> production_start;
  int last_decile = 0, last_percent = -1;
  auto progress = [&](const dem::RunProgress& p) {
    if (p.fluidizing) {
      const int percent = static_cast<int>(100 * p.fraction + 1e-6);
      if (tty)
        err << "\r  fluidizing: t = " << fmt(p.time) << " s (" << percent << " %)   " << std::flush;
      else if (percent / 20 > last_percent / 20)
        err << "  fluidizing: t = " << fmt(p.time) << " s (" << percent << " %)\n";
      last_percent = percent;
      return;
    }
    if (p.settling) {
      if (tty)
        err << "\r  settling: t = " << fmt(p.time) << " s, kinetic energy "
            << fmt(p.kinetic_energy, 3) << " J   " << std::flush;
      else
        err << "  settling: t = " << fmt(p.time) << " s, kinetic energy "
            << fmt(p.kinetic_energy, 3) << " J\n";
      return;
    }
    if (!production_start) {
      production_start = clock::now();
      last_percent = -1;
      if (tty) err << "\n";
    }
    const double wall = std::chrono::duration<double>(clock::now() - *production_start).count();
    const double eta = p.fraction > 0 ? wall * (1.0 - p.fraction) / p.fraction : 0.0;
    const std::string where = "  t = " + fmt(p.time) + " / " + fmt(p.end_time) + " s (";
    if (tty) {
      const int percent = static_cast<int>(100 * p.fraction + 1e-9);  // one update per percent
      if (percent == last_percent) return;
      last_percent = percent;
      err << "\r" << where << percent << " %), ETA " << fmt(eta, 2) << " s   " << std::flush;
    } else if (static_cast<int>(10 * p.fraction + 1e-9) > last_decile) {
      last_decile = static_cast<int>(10 * p.fraction + 1e-9);
      err << where << 10 * last_decile << " %), ETA " << fmt(eta, 2) << " s\n";
    }
  };

  dem::RunReport r;
  install_interrupt_handlers();
  try {
    r = dem::run_scene(ds, dir, provenance, restart_checkpoint, progress, err);
  } catch (const dem::SimulationError& e) {
    if (tty) err << "\n";
    const std::string message =
        std::string("the DEM run blew up at step ") + std::to_string(e.step()) +
        (e.particle_id() >= 0 ? ", particle " + std::to_string(e.particle_id()) : std::string()) +
        ": " + dem::in_scene_terms(e.what());
    const nlohmann::json failed{{"command", "dem"},           {"scene_source", scene.source()},
                                {"scene_hash", scene.hash()}, {"status", "blew up"},
                                {"step", e.step()},           {"particle", e.particle_id()},
                                {"message", message},         {"derived", constants_json(k)}};
    write_file_atomically(dir / "summary.json", failed.dump(2) + "\n");
    throw NumericalError(message);
  } catch (const NumericalError& e) {  // the fluid coupling's guards
    if (tty) err << "\n";
    const nlohmann::json failed{{"command", "dem"},           {"scene_source", scene.source()},
                                {"scene_hash", scene.hash()}, {"status", "numerical error"},
                                {"message", e.what()}};
    write_file_atomically(dir / "summary.json", failed.dump(2) + "\n");
    throw;
  } catch (const InputError& e) {  // the initial particles, a restart file
    throw InputError(scene.source() + ": " + e.what());
  } catch (const dem::ParameterError& e) {
    throw InputError(scene.source() + ": " + dem::in_scene_terms(e.what()));
  } catch (const dem::CheckpointError& e) {
    throw InputError(e.what());
  }
  if (tty) err << "\n";

  const double t_end = static_cast<double>(r.end_step) * k.time_step;
  nlohmann::json j{{"command", "dem"},
                   {"status", "done"},
                   {"scene_source", scene.source()},
                   {"scene_hash", scene.hash()},
                   {"scene", scene.to_json()},
                   {"derived", constants_json(k)},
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
  if (r.fluid && (r.momentum_balance.extra_particles_z != 0.0 || r.momentum_balance.implicit_added_mass_z != 0.0)) {
    j["fluid"]["optional_forces_on_particles_z"] = r.momentum_balance.extra_particles_z;
    j["fluid"]["implicit_added_mass_rate_z"] = r.momentum_balance.implicit_added_mass_z;
    j["fluid"]["optional_forces_source_on_fluid_z"] = r.momentum_balance.extra_fluid_z;
  }
  if (r.interrupted) j["status"] = "interrupted";
  write_file_atomically(dir / "summary.json", j.dump(2) + "\n");
  if (r.interrupted) {
    err << "dem: stopped by " << interrupt_signal_name() << " at t = " << fmt(t_end, 6)
        << " s (step " << r.end_step << "); wrote the outputs so far and the checkpoint "
        << r.checkpoint.string() << ". Continue (bitwise the uninterrupted run) with:\n  voidwave dem "
        << scene.source() << " [the same --set options] --out " << dir.string() << " --restart "
        << r.checkpoint.string() << "\n";
    if (json) out << j.dump(2) << "\n";
    return kExitInterrupted;
  }
  if (json) {
    out << j.dump(2) << "\n";
  } else {
    out << "dem: " << r.particles << " particles to t = " << fmt(t_end, 6) << " s (" << r.end_step
        << " steps, "
        << (r.settle.steps > 0 ? std::to_string(r.settle.steps) + " of them settling"
                               : std::string("no settling"))
        << ") in " << fmt(r.wall_seconds, 3) << " s wall, " << fmt(r.particle_steps_per_second, 3)
        << " particle-steps/s\n  bed top " << fmt(r.contacts.bed_top * 1e3) << " mm, coordination "
        << fmt(r.contacts.coordination) << ", max overlap "
        << fmt(r.contacts.max_overlap / ds.parameters.particles.diameter * 100, 3)
        << " % of d\n  wrote " << r.snapshots << " snapshots (" << (dir / "particles.pvd").string()
        << "), " << r.statistics_rows << " rows of energies.csv/contacts.csv, " << r.pngs
        << " PNG, checkpoint " << r.checkpoint.string() << "\n";
    if (r.fluid)
      out << "  CFD-DEM: " << fmt(r.simulated_seconds_per_wall_second, 3)
          << " simulated s per wall s; wall time DEM " << fmt(r.timers.dem, 3) << " s, fluid "
          << fmt(r.timers.fluid, 3) << " s, coupling " << fmt(r.timers.coupling, 3) << " s; "
          << r.fluid_steps << " fluid steps; drag on particles " << fmt(r.momentum_balance.particles_z, 6)
          << " N = reaction on the fluid " << fmt(r.momentum_balance.fluid_z, 6) << " N\n";
  }
  return 0;
}

}  // namespace voidwave
