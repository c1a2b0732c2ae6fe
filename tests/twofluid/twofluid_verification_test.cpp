// The 1D two-fluid model (PHYSICS.md §5) against exact properties and the local linear
// theory of §6: uniform state, conservation, one Fourier mode vs the dispersion relation.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <complex>
#include <numbers>
#include <utility>

#include "voidwave/common/error.hpp"
#include "voidwave/stability/local.hpp"
#include "voidwave/twofluid/column.hpp"
#include "voidwave/twofluid/integrator.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave {
namespace {

twofluid::ColumnParameters periodic_case(double length, int cells, twofluid::Scheme scheme) {
  twofluid::ColumnParameters p;  // seed suspension, Di Felice, P' = 3 Pa, mu_p = 1 Pa s
  p.boundary = twofluid::Boundary::periodic;
  p.scheme = scheme;
  p.length = length;
  p.cells = cells;
  return p;
}

TEST(TwoFluid, UniformPeriodicColumnStaysUniform) {
  for (twofluid::Scheme s :
       {twofluid::Scheme::muscl, twofluid::Scheme::central2, twofluid::Scheme::central4}) {
    const twofluid::TwoFluidColumn col(periodic_case(0.05, 64, s));
    const double phi0 = twofluid::uniform_solid_fraction(col.parameters().suspension,
                                                         col.parameters().closures, 0.03);
    twofluid::ColumnIntegrator in(col, col.cosine_state(phi0, 0.0, 1), 0.0, {});
    in.advance_to(2.0);
    double dphi = 0.0, vmax = 0.0;
    for (int i = 0; i < col.cells(); ++i) {
      dphi = std::max(dphi, std::abs(in.state()[2 * i] - phi0));
      vmax = std::max(vmax, std::abs(in.state()[2 * i + 1]));
    }
    // Mass fluxes are equal on every face, so phi does not move at all; v feels only the
    // ~1e-16 residual of f(phi0, U) = 1.
    EXPECT_EQ(dphi, 0.0) << to_string(s);
    EXPECT_LT(vmax, 1e-12) << to_string(s);
  }
}

// IntegratorOptions::cancel: a run whose flag another thread set stops at its next
// right-hand side with IntegrationCancelled (the waveform fit's failed evaluations), and
// one whose flag stays clear runs as without it, bit for bit.
TEST(TwoFluid, ACancelledIntegrationStopsAtItsNextRightHandSide) {
  const twofluid::TwoFluidColumn col(periodic_case(0.05, 64, twofluid::Scheme::muscl));
  const double phi0 = twofluid::uniform_solid_fraction(col.parameters().suspension,
                                                       col.parameters().closures, 0.03);
  const std::vector<double> y0 = col.cosine_state(phi0, 0.02, 1);
  std::atomic<bool> cancel{false};
  twofluid::IntegratorOptions o;
  o.cancel = &cancel;
  twofluid::ColumnIntegrator with_flag(col, y0, 0.0, o), without(col, y0, 0.0, {});
  with_flag.advance_to(0.5);
  without.advance_to(0.5);
  for (int q = 0; q < col.size(); ++q) ASSERT_EQ(with_flag.state()[q], without.state()[q]) << q;
  cancel = true;
  EXPECT_THROW(with_flag.advance_to(1.0), twofluid::IntegrationCancelled);
  EXPECT_LE(with_flag.stats().rhs_evaluations, without.stats().rhs_evaluations + 1);
}

TEST(TwoFluid, ParticleVolumeConservedToRoundOff) {
  for (twofluid::Scheme s :
       {twofluid::Scheme::muscl, twofluid::Scheme::central2, twofluid::Scheme::central4}) {
    const twofluid::TwoFluidColumn col(periodic_case(0.05, 100, s));
    const double phi0 = twofluid::uniform_solid_fraction(col.parameters().suspension,
                                                         col.parameters().closures, 0.03);
    const std::vector<double> y0 = col.cosine_state(phi0, 0.02, 1);
    twofluid::ColumnIntegrator in(col, y0, 0.0, {});
    in.advance_to(2.0);
    const double v0 = col.particle_volume(y0.data()), v1 = col.particle_volume(in.state());
    EXPECT_LT(std::abs(v1 - v0) / v0, 1e-12) << to_string(s);
  }
}

TEST(TwoFluid, ParticleVolumeConservedInTheForcedPistonBed) {
  // The seed forcing (A = 1.5 mm, f = 2 Hz: the flux swings by +-63 %), seed closures.
  twofluid::ColumnParameters p;
  p.closures.particle_pressure = twofluid::ContactPressure{0.2107, 0.64};
  p.length = 0.2;
  p.cells = 128;
  p.piston = {1.5e-3, 2.0};
  const twofluid::TwoFluidColumn col(p);
  const std::vector<double> y0 = col.bed_state(0.428, 0.05);
  twofluid::ColumnIntegrator in(col, y0, 0.0, {});
  in.advance_to(2.0);
  const double v0 = col.particle_volume(y0.data()), v1 = col.particle_volume(in.state());
  EXPECT_LT(std::abs(v1 - v0) / v0, 1e-12);
}

// The steady bed a piston run starts from (run.hpp), with the stiff closures of the
// response fit on the CFD-DEM seed runs (results/constitutive-laws/dem/: contact P_p with
// scale 7.296 Pa, P'(phi0) = 104 Pa, mu_p = 0.806 Pa s) in the seed scene's column (256
// cells over 0.3058 m, 0.06545 m of solid). The relaxation fails CVODE's error test at the
// bed surface at t = 70.35 s, while the beads are within 1.8e-8 m/s of rest and only the
// freeboard (phi ~ 0) still moves at 4e-5 m/s; it now returns the last whole second's
// state. Asserted: a state, at rest where the beads are (phi/phi0-weighted |v| below the
// 1e-7 m/s it accepts), holding the solid volume to 1e-9 (the integrator's tolerance).
TEST(TwoFluid, SteadyBedOfAStiffFittedPressureSettles) {
  twofluid::ColumnParameters p;
  p.closures.particle_pressure = twofluid::ContactPressure{7.296273402392902, 0.64};
  p.closures.particle_viscosity = twofluid::ConstantViscosity{0.80577011812449106};
  const double phi0 = twofluid::uniform_solid_fraction(p.suspension, p.closures, 0.03);
  // As twofluid_run_from_scene: 2500 beads in the 2 cm x d slab, the column twice the bed.
  const double solid =
      2500 * p.suspension.particle_volume() / (0.02 * p.suspension.particle_diameter);
  p.length = 2.0 * solid / phi0;
  p.cells = 256;
  const twofluid::TwoFluidColumn col(p);
  std::vector<double> y;
  ASSERT_NO_THROW(y = twofluid::steady_bed(col, phi0, solid, {}));
  double beads = 0.0;
  for (int i = 0; i < col.cells(); ++i)
    beads = std::max(beads, std::min(1.0, y[2 * i] / phi0) * std::abs(y[2 * i + 1]));
  EXPECT_LT(beads, 1e-7);
  EXPECT_NEAR(col.particle_volume(y.data()), col.particle_volume(col.bed_state(phi0, solid).data()),
              1e-9 * solid);
}

TEST(TwoFluid, LinearPressurePassingPackingStopsWithAClearMessage) {
  // PHYSICS.md §5: with a linear P_p nothing stops phi passing packing (the anchor's run
  // reaches 0.61 at 10 s). The rhs returns SUNDIALS' recoverable code at phi >= phi_max,
  // CVODE gives up, and the message says why.
  twofluid::ColumnParameters p;
  p.boundary = twofluid::Boundary::periodic;
  p.length = 0.05;
  p.cells = 64;
  const twofluid::TwoFluidColumn col(p);
  twofluid::ColumnIntegrator in(col, col.cosine_state(0.428, 0.02, 1), 0.0, {});
  try {
    in.advance_to(60.0);
    FAIL() << "phi should have reached packing";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("packing"), std::string::npos) << e.what();
    EXPECT_GT(in.time(), 10.0);  // after the anchor's phi = 0.61 at 10 s
  }
}

