// Di Felice reference numbers of PHYSICS.md §1 and the uniform state of §3.
#include <gtest/gtest.h>

#include <cmath>

#include "voidwave/common/error.hpp"
#include "voidwave/twofluid/closures.hpp"

namespace voidwave {
namespace {

// PHYSICS.md quotes 3 significant digits: tolerance half a unit of the last digit.
TEST(DiFelice, TerminalVelocityOfOneMillimetreGlassBead) {
  EXPECT_NEAR(difelice_terminal_velocity(Suspension{}), 0.134, 0.0005);
}

TEST(DiFelice, UniformSolidFractionAtTheSeedVelocities) {
  const Suspension s;
  const twofluid::Closures c;
  EXPECT_NEAR(twofluid::uniform_solid_fraction(s, c, 0.018), 0.518, 0.0005);
  EXPECT_NEAR(twofluid::uniform_solid_fraction(s, c, 0.030), 0.428, 0.0005);
}

TEST(DiFelice, UniformStateBalancesDragAndBuoyantWeight) {
  // f(phi0, U) = 1 to round-off (Newton converged to 1e-15 in phi).
  const Suspension s;
  const twofluid::Closures c;
  for (double U : {0.012, 0.018, 0.03, 0.06, 0.12}) {
    const double phi0 = twofluid::uniform_solid_fraction(s, c, U);
    EXPECT_NEAR(c.normalized_drag(s, phi0, U), 1.0, 1e-12) << "U = " << U;
    // Per-particle form: F_d(eps, U/eps) = eps drho g V_p (PHYSICS.md §3).
    const double eps = 1.0 - phi0;
    EXPECT_NEAR(DiFeliceDrag::particle_force(s, eps, U / eps) /
                    (eps * s.density_difference() * kGravity * s.particle_volume()),
                1.0, 1e-12);
  }
}

TEST(DiFelice, KinematicWaveSpeedIsTheSlopeOfTheEquilibriumCurve) {
  // c_k = -phi0 dU_eq/dphi (PHYSICS.md §6), from the Jets, against a central difference of
  // the equilibrium curve U_eq(phi) obtained by inverting phi0(U) (two root solves, each
  // converged to 1e-15): truncation ~ h^2 = 1e-12 relative, round-off ~ 1e-15/h = 1e-9.
  const Suspension s;
  const twofluid::Closures c;
  for (double U : {0.018, 0.030}) {
    const double h = 1e-6;
    const double phi_p = twofluid::uniform_solid_fraction(s, c, U * (1.0 + h));
    const double phi_m = uniform_solid_fraction(s, c, U * (1.0 - h));
    const double phi0 = uniform_solid_fraction(s, c, U);
    const double ck_fd = -phi0 * (2.0 * h * U) / (phi_p - phi_m);
    EXPECT_NEAR(twofluid::drag_slopes(s, c, phi0, U).kinematic_wave_speed, ck_fd, 1e-7 * ck_fd);
  }
}

TEST(DiFelice, SlipExponentAndEffectiveRichardsonZakiExponent) {
  // PHYSICS.md §1 and §6 quote m ~ 1.3-1.4 and n_eff = c_k (1-phi0)/(U phi0) ~ 2.9-3.1 for
  // U between 0.018 and 0.030; we get m = 1.309 and 1.415, n_eff = 3.109 and 2.863: the
  // quoted ranges are rounded, so each bound is widened by 0.05.
  const Suspension s;
  const twofluid::Closures c;
  for (double U : {0.018, 0.030}) {
    const double phi0 = twofluid::uniform_solid_fraction(s, c, U);
    const twofluid::DragSlopes d = drag_slopes(s, c, phi0, U);
    EXPECT_GT(d.slip_exponent, 1.25);
    EXPECT_LT(d.slip_exponent, 1.45);
    const double n_eff = d.kinematic_wave_speed * (1.0 - phi0) / (U * phi0);
    EXPECT_GT(n_eff, 2.85);
    EXPECT_LT(n_eff, 3.15);
  }
}

TEST(RichardsonZaki, ClosedFormsOfLinearDrag) {
  // U_eq = V_t (1-phi)^n: phi0 = 1 - (U/V_t)^(1/n), c_k = n U phi0/(1-phi0), m = 1 exactly.
  const Suspension s;
  twofluid::Closures c;
  c.drag = RichardsonZakiDrag{0.134, 2.7};
  const double U = 0.03;
  const double phi0 = twofluid::uniform_solid_fraction(s, c, U);
  EXPECT_NEAR(phi0, 1.0 - std::pow(U / 0.134, 1.0 / 2.7), 1e-13);
  const twofluid::DragSlopes d = drag_slopes(s, c, phi0, U);
  EXPECT_NEAR(d.kinematic_wave_speed, 2.7 * U * phi0 / (1.0 - phi0), 1e-14);
  EXPECT_NEAR(d.slip_exponent, 1.0, 1e-14);
}

TEST(UniformState, DoesNotExistAboveTerminalVelocityOrBelowFluidization) {
  const Suspension s;
  const twofluid::Closures c;
  EXPECT_THROW(twofluid::uniform_solid_fraction(s, c, 0.2), InputError);    // U > V_t: washes out
  EXPECT_THROW(twofluid::uniform_solid_fraction(s, c, 0.002), InputError);  // phi0 > 0.64: packed
}

}  // namespace
}  // namespace voidwave
