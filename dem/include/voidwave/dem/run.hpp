// A complete DEM run of a scene (what `voidwave dem` does): create the particles, settle
// them on the fixed base, with [fluid] fluidize them at U on the still base for
// dem.fluidize_time (CFD-DEM, coupling.hpp), start the piston with phase 0, run
// dem.duration, and write the outputs of DESIGN.md "Outputs" into one directory:
//   snapshots/snapshot_NNNNNN.vtp + particles.pvd   VTK for ParaView (every snapshot_interval)
//   energies.csv, contacts.csv                       commented header (scene hash, units,
//                                                    columns), a row every statistics_interval
//                                                    and one at the end
//   png/snapshot_NNNNNN.png                          through gnuplot if it is on PATH
//   dem.ckpt (+ dem.ckpt.json)                       every checkpoint_interval and at the end
//                                                    (CFD-DEM: the fluid state inside)
//   fluid.csv, fluid/snapshot_NNNNNN.vti + fluid.pvd CFD-DEM: row-mean profiles (every
//                                                    field_interval) and the grid (ParaView)
// Every file is written atomically. The output schedule counts steps from the piston start
// S (event k at production step round(k·interval/dt)), so a run restarted from a checkpoint
// writes the same rows and files as the uninterrupted run, and its final state is bitwise
// the same (DemSystem's guarantee).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "voidwave/dem/coupling.hpp"
#include "voidwave/dem/initial_conditions.hpp"
#include "voidwave/dem/scene.hpp"
#include "voidwave/dem/system.hpp"

namespace voidwave::dem {

struct RunProgress {
  bool settling = false;        // settle phase (fraction: of settle_max_time) or production
  double fraction = 0.0;        // [0, 1]
  double time = 0.0;            // simulated time since the start [s]
  double kinetic_energy = 0.0;  // [J], settle phase only
  double end_time = 0.0;        // simulated time at the end of the run [s], production only
  bool fluidizing = false;      // CFD-DEM fluidize phase (fraction: of dem.fluidize_time)
};
using ProgressCallback = std::function<void(const RunProgress&)>;

struct RunReport {
  bool restarted = false;
  bool interrupted = false;       // SIGINT/SIGTERM (common/interrupt.hpp): stopped
                                  // after a checkpoint at end_step; --restart
                                  // continues bitwise
  std::int64_t restart_step = 0;  // step of the checkpoint restarted from
  SettleReport settle;            // of the original run (kept in dem.ckpt.json)
  // The settled bed's interior solid fraction (coarse_grain.hpp settled_solid_fraction, in
  // the W-slab definition of the fields): the DEM's own packing, φ_max of its fits. NaN
  // without a settle phase (or in a run file written before 2026-12-17).
  double settled_solid_fraction = std::numeric_limits<double>::quiet_NaN();
  std::int64_t production_start_step = 0;  // S: the piston start [steps]
  std::int64_t end_step = 0;
  double wall_seconds = 0.0;
  double particle_steps_per_second = 0.0;  // of this invocation
  std::int64_t snapshots = 0, statistics_rows = 0, pngs = 0, checkpoints = 0;
  bool gnuplot_found = false;
  std::filesystem::path checkpoint;  // the last one written
  Energies energies;                 // final state
  ContactStatistics contacts;        // final state
  std::int64_t particles = 0;
  std::vector<std::string> warnings;
  double simulated_seconds_per_wall_second = 0.0;  // production phase of this invocation
  // CFD-DEM (the scene has [fluid]).
  bool fluid = false;
  std::int64_t fluidize_steps = 0;
  CouplingTimers timers;  // wall time split of this invocation [s]
  std::int64_t fluid_steps = 0;
  int substeps = 0, fluid_cells_x = 0, fluid_cells_z = 0;
  double fluid_time_step = 0.0;
  double max_drag_stability_number = 0.0;  // max dt_f beta_p/m_p (stable below 1)
  MomentumBalance momentum_balance;        // the last exchange
  double fluid_mass_residual = 0.0;        // [1/s]
};

// `preamble`: comment lines for the CSV headers (scene source and hash). `restart`: empty,
// or a checkpoint written by run_scene (dem.ckpt with its dem.ckpt.json). Throws
// InputError for a bad scene or restart file (with the cause), SimulationError on a blow-up
// after writing the outputs so far (the last checkpoint is untouched and named in the
// message). Warnings (settle not reached, no gnuplot) go to `log` and the report.
RunReport run_scene(const DemScene& scene, const std::filesystem::path& out_dir,
                    const std::string& preamble, const std::filesystem::path& restart,
                    const ProgressCallback& progress, std::ostream& log);

// Checks, before a fresh run writes anything, what run_scene would refuse once started:
// builds the initial particles and a DemSystem on the still base (walls, overlaps, the
// container) and, with [fluid], the coupling on that bed (grid, kernel, the optional
// forces). Throws InputError in scene terms ("dem.initial_condition: ...", "fluid...").
void check_fresh_run(const DemScene& scene);

// Steps between two looks at SIGINT/SIGTERM in every phase (settle, fluidize, production):
// ~3e6 particle-steps, a fifth of a second of dry DEM at the 1.5e7 particle-steps/s of one
// core (results/dem-vs-lammps), less with a fluid. A stop checkpoints there; where the
// pieces fall does not change a run (DemSystem::run and CfdDemCoupling::advance continue
// bitwise across calls), so --restart continues it bitwise, in the settle phase too.
std::int64_t stop_check_steps(std::size_t particles);

// Whether an executable `name` is on PATH.
bool on_path(const std::string& name);

}  // namespace voidwave::dem
