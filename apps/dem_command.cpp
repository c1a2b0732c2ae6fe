#include "dem_command.hpp"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/progress.hpp"
#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/run.hpp"
#include "voidwave/dem/scene.hpp"
#include "voidwave/dem/summary.hpp"

namespace voidwave {

namespace {

// The text report of a finished run (the JSON's main figures).
void print_run(const dem::DemScene& ds, const dem::RunReport& r, double t_end,
               const std::filesystem::path& dir, std::ostream& out) {
  out << "dem: " << r.particles << " particles to t = " << fmt(t_end, 6) << " s (" << r.end_step
      << " steps, "
      << (r.settle.steps > 0 ? std::to_string(r.settle.steps) + " of them settling"
                             : std::string("no settling"))
      << ") in " << fmt(r.wall_seconds, 3) << " s wall, " << fmt(r.particle_steps_per_second, 3)
      << " particle-steps/s\n  bed top " << fmt(r.contacts.bed_top * 1e3, 4) << " mm, coordination "
      << fmt(r.contacts.coordination, 4) << ", max overlap "
      << fmt(r.contacts.max_overlap / ds.parameters.particles.diameter * 100, 3)
      << " % of d\n  wrote " << r.snapshots << " snapshots (" << (dir / "particles.pvd").string()
      << "), " << r.statistics_rows << " rows of energies.csv/contacts.csv, " << r.pngs
      << " PNG, checkpoint " << r.checkpoint.string() << "\n";
  if (r.fluid)
    out << "  CFD-DEM: " << fmt(r.simulated_seconds_per_wall_second, 3)
        << " simulated s per wall s; wall time DEM " << fmt(r.timers.dem, 3) << " s, fluid "
        << fmt(r.timers.fluid, 3) << " s, coupling " << fmt(r.timers.coupling, 3) << " s; "
        << r.fluid_steps << " fluid steps; drag on particles "
        << fmt(r.momentum_balance.particles_z, 6) << " N = reaction on the fluid "
        << fmt(r.momentum_balance.fluid_z, 6) << " N\n";
}

// The CFD-DEM's grid, steps and bounds (dem/coupling.hpp), and the wash-out warning.
void print_coupling(const dem::DemScene& ds, const dem::ContactConstants& k, std::ostream& err) {
  const dem::CouplingParameters cp =
      dem::coupling_parameters(ds.parameters, k.time_step, ds.coupling);
  const Suspension& su = cp.fluid.suspension;  // the liquid and the bed's beads
  const double vt = difelice_terminal_velocity(su);
  err << "dem: CFD-DEM (dem/coupling.hpp): U = " << fmt(ds.coupling.superficial_velocity, 4)
      << " m/s, fluid grid " << cp.fluid.cells_x << " x " << cp.fluid.cells_z << " cells of "
      << fmt(cp.fluid.cell_width * 1e3, 4) << " mm from z = " << fmt(cp.grid_bottom * 1e3, 4)
      << " mm, kernel sigma " << fmt(cp.smoothing_width * 1e3, 4)
      << " mm, slab W = " << fmt(cp.slab_depth * 1e3, 4) << " mm, fluid step "
      << fmt(cp.fluid.time_step, 6) << " s = " << cp.substeps
      << " DEM steps (coupling bound m_p/beta_p = "
      << fmt(dem::coupling_time_step_bound(su, ds.coupling.superficial_velocity), 3)
      << " s), Di Felice V_t = " << fmt(vt, 4) << " m/s\n";
  if (const std::string w = dem::wash_out_warning(su, ds.coupling.superficial_velocity,
                                                  ds.parameters.container.height);
      !w.empty())
    err << "warning: " << w << "\n";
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
  if (ds.fluid) print_coupling(ds, k, err);
  err << "dem: "
      << (restart_checkpoint.empty() ? "fresh run" : "restart from " + restart_checkpoint) << ", "
      << (ds.settle && restart_checkpoint.empty() ? "settle, then " : "")
      << (ds.fluid && restart_checkpoint.empty()
              ? "fluidize " + fmt(ds.fluidize_time, 4) + " s, then "
              : "")
      << (ds.parameters.piston.amplitude > 0 ? "piston on" : "fixed base") << " for " << ds.duration
      << " s; output in " << dir.string() << "\n";

  ProgressLine line(err);
  bool producing = false;
  int last_percent = -1;
  auto progress = [&](const dem::RunProgress& p) {
    if (p.fluidizing) {
      const int percent = static_cast<int>(100 * p.fraction + 1e-6);
      if (line.tty())
        err << "\r  fluidizing: t = " << fmt(p.time, 4) << " s (" << percent << " %)   "
            << std::flush;
      else if (percent / 20 > last_percent / 20)
        err << "  fluidizing: t = " << fmt(p.time, 4) << " s (" << percent << " %)\n";
      last_percent = percent;
      return;
    }
    if (p.settling) {
      err << (line.tty() ? "\r" : "") << "  settling: t = " << fmt(p.time, 4)
          << " s, kinetic energy " << fmt(p.kinetic_energy, 3) << " J"
          << (line.tty() ? "   " : "\n") << std::flush;
      return;
    }
    if (!producing) {  // the ETA counts from the production's start
      producing = true;
      line.start();
      line.end_line();
    }
    line.report(p.time, p.end_time, p.fraction);
  };

  dem::RunReport r;
  install_interrupt_handlers();
  try {
    r = dem::run_scene(ds, dir, provenance, restart_checkpoint, progress, err);
  } catch (const dem::SimulationError& e) {
    line.end_line();
    const std::string message =
        std::string("the DEM run blew up at step ") + std::to_string(e.step()) +
        (e.particle_id() >= 0 ? ", particle " + std::to_string(e.particle_id()) : std::string()) +
        ": " + dem::in_scene_terms(e.what());
    const nlohmann::json failed{{"command", "dem"},           {"scene_source", scene.source()},
                                {"scene_hash", scene.hash()}, {"status", "blew up"},
                                {"step", e.step()},           {"particle", e.particle_id()},
                                {"message", message},         {"derived", nlohmann::json(k)}};
    write_file_atomically(dir / "summary.json", failed.dump(2) + "\n");
    throw NumericalError(message);
  } catch (const NumericalError& e) {  // the fluid coupling's guards
    line.end_line();
    const nlohmann::json failed{{"command", "dem"},
                                {"scene_source", scene.source()},
                                {"scene_hash", scene.hash()},
                                {"status", "numerical error"},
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
  line.end_line();

  const double t_end = static_cast<double>(r.end_step) * k.time_step;
  nlohmann::json j = dem::run_summary_json(ds, k, r, dir);
  add_scene_keys(j, "dem", scene);
  if (r.interrupted) j["status"] = "interrupted";
  write_file_atomically(dir / "summary.json", j.dump(2) + "\n");
  if (r.interrupted) {
    err << "dem: stopped by " << interrupt_signal_name() << " at t = " << fmt(t_end, 6)
        << " s (step " << r.end_step << "); wrote the outputs so far and the checkpoint "
        << r.checkpoint.string()
        << ". Continue (bitwise the uninterrupted run) with:\n  voidwave dem " << scene.source()
        << " [the same --set options] --out " << dir.string() << " --restart "
        << r.checkpoint.string() << "\n";
    if (json) out << j.dump(2) << "\n";
    return kExitInterrupted;
  }
  if (json)
    out << j.dump(2) << "\n";
  else
    print_run(ds, r, t_end, dir, out);
  return 0;
}

}  // namespace voidwave
