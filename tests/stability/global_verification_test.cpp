// Global linear analysis of the piston-forced bed (PHYSICS.md §6) against the time-
// integrated twofluid model and against the local spatial branch k+.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <iostream>
#include <numbers>

#include "voidwave/stability/global.hpp"
#include "voidwave/stability/local.hpp"
#include "voidwave/twofluid/integrator.hpp"

namespace voidwave {
namespace {
using C = std::complex<double>;

// Seed suspension at U = 0.03 m/s with a linear P' = 6 Pa (convective, well away from the
// absolute boundary near 3 Pa), mu_p = 1 Pa s.
twofluid::ColumnParameters bed(double length, int cells) {
  twofluid::ColumnParameters p;
  p.closures.particle_pressure = twofluid::LinearPressure{6.0};
  p.boundary = twofluid::Boundary::piston;
  p.length = length;
  p.cells = cells;
  return p;
}

TEST(GlobalAnalysis, ForcedResponseMatchesTimeIntegratedHarmonic) {
  twofluid::ColumnParameters p = bed(0.15, 100);
  const double phi0 =
      twofluid::uniform_solid_fraction(p.suspension, p.closures, p.superficial_velocity);
  const double solid = 0.04;  // bed height 0.093 m
  twofluid::IntegratorOptions tight;
  tight.relative_tolerance = 1e-8;
  tight.absolute_tolerance = 1e-14;
  const stability::GlobalAnalysis g(p, phi0, solid, tight);
  for (const stability::GlobalMode& m : g.leading_modes(3))
    std::cout << "global mode omega = " << m.frequency << " 1/s, bed fraction " << m.bed_fraction
              << "\n";
  ASSERT_LT(g.leading_modes(1).at(0).frequency.imag(), 0.0)
      << "the finite bed must be globally stable";
  const double amp = 1e-5, f = 2.0, w = 2.0 * std::numbers::pi * f;
  const stability::ForcedResponse lin = g.forced_response(amp, f);

  p.piston = {amp, f};
  const twofluid::TwoFluidColumn forced(p);
  twofluid::ColumnIntegrator in(forced, g.base_state(), 0.0, tight);
  // Transients leave the bed (waves run up and out at ~0.05 m/s; global modes decay):
  // discard 10 s, then project phi - phi_base on exp(i w t) over 4 whole periods.
  const int per_period = 40, periods = 4;
  const double t0 = 6.0, dt = 1.0 / (f * per_period);
  std::vector<C> x(p.cells, C(0.0));
  for (int s = 0; s < per_period * periods; ++s) {
    const double t = t0 + s * dt;
    in.advance_to(t);
    for (int i = 0; i < p.cells; ++i)
      x[i] += (in.state()[2 * i] - g.base_state()[2 * i]) * std::exp(C(0.0, w * t));
  }
  // Compare in the bed, below its surface layer: the top 8 cells (1.2 cm) of the bed (where the
  // limiter acts on the surface jump, so that the finite response of the front is not the
  // linearisation of the limited reconstruction; the difference reaches ~2 % four cells
  // below the surface and decays downward) are left out.
  int surface = 0;
  while (surface < p.cells && g.base_state()[2 * surface] > 0.5 * phi0) ++surface;
  double scale = 0.0, err = 0.0;
  for (int i = 0; i < p.cells; ++i) {
    x[i] *= 2.0 / (per_period * periods);
    if (i >= surface - 8) continue;
    scale = std::max(scale, std::abs(lin.solid_fraction[i]));
    err = std::max(err, std::abs(x[i] - lin.solid_fraction[i]));
  }
  std::cout << "max |harmonic - global| / max |global| = " << err / scale << " over " << surface - 8
            << " cells\n";
  EXPECT_LT(err / scale,
            0.02);  // the bound; measured ~1e-3 (time-integration and projection error)
}

TEST(GlobalAnalysis, ForcedResponseOnALongBedFollowsTheLocalSpatialBranch) {
  // Fit ln|x_phi| and arg x_phi against z over the middle of a long bed (away from the
  // piston's near field and from the waves reflected at the surface): slopes -Im k+ and
  // Re k+. Grid h = 0.5 mm, k h = 0.12 at 2 Hz: second-order dispersion error ~ (kh)^2/12
  // ~ 1e-3 on the phase speed; the bound is 3 %.
  twofluid::ColumnParameters p = bed(0.42, 840);
  const double phi0 =
      twofluid::uniform_solid_fraction(p.suspension, p.closures, p.superficial_velocity);
  const stability::GlobalAnalysis g(p, phi0, 0.13);  // bed height 0.30 m
  const double f = 2.0, w = 2.0 * std::numbers::pi * f;
  const stability::ForcedResponse r = g.forced_response(1e-5, f);
  const twofluid::TwoFluidColumn& col = g.column();
  double sz = 0, sa = 0, sp = 0, szz = 0, sza = 0, szp = 0, n = 0, unwrap = 0, prev = 0;
  bool first = true;
  for (int i = 0; i < col.cells(); ++i) {
    const double z = col.cell_centre(i);
    if (z < 0.06 || z > 0.22) continue;
    double ph = std::arg(r.solid_fraction[i]);
    if (!first) {
      while (ph + unwrap - prev > std::numbers::pi) unwrap -= 2 * std::numbers::pi;
      while (ph + unwrap - prev < -std::numbers::pi) unwrap += 2 * std::numbers::pi;
    }
    first = false;
    prev = ph + unwrap;
    const double la = std::log(std::abs(r.solid_fraction[i]));
    sz += z, sa += la, sp += prev, szz += z * z, sza += z * la, szp += z * prev, n += 1;
  }
  const double growth = (n * sza - sz * sa) / (n * szz - sz * sz);
  const double wavenumber = (n * szp - sz * sp) / (n * szz - sz * sz);  // x ~ exp(i k z): arg = k z
  const stability::LocalDispersion d(
      stability::uniform_bed(p.suspension, p.closures, p.superficial_velocity));
  const stability::complex kp = d.downstream_wavenumber(w).wavenumber;
  std::cout << "global: -Im k+ = " << growth << " 1/m, Re k+ = " << wavenumber
            << " 1/m, phase speed " << w / wavenumber << " m/s; local: " << -kp.imag() << ", "
            << kp.real() << ", " << w / kp.real() << "\n";
  EXPECT_NEAR(growth, -kp.imag(), 0.03 * std::abs(kp.imag()));
  EXPECT_NEAR(w / wavenumber, w / kp.real(), 0.03 * w / kp.real());
}

}  // namespace
}  // namespace voidwave
