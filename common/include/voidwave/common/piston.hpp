#pragma once
// The vibrating porous piston at the base of the bed, z_b = A sin(2 pi f t) (PHYSICS.md §1,
// §4): the one description the DEM, the twofluid model and the fits share. t is the
// piston's own clock (the DEM's starts when its piston is switched on).
#include <cmath>
#include <numbers>

#include "voidwave/common/scene_field.hpp"

namespace voidwave {

class Scene;

struct PistonMotion {
  double amplitude = 0.0;  // A [m], >= 0; 0 (or f = 0): a fixed base
  double frequency = 0.0;  // f [Hz], >= 0
  double omega() const { return 2.0 * std::numbers::pi * frequency; }  // [rad/s]
  bool moving() const { return amplitude > 0.0 && frequency > 0.0; }
  double position(double t) const { return amplitude * std::sin(omega() * t); }  // [m]
  double velocity(double t) const {                                              // [m/s]
    return amplitude * omega() * std::cos(omega() * t);
  }
  double acceleration(double t) const {  // [m/s^2]
    return -amplitude * omega() * omega() * std::sin(omega() * t);
  }
};

// Its scene keys ([base]).
inline constexpr SceneField<PistonMotion> kPistonFields[] = {
    {"base.amplitude", &PistonMotion::amplitude, "m"},
    {"base.frequency", &PistonMotion::frequency, "Hz"}};

// The scene's [base] (base.amplitude, base.frequency); a fixed base when it has none.
PistonMotion piston_from_scene(const Scene& scene);

}  // namespace voidwave
