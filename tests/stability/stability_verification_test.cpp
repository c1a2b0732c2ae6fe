// Local linear stability (PHYSICS.md §6): the dispersion relation against its closed-form
// limits, the spatial branch against the temporal one, and the absolute frequency from the
// double-root cubic against an independent min-max saddle search.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>

#include "voidwave/common/scene.hpp"
#include "voidwave/stability/local.hpp"
#include "voidwave/stability/map.hpp"

namespace voidwave {
namespace {

// The seed bed with the anchors' reference closures: linear P_p (P' = 3 Pa unless
// overridden), mu_p = 1 Pa s.
stability::LocalDispersion seed(const std::vector<std::string>& overrides = {}) {
  std::vector<std::string> o{"closures.particle_pressure.model=linear",
                             "closures.particle_pressure.slope=3"};
  o.insert(o.end(), overrides.begin(), overrides.end());
  const stability::LocalInputs in = stability::local_inputs_from_scene(Scene::builtin_seed(o));
  return stability::LocalDispersion(
      stability::uniform_bed(in.suspension, in.closures, in.superficial_velocity));
}

std::string slope(double p) {
  std::ostringstream s;
  s << std::setprecision(17) << "closures.particle_pressure.slope=" << p;
  return s.str();
}

double ks(const stability::LocalDispersion& d) { return 1.0 / std::sqrt(d.nu() * d.tau()); }

TEST(LocalStability, LongWavePhaseSpeedTendsToKinematicWaveSpeed) {
  // omega = c_k k + i tau (c_k-c+)(c_k-c-) k^2 + O(k^3): the phase speed error is O(k^2),
  // so it must fall by 4 per halving of k and be < 1e-5 relative at k = 1e-3 k_s
  // (k_s = 1/sqrt(nu tau), the scale where viscosity and drag relaxation compete).
  const stability::LocalDispersion d = seed();
  const double ck = d.bed().kinematic_wave_speed;
  auto err = [&](double k) { return std::abs(d.frequencies(k)[0].real() / k - ck) / ck; };
  const double k = 1e-3 * ks(d);
  EXPECT_LT(err(k), 1e-5);
  EXPECT_NEAR(err(k) / err(k / 2), 4.0, 0.05);
}

TEST(LocalStability, LongWaveGrowthRate) {
  // Im omega / k^2 -> tau (c_k - c+)(c_k - c-), with an O(k^2) correction: at k = 1e-3 k_s
  // it is below 1e-5 of the coefficient's natural scale tau c_k^2 (near Wallis the
  // coefficient itself vanishes, so a relative bound would not be meaningful).
  for (double p : {3.0, 6.0, 12.0}) {  // unstable, unstable, stable (Wallis 10.43 Pa)
    const stability::LocalDispersion d = seed({slope(p)});
    const double ck = d.bed().kinematic_wave_speed;
    const double expected =
        d.tau() * (ck - d.dynamic_wave_speed_plus()) * (ck - d.dynamic_wave_speed_minus());
    const double k = 1e-3 * ks(d);
    EXPECT_NEAR(d.temporal_growth_rate(k) / (k * k), expected, 1e-5 * d.tau() * ck * ck)
        << "P' = " << p;
  }
}

TEST(LocalStability, NeutralWavenumberFromClosedForm) {
  const stability::LocalDispersion d = seed();
  const double kc = d.neutral_wavenumber();
  ASSERT_TRUE(std::isfinite(kc));
  const double rate_scale = 1.0 / d.tau();
  EXPECT_NEAR(d.temporal_growth_rate(kc), 0.0, 1e-12 * rate_scale);  // exact: omega = c+ k_c real
  EXPECT_GT(d.temporal_growth_rate(0.99 * kc), 0.0);
  EXPECT_LT(d.temporal_growth_rate(1.01 * kc), 0.0);
  EXPECT_NEAR(d.frequencies(kc)[0].real(), d.dynamic_wave_speed_plus() * kc, 1e-10 * kc);
}

TEST(LocalStability, ShortWaveLimit) {
  // Im omega -> b/nu as k -> inf, with relative correction O(1/(nu tau k^2)).
  for (const auto& o : std::vector<std::vector<std::string>>{
           {}, {slope(0.5), "closures.fluid_inertia=false"}, {slope(1.7)}}) {
    const stability::LocalDispersion d = seed(o);
    const double k = 1e4 * ks(d);
    EXPECT_NEAR(d.temporal_growth_rate(k), d.b() / d.nu(), 1e-6 * std::abs(d.b() / d.nu()));
  }
}

TEST(LocalStability, GrowthPassesZeroAtTheWallisThreshold) {
  const stability::LocalDispersion d0 = seed();
  const double pw = d0.wallis_threshold();
  // At P' = P'_W exactly, c+ = c_k (generalised Wallis criterion).
  const stability::LocalDispersion dw = seed({slope(pw)});
  EXPECT_NEAR(dw.dynamic_wave_speed_plus(), dw.bed().kinematic_wave_speed, 1e-9);
  EXPECT_GT(seed({slope(0.99 * pw)}).max_temporal_growth().rate, 0.0);
  const stability::GrowthMaximum above = seed({slope(1.01 * pw)}).max_temporal_growth();
  EXPECT_LE(above.rate, 0.0);
  // Just below, the maximum growth is small and tends to zero linearly in (P'_W - P').
  const double g1 = seed({slope(0.99 * pw)}).max_temporal_growth().rate;
  const double g2 = seed({slope(0.995 * pw)}).max_temporal_growth().rate;
  EXPECT_NEAR(g1 / g2, 4.0, 0.2);  // growth ~ k_c^2 ~ (c_k - c+) and k_c^2 ~ (c_k - c+): quadratic
}

TEST(LocalStability, SpatialBranchSolvesTheDispersionRelation) {
  // omega(k+(omega_f)) = omega_f on one branch, to round-off.
  for (double p : {3.0, 6.0, 12.0}) {
    const stability::LocalDispersion d = seed({slope(p)});
    for (double f : {0.5, 1.0, 2.0, 3.0, 10.0}) {
      const double w = 2.0 * std::numbers::pi * f;
      const stability::complex k = d.downstream_wavenumber(w).wavenumber;
      const auto ws = d.frequencies(k);
      const double e = std::min(std::abs(ws[0] - w), std::abs(ws[1] - w));
      EXPECT_LT(e, 1e-10 * w) << "P' = " << p << ", f = " << f;
    }
  }
}

TEST(LocalStability, DownstreamBranchDecaysInAStableBedAndGrowsInAnUnstableOne) {
  // Briggs–Bers, not a sign guess: a stable bed damps the forcing downstream (Im k+ > 0);
  // a convectively unstable bed amplifies it at frequencies inside the unstable band.
  EXPECT_GT(
      seed({slope(12.0)}).downstream_wavenumber(2.0 * std::numbers::pi * 2.0).wavenumber.imag(),
      0.0);
  EXPECT_LT(
      seed({slope(3.0)}).downstream_wavenumber(2.0 * std::numbers::pi * 2.0).wavenumber.imag(),
      0.0);
  // Re k+ > 0: the waves travel up, away from the piston.
  EXPECT_GT(seed().downstream_wavenumber(2.0 * std::numbers::pi * 2.0).wavenumber.real(), 0.0);
}

TEST(LocalStability, GasterRelationForWeakGrowth) {
  // Gaster (1962): for weak growth -Im k+ ~ sigma(k_r)/c_g, with sigma the temporal growth at
  // k_r = Re k+ and c_g = d Re omega/dk there; the error is higher order in the growth.
  const double pw = seed().wallis_threshold();
  auto gaster_error = [&](double frac) {
    const stability::LocalDispersion d = seed({slope(frac * pw)});
    const double w = 2.0 * std::numbers::pi * 0.5;
    const stability::complex kp = d.downstream_wavenumber(w).wavenumber;
    const double kr = kp.real(), h = 1e-5 * kr;
    const double sigma = d.temporal_growth_rate(kr);
    const double cg =
        (d.frequencies(kr + h)[0].real() - d.frequencies(kr - h)[0].real()) / (2.0 * h);
    return std::abs(-kp.imag() - sigma / cg) / std::abs(kp.imag());
  };
  const double strong = gaster_error(0.3), weak = gaster_error(0.9);
  std::cout << "Gaster relative error: P' = 0.3 P'_W: " << strong << ", 0.9 P'_W: " << weak << "\n";
  EXPECT_LT(weak, 1e-4);
  EXPECT_LT(weak, strong);
}

TEST(LocalStability, AbsoluteFrequencyMatchesSaddleSearch) {
  // Cubic double root against min over Im k of max over Re k of Im omega; the search is
  // converged to ~1e-9 of the rate scale by golden sections on a 401 x 201 grid.
  for (const auto& o :
       std::vector<std::vector<std::string>>{{},
                                             {slope(2.0)},
                                             {slope(6.0)},
                                             {slope(1.0), "closures.fluid_inertia=false"},
                                             {"closures.particle_viscosity.value=10"}}) {
    const stability::LocalDispersion d = seed(o);
    const double cubic = d.absolute_mode().frequency.imag();
    const double search = stability::absolute_growth_rate_by_saddle_search(d);
    std::cout << "Im omega0: cubic " << cubic << ", saddle search " << search << " 1/s\n";
    EXPECT_NEAR(cubic, search, 1e-6 / d.tau()) << (o.empty() ? "seed" : o[0]);
  }
}

TEST(LocalStability, AbsoluteWavenumberIsADoubleRoot) {
  const stability::LocalDispersion d = seed();
  const stability::AbsoluteMode m = d.absolute_mode();
  const auto ks2 = d.wavenumbers(m.frequency);
  EXPECT_LT(std::abs(ks2[0] - ks2[1]), 1e-6 * std::abs(m.wavenumber));
  EXPECT_LT(std::abs(d.residual(m.frequency, m.wavenumber)), 1e-9 * std::norm(m.frequency));
}

// P' where Im omega0 = 0, by bisection between a convective and an absolute bed.
double absolute_boundary(const std::vector<std::string>& base) {
  double lo = 0.01, hi = seed(base).wallis_threshold();
  auto with = [&](double p) {
    auto o = base;
    o.push_back(slope(p));
    return seed(o);
  };
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (with(mid).absolute_mode().frequency.imag() > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(LocalStability, AbsoluteConvectiveBoundaryWithoutFluidInertiaAtLargeNuTau) {
  // PHYSICS.md §6: without fluid inertia and for large nu tau the boundary is
  // c_d = sqrt(P'/rho_p) = c_k/2, i.e. P'_abs = rho_p c_k^2/4. Raising mu_p by 10 must bring
  // the boundary closer, and at mu_p = 1e3 Pa s within 1 %.
  double previous = 1.0;
  for (double mu : {10.0, 100.0, 1000.0}) {
    const std::vector<std::string> base{"closures.fluid_inertia=false",
                                        "closures.particle_viscosity.value=" + std::to_string(mu)};
    const stability::LocalDispersion d = seed(base);
    const double expected = d.bed().rho1 * std::pow(d.bed().kinematic_wave_speed, 2) / 4.0;
    const double rel = std::abs(absolute_boundary(base) - expected) / expected;
    std::cout << "mu_p = " << mu << " Pa s: P'_abs = " << absolute_boundary(base)
              << " Pa vs rho_p c_k^2/4 = " << expected << " Pa (relative difference " << rel
              << ")\n";
    EXPECT_LT(rel, previous) << "mu_p = " << mu;
    previous = rel;
  }
  EXPECT_LT(previous, 0.01);
}

TEST(LocalStability, ClassificationAgreesWithNumericalGrowthAndPinch) {
  // Sweep P' from the hyperbolicity threshold to beyond Wallis: stable exactly when the
  // numerically maximised growth is <= 0; absolute exactly when Im omega0 > 0.
  const stability::LocalDispersion d0 = seed();
  int seen[4] = {0, 0, 0, 0};
  for (double p = 1.0; p < 14.0; p += 0.25) {
    const stability::LocalDispersion d = seed({slope(p)});
    const stability::Classification c = d.classify();
    ++seen[static_cast<int>(c)];
    if (c == stability::Classification::ill_posed) {
      EXPECT_LT(p, d0.hyperbolicity_threshold());
      continue;
    }
    EXPECT_EQ(c == stability::Classification::stable, d.max_temporal_growth().rate <= 0.0)
        << "P' = " << p;
    if (c != stability::Classification::stable) {
      EXPECT_EQ(c == stability::Classification::absolute,
                stability::absolute_growth_rate_by_saddle_search(d) > 0.0)
          << "P' = " << p;
    }
  }
  for (int c = 0; c < 4; ++c)
    EXPECT_GT(seen[c], 0) << to_string(static_cast<stability::Classification>(c));
}

TEST(LocalStability, AgreesWithTheScipyAnchorClosedForm) {
  // ../shared/anchors/twofluid-scipy/README.md quotes its own closed-form dispersion
  // relation (independent code) at U = 0.03, P' = 3 Pa, mu_p = 1 Pa s (our seed closures):
  // lambda = 2 cm: growth 0.29998813 1/s, phase speed 0.04816287 m/s; lambda = 5 cm:
  // 0.13705702 1/s, 0.06096581 m/s. Eight digits quoted: tolerance 1e-7 relative.
  const stability::LocalDispersion d = seed();
  const struct {
    double lambda, growth, speed;
  } ref[] = {{0.02, 0.29998813, 0.04816287}, {0.05, 0.13705702, 0.06096581}};
  for (const auto& r : ref) {
    const double k = 2.0 * std::numbers::pi / r.lambda;
    const stability::complex w = d.frequencies(k)[0];
    EXPECT_NEAR(w.imag(), r.growth, 1e-7 * r.growth) << "lambda = " << r.lambda;
    EXPECT_NEAR(w.real() / k, r.speed, 1e-7 * r.speed) << "lambda = " << r.lambda;
  }
}

}  // namespace
}  // namespace voidwave

namespace voidwave {
namespace {

// Issue 19, found by the stress test of `voidwave stability` (tests/stress/README.md): the
// double-root cubic, the growth maximum and the k+ continuation as nu -> 0.

// Roots of a cubic with three scales at once (1e-3, 1, 1e12: the shape of the double-root
// cubic at small nu), each to round-off relative to itself.
TEST(LocalStability, CubicRootsWithDisparateScales) {
  const stability::complex r1(1e-3, 2e-3), r2(-1.0, 0.5), r3(3e11, -1e12);
  const stability::complex lead(0.0, -4e-9);  // c3 = -4i nu, as in (D)
  const stability::complex c2 = -lead * (r1 + r2 + r3), c1 = lead * (r1 * r2 + r1 * r3 + r2 * r3),
                           c0 = -lead * r1 * r2 * r3;
  const std::array<stability::complex, 3> r = stability::cubic_roots(lead, c2, c1, c0);
  EXPECT_LT(std::abs(r[0] - r2), 1e-12 * std::abs(r2));  // sorted by Im: r2, r1, r3
  EXPECT_LT(std::abs(r[1] - r1), 1e-12 * std::abs(r1));
  EXPECT_LT(std::abs(r[2] - r3), 1e-12 * std::abs(r3));
  const std::array<stability::complex, 3> q = stability::cubic_roots(
      0.0, 1.0, -stability::complex(1.0, 1.0), stability::complex(0.0, 1.0));  // c3 = 0
  EXPECT_LT(std::abs(q[0] - stability::complex(0.0, 1.0)), 1e-15);
  EXPECT_LT(std::abs(q[1] - 1.0), 1e-15);
  EXPECT_EQ(q[2].imag(), -std::numeric_limits<double>::infinity());
}

// The seed bed as mu_p -> 0 (P' = 3 Pa: the inviscid model is hyperbolic, b < 0): omega0,
// k0 and the growth maximum tend to the inviscid values, smoothly. Before: Re omega0 of the
// wrong sign at 1e-12 Pa s, "absolute" at 1e-20, growth rate 0 at 1e-30 (the scan window
// around k_s = 1/sqrt(nu tau) alone), the k+ continuation stalled at 1e-200 (w^2 overflow).
// Reference: mu_p = 1e-30 Pa s. omega0, k0 and k+ differ from it by < 1e-9 relative from
// 1e-12 Pa s down (measured: 4e-10 at 1e-12); the growth maximum, set at k ~ k_s where
// viscosity cuts the plateau off, converges more slowly (4e-5 relative at 1e-12, 4e-7 at
// 1e-16), so it is compared from 1e-40 down, where only round-off remains.
TEST(LocalStability, InviscidLimitIsSmooth) {
  const auto with_mu = [](double mu) {
    std::ostringstream s;
    s << std::setprecision(17) << "closures.particle_viscosity.value=" << mu;
    return seed({s.str()});
  };
  const stability::LocalDispersion ref = with_mu(1e-30);
  const stability::AbsoluteMode m0 = ref.absolute_mode();
  const double g0 = ref.max_temporal_growth().rate;
  const stability::complex kp0 = ref.downstream_wavenumber(2.0 * std::numbers::pi * 2.0).wavenumber;
  for (double mu : {1e-12, 1e-16, 1e-40, 1e-100, 1e-200, 1e-300}) {
    const stability::LocalDispersion d = with_mu(mu);
    const stability::AbsoluteMode m = d.absolute_mode();
    EXPECT_LT(std::abs(m.frequency - m0.frequency), 1e-9 * std::abs(m0.frequency)) << mu;
    EXPECT_LT(std::abs(m.wavenumber - m0.wavenumber), 1e-9 * std::abs(m0.wavenumber)) << mu;
    EXPECT_LT(std::abs(d.residual(m.frequency, m.wavenumber)), 1e-9 * std::norm(m.frequency)) << mu;
    EXPECT_EQ(d.classify(), stability::Classification::convective) << mu;
    if (mu < 1e-30) {
      EXPECT_NEAR(d.max_temporal_growth().rate, g0, 1e-9 * g0) << mu;
    }
    const stability::complex kp = d.downstream_wavenumber(2.0 * std::numbers::pi * 2.0).wavenumber;
    EXPECT_LT(std::abs(kp - kp0), 1e-9 * std::abs(kp0)) << mu;
  }
  // Independently: Im omega0 from the saddle search at 1e-12 Pa s (its grid spans the
  // viscous scale k_s, which at 1e-30 lies beyond its reach).
  const stability::LocalDispersion small = with_mu(1e-12);
  EXPECT_NEAR(small.absolute_mode().frequency.imag(),
              stability::absolute_growth_rate_by_saddle_search(small), 1e-6 / small.tau());
}

// A stiff contact pressure near packing and a small mu_p (P'(phi0) = 1.6e6 Pa, mu_p =
// 1.2e-6 Pa s; the stress test's draw, shrunk to its closures): Cardano gave Im omega0 =
// -30 1/s, not a double root; the saddle search finds -3.4e-4 1/s.
TEST(LocalStability, DoubleRootOfAStiffPressureWithSmallViscosity) {
  const stability::LocalInputs in = stability::local_inputs_from_scene(Scene::builtin_seed(
      {"fluid.superficial_velocity=0.0403694433057257", "closures.added_mass=4.08859263720308",
       "closures.fluid_inertia=false", "closures.particle_pressure.model=kinetic-contact",
       "closures.particle_pressure.scale=812067.3520164125",
       "closures.particle_pressure.exponent=0.30461520321282887",
       "closures.particle_pressure.contact_scale=146360.39591925286",
       "closures.particle_viscosity.value=1.1622595433545968e-06"}));
  const stability::LocalDispersion d(
      stability::uniform_bed(in.suspension, in.closures, in.superficial_velocity));
  const stability::AbsoluteMode m = d.absolute_mode();
  const auto k = d.wavenumbers(m.frequency);
  EXPECT_LT(std::abs(k[0] - k[1]), 1e-6 * std::abs(m.wavenumber));
  const double search = stability::absolute_growth_rate_by_saddle_search(d);
  std::cout << "P' = " << d.bed().pressure_slope << " Pa: Im omega0 cubic " << m.frequency.imag()
            << ", saddle search " << search << " 1/s\n";
  EXPECT_NEAR(m.frequency.imag(), search, 1e-6 / d.tau());
}

}  // namespace
}  // namespace voidwave

namespace voidwave {
namespace {

// Two maxima of Im omega(k) (the stress test's draw 3171 of seed 2026): an interior peak
// at k = 190 1/m and, with b > 0, the short-wave limit b/nu 0.5 % below it. The scan
// refined only its largest point, which was the last one (the limit), and reported b/nu.
// Now: the interior peak, checked against a dense scan (2000 points across 4 decades:
// spacing 0.5 %, so the scan's best lies within ~1e-5 of the true peak, below it).
TEST(LocalStability, GrowthMaximumWithAnInteriorPeakAboveTheShortWaveLimit) {
  const stability::LocalInputs in = stability::local_inputs_from_scene(Scene::builtin_seed(
      {"particles.diameter=0.0008138105985824451", "particles.density=2186.4633470802382",
       "fluid.density=1199.6305274084702", "fluid.viscosity=0.0009606041878189751",
       "closures.added_mass=1.3538184023331383", "closures.packing_fraction=0.5910933032522516",
       "closures.particle_pressure.model=linear",
       "closures.particle_pressure.slope=2.5001818903101807"}));
  const stability::LocalDispersion d(
      stability::uniform_bed(in.suspension, in.closures, in.superficial_velocity));
  ASSERT_GT(d.b(), 0.0);
  const stability::GrowthMaximum g = d.max_temporal_growth();
  double scan = -1.0;
  for (int j = 0; j <= 2000; ++j)
    scan = std::max(scan, d.temporal_growth_rate(std::pow(10.0, 1.0 + 4.0 * j / 2000)));
  std::cout << "max growth " << g.rate << " 1/s at k = " << g.wavenumber
            << " 1/m; short-wave limit b/nu = " << d.b() / d.nu() << " 1/s; dense scan " << scan
            << " 1/s\n";
  EXPECT_GT(g.rate, 1.001 * d.b() / d.nu());
  EXPECT_GE(g.rate, scan);
  EXPECT_NEAR(g.rate, scan, 1e-5 * scan);
  EXPECT_NEAR(g.wavenumber, 190.0, 5.0);
  EXPECT_NEAR(d.temporal_growth_rate(g.wavenumber), g.rate, 1e-12 * g.rate);
}

}  // namespace
}  // namespace voidwave
