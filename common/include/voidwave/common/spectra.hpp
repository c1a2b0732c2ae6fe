#pragma once
// Spectral and wave analysis of sampled signals, shared by the DEM and twofluid outputs so
// that the three models are compared on identical definitions (issue 6). FFTW plans live
// in an RAII wrapper. SI units: signals in their own units, time in s, frequency in Hz.
#include <complex>
#include <cstddef>
#include <optional>
#include <vector>

namespace voidwave {

// One-sided power spectral density by Welch's method: Hann-windowed segments of
// `segment` samples, 50 % overlap, mean removed per segment, scaled so that
// sum(psd) * df = variance of the signal (Parseval; units signal^2/Hz).
struct PowerSpectrum {
  std::vector<double> frequency;  // [Hz], 0 .. Nyquist
  std::vector<double> density;    // [signal^2/Hz]
  int segments = 0;
  double resolution() const { return frequency.size() > 1 ? frequency[1] - frequency[0] : 0.0; }
  // Frequency of the largest density above `min_frequency`, refined by a parabola through
  // the peak bin and its neighbours [Hz].
  double peak_frequency(double min_frequency = 0.0) const;
};
PowerSpectrum welch_psd(const std::vector<double>& signal, double sample_rate, std::size_t segment);

// Complex amplitude X of the harmonic at `frequency` in signal(t) ~ mean + Re[X exp(-i 2 pi f t)]
// by least squares on (1, cos, sin), with the standard error of |X| from the residual.
struct Harmonic {
  std::complex<double> amplitude;  // X
  double amplitude_error;          // standard error of |X|
};
Harmonic fit_harmonic(const std::vector<double>& t, const std::vector<double>& signal,
                      double frequency);

// Phase-locked ensemble average over cycles of period 1/frequency: `bins` phase bins from
// t = t0 on, mean and standard deviation over the cycles in each bin.
struct PhaseAverage {
  std::vector<double> phase;         // [rad], bin centres in [0, 2 pi)
  std::vector<double> mean, spread;  // NaN (not defined) in a bin with 0 samples; spread with < 2
  std::vector<int> samples;          // per bin (non-finite samples of the signal left out)
  int cycles = 0;
};
PhaseAverage phase_average(const std::vector<double>& t, const std::vector<double>& signal,
                           double frequency, int bins, double t0 = 0.0);

// Phase unwrapping, one angle at a time [rad]: angle + offset, moved by whole turns to within
// pi of `previous` (none: the first angle), the turns added to `offset` (start at 0), which
// carries them on to the next angle.
double unwrap_angle(double angle, std::optional<double> previous, double& offset);

// Travelling wave from the forcing harmonic versus height, X(z) ~ C exp(i k z): spatial
// growth rate -Im k = d ln|X|/dz and wavenumber Re k = d arg X/dz by weighted least
// squares, with standard errors; phase speed = 2 pi f / Re k.
struct SpatialWave {
  double spatial_growth_rate, spatial_growth_rate_error;  // [1/m]
  double wavenumber, wavenumber_error;                    // [1/m]
  double phase_speed, phase_speed_error;                  // [m/s]
};
SpatialWave fit_spatial_wave(const std::vector<double>& z,
                             const std::vector<std::complex<double>>& harmonic, double frequency);

// Mean-square displacement <|r(t0+tau) - r(t0)|^2> of one coordinate averaged over
// particles and origins, and the dispersion coefficient D = slope / 2 of its linear part
// (long-time diffusive regime) fitted for tau in [tau_min, tau_max].
struct Dispersion {
  std::vector<double> lag, msd;
  double coefficient;  // [m^2/s]
};
// positions[i][n]: coordinate of particle i at sample n (uniform dt).
Dispersion dispersion(const std::vector<std::vector<double>>& positions, double dt, double tau_min,
                      double tau_max);

}  // namespace voidwave
