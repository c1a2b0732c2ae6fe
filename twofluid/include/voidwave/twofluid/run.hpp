#pragma once
// A twofluid run as the scene describes it: initial state, time integration, outputs.
// Outputs (DESIGN.md "Outputs"), lab frame (heights above the mean piston position,
// velocities in the lab), the column names the DEM analysis uses:
//   fields.csv   time,height,solid_fraction,particle_velocity on fixed lab heights (the
//                cell centres of the grid), every output_interval; NaN below the piston;
//                blank line between times (gnuplot pm3d order)
//   probes.csv   time,probe_height,solid_fraction,particle_velocity
// Both are written to NAME.tmp and renamed when the run ends: a killed run leaves no file
// that looks complete.
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "voidwave/twofluid/column.hpp"
#include "voidwave/twofluid/integrator.hpp"

namespace voidwave {
class Scene;

struct TwoFluidRun {
  ColumnParameters column;
  IntegratorOptions integrator;
  double end_time = 10.0;          // [s]
  double output_interval = 0.01;   // [s]
  std::vector<double> probe_heights{0.05};  // [m], lab frame
  double initial_amplitude = 0.0;  // periodic cosine perturbation [-]
  int initial_mode = 1;
  double solid_height = 0.0;       // piston: particle volume per cross-section [m]
  double uniform_solid_fraction = 0.0;  // phi0 at U
};

// Reads [twofluid] and the physics sections; validates that the bed fits the domain.
TwoFluidRun twofluid_run_from_scene(const Scene& scene);

// Steady state of the unforced piston bed holding `solid_height`, by integrating the same
// right-hand side without forcing from a uniform bed until max |v| < 1e-8 m/s (or 200 s):
// 10 nm/s moves a bead by 10 um over the bed's slowest relaxation time (~1000 s, the
// least stable global mode), far below a cell.
std::vector<double> steady_bed(const TwoFluidColumn& unforced, double phi0, double solid_height,
                               const IntegratorOptions& options);

std::vector<double> initial_state(const TwoFluidColumn& column, const TwoFluidRun& run);

struct TwoFluidResult {
  IntegratorStats stats;
  double wall_seconds = 0.0;
  double particle_volume_drift = 0.0;  // relative
  int outputs = 0;
  std::vector<double> final_state;
};

// Runs to run.end_time. out_dir empty: no files. progress: called after each output with
// the time reached.
TwoFluidResult run_twofluid(const TwoFluidRun& run, const std::filesystem::path& out_dir,
                            const std::string& csv_header,
                            const std::function<void(double)>& progress = {});

// phi and lab-frame v sampled at piston-frame height z (linear interpolation); NaN outside.
std::pair<double, double> sample_column(const TwoFluidColumn& c, const double* y, double z);

}  // namespace voidwave