struct ModeFit {
  double growth, speed;
};

// Growth rate and phase speed of one small Fourier mode: least squares of ln|A| and arg A
// on t in [0.25, 3] s, A(t) the discrete Fourier coefficient of phi. The initial v is the
// least-stable linear eigenvector, and the other root decays at > 200 1/s.
ModeFit fourier_mode(const twofluid::ColumnParameters& p, const stability::LocalDispersion& d) {
  const twofluid::TwoFluidColumn col(p);
  const double phi0 = d.bed().solid_fraction, L = p.length, k = 2.0 * std::numbers::pi / L;
  const double amp = 1e-6;
  std::vector<double> y = col.cosine_state(phi0, amp, 1);
  const stability::complex w = d.frequencies(k)[0];
  for (int i = 0; i < col.cells(); ++i)
    y[2 * i + 1] =
        amp * std::real(w / (phi0 * k) * std::exp(stability::complex(0.0, k * col.face(i))));
  twofluid::IntegratorOptions o;
  o.relative_tolerance = 1e-10;
  o.absolute_tolerance = 1e-16;
  twofluid::ColumnIntegrator in(col, y, 0.0, o);
  std::vector<double> ts, lnA, argA;
  double unwrap = 0.0, prev = 0.0;
  for (int j = 0; j <= 110; ++j) {
    const double t = 0.25 + j * 0.025;
    in.advance_to(t);
    stability::complex A(0.0);
    for (int i = 0; i < col.cells(); ++i)
      A += (in.state()[2 * i] - phi0) * std::exp(stability::complex(0.0, -k * col.cell_centre(i)));
    double a = std::arg(A);
    if (j > 0) {
      while (a + unwrap - prev > std::numbers::pi) unwrap -= 2.0 * std::numbers::pi;
      while (a + unwrap - prev < -std::numbers::pi) unwrap += 2.0 * std::numbers::pi;
    }
    prev = a + unwrap;
    ts.push_back(t), lnA.push_back(std::log(std::abs(A))), argA.push_back(prev);
  }
  auto slope = [&](const std::vector<double>& f) {
    double st = 0, sf = 0, stt = 0, stf = 0;
    const double n = static_cast<double>(ts.size());
    for (std::size_t i = 0; i < ts.size(); ++i)
      st += ts[i], sf += f[i], stt += ts[i] * ts[i], stf += ts[i] * f[i];
    return (n * stf - st * sf) / (n * stt - st * st);
  };
  return {slope(lnA), -slope(argA) / k};
}

