// Physical and numerical parameters of the particle (DEM) model, PHYSICS.md §2.
//
// Geometry: particle centres move in the x–z plane (x horizontal, z up), each particle
// has one rotation about y. Side walls at x = 0 and x = container.width; the base is a
// porous piston at z_b(t) = A sin(2πf (t − t_on)), t_on the time the piston was switched
// on (see DemSystem::start_piston). The column is open at the top; container.height
// bounds the region a particle may reach.
//
// Every field carries its SI unit. Derived quantities (k_n, η_n, t_c, dt) are computed by
// derive_contact_constants(), never stored beside the inputs.
#pragma once

#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "voidwave/common/piston.hpp"
#include "voidwave/common/properties.hpp"

namespace voidwave::dem {

inline constexpr double kPi = std::numbers::pi;

// Monodisperse spheres: m = ρ_p π d³/6, I = m d²/10 (PHYSICS.md §2).
struct ParticleProperties {
  double diameter = 1.0e-3;  // d [m]
  double density = 2500.0;   // ρ_p [kg/m³]
};

double particle_mass(const ParticleProperties& p);               // [kg]
double particle_moment_of_inertia(const ParticleProperties& p);  // [kg m²]

// Linear spring-dashpot with tangential history and Coulomb cap (PHYSICS.md §2).
// Give exactly one of collision_time and normal_stiffness (the other 0). The collision
// time refers to a head-on particle–particle impact (m_eff = m/2); a wall impact has
// m_eff = m and lasts √2 times longer.
struct ContactParameters {
  double collision_time = 0.0;                    // t_c [s]; 0: derive from normal_stiffness
  double normal_stiffness = 0.0;                  // k_n [N/m]; 0: derive from collision_time
  double restitution = 0.9;                       // e [-], 0 < e <= 1
  double friction_coefficient = 0.0;              // tan φ [-], φ the friction angle; >= 0
  double cohesion = 0.0;                          // c [N], added to the Coulomb cap; >= 0
  double tangential_stiffness_ratio = 2.0 / 7.0;  // k_t / k_n [-] (LAMMPS default 2/7)
  double tangential_damping_ratio = 0.5;          // η_t / η_n [-] (LAMMPS default 1/2)
};

struct ContainerParameters {
  double width = 0.02;   // distance between the side walls [m]
  double height = 0.25;  // highest centre position a particle may reach [m]
};

struct IntegrationParameters {
  double time_step = 0.0;  // dt [s]; 0: t_c / steps_per_collision
  // N = t_c / dt [-] when time_step = 0: 20, PHYSICS.md §2's bound (50 until 2026-12-25; the
  // seed bed's statistics agree within the member scatter: results/ensemble-throughput/).
  double steps_per_collision = 20.0;
  double gravity = kGravity;       // g [m/s²] (PHYSICS.md, shared), acting along −z; >= 0
  double neighbour_skin = 1.0e-4;  // Verlet-list skin [m] (LAMMPS anchor: 0.1 mm)
  double initial_overlap_tolerance = 0.0;  // overlap accepted at start [m] (a settled bed
                                           // read from a file overlaps by ~mg/k_n)
};

struct DemParameters {
  ParticleProperties particles;
  ContactParameters contact;
  ContainerParameters container;
  PistonMotion piston;  // z_b(t) = A sin(2π f (t − t_on)) (common/piston.hpp)
  IntegrationParameters integration;
};

// The one table of DemParameters' numbers, in the checkpoint's order: the library's name
// (the one ParameterError messages use), the scene key ("" where the scene has none), whether
// a restart must keep it (the physics a restart continues; the piston and the start-up
// overlap tolerance may change), and the field. Checkpoints, the restart check and the
// scene-terms translation of messages all read it.
struct DemParameterField {
  const char* name;
  const char* scene_key;
  bool fixed_on_restart;
  double& (*field)(DemParameters&);
  double value(const DemParameters& p) const { return field(const_cast<DemParameters&>(p)); }
};
const std::vector<DemParameterField>& dem_parameter_fields();

// Not physics: how the run is executed. Results do not depend on these (see
// DemSystem for the reproducibility guarantees).
struct ExecutionOptions {
  int threads = 0;                           // OpenMP threads; 0: omp_get_max_threads()
  std::int64_t health_check_interval = 100;  // steps between NaN / overlap checks
};

// Constants derived from DemParameters (PHYSICS.md §2):
//   ζ = −ln e / √(π² + ln² e),  η_n = 2ζ √(m_eff k_n),
//   t_c = π / √(k_n/m_eff − (η_n/2m_eff)²) = √(π² + ln² e) √(m_eff/k_n).
struct ContactConstants {
  double normal_stiffness;             // k_n [N/m]
  double tangential_stiffness;         // k_t [N/m]
  double damping_ratio;                // ζ [-]
  double normal_damping_particle;      // η_n, particle–particle (m_eff = m/2) [kg/s]
  double normal_damping_wall;          // η_n, particle–wall (m_eff = m) [kg/s]
  double tangential_damping_particle;  // η_t, particle–particle [kg/s]
  double tangential_damping_wall;      // η_t, particle–wall [kg/s]
  double collision_time_particle;      // t_c, particle–particle [s]
  double collision_time_wall;          // t_c, particle–wall [s]
  double time_step;                    // dt [s]
  double steps_per_collision;          // t_c(particle–particle) / dt [-]
  std::vector<std::string> warnings;   // e.g. t_c/dt below 20
};

// Validates `p` (throws ParameterError naming field, value and rule) and returns the
// derived constants. t_c/dt < 8 is refused; t_c/dt < 20 is accepted with a warning.
ContactConstants derive_contact_constants(const DemParameters& p);

// Human-readable multi-line summary of the derived constants (for logs / scene echo).
std::string describe(const ContactConstants& c);

}  // namespace voidwave::dem
