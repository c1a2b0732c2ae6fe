// Wave statistics (issue 16) on synthetic fields with known answers: the block bootstrap's
// error against the true scatter over independent noise realisations (white and correlated
// noise, where the formal error is too small), the near-field criterion, signal-to-noise
// weighting, coherence, the noise verdict, band tracking and ensemble combination
// (`voidwave analyze` on synthetic run directories: analyze_test.cpp).
#include "voidwave/common/wave_statistics.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <tuple>

#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"

namespace voidwave {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
using C = std::complex<double>;

// The synthetic bed: f = 2 Hz sampled every 0.01 s (fields.csv's 50 per cycle) for 20 s
// (40 cycles, 20 blocks of 2), heights every 2 mm (dem.field_slab).
struct Bed {
  double frequency = 2.0, dt = 0.01, duration = 20.0;
  double bottom = 0.02, top = 0.10, step = 0.002;
  std::vector<double> heights() const {
    std::vector<double> z;
    for (int i = 0; bottom + i * step <= top + 1e-12; ++i) z.push_back(bottom + i * step);
    return z;
  }
  std::vector<double> times() const {
    std::vector<double> t;
    for (int n = 0; n < std::lround(duration / dt); ++n) t.push_back(n * dt);
    return t;
  }
};

// phi(z, t) = 0.4 + Re[X(z) exp(-i w t)] + noise(i, n).
SpaceTimeField forced_field(const Bed& b, const std::function<C(double)>& x,
                            const std::vector<std::vector<double>>& noise) {
  SpaceTimeField f{b.times(), b.heights(), {}};
  const double w = kTwoPi * b.frequency;
  for (std::size_t i = 0; i < f.height.size(); ++i) {
    const C xi = x(f.height[i]);
    std::vector<double> v;
    for (std::size_t n = 0; n < f.time.size(); ++n)
      v.push_back(0.4 + std::real(xi * std::exp(C(0.0, -w * f.time[n]))) + noise[i][n]);
    f.value.push_back(std::move(v));
  }
  return f;
}

// Gaussian noise of standard deviation sigma(z): white, or AR(1) in time with correlation
// time tau and AR(1) across heights with correlation length ell (stationary, unit variance
// before scaling).
std::vector<std::vector<double>> noise(const Bed& b, std::mt19937_64& rng,
                                       const std::function<double(double)>& sigma, double tau = 0.0,
                                       double ell = 0.0) {
  const std::vector<double> z = b.heights();
  const std::size_t nt = b.times().size();
  std::normal_distribution<double> g(0.0, 1.0);
  const double rt = tau > 0.0 ? std::exp(-b.dt / tau) : 0.0;
  const double rz = ell > 0.0 ? std::exp(-b.step / ell) : 0.0;
  std::vector<std::vector<double>> e(z.size(), std::vector<double>(nt));
  for (auto& row : e) {
    double x = g(rng);
    for (double& v : row) v = x, x = rt * x + std::sqrt(1.0 - rt * rt) * g(rng);
  }
  for (std::size_t i = 1; i < z.size(); ++i)
    for (std::size_t n = 0; n < nt; ++n)
      e[i][n] = rz * e[i - 1][n] + std::sqrt(1.0 - rz * rz) * e[i][n];
  for (std::size_t i = 0; i < z.size(); ++i)
    for (double& v : e[i]) v *= sigma(z[i]);
  return e;
}

double mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / x.size();
}
double rms(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return std::sqrt(s / x.size());
}
double sd(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / (x.size() - 1));
}

// The wave of (a): -Im k = 10 1/m, c = 0.1 m/s (Re k = 125.66 1/m), |X| = 0.01 at z = 2 cm.
constexpr double kGrowth = 10.0, kSpeed = 0.1;
C travelling(double z) {
  const double k = kTwoPi * 2.0 / kSpeed;
  return 0.01 * std::exp(C(kGrowth, k) * (z - 0.02));
}