TEST(TwoFluid, FourierModeMatchesLocalDispersionRelation) {
  // Several wavelengths and P': unstable and stable modes. 64 cells per wavelength with the
  // fourth-order scheme: discretisation error ~ (kh)^4/100 ~ 1e-6; the bound is the 1 %
  // that the issue asks for.
  struct Case {
    double lambda, slope;
  } cases[] = {{0.02, 3.0}, {0.05, 3.0}, {0.01, 3.0}, {0.03, 12.0}};
  for (const auto& c : cases) {
    twofluid::ColumnParameters p = periodic_case(c.lambda, 64, twofluid::Scheme::central4);
    p.closures.particle_pressure = twofluid::LinearPressure{c.slope};
    const stability::LocalDispersion d(
        stability::uniform_bed(p.suspension, p.closures, p.superficial_velocity));
    const double k = 2.0 * std::numbers::pi / c.lambda;
    const stability::complex w = d.frequencies(k)[0];
    const ModeFit m = fourier_mode(p, d);
    std::cout << "lambda " << c.lambda << " P' " << c.slope << ": growth " << m.growth << " vs "
              << w.imag() << ", speed " << m.speed << " vs " << w.real() / k << "\n";
    EXPECT_NEAR(m.growth, w.imag(), 0.01 * std::abs(w.imag()));
    EXPECT_NEAR(m.speed, w.real() / k, 0.01 * w.real() / k);
  }
}

}  // namespace
}  // namespace voidwave

