// Closures: every family's derivative checked by the one helper; limits and shapes.
#include "voidwave/twofluid/closures.hpp"

#include <gtest/gtest.h>

#include "derivative_check.hpp"
#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"

namespace voidwave {
namespace {
using testing::expect_jet_derivative_matches_finite_difference;

TEST(Closures, ParticlePressureDerivatives) {
  const twofluid::LinearPressure lin{3.0};
  const twofluid::KineticPressure kin{10.0, 2.0, 0.64};
  const twofluid::KineticContactPressure kc{kin, {0.5, 0.64}};
  for (double phi : {0.1, 0.3, 0.428, 0.518, 0.6}) {
    expect_jet_derivative_matches_finite_difference([&](auto p) { return lin(p); }, phi);
    expect_jet_derivative_matches_finite_difference([&](auto p) { return kin(p); }, phi);
    expect_jet_derivative_matches_finite_difference([&](auto p) { return kc(p); }, phi);
    // The closed-form slopes used by the 1D model equal the Jet derivatives.
    for (const twofluid::ParticlePressure& pp :
         {twofluid::ParticlePressure(lin), twofluid::ParticlePressure(kin),
          twofluid::ParticlePressure(kc),
          twofluid::ParticlePressure(twofluid::ContactPressure{0.2, 0.64})}) {
      const twofluid::Closures c{DiFeliceDrag{}, pp,  twofluid::ConstantViscosity{1.0}, 0.0,
                                 true,           0.64};
      const double jet = c.pressure(ceres::Jet<double, 1>(phi, 0)).v[0];
      EXPECT_NEAR(c.pressure_slope(phi), jet, 1e-12 * std::max(1.0, std::abs(jet)));
      expect_jet_derivative_matches_finite_difference([&](auto p) { return c.pressure_slope(p); },
                                                      phi);
    }
  }
}

TEST(Closures, ParticleViscosityDerivatives) {
  const twofluid::ConstantViscosity c{1.0};
  const twofluid::DivergentViscosity d{0.1, 2.0, 0.64};
  for (double phi : {0.1, 0.3, 0.428, 0.6}) {
    expect_jet_derivative_matches_finite_difference([&](auto p) { return c(p); }, phi);
    expect_jet_derivative_matches_finite_difference([&](auto p) { return d(p); }, phi);
    for (const twofluid::ParticleViscosity& mv :
         {twofluid::ParticleViscosity(c), twofluid::ParticleViscosity(d)}) {
      const twofluid::Closures cl{
          DiFeliceDrag{}, twofluid::LinearPressure{3.0}, mv, 0.0, true, 0.64};
      const double jet = cl.viscosity(ceres::Jet<double, 1>(phi, 0)).v[0];
      EXPECT_NEAR(cl.viscosity_slope(phi), jet, 1e-12 * std::max(1.0, std::abs(jet)));
    }
  }
}

TEST(Closures, DragDerivativesInSolidFractionAndSlip) {
  const Suspension s;
  const DiFeliceDrag df;
  const RichardsonZakiDrag rz{0.134, 2.7};
  for (double phi : {0.05, 0.3, 0.428, 0.55}) {
    for (double w : {1e-3, 0.018, 0.03, 0.1}) {
      expect_jet_derivative_matches_finite_difference(
          [&](auto p) { return df.normalized(s, p, decltype(p)(w)); }, phi);
      expect_jet_derivative_matches_finite_difference(
          [&](auto x) { return df.normalized(s, decltype(x)(phi), x); }, w);
      expect_jet_derivative_matches_finite_difference(
          [&](auto p) { return rz.normalized(s, p, decltype(p)(w)); }, phi);
    }
  }
}

// U_mf is where the packed bed's drag carries its buoyant weight: f(packing, U_mf) = 1, and
// the uniform state just above it sits just below packing (the same law from the other side).
TEST(Closures, MinimumFluidizationIsWhereThePackedBedIsJustCarried) {
  const Suspension s;
  const twofluid::Closures c;
  for (double packing : {0.55, 0.5729, 0.64}) {
    const double umf = twofluid::minimum_fluidization_velocity(s, c, packing);
    EXPECT_NEAR(c.normalized_drag(s, packing, umf), 1.0, 1e-12) << packing;
    EXPECT_GT(umf, 0.0);
    EXPECT_LT(umf, difelice_terminal_velocity(s));
    twofluid::Closures loose = c;
    loose.packing_fraction = 0.99;  // so that phi0 near packing is allowed
    EXPECT_NEAR(twofluid::uniform_solid_fraction(s, loose, umf * (1.0 + 1e-9)), packing, 1e-7)
        << packing;
  }
  EXPECT_THROW(twofluid::minimum_fluidization_velocity(s, c, 1.0), InputError);
}

TEST(Closures, KineticPressurePeaksAtPackingOverOnePlusExponent) {
  // d/dphi [phi (1 - phi/phi_max)^beta] = 0 at phi = phi_max/(1 + beta): non-monotonic.
  const twofluid::KineticPressure kin{10.0, 2.0, 0.64};
  const twofluid::Closures c{DiFeliceDrag{}, kin, twofluid::ConstantViscosity{1.0}, 0.0,
                             true,           0.64};
  const double peak = 0.64 / 3.0;
  EXPECT_NEAR(c.pressure_slope(peak), 0.0, 1e-12);
  EXPECT_GT(c.pressure_slope(peak - 0.05), 0.0);
  EXPECT_LT(c.pressure_slope(peak + 0.05), 0.0);
}

TEST(Closures, KineticContactPressureDivergesAtPacking) {
  const twofluid::KineticContactPressure kc{{10.0, 2.0, 0.64}, {0.5, 0.64}};
  EXPECT_GT(kc(0.6399), 1e3);  // 0.5 * 0.64 / 1e-4 = 3200 Pa
  EXPECT_GT(kc(0.6399), kc(0.63));
}

TEST(Closures, DragIsStokesLikeAtZeroSlip) {
  // The rewritten Di Felice law stays finite as u_r -> 0 and is odd in u_r.
  const Suspension s;
  const double f1 = DiFeliceDrag::particle_force(s, 0.6, 1e-9);
  EXPECT_TRUE(std::isfinite(f1));
  EXPECT_DOUBLE_EQ(DiFeliceDrag::particle_force(s, 0.6, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(DiFeliceDrag::particle_force(s, 0.6, -0.01),
                   -DiFeliceDrag::particle_force(s, 0.6, 0.01));
}

}  // namespace
}  // namespace voidwave