// The weighted fit over every height and its block-bootstrap error, over `count` independent
// noise realisations (the primitives analyze_wave calls, with the window fixed so that the
// scatter is the fit's alone).
struct Scatter {
  std::vector<double> growth, speed, growth_error, speed_error, formal_growth, formal_speed;
};
Scatter realisations(int count, std::uint64_t seed, double sigma, double tau, double ell) {
  const Bed b;
  std::mt19937_64 rng(seed);
  Scatter s;
  const WaveStatisticsOptions o;
  for (int r = 0; r < count; ++r) {
    const SpaceTimeField f = forced_field(b, travelling,
                                          noise(
                                              b, rng, [&](double) { return sigma; }, tau, ell));
    const HarmonicProfile p = harmonic_profile(f, b.frequency, o.cycles_per_block);
    const SpatialWave w =
        fit_spatial_wave_weighted(p.height, p.amplitude, p.formal_error, b.frequency);
    std::vector<double> g, c;
    for (const auto& d : bootstrap_draws(p.blocks.count, o.resamples, o.seed + r)) {
      const SpatialWave x = fit_spatial_wave_weighted(p.height, resampled_harmonics(p, d),
                                                      p.formal_error, b.frequency);
      g.push_back(x.spatial_growth_rate), c.push_back(x.phase_speed);
    }
    s.growth.push_back(w.spatial_growth_rate), s.speed.push_back(w.phase_speed);
    s.growth_error.push_back(sd(g)), s.speed_error.push_back(sd(c));
    s.formal_growth.push_back(w.spatial_growth_rate_error),
        s.formal_speed.push_back(w.phase_speed_error);
  }
  return s;
}

// (a) White noise: the bootstrap error (rms over 100 realisations) within a factor 1.5 of
// the true scatter of the 100 estimates; the sampling scatter of a 100-sample standard
// deviation is 7 %, the bootstrap's own bias (n_b - 1) / n_b = 0.95 in variance, so 1.5 can
// fail only on a wrong error (0.96 and 0.89 here for growth and speed).
TEST(WaveStatistics, BootstrapErrorMatchesTheScatterForWhiteNoise) {
  const Scatter s = realisations(100, 1, 0.02, 0.0, 0.0);
  EXPECT_NEAR(mean(s.growth), kGrowth, 3.0 * sd(s.growth) / std::sqrt(100.0) + 0.05);
  EXPECT_NEAR(mean(s.speed), kSpeed, 3.0 * sd(s.speed) / std::sqrt(100.0) + 1e-4);
  for (const auto& [estimate, error] :
       {std::pair{s.growth, s.growth_error}, std::pair{s.speed, s.speed_error}}) {
    const double ratio = rms(error) / sd(estimate);
    EXPECT_GT(ratio, 1.0 / 1.5);
    EXPECT_LT(ratio, 1.5);
  }
}

// (a) Red noise, AR(1) correlated over a forcing cycle in time (tau = 0.5 s) and over 2 cm in
// height (ten heights): the residuals of the spatial fit are smooth, so the formal error is
// too small, here 0.43-0.48 of the true scatter (bound 0.65) and 0.4 of the bootstrap's
// (bound 0.5, free of the truth's 7 % sampling scatter), while the bootstrap, which keeps
// whole cycles at every height together, stays within a factor 1.5 of the scatter. It errs
// high (1.06-1.27 here, up to 1.35 over other seeds): a 2-cycle block sees the noise spectrum
// through a window 1 / T_block = 1 Hz wide, and this AR(1) spectrum falls steeply across
// it, so the blocks' harmonics leak more low-frequency noise than the whole record's.
TEST(WaveStatistics, FormalErrorIsTooSmallForCorrelatedNoiseAndTheBootstrapIsNot) {
  const Scatter s = realisations(100, 12, 0.03, 0.5, 0.02);
  for (const auto& [estimate, error, formal] :
       {std::tuple{s.growth, s.growth_error, s.formal_growth},
        std::tuple{s.speed, s.speed_error, s.formal_speed}}) {
    const double truth = sd(estimate);
    EXPECT_LT(rms(formal) / truth, 0.65);
    EXPECT_LT(rms(formal) / rms(error), 0.5);
    EXPECT_GT(rms(error) / truth, 1.0 / 1.5);
    EXPECT_LT(rms(error) / truth, 1.5);
  }
}