namespace voidwave {
namespace {

// A 24-cell column of `scheme` and `boundary` on 5 cm, forced at 1 mm, 2 Hz, and a state on
// it that is non-uniform in phi and v (the Jacobian tests' bed; v = 0 on the piston face).
std::pair<twofluid::TwoFluidColumn, std::vector<double>> nonuniform_column(
    twofluid::Boundary boundary, twofluid::Scheme scheme) {
  twofluid::ColumnParameters p;
  p.boundary = boundary;
  p.scheme = scheme;
  p.length = 0.05;
  p.cells = 24;
  p.piston = {1e-3, 2.0};
  twofluid::TwoFluidColumn col(p);
  std::vector<double> y = col.cosine_state(0.43, 0.03, 1);
  for (int i = 0; i < col.cells(); ++i) {
    y[2 * i] += 0.01 * std::sin(7.0 * i);
    y[2 * i + 1] = 1e-3 * std::cos(3.0 * i);
  }
  if (boundary == twofluid::Boundary::piston) y[2 * col.cells() - 1] = 0.0;
  return {std::move(col), std::move(y)};
}

// The automatic-differentiation Jacobian (sparse, coloured) against central finite
// differences of the same rhs, column by column, on a non-uniform state of each scheme and
// boundary. FD error ~ h^2 |f'''| + eps |f|/h with h = 1e-7: agreement to ~1e-6 of the
// column's largest entry.
TEST(TwoFluid, JacobianMatchesFiniteDifferences) {
  for (twofluid::Boundary bc : {twofluid::Boundary::periodic, twofluid::Boundary::piston}) {
    for (twofluid::Scheme s :
         {twofluid::Scheme::muscl, twofluid::Scheme::central2, twofluid::Scheme::central4}) {
      const auto [col, y] = nonuniform_column(bc, s);
      const double t = 0.1;
      std::vector<double> values(col.jacobian_row_indices().size());
      ASSERT_EQ(col.jacobian(t, y.data(), values.data()), 0);
      std::vector<double> dense(col.size() * col.size(), 0.0);
      const auto& cp = col.jacobian_column_starts();
      const auto& ri = col.jacobian_row_indices();
      for (int q = 0; q < col.size(); ++q)
        for (int k = cp[q]; k < cp[q + 1]; ++k) dense[ri[k] * col.size() + q] = values[k];
      std::vector<double> fp(col.size()), fm(col.size());
      for (int q = 0; q < col.size(); ++q) {
        const double h = 1e-7 * std::max(1e-3, std::abs(y[q]));
        std::vector<double> yp = y, ym = y;
        yp[q] += h, ym[q] -= h;
        col.rhs(t, yp.data(), fp.data());
        col.rhs(t, ym.data(), fm.data());
        double colmax = 0.0;
        for (int r = 0; r < col.size(); ++r)
          colmax = std::max(colmax, std::abs((fp[r] - fm[r]) / (2 * h)));
        for (int r = 0; r < col.size(); ++r)
          ASSERT_NEAR(dense[r * col.size() + q], (fp[r] - fm[r]) / (2 * h), 1e-5 * colmax + 1e-9)
              << to_string(s) << (bc == twofluid::Boundary::piston ? " piston" : " periodic")
              << " row " << r << " col " << q;
      }
    }
  }
}

}  // namespace
}  // namespace voidwave

