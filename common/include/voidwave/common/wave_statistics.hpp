#pragma once
// Honest statistics of a forced voidage wave (issue 16, PHYSICS.md §6 "Statistics"): a DEM
// bed is chaotic, so the error of a wave statistic is the scatter between independent
// members or a block bootstrap over forcing cycles, not the white-noise formal error of a
// fit. Pure functions on plain structs; SI units (heights m, times s, frequencies Hz,
// growth rates and wavenumbers 1/m, speeds m/s). The harmonic convention is that of
// spectra.hpp: phi(z, t) = mean(z) + Re[X(z) exp(-i 2 pi f t)], and a wave travelling up is
// X(z) ~ C exp(i k z) with Re k > 0, spatial growth rate -Im k = d ln|X|/dz, phase speed
// 2 pi f / Re k.
//
// The pieces, each a function below:
//  - harmonic_profile: X(z) over the whole record, its white-noise ("formal") error, and X_b
//    in each block of B whole forcing cycles (block error, coherence with the forcing);
//  - bootstrap_draws / resampled_harmonics: blocks resampled with replacement (fixed-seed
//    std::mt19937_64: reproducible), X(z) recomputed from the resampled blocks;
//  - fit_spatial_wave_weighted: the travelling-wave fit weighted by the harmonic's
//    signal-to-noise ratio;
//  - locate_near_field: where the piston's in-phase near field ends (a stated criterion);
//  - band_speed: the speed of the bands from the space-time cross-correlation;
//  - noise_reference / noise_verdict: the forced harmonic against a still bed's content at f;
//  - analyze_wave: all of the above on one run (what `voidwave analyze` reports);
//  - combine_members / combine_profiles: an ensemble of runs.
#include <complex>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "voidwave/common/spectra.hpp"