// (b) An in-phase near field B exp(-kappa z) (kappa = 80 1/m, phase 0.3 rad at every height),
// equal to the wave at 1 cm, on the wave of (a): the window starts where the near field is
// below 10 % of the wave (3.6 cm; the criterion's tolerance stops it near 3 %, 4.8 cm), and
// the fit there recovers the wave's growth and speed within 3 bootstrap errors plus 3 %
// (the near field's remaining few per cent bias the fit by ~2 %); a fit from the floor is
// off by far more (the criterion is what makes the difference).
TEST(WaveStatistics, NearFieldCriterionStartsTheWindowAboveThePistonsNearField) {
  Bed b;
  b.bottom = 0.004, b.top = 0.12;
  const double kappa = 80.0, k = kTwoPi * b.frequency / kSpeed;
  const double a0 = 0.005, B = a0 * std::exp((kappa + kGrowth) * 0.01);  // equal at z = 1 cm
  auto x = [&](double z) {
    return a0 * std::exp(C(kGrowth, k) * z) + std::polar(B * std::exp(-kappa * z), 0.3);
  };
  // near field / wave = 0.1 at z10:
  const double z10 = std::log(10.0 * B / a0) / (kappa + kGrowth);
  std::mt19937_64 rng(3);
  const SpaceTimeField f = forced_field(b, x, noise(b, rng, [](double) { return 0.005; }));
  WaveStatisticsOptions o;
  const HarmonicProfile p = harmonic_profile(f, b.frequency, o.cycles_per_block);
  const WaveAnalysis a = analyze_wave(f, p, b.bottom, b.top, o);
  ASSERT_TRUE(a.fitted && a.bootstrapped);
  EXPECT_TRUE(a.near_field.found);
  EXPECT_FALSE(a.near_field.fills_window);
  EXPECT_GE(p.height[a.first], z10);
  EXPECT_LT(p.height[a.first], 0.06);  // and leaves most of the bed to fit
  EXPECT_LT(a.near_field.top, p.height[a.first]);
  EXPECT_NEAR(a.fit.spatial_growth_rate, kGrowth,
              3.0 * a.spatial_growth_rate_error + 0.03 * kGrowth);
  EXPECT_NEAR(a.fit.phase_speed, kSpeed, 3.0 * a.phase_speed_error + 0.03 * kSpeed);
  // From the floor the near field's decay drags the growth down by tens of 1/m.
  const std::vector<double> z(p.height.begin() + a.candidate_first,
                              p.height.begin() + a.candidate_last + 1);
  const std::vector<C> xs(p.amplitude.begin() + a.candidate_first,
                          p.amplitude.begin() + a.candidate_last + 1);
  const SpatialWave floor_fit = fit_spatial_wave(z, xs, b.frequency);
  EXPECT_GT(std::abs(floor_fit.spatial_growth_rate - kGrowth), 10.0 * a.spatial_growth_rate_error);
}

// (c) Every third height ten times noisier: weights |X|^2 / sigma^2 make those heights count
// ~1/100, so the weighted fit's scatter over 20 realisations is well below the unweighted
// one's (about half for this layout; bound 0.7), and so is its bootstrap error.
TEST(WaveStatistics, SignalToNoiseWeightingShrinksTheError) {
  const Bed b;
  std::mt19937_64 rng(4);
  const std::vector<double> z = b.heights();
  auto sigma = [&](double h) {
    const auto i = std::lround((h - b.bottom) / b.step);
    return i % 3 == 0 ? 0.1 : 0.01;
  };
  std::vector<double> gw, gu, ew, eu;
  WaveStatisticsOptions o;
  for (int r = 0; r < 20; ++r) {
    const SpaceTimeField f = forced_field(b, travelling, noise(b, rng, sigma));
    const HarmonicProfile p = harmonic_profile(f, b.frequency, o.cycles_per_block);
    const auto draws = bootstrap_draws(p.blocks.count, o.resamples, o.seed);
    std::vector<double> bw, bu;
    for (const auto& d : draws) {
      const std::vector<C> x = resampled_harmonics(p, d);
      bw.push_back(
          fit_spatial_wave_weighted(z, x, p.formal_error, b.frequency).spatial_growth_rate);
      bu.push_back(fit_spatial_wave_weighted(z, x, {}, b.frequency).spatial_growth_rate);
    }
    gw.push_back(
        fit_spatial_wave_weighted(z, p.amplitude, p.formal_error, b.frequency).spatial_growth_rate);
    gu.push_back(fit_spatial_wave_weighted(z, p.amplitude, {}, b.frequency).spatial_growth_rate);
    ew.push_back(sd(bw)), eu.push_back(sd(bu));
    // Equal weights are fit_spatial_wave exactly.
    EXPECT_NEAR(gu.back(), fit_spatial_wave(z, p.amplitude, b.frequency).spatial_growth_rate, 1e-9);
  }
  EXPECT_LT(sd(gw), 0.5 * sd(gu));
  EXPECT_LT(rms(ew), 0.5 * rms(eu));
  EXPECT_GT(rms(ew) / sd(gw), 1.0 / 1.5);  // and the weighted fit's bootstrap error is honest
  EXPECT_LT(rms(ew) / sd(gw), 1.5);
  EXPECT_NEAR(mean(gw), kGrowth, 3.0 * sd(gw) / std::sqrt(20.0) + 0.05);
}