namespace voidwave {
namespace {

// Nonlinear: an unstable periodic column seeded with 40 Fourier modes of equal amplitude
// 1e-4 (pseudo-random phases). The mode of largest linear growth must dominate first; the
// waves then saturate (the seed's contact P_p diverges at packing). PHYSICS.md §7: a
// saturated wave of speed c_s has P' = rho1 c_s^2 + rho2'(c_s - u0)^2; for these large
// waves (phi 0.36-0.55) that P' must be an effective slope inside the range of P_p'(phi)
// the wave spans. Measured: c_s = 0.0534 m/s, i.e. an effective P' of 7.1 Pa (P_p' spans
// 1.7-16.6 Pa over the wave), not c+(phi0) = 0.033 m/s: waves born near c+ at the Hopf point
// (small amplitude, k near k_c) are not what a far-from-threshold column saturates into.

// J s by narrow jets (jacobian_times, the sensitivities' right-hand side) against the sparse
// Jacobian's product, for 1 to 6 directions (widths 1-4 and a second pass): both are exact
// derivatives of one rhs, so they agree to round-off (1e-12 of the product's largest entry).
TEST(TwoFluid, JacobianTimesMatchesJacobianProduct) {
  for (twofluid::Boundary bc : {twofluid::Boundary::periodic, twofluid::Boundary::piston}) {
    for (twofluid::Scheme sc : {twofluid::Scheme::muscl, twofluid::Scheme::central4}) {
      const auto [col, y] = nonuniform_column(bc, sc);
      const double t = 0.1;
      std::vector<double> values(col.jacobian_row_indices().size());
      ASSERT_EQ(col.jacobian(t, y.data(), values.data()), 0);
      const auto& cp = col.jacobian_column_starts();
      const auto& ri = col.jacobian_row_indices();
      for (int n = 1; n <= 6; ++n) {
        std::vector<std::vector<double>> s(n, std::vector<double>(col.size())),
            out(n, std::vector<double>(col.size()));
        std::vector<const double*> sp;
        std::vector<double*> op;
        for (int i = 0; i < n; ++i) {
          for (int q = 0; q < col.size(); ++q) s[i][q] = std::cos(0.37 * q * (i + 1) + i);
          sp.push_back(s[i].data()), op.push_back(out[i].data());
        }
        ASSERT_EQ(col.jacobian_times(t, y.data(), n, sp.data(), op.data()), 0);
        for (int i = 0; i < n; ++i) {
          std::vector<double> product(col.size(), 0.0);
          for (int q = 0; q < col.size(); ++q)
            for (int k = cp[q]; k < cp[q + 1]; ++k) product[ri[k]] += values[k] * s[i][q];
          double largest = 0.0;
          for (double v : product) largest = std::max(largest, std::abs(v));
          ASSERT_GT(largest, 0.0);
          for (int r = 0; r < col.size(); ++r)
            ASSERT_NEAR(out[i][r], product[r], 1e-12 * largest)
                << to_string(sc) << " n " << n << " direction " << i << " row " << r;
        }
      }
    }
  }
}
TEST(TwoFluid, UnstableColumnSaturatesIntoTravellingWaves) {
  twofluid::ColumnParameters p;
  p.boundary = twofluid::Boundary::periodic;
  p.closures.particle_pressure = twofluid::ContactPressure{0.2107, 0.64};  // the seed scene's
  p.length = 0.2;
  p.cells = 256;
  const stability::LocalDispersion d(
      stability::uniform_bed(p.suspension, p.closures, p.superficial_velocity));
  const double phi0 = d.bed().solid_fraction, L = p.length;
  constexpr int modes = 40;
  int fastest = 1;
  for (int n = 1; n <= modes; ++n)
    if (d.temporal_growth_rate(2 * std::numbers::pi * n / L) >
        d.temporal_growth_rate(2 * std::numbers::pi * fastest / L))
      fastest = n;
  const twofluid::TwoFluidColumn col(p);
  std::vector<double> y(col.size(), 0.0), phase(modes + 1);
  unsigned s = 12345;
  for (int n = 1; n <= modes; ++n)
    s = s * 1103515245u + 12345u, phase[n] = 2 * std::numbers::pi * (s >> 8) / 16777216.0;
  for (int i = 0; i < col.cells(); ++i) {
    y[2 * i] = phi0;
    for (int n = 1; n <= modes; ++n)
      y[2 * i] += 1e-4 * std::cos(2 * std::numbers::pi * n * col.cell_centre(i) / L + phase[n]);
  }
  twofluid::ColumnIntegrator in(col, y, 0.0, {});
  auto mode = [&](int n) {
    stability::complex a(0.0);
    for (int i = 0; i < col.cells(); ++i)
      a += (in.state()[2 * i] - phi0) *
           std::exp(stability::complex(0.0, -2 * std::numbers::pi * n * col.cell_centre(i) / L));
    return 2.0 * a / static_cast<double>(col.cells());
  };
  auto dominant = [&] {
    int best = 1;
    for (int n = 2; n <= modes; ++n)
      if (std::abs(mode(n)) > std::abs(mode(best))) best = n;
    return best;
  };
  for (double t : {6.0, 10.0, 14.0}) {  // linear phase: amplitude 4e-4 .. 6e-3
    in.advance_to(t);
    EXPECT_EQ(dominant(), fastest) << "t = " << t;
  }
  in.advance_to(32.0);
  const double a32 = std::abs(mode(fastest));
  // Phase speed from arg of the mode, sampled every 0.05 s (|omega| dt < 1 rad: no aliasing).
  const double k = 2 * std::numbers::pi * fastest / L;
  double phase_now = std::arg(mode(fastest)), total = 0.0;
  for (double t = 32.05; t <= 40.0 + 1e-9; t += 0.05) {
    in.advance_to(t);
    const double next = std::arg(mode(fastest));
    total += std::remainder(next - phase_now, 2 * std::numbers::pi);
    phase_now = next;
  }
  const double speed = -total / (k * 8.0);  // mode ~ exp(-i omega t): arg falls at omega
  const double a40 = std::abs(mode(fastest));
  double lo = 1.0, hi = 0.0;
  for (int i = 0; i < col.cells(); ++i)
    lo = std::min(lo, in.state()[2 * i]), hi = std::max(hi, in.state()[2 * i]);
  const double c_plus = d.dynamic_wave_speed_plus(), c_lin = d.frequencies(k)[0].real() / k;
  std::cout << "fastest mode n = " << fastest << "; saturated amplitude " << a32 << " -> " << a40
            << ", phi in [" << lo << ", " << hi << "]; wave speed " << speed
            << " m/s, c+ = " << c_plus << ", linear " << c_lin
            << ", c_k = " << d.bed().kinematic_wave_speed << "\n";
  EXPECT_NEAR(a40 / a32, 1.0, 0.25);           // saturated: amplitude no longer grows e^(0.3 t)
  EXPECT_LT(hi, p.closures.packing_fraction);  // bounded below packing
  const double rho2 = d.bed().rho2, u0 = d.bed().interstitial_velocity;
  const double p_eff = d.bed().rho1 * speed * speed + rho2 * (speed - u0) * (speed - u0);
  const twofluid::Closures& c = p.closures;
  std::cout << "effective P' = " << p_eff << " Pa; P_p' over the wave: " << c.pressure_slope(lo)
            << " .. " << c.pressure_slope(hi) << " Pa\n";
  EXPECT_GT(p_eff, c.pressure_slope(lo));
  EXPECT_LT(p_eff, c.pressure_slope(hi));
  EXPECT_GT(speed, c_plus);  // finite-amplitude waves: faster than c+(phi0) ...
  EXPECT_LT(speed, d.bed().kinematic_wave_speed);  // ... slower than kinematic waves
}

}  // namespace
}  // namespace voidwave

