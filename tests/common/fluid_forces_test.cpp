// The fluid forces on a bead beside the drag (common/fluid_forces.hpp, PHYSICS.md §3).
#include "voidwave/common/fluid_forces.hpp"

#include <gtest/gtest.h>

#include "voidwave/common/properties.hpp"

namespace voidwave {
namespace {

// The Saffman-Mei lift (common/fluid_forces.hpp) against the literature formula evaluated by
// hand for a 1 mm bead in water, slip 0.01 m/s up, shear du_z/dx = 10 1/s (ω_y = −10 1/s):
// Re_s = 10, β = 0.5, Mei's f = (1 − 0.3314 √0.5) e^−1 + 0.3314 √0.5 = 0.516008,
// F_x = 1.615 d² √(ρμ/|ω|) f |u_r||ω| = 2.63529e-8 N, towards the faster fluid (+x); and
// at Re_s = 60 (Mei's second branch, f = 0.0524 √(βRe_s) = 0.117170) 3.59038e-8 N. A bead
// that leads the fluid drifts the other way; no shear or no slip, no lift.
TEST(FluidForces, SaffmanMeiLiftMatchesTheFormulaAndPointsToTheFasterFluid) {
  Suspension s;
  s.particle_diameter = 1e-3;
  s.fluid_density = 1000.0;
  s.fluid_viscosity = 1e-3;
  const PlaneForce lag = saffman_mei_lift(s, 0.0, 0.01, -10.0);
  EXPECT_NEAR(lag.x, 2.63529e-8, 1e-5 * 2.63529e-8);
  EXPECT_EQ(lag.z, 0.0);
  const PlaneForce fast = saffman_mei_lift(s, 0.0, 0.06, -10.0);
  EXPECT_NEAR(fast.x, 3.59038e-8, 1e-5 * 3.59038e-8);
  EXPECT_LT(saffman_mei_lift(s, 0.0, -0.01, -10.0).x, 0.0);  // leading bead
  EXPECT_EQ(saffman_mei_lift(s, 0.0, 0.01, 0.0).x, 0.0);
  EXPECT_EQ(saffman_mei_lift(s, 0.0, 0.0, -10.0).x, 0.0);
  // Horizontal slip in a shear: the lift is vertical, u_rx ω_y.
  EXPECT_LT(saffman_mei_lift(s, 0.01, 0.0, -10.0).z, 0.0);
}

}  // namespace
}  // namespace voidwave