// (d) Coherence with the forcing: a clean forced response is locked to the piston (gamma^2 =
// 1 to round-off and a 1e-4 noise: > 0.999); pure noise gives E gamma^2 = 1 / n_b exactly
// for independent blocks (n_b = 20 here); its mean over 41 heights scatters by ~16 %: 40 %.
TEST(WaveStatistics, CoherenceIsOneForAForcedResponseAndOneOverBlocksForNoise) {
  const Bed b;
  std::mt19937_64 rng(5);
  const SpaceTimeField clean =
      forced_field(b, travelling, noise(b, rng, [](double) { return 1e-4; }));
  const HarmonicProfile pc = harmonic_profile(clean, b.frequency, 2);
  for (double g : pc.coherence) EXPECT_GT(g, 0.999);
  const SpaceTimeField pure = forced_field(
      b, [](double) { return C(0.0); }, noise(b, rng, [](double) { return 0.02; }));
  const HarmonicProfile pn = harmonic_profile(pure, b.frequency, 2);
  ASSERT_EQ(pn.blocks.count, 20);
  EXPECT_NEAR(mean(pn.coherence), 1.0 / 20.0, 0.4 / 20.0);
}

// (e) The noise verdict against a still bed of the same noise. White noise of sigma over N_s
// samples gives a harmonic of rms |X| = 2 sigma / sqrt(N_s): the reference within 10 % of it
// (41 heights x 20 blocks, ~3 % scatter); a forced amplitude equal to it is "not above
// noise": |X| > 2 N then happens by chance at about 1 height in 5 (9 of 41 here), fewer
// than half, though more than 3 (why the verdict also asks for half of the window);
// ten times it is above at every height.
TEST(WaveStatistics, NotAboveNoiseVerdict) {
  const Bed b;
  const double sigma = 0.02;
  std::mt19937_64 rng(6);
  WaveStatisticsOptions o;
  const SpaceTimeField still = forced_field(
      b, [](double) { return C(0.0); }, noise(b, rng, [&](double) { return sigma; }));
  const HarmonicProfile ps = harmonic_profile(still, b.frequency, o.cycles_per_block);
  const NoiseReference nr = noise_reference(ps, still.duration());
  const double expected = 2.0 * sigma / std::sqrt(static_cast<double>(still.time.size()));
  EXPECT_NEAR(rms(nr.amplitude), expected, 0.1 * expected);
  for (const double level : {1.0, 10.0}) {
    const SpaceTimeField forced = forced_field(
        b, [&](double z) { return std::polar(level * expected, 100.0 * z); },
        noise(b, rng, [&](double) { return sigma; }));
    const HarmonicProfile pf = harmonic_profile(forced, b.frequency, o.cycles_per_block);
    const NoiseVerdict v = noise_verdict(pf, nr, 0, pf.height.size() - 1, o);
    EXPECT_EQ(v.heights_in_window, static_cast<int>(pf.height.size()));
    if (level == 1.0) {
      EXPECT_TRUE(v.not_above_noise) << v.heights_above << " heights above noise";
      EXPECT_EQ(v.verdict, "not above noise");
    } else {
      EXPECT_FALSE(v.not_above_noise);
      EXPECT_EQ(v.verdict, "above noise");
      EXPECT_EQ(v.heights_above, v.heights_in_window);
    }
  }
}