namespace voidwave {
namespace {

// Issue 19: the ring colouring (band_colouring) on small odd periodic grids, where the ring
// closes on blocks of unequal length (19, 29, 31, 37 cells) or is a complete graph (9, 13,
// 17: every cell a colour of its own; central4 on 17 cells takes two Jet passes). The
// coloured Jacobian against a dense central-difference Jacobian of the same rhs, entry by
// entry (tolerance as JacobianMatchesFiniteDifferences above), and nothing outside the
// sparsity pattern.
TEST(TwoFluid, ColouredJacobianMatchesDenseFiniteDifferencesOnOddRings) {
  for (int cells : {9, 13, 17, 19, 29, 31, 37}) {
    for (twofluid::Scheme s :
         {twofluid::Scheme::muscl, twofluid::Scheme::central2, twofluid::Scheme::central4}) {
      twofluid::ColumnParameters p = periodic_case(0.02, cells, s);
      const twofluid::TwoFluidColumn col(p);
      std::vector<double> y = col.cosine_state(0.43, 0.03, 1);
      for (int i = 0; i < col.cells(); ++i) {
        y[2 * i] += 0.01 * std::sin(7.0 * i);
        y[2 * i + 1] = 1e-3 * std::cos(3.0 * i);
      }
      const double t = 0.1;
      const int m = col.size();
      std::vector<double> values(col.jacobian_row_indices().size());
      ASSERT_EQ(col.jacobian(t, y.data(), values.data()), 0);
      std::vector<double> coloured(m * m, 0.0);
      std::vector<bool> in_pattern(m * m, false);
      const auto& cp = col.jacobian_column_starts();
      const auto& ri = col.jacobian_row_indices();
      for (int q = 0; q < m; ++q)
        for (int k = cp[q]; k < cp[q + 1]; ++k)
          coloured[ri[k] * m + q] = values[k], in_pattern[ri[k] * m + q] = true;
      std::vector<double> fp(m), fm(m);
      for (int q = 0; q < m; ++q) {
        const double h = 1e-7 * std::max(1e-3, std::abs(y[q]));
        std::vector<double> yp = y, ym = y;
        yp[q] += h, ym[q] -= h;
        ASSERT_EQ(col.rhs(t, yp.data(), fp.data()), 0);
        ASSERT_EQ(col.rhs(t, ym.data(), fm.data()), 0);
        double colmax = 0.0;
        for (int r = 0; r < m; ++r) colmax = std::max(colmax, std::abs((fp[r] - fm[r]) / (2 * h)));
        for (int r = 0; r < m; ++r) {
          const double fd = (fp[r] - fm[r]) / (2 * h);
          if (!in_pattern[r * m + q]) {
            ASSERT_EQ(fd, 0.0) << to_string(s) << " " << cells << " cells: row " << r << " col "
                               << q << " outside the pattern";
            continue;
          }
          ASSERT_NEAR(coloured[r * m + q], fd, 1e-5 * colmax + 1e-9)
              << to_string(s) << " " << cells << " cells: row " << r << " col " << q;
        }
      }
    }
  }
}

}  // namespace
}  // namespace voidwave
