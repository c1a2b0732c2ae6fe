#pragma once
// A twofluid run as the scene describes it: initial state, time integration, outputs.
// Outputs (DESIGN.md "Outputs"), lab frame (heights above the mean piston position,
// velocities in the lab), the column names the DEM analysis uses:
//   fields.csv   time,height,solid_fraction,particle_velocity on fixed lab heights (the
//                cell centres of the grid), every output_interval; NaN below the piston;
//                blank line between times (gnuplot pm3d order)
//   probes.csv   time,probe_height,solid_fraction,particle_velocity
//   twofluid.ckpt  the checkpoint (below)
// Both CSV files are rewritten atomically (common/io.hpp) at every checkpoint and at the
// end: a killed run leaves the outputs of its last checkpoint, never a half-written file.
//
// Checkpoints and restart. Every twofluid.checkpoint_interval (a whole number of output
// intervals; 0: none) and at t = 0 and the end, the run writes twofluid.ckpt atomically:
// the state y, the output count, the time, the initial particle volume, the solver
// statistics so far, the resolved scene, and the length and FNV-1a hash of the fields.csv
// and probes.csv bytes written so far; a magic "VWTFCKP1", a format version and an FNV-1a
// checksum of the whole file guard it (a corrupt or truncated file is refused, naming it).
// A restart (run_twofluid with restart set) reloads the state, truncates the CSV files of
// the run directory to the recorded bytes (refusing files that do not start with them) and
// continues.
//
// Bitwise restart: CVODE/ARKODE keep internal history (BDF order and Nordsieck array, step
// size) that the public API cannot restore. So the integrator is restarted at every
// scheduled checkpoint time, in the uninterrupted run as in a restarted one: both then
// compute the same floating-point operations and write the same bytes. The cost is one
// integrator start-up (first order, small first step) per checkpoint, plus rewriting the
// CSV files (O(outputs so far) each time): at the default 1 s on the seed scene no more
// steps (17642 against 17882 without checkpoints) and 8 % more wall time (the numbers:
// twofluid.checkpoint_interval in common/schema/scene.toml). Very short intervals on
// long runs make the rewrites dominate. A checkpoint written on SIGINT/SIGTERM is at an unscheduled
// output time: a restart from it is exact to the integrator tolerance, not bitwise.
// With checkpoint_interval = 0 the run neither restarts the integrator nor writes files
// before the end (results then differ from a checkpointed run at the tolerance level).
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "voidwave/twofluid/column.hpp"
#include "voidwave/twofluid/integrator.hpp"

namespace voidwave {
class Scene;
}  // namespace voidwave

