#include "voidwave/common/drag.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "voidwave/common/error.hpp"

namespace voidwave {

double difelice_terminal_velocity(const Suspension& s) {
  const double weight = s.density_difference() * kGravity * s.particle_volume();
  const double d = s.particle_diameter;
  double v = s.density_difference() * kGravity * d * d / (18.0 * s.fluid_viscosity);  // Stokes
  // Start below the root: Di Felice drag exceeds Stokes drag at every Re, so cap the start.
  v = std::min(v, 1e-3);
  for (int iter = 0; iter < 100; ++iter) {
    const double h = 1e-7 * v;
    const double g = DiFeliceDrag::particle_force(s, 1.0, v) - weight;
    const double dg = (DiFeliceDrag::particle_force(s, 1.0, v + h) -
                       DiFeliceDrag::particle_force(s, 1.0, v - h)) /
                      (2.0 * h);
    const double step = g / dg;
    v -= step;
    if (std::abs(step) < 1e-14 * v) return v;
  }
  throw NumericalError("difelice_terminal_velocity: Newton did not converge");
}

double richardson_zaki_exponent(double re) {
  if (re < 0.2) return 4.65;
  if (re < 1.0) return 4.35 * std::pow(re, -0.03);
  if (re < 500.0) return 4.45 * std::pow(re, -0.1);
  return 2.39;
}

void require_representable(const Suspension& s) {
  // The drag law multiplies pairs of these scales (e.g. the Reynolds number, C_D d^2 rho_f
  // u^2): each within 1e+-150 keeps every product inside double precision (1e+-308).
  // Physical suspensions lie within 1e+-30 (0.1 um to 10 cm beads, gas to heavy liquids).
  const double drho = s.density_difference(), d = s.particle_diameter;
  const double weight = drho * kGravity * s.particle_volume();                 // [N]
  const double stokes = drho * kGravity * d * d / (18.0 * s.fluid_viscosity);  // [m/s]
  const double viscous = s.fluid_viscosity / (s.fluid_density * d);            // [m/s]
  const double archimedes =
      s.fluid_density * drho * kGravity * d * d * d / (s.fluid_viscosity * s.fluid_viscosity);
  const auto fits = [](double x) { return x >= 1e-150 && x <= 1e150; };
  if (fits(weight) && fits(stokes) && fits(viscous) && fits(archimedes)) return;
  std::ostringstream m;
  m << std::setprecision(6) << describe(s, 6) << ": the beads' weight " << weight
    << " N, Stokes velocity " << stokes << " m/s, viscous velocity "
    << "mu_f/(rho_f d) " << viscous << " m/s and Archimedes number " << archimedes
    << " must each lie in [1e-150, 1e150] for the drag law to be evaluated in double precision; "
       "these values "
       "are far outside any physical suspension";
  throw InputError(m.str());
}

}  // namespace voidwave
