#pragma once
// Material properties of a suspension of identical spheres in a Newtonian liquid
// (PHYSICS.md §1). SI units. Shared by every module.
#include <numbers>
#include <string>

#include "voidwave/common/scene_field.hpp"

namespace voidwave {

class Scene;

// Gravitational acceleration, PHYSICS.md preamble (exact by definition of the spec).
inline constexpr double kGravity = 9.81;  // m/s^2

struct Suspension {
  double particle_diameter = 1.0e-3;  // d [m]
  double particle_density = 2500.0;   // rho_p [kg/m^3]
  double fluid_density = 1000.0;      // rho_f [kg/m^3]
  double fluid_viscosity = 1.0e-3;    // mu_f [Pa s]

  double density_difference() const { return particle_density - fluid_density; }  // [kg/m^3]
  double particle_volume() const {  // pi d^3 / 6 [m^3]
    return std::numbers::pi * particle_diameter * particle_diameter * particle_diameter / 6.0;
  }
  double particle_mass() const { return particle_density * particle_volume(); }  // [kg]
};

// Its scene keys ([particles] and [fluid]), in the order they are read and described.
inline constexpr SceneField<Suspension> kSuspensionFields[] = {
    {"particles.diameter", &Suspension::particle_diameter, "m"},
    {"particles.density", &Suspension::particle_density, "kg/m^3"},
    {"fluid.density", &Suspension::fluid_density, "kg/m^3"},
    {"fluid.viscosity", &Suspension::fluid_viscosity, "Pa s"}};

// "particles.diameter = 0.001 m, particles.density = 2500 kg/m^3, ..." to `digits` digits.
std::string describe(const Suspension& s, int digits = 6);

// The scene's [particles] and [fluid] (particles.diameter, particles.density, fluid.density,
// fluid.viscosity), read once for every module. InputError naming the scene if it has no
// [fluid] (a dry scene has no drag), if the beads do not sink, or if the drag law is not
// representable in double precision (drag.hpp, require_representable).
Suspension suspension_from_scene(const Scene& scene);

}  // namespace voidwave
