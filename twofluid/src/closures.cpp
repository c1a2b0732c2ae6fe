#include "voidwave/twofluid/closures.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave::twofluid {

Closures closures_from_scene(const Scene& scene, const Suspension& s) {
  Closures c;
  c.packing_fraction = scene.number("closures.packing_fraction");
  const std::string drag = scene.string("closures.drag");
  if (drag == "difelice") {
    c.drag = DiFeliceDrag{};
  } else {
    const double vt = difelice_terminal_velocity(s);
    const double n = scene.has("closures.richardson_zaki_exponent")
                         ? scene.number("closures.richardson_zaki_exponent")
                         : richardson_zaki_exponent(s.fluid_density * s.particle_diameter * vt /
                                                    s.fluid_viscosity);
    c.drag = RichardsonZakiDrag{vt, n};
  }
  const std::string pp = scene.string("closures.particle_pressure.model");
  if (pp == "linear") {
    c.particle_pressure = LinearPressure{scene.number("closures.particle_pressure.slope")};
  } else if (pp == "contact") {
    c.particle_pressure = ContactPressure{scene.number("closures.particle_pressure.contact_scale"),
                                          c.packing_fraction};
  } else {
    const KineticPressure kinetic{scene.number("closures.particle_pressure.scale"),
                                  scene.number("closures.particle_pressure.exponent"),
                                  c.packing_fraction};
    if (pp == "kinetic")
      c.particle_pressure = kinetic;
    else
      c.particle_pressure = KineticContactPressure{
          kinetic, {scene.number("closures.particle_pressure.contact_scale"), c.packing_fraction}};
  }
  const std::string mu = scene.string("closures.particle_viscosity.model");
  const double mu_value = scene.number("closures.particle_viscosity.value");
  if (mu == "constant")
    c.particle_viscosity = ConstantViscosity{mu_value};
  else
    c.particle_viscosity = DivergentViscosity{
        mu_value, scene.number("closures.particle_viscosity.exponent"), c.packing_fraction};
  c.added_mass = scene.number("closures.added_mass");
  c.fluid_inertia = scene.boolean("closures.fluid_inertia");
  return c;
}

double uniform_solid_fraction(const Suspension& s, const Closures& c, double U) {
  using Jet = ceres::Jet<double, 1>;
  require_representable(s);
  // h(phi) = ln f(phi, U) increases monotonically from ln f(0, U) to +inf as phi -> 1.
  const double h0 = std::log(c.normalized_drag(s, 0.0, U));
  if (!(h0 < 0.0)) {
    std::ostringstream m;
    m << "fluid.superficial_velocity = " << U
      << " m/s has no uniformly fluidized state: at or above the single-particle terminal "
         "velocity the drag on an isolated bead exceeds its buoyant weight (the bed washes out); "
         "allowed U < V_t = "
      << difelice_terminal_velocity(s) << " m/s for these beads";
    throw InputError(m.str());
  }
  double lo = 0.0, hi = 1.0, phi = 0.5;
  for (int iter = 0; iter < 200; ++iter) {
    const Jet h = log(c.normalized_drag(s, Jet(phi, 0), Jet(U)));
    if (h.a > 0.0)
      hi = phi;
    else
      lo = phi;
    double next = phi - h.a / h.v[0];
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    const bool done = std::abs(next - phi) < 1e-15 || hi - lo < 1e-15;
    phi = next;
    if (done) break;
  }
  if (phi >= c.packing_fraction) {
    std::ostringstream m;
    m << "fluid.superficial_velocity = " << U
      << " m/s is below minimum fluidization: the uniform state would need phi0 = " << phi
      << " >= closures.packing_fraction = " << c.packing_fraction;
    throw InputError(m.str());
  }
  return phi;
}

double minimum_fluidization_velocity(const Suspension& s, const Closures& c, double packing) {
  if (!(packing > 0.0 && packing < 1.0)) {
    std::ostringstream m;
    m << "minimum fluidization: the packing solid fraction " << packing
      << " is out of range: allowed (0, 1)";
    throw InputError(m.str());
  }
  // f(packing, U) increases with U from 0 (no slip) through 1 at U_mf, which lies below the
  // terminal velocity V_t (f(0, V_t) = 1 and f grows with phi): bisection on [0, V_t].
  require_representable(s);
  double lo = 0.0, hi = difelice_terminal_velocity(s);
  for (int k = 0; k < 60 && !(c.normalized_drag(s, packing, hi) > 1.0); ++k)
    lo = hi, hi *= 2.0;  // another drag law
  for (int iter = 0; iter < 200 && hi - lo > 1e-15 * hi; ++iter) {
    const double mid = 0.5 * (lo + hi);
    if (c.normalized_drag(s, packing, mid) > 1.0)
      hi = mid;
    else
      lo = mid;
  }
  return 0.5 * (lo + hi);
}

DragSlopes drag_slopes(const Suspension& s, const Closures& c, double phi0, double U) {
  using Jet = ceres::Jet<double, 2>;
  const Jet f = c.normalized_drag(s, Jet(phi0, 0), Jet(U, 1));
  return {phi0 * f.v[0] / f.v[1], U * f.v[1] / f.a};
}

}  // namespace voidwave::twofluid
