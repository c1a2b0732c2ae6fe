// The scene's [particles], [fluid] and [base] as the shared structs (properties.hpp,
// piston.hpp).
#include "voidwave/common/properties.hpp"

#include <iomanip>
#include <sstream>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/piston.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave {

std::string describe(const Suspension& s, int digits) {
  std::ostringstream m;
  m << std::setprecision(digits);
  for (const auto& f : kSuspensionFields)
    m << (&f == kSuspensionFields ? "" : ", ") << f.key << " = " << s.*f.member << ' ' << f.unit;
  return m.str();
}

Suspension suspension_from_scene(const Scene& scene) {
  if (!scene.has_section("fluid"))
    throw InputError(scene.source() +
                     ": this command needs a [fluid] section (a dry scene has no "
                     "drag, no uniform fluidized state)");
  Suspension s;
  for (const auto& f : kSuspensionFields) s.*f.member = scene.number(f.key);
  if (!(s.particle_density > s.fluid_density)) {
    std::ostringstream m;
    m << std::setprecision(12) << scene.source() << ": particles.density = " << s.particle_density
      << " kg/m^3 must exceed fluid.density = " << s.fluid_density
      << " kg/m^3 (beads that do not sink cannot be fluidized)";
    throw InputError(m.str());
  }
  try {
    require_representable(s);
  } catch (const InputError& e) {
    throw InputError(scene.source() + ": " + e.what());
  }
  return s;
}

PistonMotion piston_from_scene(const Scene& scene) {
  PistonMotion p;
  if (scene.has_section("base"))
    for (const auto& f : kPistonFields) p.*f.member = scene.number(f.key);
  return p;
}

}  // namespace voidwave
