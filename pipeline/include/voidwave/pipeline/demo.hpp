#pragma once
// The teaching demos of `voidwave demo NAME` (apps/demo_command.hpp), each under a minute on
// one core, printing what to look at.
//   convective   impulse response of the linearised model (PHYSICS.md §6) on the seed bed
//                (convective) and on the same bed with P' lowered past the absolute
//                boundary: DIR/convective.gif (gnuplot), DIR/convective.csv, and the x-t
//                diagram of the log envelope with the edge rays of the linear theory
//                (DIR/convective-xt.png, DIR/convective-xt.csv)
//   forced-bed   the forced two-fluid bed (PHYSICS.md §5) at U = 0.030 m/s (waves grow) and
//                0.018 m/s (they die): DIR/forced-bed.png, the spatial growth rate of the
//                forcing harmonic of each (`voidwave analyze`)
// --set overrides keys of the built-in seed scene. The pieces below are the tested ones.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "voidwave/stability/impulse.hpp"
#include "voidwave/stability/local.hpp"

namespace voidwave {
namespace demo {

// --- convective ------------------------------------------------------------------------

struct ImpulseCase {
  std::string label;  // "seed bed" / "P' lowered"
  stability::LocalDispersion dispersion;
  stability::Classification classification;
  stability::AbsoluteMode absolute;  // omega0, k0
};

struct ConvectiveSetup {
  ImpulseCase convective;          // the scene's bed (must be convective)
  ImpulseCase absolute;            // P' halfway between hyperbolicity and the boundary
  double hyperbolicity_threshold;  // [Pa]
  double absolute_boundary;        // P' where Im omega0 = 0 [Pa]
  stability::ImpulseGrid grid;     // long enough that neither packet wraps by end_time
  double end_time;                 // [s]
};
// From a scene's uniform state; end_time_scale scales the shown time (tests use < 1).
ConvectiveSetup convective_setup(const std::vector<std::string>& overrides,
                                 double end_time_scale = 1.0);

struct ImpulseHistory {
  std::vector<double> time;             // [s]
  std::vector<double> envelope_max;     // max over z of the packet envelope [-]
  std::vector<double> source_envelope;  // the envelope at the source [-]
};
ImpulseHistory impulse_history(const stability::ImpulseResponse& r,
                               const std::vector<double>& times);

// --- forced-bed ------------------------------------------------------------------------

struct ForcedBedRun {
  double superficial_velocity;       // U [m/s]
  double spatial_growth_rate;        // measured -Im k of the forcing harmonic [1/m]
  double spatial_growth_rate_error;  // its standard error [1/m]
  double phase_speed;                // measured [m/s]
  double local_growth_rate;          // -Im k+ of the local theory at the forcing frequency [1/m]
  double bed_height;                 // mean bed height [m]
  double probe_solid_fraction;       // mean phi at the probe (5 cm) [-]
  double probe_rms;                  // rms of phi at the probe [-]
  double wall_seconds;
  std::filesystem::path dir;  // the run directory (analysis/spacetime.csv inside)
};
struct ForcedBedSize {
  int cells = 256;        // default muscl grid: 1.2 mm, ~20 cells per forced wavelength
  double end_time = 8.0;  // [s]
  double discard = 3.0;   // [s] the waves' transit time up the bed
};
// Runs the seed bed at each U (overrides after the demo's own keys) into dir/u0.0XX.
std::vector<ForcedBedRun> forced_bed_runs(const std::vector<std::string>& overrides,
                                          const std::vector<double>& superficial_velocities,
                                          const ForcedBedSize& size,
                                          const std::filesystem::path& dir, std::ostream& err);

// --- the demos (DIR: the output directory; overrides: --set keys of the seed scene) -------

int convective_demo(const std::vector<std::string>& overrides, const std::filesystem::path& dir,
                    std::ostream& out, std::ostream& err);
int forced_bed_demo(const std::vector<std::string>& overrides, const std::filesystem::path& dir,
                    std::ostream& out, std::ostream& err);

}  // namespace demo
}  // namespace voidwave
