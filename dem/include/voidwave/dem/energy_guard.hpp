// The energy guard of a dry DEM run (issue 19). Contacts dissipate (e <= 1, Coulomb
// friction; cohesion only raises the friction cap), so a dry bed on a still base cannot
// gain mechanical energy, and on a moving piston a bead cannot outrun the bouncing-bead
// bound. An integration going unstable shows here before the health checks of DemSystem
// (non-finite state, overlaps > d/2, a bead through the top) see it.
//   Still base: E(t) <= E_ref + 0.01 N m g d, with E = kinetic + gravitational + elastic
//   and E_ref the energy where the guard was reset (the phase's start). Velocity Verlet's
//   energy error at t_c/dt >= 8 is O((w_n dt)^2) of the contact energy, far below the
//   tolerance: 1 % of lifting every bead by one diameter.
//   Moving piston (A w > 0, e < 1): E_kin <= 10 N (1/2) m v_b^2 with
//   v_b = (1 + e)/(1 - e) A w + sqrt(2 g H): the fixed point of one bead bouncing on the
//   piston (it leaves at v and comes back at v: v = e v + (1 + e) A w) plus the free fall
//   from the container's top H; the factor 10 leaves room for energy that collisions pass
//   between beads. With e = 1 there is no bound (a bouncing bead may gain energy without
//   limit, Fermi acceleration), and the guard checks nothing on a moving piston.
#pragma once

#include <cstddef>

#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/system.hpp"

namespace voidwave::dem {

class EnergyGuard {
 public:
  // `steps_per_collision`: the run's t_c/dt (ContactConstants), named in the message.
  EnergyGuard(const DemParameters& p, std::size_t count, double steps_per_collision);
  // Starts a phase at `time` [s]: on a still base the reference energy is e.total().
  void reset(const Energies& e, bool piston_moving, double time);
  // Throws NumericalError naming the energies, the times and the likely cause.
  void check(const Energies& e, double time) const;
  double still_tolerance() const { return still_tolerance_; }  // [J]
  double kinetic_bound() const { return kinetic_bound_; }      // [J]; inf for e = 1

 private:
  double still_tolerance_ = 0.0, kinetic_bound_ = 0.0, reference_ = 0.0, reference_time_ = 0.0;
  double steps_per_collision_ = 0.0;
  bool piston_moving_ = false;
};

}  // namespace voidwave::dem
