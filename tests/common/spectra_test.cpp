// Signal analysis on synthetic signals with known answers (issue 6): PSD of a sinusoid in
// noise, harmonic fit, phase-locked average, travelling wave with known growth and speed,
// random walk with known dispersion coefficient.
#include "voidwave/common/spectra.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace voidwave {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

TEST(Spectra, SinusoidInNoise) {
  const double fs = 100.0, f0 = 2.0, a = 0.05, sigma = 0.02;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> x(120000);  // 1200 s: 120 cycles
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = 0.4 + a * std::sin(kTwoPi * f0 * i / fs) + noise(rng);
  const PowerSpectrum s = welch_psd(x, fs, 4096);
  // Peak within a tenth of a bin (df = 0.024 Hz) after parabolic refinement.
  EXPECT_NEAR(s.peak_frequency(0.1), f0, 0.1 * s.resolution());
  // Parseval: sum psd df = a^2/2 + sigma^2 (Hann leakage keeps the sinusoid's power; the
  // estimate over 57 segments scatters by ~1/sqrt(57) of the noise part): 2 %.
  double total = 0.0;
  for (double d : s.density) total += d * s.resolution();
  EXPECT_NEAR(total, a * a / 2 + sigma * sigma, 0.02 * (a * a / 2 + sigma * sigma));
  // White-noise floor 2 sigma^2/fs (one-sided), averaged over 10-40 Hz: 5 %.
  double floor = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < s.frequency.size(); ++k)
    if (s.frequency[k] > 10.0 && s.frequency[k] < 40.0) floor += s.density[k], ++n;
  EXPECT_NEAR(floor / n, 2 * sigma * sigma / fs, 0.05 * 2 * sigma * sigma / fs);
}

TEST(Spectra, HarmonicFitRecoversAmplitudeAndPhaseWithinItsError) {
  const double f = 2.0;
  const std::complex<double> X = std::polar(0.03, 0.7);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> t, y;
  for (int i = 0; i < 4000; ++i) {
    t.push_back(i * 0.01);
    y.push_back(0.4 + std::real(X * std::exp(std::complex<double>(0.0, -kTwoPi * f * t.back()))) +
                noise(rng));
  }
  const Harmonic h = fit_harmonic(t, y, f);
  EXPECT_NEAR(h.amplitude_error, 0.01 * std::sqrt(2.0 / 4000.0),
              0.1 * 0.01 * std::sqrt(2.0 / 4000.0));
  EXPECT_LT(std::abs(h.amplitude - X), 4.0 * h.amplitude_error);  // 4 standard errors
}

TEST(Spectra, PhaseLockedAverage) {
  const double f = 2.0;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> t, y;
  for (int i = 0; i < 6000; ++i) {  // 60 s, 120 cycles, 50 samples per cycle, off the bin edges
    t.push_back((i + 0.5) * 0.01);
    y.push_back(std::sin(kTwoPi * f * t.back()) + noise(rng));
  }
  const PhaseAverage a = phase_average(t, y, f, 25);
  EXPECT_EQ(a.cycles, 119);
  for (std::size_t b = 0; b < a.phase.size(); ++b) {
    // Bin b holds the samples at cycle fractions (4b+1)/100 and (4b+3)/100: its mean is the
    // mean of the sine there, up to the noise averaged over ~2 x 119 samples (4 sigma/sqrt(238)).
    const double expected = 0.5 * (std::sin(kTwoPi * (4.0 * b + 1.0) / 100.0) +
                                   std::sin(kTwoPi * (4.0 * b + 3.0) / 100.0));
    EXPECT_NEAR(a.mean[b], expected, 4 * 0.01 / std::sqrt(238.0)) << "bin " << b;
    EXPECT_NEAR(a.spread[b], 0.0, 0.1);
  }
}

TEST(Spectra, TravellingWaveGrowthAndSpeed) {
  // phi(z, t) = 0.4 + 0.002 exp(sigma z) cos(k z - w t) + noise: -Im k = sigma = 7.5 1/m,
  // Re k = 230 1/m, f = 2 Hz (phase speed 0.05464 m/s), sampled at 100 Hz for 20 s.
  const double f = 2.0, w = kTwoPi * f, sigma = 7.5, k = 230.0;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 2e-4);
  std::vector<double> zs;
  std::vector<std::complex<double>> xs;
  for (double z = 0.02; z <= 0.12; z += 0.005) {
    std::vector<double> t, y;
    for (int i = 0; i < 2000; ++i) {
      t.push_back(i * 0.01);
      y.push_back(0.4 + 0.002 * std::exp(sigma * z) * std::cos(k * z - w * t.back()) + noise(rng));
    }
    zs.push_back(z);
    xs.push_back(fit_harmonic(t, y, f).amplitude);
  }
  const SpatialWave s = fit_spatial_wave(zs, xs, f);
  EXPECT_NEAR(s.spatial_growth_rate, sigma, 4 * s.spatial_growth_rate_error + 1e-9);
  EXPECT_NEAR(s.wavenumber, k, 4 * s.wavenumber_error + 1e-9);
  EXPECT_NEAR(s.phase_speed, w / k, 4 * s.phase_speed_error + 1e-12);
  EXPECT_LT(s.spatial_growth_rate_error, 0.05);  // the fit is informative
}

TEST(Spectra, RandomWalkDispersionCoefficient) {
  // Steps N(0, 2 D dt): MSD = 2 D tau. 400 walkers x 2000 steps: D to ~2 %; bound 5 %.
  const double D = 3e-7, dt = 0.01;
  std::mt19937 rng(9);
  std::normal_distribution<double> step(0.0, std::sqrt(2 * D * dt));
  std::vector<std::vector<double>> r(400, std::vector<double>(2000, 0.0));
  for (auto& p : r)
    for (std::size_t n = 1; n < p.size(); ++n) p[n] = p[n - 1] + step(rng);
  const Dispersion d = dispersion(r, dt, 0.5, 5.0);
  EXPECT_NEAR(d.coefficient, D, 0.05 * D);
}

}  // namespace
}  // namespace voidwave
