#include "voidwave/dem/energy_guard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "voidwave/common/error.hpp"

namespace voidwave::dem {

EnergyGuard::EnergyGuard(const DemParameters& p, std::size_t count, double steps_per_collision)
    : steps_per_collision_(steps_per_collision) {
  const double n = static_cast<double>(count), m = particle_mass(p.particles);
  const double g = p.integration.gravity, d = p.particles.diameter, e = p.contact.restitution;
  still_tolerance_ = 0.01 * n * m * std::max(g, 0.0) * d;
  const double aw = p.piston.amplitude * 2.0 * std::numbers::pi * p.piston.frequency;
  const double v =
      e < 1.0 ? (1.0 + e) / (1.0 - e) * aw + std::sqrt(2.0 * std::max(g, 0.0) * p.container.height)
              : std::numeric_limits<double>::infinity();
  kinetic_bound_ = 10.0 * n * 0.5 * m * v * v;
}

void EnergyGuard::reset(const Energies& e, bool piston_moving, double time) {
  reference_ = e.total();
  reference_time_ = time;
  piston_moving_ = piston_moving;
}

void EnergyGuard::check(const Energies& e, double time) const {
  std::ostringstream m;
  m.precision(6);
  if (!piston_moving_ && still_tolerance_ > 0.0 && e.total() > reference_ + still_tolerance_) {
    m << "dry DEM energy guard: on the still base the bed's energy rose from " << reference_
      << " J (t = " << reference_time_ << " s) to " << e.total() << " J (t = " << time
      << " s), more than 1 % of lifting every bead by one diameter (" << still_tolerance_
      << " J); dissipative contacts cannot do that";
  } else if (piston_moving_ && e.kinetic() > kinetic_bound_) {
    m << "dry DEM energy guard: the beads' kinetic energy " << e.kinetic() << " J at t = " << time
      << " s exceeds 10 times the bouncing-bead bound N m v_b^2 / 2 = " << kinetic_bound_ / 10.0
      << " J (v_b = (1 + e)/(1 - e) A w + sqrt(2 g H))";
  } else {
    return;
  }
  m << "; the integration is unstable: likely a time step too large for the contact (t_c/dt = "
    << steps_per_collision_ << "; raise dem.steps_per_collision or lower dem.time_step)";
  throw NumericalError(m.str());
}

}  // namespace voidwave::dem