// (f) Band tracking: phi = 0.4 + 0.01 sin(k z - w t) + noise (sigma 0.005) at c = w / k =
// 0.07 m/s: the ridge's travel time over 1 cm (0.143 s, 14 samples) refined by a parabola,
// its median over 36 pairs: within 5 % (the parabola on a sampled cosine peak is off by
// < 0.1 %), and its bootstrap error below 5 %.
TEST(WaveStatistics, BandTrackingRecoversTheBandSpeed) {
  const Bed b;
  const double c = 0.07, k = kTwoPi * b.frequency / c;
  std::mt19937_64 rng(7);
  const SpaceTimeField f = forced_field(
      b, [&](double z) { return std::polar(0.01, k * z - 0.5 * std::numbers::pi); },
      noise(b, rng, [](double) { return 0.005; }));
  WaveStatisticsOptions o;
  const HarmonicProfile p = harmonic_profile(f, b.frequency, o.cycles_per_block);
  const BandSpeed band =
      band_speed(f, p, 0, p.height.size() - 1, bootstrap_draws(p.blocks.count, 50, 1), o);
  EXPECT_EQ(band.pairs, static_cast<int>(p.height.size()) - 5);  // z + 1 cm inside the window
  EXPECT_NEAR(band.speed, c, 0.05 * c);
  EXPECT_GT(band.speed_error, 0.0);
  EXPECT_LT(band.speed_error, 0.05 * c);
}

// (g) Ensembles: {1, 2, 3, 4} give 2.5 +- sqrt(5/3)/2 (sample sd over sqrt(4)); one member
// keeps its own error; a non-finite member is left out. Profiles: the complex mean, and the
// per-component error sqrt(sum |X_m - X|^2 / (2 n (n - 1))).
TEST(WaveStatistics, EnsembleCombination) {
  const EnsembleEstimate e =
      combine_members({{1.0, 0.1}, {2.0, 0.1}, {3.0, 0.1}, {4.0, 0.1}, {std::nan(""), 0.1}});
  EXPECT_EQ(e.members, 4);
  EXPECT_DOUBLE_EQ(e.mean, 2.5);
  EXPECT_NEAR(e.scatter, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_NEAR(e.error, std::sqrt(5.0 / 3.0) / 2.0, 1e-12);
  EXPECT_EQ(e.error_method, "member-scatter");
  const EnsembleEstimate one = combine_members({{3.0, 0.2}});
  EXPECT_EQ(one.members, 1);
  EXPECT_DOUBLE_EQ(one.mean, 3.0);
  EXPECT_DOUBLE_EQ(one.error, 0.2);
  EXPECT_EQ(one.error_method, "block-bootstrap");
  const MemberProfile m1{{0.01, 0.02}, {0.4, 0.4}, {C(1.0, 1.0), C(2.0, 0.0)}, {0.1, 0.1}};
  const MemberProfile m2{
      {0.01, 0.02, 0.03}, {0.5, 0.5, 0.5}, {C(3.0, 1.0), C(2.0, 2.0), C(9.0)}, {0.1, 0.1, 0.1}};
  const EnsembleProfile p = combine_profiles({m1, m2});
  ASSERT_EQ(p.height.size(), 2u);  // 0.03 m is not in every member
  EXPECT_NEAR(std::abs(p.amplitude[0] - C(2.0, 1.0)), 0.0, 1e-12);
  EXPECT_NEAR(p.error[0], std::sqrt(2.0 / 4.0), 1e-12);
  EXPECT_NEAR(p.error[1], std::sqrt(2.0 / 4.0), 1e-12);
  EXPECT_NEAR(p.mean[0], 0.45, 1e-12);
  EXPECT_EQ(p.error_method, "member-scatter");
}

TEST(WaveStatistics, OptionsAreValidated) {
  std::string why;
  EXPECT_TRUE(WaveStatisticsOptions{}.is_valid(&why));
  WaveStatisticsOptions o;
  o.cycles_per_block = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_EQ(why, "cycles_per_block = 0: allowed >= 1");
  o = {};
  o.min_fraction_above_noise = 1.5;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("min_fraction_above_noise"), std::string::npos);
}

// Blocks are whole cycles from the first sample: 20 s at 2 Hz and 0.01 s is 20 blocks of 2
// cycles, 100 samples each; a 19.99 s record leaves the last, partial one out.
TEST(WaveStatistics, CycleBlocks) {
  Bed b;
  const CycleBlocks k = cycle_blocks(b.times(), b.frequency, 2);
  EXPECT_EQ(k.count, 20);
  EXPECT_EQ(std::count(k.index.begin(), k.index.end(), 0), 100);
  EXPECT_EQ(k.index.back(), 19);
  b.duration = 19.99;
  const CycleBlocks p = cycle_blocks(b.times(), b.frequency, 2);
  EXPECT_EQ(p.count, 19);
  EXPECT_EQ(p.index.back(), -1);
}

}  // namespace
}  // namespace voidwave