namespace voidwave {

// phi(z, t) on one uniform time grid at fixed heights (fields.csv after the discard).
struct SpaceTimeField {
  std::vector<double> time;                // [s], increasing, uniform spacing
  std::vector<double> height;              // [m], increasing
  std::vector<std::vector<double>> value;  // value[i][n] at height[i], time[n]; NaN: none
  double sample_interval() const;          // [s], (t_last - t_first) / (samples - 1)
  double duration() const;                 // [s], samples x sample_interval
};

struct WaveStatisticsOptions {
  int cycles_per_block = 2;  // B: whole forcing cycles in one bootstrap block
  int resamples = 200;       // R: bootstrap resamples
  std::uint64_t seed = 16;   // of the std::mt19937_64 drawing the blocks
  int min_blocks = 4;        // fewer blocks: no bootstrap, the formal errors are reported
  // Near field (locate_near_field, where the criterion is stated in full): local fits over
  // windows of near_field_window height [m] are flagged when their -Im k or Re k differs from
  // the window fit's by more than near_field_sigmas (bootstrap) errors and by more than
  // near_field_tolerance x |Re k| (a near field below ~10 % of the wave is not cut), or when
  // their phase speed exceeds near_field_speed_factor x the window's (an in-phase near field).
  double near_field_window = 0.01;
  double near_field_sigmas = 3.0;
  double near_field_tolerance = 0.1;
  double near_field_speed_factor = 3.0;
  int min_fit_heights = 5;        // the near field never leaves fewer heights than this to fit
  double band_separation = 0.01;  // Delta z of band tracking [m]
  // Noise verdict: a height is above noise when |X| > noise_factor x the still bed's rms
  // harmonic amplitude N(z); the wave is "not above noise" when fewer than
  // min_heights_above_noise, or fewer than min_fraction_above_noise of the fit window's
  // heights, are above noise.
  double noise_factor = 2.0;
  int min_heights_above_noise = 3;
  double min_fraction_above_noise = 0.5;
  // false: the option that is wrong and why in *error ("cycles_per_block = 0: allowed >= 1").
  bool is_valid(std::string* error) const;
};

// Blocks of B whole forcing cycles from the first sample on: sample n is in block
// floor((t_n - t_0) f / B); the samples after the last whole block (a partial block) are in
// none (-1).
struct CycleBlocks {
  int count = 0;             // whole blocks in the record
  int cycles_per_block = 0;  // B
  double duration = 0.0;     // of one block [s], B / f
  std::vector<int> index;    // per sample: its block, or -1
};
CycleBlocks cycle_blocks(const std::vector<double>& time, double frequency, int cycles_per_block);

// Sums of the normal equations of phi ~ c0 + a cos(w t) + b sin(w t) over a set of samples:
// a block's contribution, added over resampled blocks and solved for X = a + i b.
struct HarmonicSums {
  double n = 0, c = 0, s = 0, cc = 0, cs = 0, ss = 0;  // basis products
  double y = 0, yc = 0, ys = 0;                        // data projections
  void add(const HarmonicSums& o);
  std::complex<double> amplitude() const;  // X; NaN when the system is singular
};

// The forcing harmonic versus height.
//  formal_error: fit_harmonic's white-noise standard error of each component of X.
//  block_error = sqrt( sum_b |X_b - mean_b X_b|^2 / (2 n_b (n_b - 1)) ): the standard error
//    of each component from the scatter of the block harmonics X_b (NaN below 2 blocks).
//  coherence gamma^2 = |mean_b X_b|^2 / mean_b |X_b|^2: the magnitude-squared coherence at f
//    between the forcing and the response over the blocks. The piston moves as
//    z_b = A sin(2 pi f t) from t = 0 (PistonMotion, common/piston.hpp, in the twofluid
//    column and the DEM alike, from base.amplitude and base.frequency; fields.csv's time
//    starts with the piston), so
//    its harmonic is the same i A in every block and the cross-spectrum of block b is
//    X_b (i A)^*: gamma^2 is 1 for a response locked to the forcing and 1 / n_b on average
//    for pure noise.
//  block_rms_amplitude = sqrt(mean_b |X_b|^2) (a still bed: its noise at f over one block).
// Blocks count at a height when they hold at least half the samples of the fullest block.
struct HarmonicProfile {
  double frequency = 0.0;        // [Hz]
  double record_duration = 0.0;  // [s]
  CycleBlocks blocks;
  std::vector<double> height, mean;             // [m], mean solid fraction
  std::vector<std::complex<double>> amplitude;  // X over the whole record (all samples)
  std::vector<double> formal_error, block_error, coherence, block_rms_amplitude;
  std::vector<int> valid_blocks;                      // per height
  std::vector<std::vector<HarmonicSums>> block_sums;  // [height][block]
};
HarmonicProfile harmonic_profile(const SpaceTimeField& field, double frequency,
                                 int cycles_per_block);

// R draws of n_b block indices with replacement from std::mt19937_64(seed).
std::vector<std::vector<int>> bootstrap_draws(int blocks, int resamples, std::uint64_t seed);
// X(z) at every height of `profile` from the blocks of one draw.
std::vector<std::complex<double>> resampled_harmonics(const HarmonicProfile& profile,
                                                      const std::vector<int>& draw);

// The travelling-wave fit X(z) ~ C exp(i k z) weighted by signal-to-noise: straight lines
// through ln|X| and the unwrapped arg X (unwrapped upwards from the lowest height) by
// weighted least squares with weights w = |X|^2 / sigma^2. Since var(ln|X|) = var(arg X) =
// sigma^2 / |X|^2 to first order for a per-component error sigma, this is the first-order
// equivalent of fitting the complex values with residuals weighted by 1 / sigma^2. Empty
// sigma: equal weights (fit_spatial_wave). Formal errors: the weighted residuals' reduced
// chi-square times the weighted (X^T W X)^-1, so only the ratios of the sigmas matter.
SpatialWave fit_spatial_wave_weighted(const std::vector<double>& z,
                                      const std::vector<std::complex<double>>& harmonic,
                                      const std::vector<double>& sigma, double frequency);

// The piston's near field: an in-phase response B exp(-kappa z) that decays away from the
// piston, on top of the travelling wave. Criterion (heights first .. last of the profile,
// the candidate window [fit_bottom, fit_top]):
//  local fits (fit_spatial_wave_weighted) over windows of near_field_window height
//  (at least 3 heights) starting at every height in the lower half of the candidate window;
//  the reference is the fit over the current window [start, fit_top]; a local window is
//  flagged when
//    (decay)  |g_local - g_ref| > near_field_sigmas sqrt(e_g,local^2 + e_g,ref^2): the local
//             decay rate of ln|X| is not the window's (where the near field dominates it
//             decays faster; where it interferes with the wave, the local rate swings to
//             either side of the wave's, which a one-sided test misses), or
//    (phase)  |k_local - k_ref| > near_field_sigmas sqrt(e_k,local^2 + e_k,ref^2), or
//             s k_local + near_field_sigmas e_k,local < |k_ref| / near_field_speed_factor,
//             s = sign(k_ref): the local phase speed is significantly above
//             near_field_speed_factor x the reference's (or of the other sign: an in-phase
//             near field has an almost constant phase),
//  with g = -Im k the growth rate, k = Re k, and e the bootstrap standard deviations of the
//  local and reference fits (formal errors when there are too few blocks); the two
//  differences must also exceed near_field_tolerance |k_ref|. Why: with X = wave (1 +
//  r e^{i theta}), a near field B exp(-kappa z) of relative size r changes the local
//  -Im k + i Re k by about r |kappa + i Re k| >= r |Re k|, so smaller differences mean a
//  near field below near_field_tolerance of the wave; without it, a run with almost no noise
//  (twofluid) would flag the gentle drift of the local k on a non-uniform bed everywhere;
//  the phase (speed-factor) test implies a difference of 2/3 |k_ref| anyway;
//  the near field is the chain of flagged local windows attached to the floor: the first
//  starts within one near_field_window of fit_bottom, each next within one
//  near_field_window of the top of those before (a gap of unflagged windows taller than
//  that ends it); its top is the top of the chain's highest window, and the fit window
//  starts at the first height above it (above which neither criterion holds in the chain);
//  the reference is refitted from there until the start no longer moves. Only the lower
//  half is searched. Why attached: the piston's near field starts at the piston, while 3-
//  sigma flags of noise fall anywhere (with ~30 overlapping windows and four tests, one
//  such flag somewhere in the lower half is common: ~1 in 4 white-noise records in
//  tests/common/wave_statistics_test.cpp) and would cut the window for nothing.
struct NearField {
  std::size_t start = 0;      // index of the fit window's first height
  bool found = false;         // some local window flagged
  double top = 0.0;           // [m] top of the highest flagged local window (when found)
  bool fills_window = false;  // the criterion would leave < min_fit_heights: start clamped
  int local_windows = 0;      // windows tested
};
NearField locate_near_field(const HarmonicProfile& profile,
                            const std::vector<std::vector<std::complex<double>>>& resampled,
                            std::size_t first, std::size_t last,
                            const WaveStatisticsOptions& options);

// Band (ridge) speed from phi(z, t): for each height z_i of the window with z_i +
// band_separation inside it, and z_j the height nearest z_i + band_separation, the
// cross-correlation
// C(tau) = sum_t phi'_i(t) phi'_j(t + tau), phi' = phi - its time mean, over lags |tau| <
// half a forcing period; its maximum refined by a parabola through the neighbouring lags gives
// the travel time tau_ij; band_speed = 1 / median_i (tau_ij / (z_j - z_i)), the median of
// the slowness (the median of the speeds when all lags have one sign, and robust to a lag
// near zero). Error: the standard deviation of the same estimate over block-bootstrap
// resamples (the correlation sums of the drawn blocks; NaN without a bootstrap).
struct BandSpeed {
  double speed = 0.0, speed_error = 0.0;  // [m/s]
  int pairs = 0;                          // height pairs with an interior maximum
};
BandSpeed band_speed(const SpaceTimeField& field, const HarmonicProfile& profile, std::size_t first,
                     std::size_t last, const std::vector<std::vector<int>>& draws,
                     const WaveStatisticsOptions& options);

// A still bed's noise at the forcing frequency, scaled to the forced record: per height
// N(z) = block_rms_amplitude(z) sqrt(T_block / T_forced), the rms |X| that noise alone gives
// over a record of the forced run's length (a noise harmonic's |X|^2 scales as 1 / T).
struct NoiseReference {
  std::vector<double> height, amplitude;  // [m], N(z)
  int blocks = 0;                         // of the still bed
};
NoiseReference noise_reference(const HarmonicProfile& still, double forced_record_duration);

// Per height: above_noise = |X| > noise_factor N at the noise reference's height nearest
// (within half a height step; otherwise unknown, -1). Verdict over heights first .. last:
// "not above noise" when fewer than min_heights_above_noise, or fewer than
// min_fraction_above_noise of them, are above noise; otherwise "above noise".
struct NoiseVerdict {
  std::vector<double> noise_amplitude;  // per profile height; NaN: no reference height
  std::vector<int> above_noise;         // per profile height: 1, 0, or -1 (unknown)
  int heights_above = 0, heights_in_window = 0;
  bool not_above_noise = false;
  std::string verdict;  // "above noise" | "not above noise"
  std::string criterion;
};
NoiseVerdict noise_verdict(const HarmonicProfile& forced, const NoiseReference& noise,
                           std::size_t first, std::size_t last,
                           const WaveStatisticsOptions& options);

// Everything `voidwave analyze` reports on the wave of one run over the candidate window
// [fit_bottom, fit_top]: the near field, the weighted fit, its bootstrap errors (the standard
// deviation over the resamples of the same fit, with the weights and window of the whole
// record) and the band speed. With fewer than min_blocks blocks there is no bootstrap: the
// errors are the formal ones (error_method says so) and the near field is not searched for
// (its test needs honest errors); the window starts at fit_bottom.
// Known bias: a block of B cycles sees the noise spectrum through a window f / B wide; for
// noise whose spectrum falls steeply across it (red noise correlated over about a cycle)
// the blocks' harmonics leak more low-frequency noise than the whole record's, and the
// bootstrap errs high (by 10-35 % in tests/common/wave_statistics_test.cpp); longer blocks reduce
// it at the price of fewer blocks.
struct WaveAnalysis {
  bool fitted = false;              // at least 3 heights in the window
  std::size_t first = 0, last = 0;  // the fit window, indices into the profile's heights
  std::size_t candidate_first = 0, candidate_last = 0;
  NearField near_field;
  SpatialWave fit;            // weighted fit; its *_error members are the formal errors
  SpatialWave unweighted;     // the same window, equal weights (fit_spatial_wave)
  bool bootstrapped = false;  // enough blocks; otherwise the errors below are the formal ones
  std::string error_method;   // "block-bootstrap" or "formal: <why>"
  double spatial_growth_rate_error = 0.0, wavenumber_error = 0.0, phase_speed_error = 0.0;
  double phase_speed_low = 0.0, phase_speed_high = 0.0;  // 16th, 84th percentiles [m/s]
  BandSpeed band;
};
WaveAnalysis analyze_wave(const SpaceTimeField& field, const HarmonicProfile& profile,
                          double fit_bottom, double fit_top, const WaveStatisticsOptions& options);

// An ensemble of members (independent realisations of one case): with n >= 2 finite values,
// mean +- scatter / sqrt(n), scatter the sample standard deviation (n - 1), error_method
// "member-scatter"; with one, its value and its own (bootstrap) error, "block-bootstrap".
// Non-finite values are left out; none: NaN, n = 0.
struct MemberEstimate {
  double value = 0.0, error = 0.0;
};
struct EnsembleEstimate {
  double mean = 0.0, error = 0.0, scatter = 0.0;
  int members = 0;
  std::string error_method;
};
EnsembleEstimate combine_members(const std::vector<MemberEstimate>& members);

// The members' complex mean profile: heights of the first member that every member has
// (within half its height step); X = mean_m X_m; with n >= 2 the per-component error
// sqrt( sum_m |X_m - X|^2 / (2 n (n - 1)) ), with one member its block error.
struct MemberProfile {
  std::vector<double> height, mean;
  std::vector<std::complex<double>> amplitude;
  std::vector<double> error;  // the member's own per-component error (block error)
};
struct EnsembleProfile {
  std::vector<double> height, mean;
  std::vector<std::complex<double>> amplitude;
  std::vector<double> error;
  int members = 0;
  std::string error_method;
};
EnsembleProfile combine_profiles(const std::vector<MemberProfile>& members);

}  // namespace voidwave
