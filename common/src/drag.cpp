#include "voidwave/common/drag.hpp"

#include <algorithm>
#include <cmath>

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
                       DiFeliceDrag::particle_force(s, 1.0, v - h)) / (2.0 * h);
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

}  // namespace voidwave