namespace voidwave::twofluid {

struct TwoFluidRun {
  ColumnParameters column;
  IntegratorOptions integrator;
  double end_time = 10.0;                   // [s]
  double output_interval = 0.01;            // [s]
  double checkpoint_interval = 1.0;         // [s], a whole number of output intervals; 0: none
  std::vector<double> probe_heights{0.05};  // [m], lab frame
  double initial_amplitude = 0.0;           // periodic cosine perturbation [-]
  int initial_mode = 1;
  double solid_height = 0.0;            // piston: particle volume per cross-section [m]
  double uniform_solid_fraction = 0.0;  // phi0 at U
  std::string source = "twofluid";      // the scene's name, for messages
};

// Reads [twofluid] and the physics sections; validates that the bed fits the domain.
TwoFluidRun twofluid_run_from_scene(const Scene& scene);

// An explicit fixed step (twofluid.fixed_step with arkode-erk, or the transport of
// arkode-imex) must keep h rho(J) within the real stability interval of explicit Runge-Kutta
// methods; rho(J) is bounded by the Jacobian's Gershgorin radius (the largest row sum of
// |J|) at the initial state. Throws InputError, naming `source`, the key and the allowed
// range, above the bound; called by twofluid_run_from_scene (fixed_step.cpp).
inline constexpr double kExplicitStabilityLimit = 2.0;
double gershgorin_radius(const TwoFluidColumn& column, const std::vector<double>& y, RhsPart part,
                         int* row = nullptr);  // row: where the largest sum is
void require_stable_fixed_step(const TwoFluidRun& run, const std::string& source);
// Any method: the same radius must stay below 1 / integrator.min_step. Above it the model
// has dynamics faster than the smallest step the integrator may take, and the start from a
// sharp bed excites them (found by tests/stress: a divergent mu_p of 1.7e15 Pa s in the bed,
// radius 2.2e14 1/s, stopped CVODE at h = 1e-14 s after 5 us; dilute_floor = 1e-12, radius
// 1.2e15 1/s in the empty cells, stopped ARK-IMEX; the passing draws of the same run had
// radii up to 1.2e13 1/s, the seed bed 1.1e9 1/s). Throws InputError naming `source`, where
// the rate is and the keys that set it; called by twofluid_run_from_scene.
void require_resolvable_rates(const TwoFluidRun& run, const std::string& source);

// The output files of a run are held in memory until it ends (fields.csv: a row of ~56 B
// per cell and output, measured on the seed run; the string may hold twice that while it
// grows). Throws InputError, naming `source`, the keys and the estimate, when that exceeds
// half the physical memory; called before any work by `voidwave twofluid`.
void require_outputs_fit_in_memory(const TwoFluidRun& run, const std::string& source);

// Steady state of the unforced piston bed holding `solid_height`, by integrating the same
// right-hand side without forcing from a uniform bed until max |v| < 1e-8 m/s (or 200 s):
// 10 nm/s moves a bead by 10 um over the bed's slowest relaxation time (~1000 s, the
// least stable global mode), far below a cell. If the integrator fails on the way while
// the beads (|v| weighted by φ/φ0, which leaves out the bead-free freeboard) are within
// 1e-7 m/s of rest, the last whole second's state is returned (a stiff P_p fails at the
// bed surface so; tests/twofluid/twofluid_verification_test.cpp); otherwise the failure is thrown.
// check (if set) sees the state at every whole second and may throw to stop early.
using StateCheck = std::function<void(const std::vector<double>&)>;
std::vector<double> steady_bed(const TwoFluidColumn& unforced, double phi0, double solid_height,
                               const IntegratorOptions& options, const StateCheck& check = {});

// The periodic column's cosine state, or the piston bed's steady_bed (check: as there; with
// cvode-bdf at tolerances no looser than the defaults, whatever the run's).
std::vector<double> initial_state(const TwoFluidColumn& column, const TwoFluidRun& run,
                                  const StateCheck& check = {});
// Throws InputError (naming `source` and twofluid.length) when the start-up's steady piston
// bed y already reaches the top 10 % of the domain, where the run's guard would stop it.
void require_steady_bed_fits(const TwoFluidColumn& column, const std::vector<double>& y,
                             const std::string& source);

struct TwoFluidResult {
  IntegratorStats stats;  // summed over the integrator restarts (and the runs before a restart)
  double wall_seconds = 0.0;
  double particle_volume_drift = 0.0;  // relative
  int outputs = 0;
  std::vector<double> final_state;
  double end_time = 0.0;             // time reached [s] (< run.end_time when interrupted)
  bool interrupted = false;          // stopped by SIGINT/SIGTERM (common/interrupt.hpp)
  int checkpoints = 0;               // written by this process
  std::filesystem::path checkpoint;  // the last one written (empty: none)
  bool restarted = false;
  double restart_time = 0.0;      // [s]
  bool restart_scheduled = true;  // false: from an interrupt checkpoint (not bitwise)
};

struct TwoFluidFiles {
  std::filesystem::path dir;      // empty: no files, no checkpoints
  std::string csv_header;         // first lines of fields.csv and probes.csv
  std::string scene_toml;         // resolved scene, kept in checkpoints; a restart compares it
  std::filesystem::path restart;  // continue from this checkpoint; empty: start at t = 0
};

// The run's summary.json fields (summary.cpp; the caller adds the command and the scene):
// status, phi0, solid height, grid, times, restart, drift, outputs, checkpoints, file paths
// in `dir`, and the integrator's counters under "solver".
nlohmann::json run_summary_json(const TwoFluidRun& run, const TwoFluidResult& r,
                                const std::filesystem::path& dir);

// Runs to run.end_time, or until interrupted() (common/interrupt.hpp): then writes a final
// checkpoint and the outputs and returns with interrupted set. progress: called after each
// output with the time reached. Throws InputError for an unusable restart checkpoint (bad
// magic, version or checksum, truncated, other physics, outputs that do not match).
TwoFluidResult run_twofluid(const TwoFluidRun& run, const TwoFluidFiles& files,
                            const std::function<void(double)>& progress = {});
// No checkpoints read; out_dir empty: no files.
TwoFluidResult run_twofluid(const TwoFluidRun& run, const std::filesystem::path& out_dir,
                            const std::string& csv_header,
                            const std::function<void(double)>& progress = {});

inline constexpr const char* kTwoFluidCheckpointName = "twofluid.ckpt";

// Particle-volume guard. The mass update is conservative (column.hpp: flux differences,
// zero flux through the piston, the lid and a periodic seam), and so is every step of
// every method: BDF Newton corrections solve with a Jacobian whose phi rows sum to zero
// column by column, ERK/IMEX stages are sums of rhs values. The total particle volume
// sum(phi_i) h is therefore conserved to round-off whatever the integrator tolerance
// (PHYSICS.md §5); only round-off accumulates, with the number of steps. Measured, the
// largest drift at any output time: the seed scene (piston, forced, 10 s, 17642 CVODE
// steps) 2.5e-15 (1.1e-15 at the end); the same at relative tolerance 1e-3 (4639 steps)
// 1.1e-15 and at 1e-10 (137223 steps) 4.2e-15, on 1024 cells 3.0e-15; a periodic column
// (contact P_p, 10 s) 2.1e-15: the round-off of the sum itself, hardly growing with the
// steps. The bound, 1e-8, leaves a factor 2e6 above that, for runs up to the 1e6 s the
// schema allows. A drift above it is broken conservation (a defect), not an accuracy issue.
inline constexpr double kParticleVolumeDriftBound = 1e-8;  // relative [-]

// |volume - volume0| / volume0; throws NumericalError naming the time t, the drift, the
// bound and what to do when it exceeds kParticleVolumeDriftBound.
double check_particle_volume(double t, double volume, double volume0);

// phi and lab-frame v sampled at piston-frame height z (linear interpolation); NaN outside
// the column (a periodic column has no outside: z is read modulo its length).
std::pair<double, double> sample_column(const TwoFluidColumn& c, const double* y, double z);

}  // namespace voidwave::twofluid
