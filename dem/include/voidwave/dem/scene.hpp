// Scene -> DEM run: the keys of [dem], [particles], [channel] and [base]
// (common/schema/dem.toml) mapped to the library's parameter structs.
// Scene keys are validated by the scene reader (types, ranges); what needs several keys
// at once (k_n vs t_c, dt vs t_c, the piston against the container, the initial particles)
// is checked here and by the library, and reported as voidwave::InputError naming the
// scene keys.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "voidwave/common/scene.hpp"
#include "voidwave/dem/coupling.hpp"
#include "voidwave/dem/initial_conditions.hpp"
#include "voidwave/dem/parameters.hpp"

namespace voidwave::dem {

enum class InitialCondition { lattice, random, file };

struct DemScene {
  // parameters.piston is the [base] piston (zero: fixed base); the run keeps the base fixed
  // during the settle phase and starts the piston with phase 0 after it.
  DemParameters parameters;
  ExecutionOptions execution;
  InitialCondition initial_condition = InitialCondition::lattice;
  std::int64_t count = 0;  // particles.count [-]
  LatticeParameters lattice;
  RandomInsertionParameters insertion;
  std::filesystem::path initial_file;
  bool settle = true;
  double settle_kinetic_energy = 1e-10;     // [J]
  double settle_check_interval = 0.1;       // [s]
  double settle_max_time = 3.0;             // [s]
  double duration = 10.0;                   // simulated time with the piston on [s]
  double snapshot_interval = 0.1;           // [s]; 0: none
  double statistics_interval = 1e-3;        // [s]; 0: none
  double png_interval = 0.5;                // [s]; 0: none
  double checkpoint_interval = 1.0;         // [s]; 0: only at the end
  double field_interval = 0.01;             // fields.csv / probes.csv rows [s]; 0: none
  double field_slab = 2.0e-3;               // slab height of fields.csv [m]
  std::vector<double> probe_heights{0.05};  // probe band centres [m]
  double probe_thickness = 5.0e-3;          // [m]
  double slab_depth = 1.0e-3;               // W of the 2D bed (channel.depth, default d) [m]
  // CFD-DEM (the scene has [fluid]): the fluid coupling of dem/coupling.hpp.
  bool fluid = false;
  CouplingRequest coupling;    // fluid.*, W = slab_depth
  double fluidize_time = 3.0;  // at U on the still base before the piston [s]
};

// Throws InputError unless the scene is a DEM scene ([dem] present); with [fluid] it is a
// CFD-DEM scene.
void require_dem_scene(const Scene& scene);

// Maps and validates (library validation included, messages in scene keys). Throws
// InputError. Does not require a dry scene (the fluid coupling will reuse it).
DemScene dem_scene_from_scene(const Scene& scene);
DemParameters dem_parameters_from_scene(const Scene& scene);

// Creates the initial particles of the scene (lattice, random insertion or file); throws
// InputError naming the scene keys.
ParticleSet initial_particles(const DemScene& scene);

// Rewrites a library message (ParameterError) in scene keys: "contact.restitution" ->
// "dem.restitution", "piston.amplitude" -> "base.amplitude", ...
std::string in_scene_terms(const std::string& library_message);

}  // namespace voidwave::dem
