#include "voidwave/common/wave_statistics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include "statistics_detail.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/spectra.hpp"

namespace voidwave {
namespace {

using detail::median;
using detail::percentile;
using detail::standard_deviation;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct WeightedLine {
  double slope = kNaN, slope_error = kNaN;
};
// y ~ a + b x by weighted least squares; error: reduced chi-square x (sum w (x - xbar)^2)^-1.
WeightedLine weighted_line(const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<double>& w) {
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) sw += w[i], sx += w[i] * x[i], sy += w[i] * y[i];
  const double mx = sx / sw, my = sy / sw;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    sxx += w[i] * (x[i] - mx) * (x[i] - mx), sxy += w[i] * (x[i] - mx) * (y[i] - my);
  WeightedLine l;
  l.slope = sxy / sxx;
  double chi2 = 0.0;
  int used = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - my - l.slope * (x[i] - mx);
    chi2 += w[i] * r * r;
    if (w[i] > 0.0) ++used;
  }
  l.slope_error = used > 2 ? std::sqrt(chi2 / (used - 2) / sxx) : kNaN;
  return l;
}

// The fit of heights a..b (inclusive) of a profile, with the standard deviations of growth
// and wavenumber over the resamples (the formal errors without resamples).
struct FitWithError {
  SpatialWave fit;
  double growth_error = kNaN, wavenumber_error = kNaN;
};

FitWithError fit_with_error(const HarmonicProfile& p,
                            const std::vector<std::vector<std::complex<double>>>& resampled,
                            std::size_t a, std::size_t b) {
  const std::vector<double> z(p.height.begin() + a, p.height.begin() + b + 1);
  const std::vector<double> sigma(p.formal_error.begin() + a, p.formal_error.begin() + b + 1);
  const std::vector<std::complex<double>> x(p.amplitude.begin() + a, p.amplitude.begin() + b + 1);
  FitWithError f{fit_spatial_wave_weighted(z, x, sigma, p.frequency)};
  if (resampled.size() < 2) {
    f.growth_error = f.fit.spatial_growth_rate_error, f.wavenumber_error = f.fit.wavenumber_error;
    return f;
  }
  std::vector<double> g, k;
  for (const auto& r : resampled) {
    const std::vector<std::complex<double>> xr(r.begin() + a, r.begin() + b + 1);
    const SpatialWave w = fit_spatial_wave_weighted(z, xr, sigma, p.frequency);
    g.push_back(w.spatial_growth_rate), k.push_back(w.wavenumber);
  }
  f.growth_error = standard_deviation(g), f.wavenumber_error = standard_deviation(k);
  return f;
}

}  // namespace

double SpaceTimeField::sample_interval() const {
  return time.size() > 1 ? (time.back() - time.front()) / static_cast<double>(time.size() - 1)
                         : 0.0;
}

double SpaceTimeField::duration() const {
  return static_cast<double>(time.size()) * sample_interval();
}

bool WaveStatisticsOptions::is_valid(std::string* error) const {
  auto bad = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (cycles_per_block < 1)
    return bad("cycles_per_block = " + std::to_string(cycles_per_block) + ": allowed >= 1");
  if (resamples < 2) return bad("resamples = " + std::to_string(resamples) + ": allowed >= 2");
  if (min_blocks < 2) return bad("min_blocks = " + std::to_string(min_blocks) + ": allowed >= 2");
  if (!(near_field_window > 0.0))
    return bad("near_field_window = " + std::to_string(near_field_window) + " m: allowed > 0");
  if (!(near_field_sigmas > 0.0))
    return bad("near_field_sigmas = " + std::to_string(near_field_sigmas) + ": allowed > 0");
  if (!(near_field_tolerance >= 0.0))
    return bad("near_field_tolerance = " + std::to_string(near_field_tolerance) + ": allowed >= 0");
  if (!(near_field_speed_factor > 1.0))
    return bad("near_field_speed_factor = " + std::to_string(near_field_speed_factor) +
               ": allowed > 1");
  if (min_fit_heights < 3)
    return bad("min_fit_heights = " + std::to_string(min_fit_heights) + ": allowed >= 3");
  if (!(band_separation > 0.0))
    return bad("band_separation = " + std::to_string(band_separation) + " m: allowed > 0");
  if (!(noise_factor > 0.0))
    return bad("noise_factor = " + std::to_string(noise_factor) + ": allowed > 0");
  if (min_heights_above_noise < 1)
    return bad("min_heights_above_noise = " + std::to_string(min_heights_above_noise) +
               ": allowed >= 1");
  if (!(min_fraction_above_noise >= 0.0 && min_fraction_above_noise <= 1.0))
    return bad("min_fraction_above_noise = " + std::to_string(min_fraction_above_noise) +
               ": allowed [0, 1]");
  return true;
}

CycleBlocks cycle_blocks(const std::vector<double>& time, double frequency, int cycles_per_block) {
  if (!(frequency > 0.0) || cycles_per_block < 1)
    throw InputError("cycle_blocks: frequency = " + std::to_string(frequency) +
                     " Hz, cycles_per_block = " + std::to_string(cycles_per_block) +
                     ": allowed > 0 Hz and >= 1");
  CycleBlocks b;
  b.cycles_per_block = cycles_per_block;
  b.duration = cycles_per_block / frequency;
  b.index.assign(time.size(), -1);
  if (time.size() < 2) return b;
  const double dt = (time.back() - time.front()) / static_cast<double>(time.size() - 1);
  const double record = static_cast<double>(time.size()) * dt;
  // 1e-6 of a block: a sample on a block boundary (up to round-off) opens the next block.
  b.count = static_cast<int>(std::floor(record / b.duration + 1e-6));
  for (std::size_t n = 0; n < time.size(); ++n) {
    const int k = static_cast<int>(std::floor((time[n] - time.front()) / b.duration + 1e-6));
    b.index[n] = k < b.count ? k : -1;
  }
  return b;
}

void HarmonicSums::add(const HarmonicSums& o) {
  n += o.n, c += o.c, s += o.s, cc += o.cc, cs += o.cs, ss += o.ss;
  y += o.y, yc += o.yc, ys += o.ys;
}

std::complex<double> HarmonicSums::amplitude() const {
  // [n c s; c cc cs; s cs ss] [c0 a b]^T = [y yc ys]^T by Cramer's rule.
  const double det = n * (cc * ss - cs * cs) - c * (c * ss - cs * s) + s * (c * cs - cc * s);
  if (!(std::abs(det) > 1e-12 * n * cc * ss)) return {kNaN, kNaN};
  const double da = n * (yc * ss - cs * ys) - y * (c * ss - cs * s) + s * (c * ys - yc * s);
  const double db = n * (cc * ys - yc * cs) - c * (c * ys - yc * s) + y * (c * cs - cc * s);
  return {da / det, db / det};
}

HarmonicProfile harmonic_profile(const SpaceTimeField& field, double frequency,
                                 int cycles_per_block) {
  HarmonicProfile p;
  p.frequency = frequency;
  p.record_duration = field.duration();
  p.blocks = cycle_blocks(field.time, frequency, cycles_per_block);
  p.height = field.height;
  const std::size_t heights = field.height.size(), nb = p.blocks.count;
  const double w = 2.0 * std::numbers::pi * frequency;
  std::vector<double> cosine(field.time.size()), sine(field.time.size());
  for (std::size_t n = 0; n < field.time.size(); ++n)
    cosine[n] = std::cos(w * field.time[n]), sine[n] = std::sin(w * field.time[n]);
  p.block_sums.assign(heights, std::vector<HarmonicSums>(nb));
  double fullest = 0.0;
  for (std::size_t i = 0; i < heights; ++i) {
    std::vector<double> t, y;
    for (std::size_t n = 0; n < field.time.size(); ++n) {
      const double v = field.value[i][n];
      if (!std::isfinite(v)) continue;
      t.push_back(field.time[n]), y.push_back(v);
      const int b = p.blocks.index[n];
      if (b < 0) continue;
      HarmonicSums& s = p.block_sums[i][b];
      const double c = cosine[n], sn = sine[n];
      s.n += 1.0, s.c += c, s.s += sn, s.cc += c * c, s.cs += c * sn, s.ss += sn * sn;
      s.y += v, s.yc += v * c, s.ys += v * sn;
    }
    double m = 0.0;
    for (double v : y) m += v;
    p.mean.push_back(y.empty() ? kNaN : m / static_cast<double>(y.size()));
    if (t.size() >= 3) {
      const Harmonic h = fit_harmonic(t, y, frequency);
      p.amplitude.push_back(h.amplitude), p.formal_error.push_back(h.amplitude_error);
    } else {
      p.amplitude.emplace_back(kNaN, kNaN), p.formal_error.push_back(kNaN);
    }
    for (const HarmonicSums& s : p.block_sums[i]) fullest = std::max(fullest, s.n);
  }
  for (std::size_t i = 0; i < heights; ++i) {
    std::vector<std::complex<double>> xb;
    for (const HarmonicSums& s : p.block_sums[i]) {
      if (s.n < std::max(3.0, 0.5 * fullest)) continue;
      const std::complex<double> x = s.amplitude();
      if (std::isfinite(x.real()) && std::isfinite(x.imag())) xb.push_back(x);
    }
    const double k = static_cast<double>(xb.size());
    p.valid_blocks.push_back(static_cast<int>(xb.size()));
    std::complex<double> sum = 0.0;
    double power = 0.0;
    for (const auto& x : xb) sum += x, power += std::norm(x);
    if (xb.empty()) {
      p.block_error.push_back(kNaN), p.coherence.push_back(kNaN);
      p.block_rms_amplitude.push_back(kNaN);
      continue;
    }
    const std::complex<double> mean = sum / k;
    double scatter = 0.0;
    for (const auto& x : xb) scatter += std::norm(x - mean);
    p.block_error.push_back(xb.size() > 1 ? std::sqrt(scatter / (2.0 * k * (k - 1.0))) : kNaN);
    p.coherence.push_back(power > 0.0 ? std::norm(mean) / (power / k) : kNaN);
    p.block_rms_amplitude.push_back(std::sqrt(power / k));
  }
  return p;
}

std::vector<std::vector<int>> bootstrap_draws(int blocks, int resamples, std::uint64_t seed) {
  std::vector<std::vector<int>> draws;
  if (blocks < 1) return draws;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, blocks - 1);
  for (int r = 0; r < resamples; ++r) {
    std::vector<int> d(blocks);
    for (int& b : d) b = pick(rng);
    draws.push_back(std::move(d));
  }
  return draws;
}

std::vector<std::complex<double>> resampled_harmonics(const HarmonicProfile& profile,
                                                      const std::vector<int>& draw) {
  std::vector<std::complex<double>> x;
  for (const auto& sums : profile.block_sums) {
    HarmonicSums s;
    for (int b : draw) s.add(sums[b]);
    x.push_back(s.amplitude());
  }
  return x;
}

SpatialWave fit_spatial_wave_weighted(const std::vector<double>& z,
                                      const std::vector<std::complex<double>>& x,
                                      const std::vector<double>& sigma, double frequency) {
  if (z.size() < 3 || x.size() != z.size() || (!sigma.empty() && sigma.size() != z.size()))
    throw InputError("spatial wave fit: " + std::to_string(z.size()) + " heights, " +
                     std::to_string(x.size()) + " harmonics, " + std::to_string(sigma.size()) +
                     " errors: need at least 3 heights, one harmonic (and error) at each");
  std::vector<double> ln, phase, w;
  double unwrap = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ln.push_back(std::log(std::abs(x[i])));
    phase.push_back(
        unwrap_angle(std::arg(x[i]), i > 0 ? std::optional(phase.back()) : std::nullopt, unwrap));
    // w = |X|^2 / sigma^2, a height without a finite error or harmonic weighs nothing.
    double wi = 1.0;
    if (!sigma.empty())
      wi =
          std::isfinite(sigma[i]) && sigma[i] > 0.0 ? std::norm(x[i]) / (sigma[i] * sigma[i]) : 0.0;
    if (!std::isfinite(ln[i]) || !std::isfinite(phase[i]) || !std::isfinite(wi)) {
      wi = 0.0, ln[i] = 0.0, phase[i] = i > 0 ? phase[i - 1] : 0.0;
    }
    w.push_back(wi);
  }
  const double top = *std::max_element(w.begin(), w.end());
  if (!(top > 0.0)) {
    return {kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  }
  for (double& wi : w) wi /= top;  // only the ratios matter
  const WeightedLine g = weighted_line(z, ln, w), k = weighted_line(z, phase, w);
  const double omega = 2.0 * std::numbers::pi * frequency;
  return {g.slope,       g.slope_error,   k.slope,
          k.slope_error, omega / k.slope, omega / (k.slope * k.slope) * k.slope_error};
}

NearField locate_near_field(const HarmonicProfile& p,
                            const std::vector<std::vector<std::complex<double>>>& resampled,
                            std::size_t first, std::size_t last, const WaveStatisticsOptions& o) {
  assert(last < p.height.size() && first <= last);
  NearField nf;
  nf.start = first;
  const auto count = static_cast<int>(last - first + 1);
  if (count < o.min_fit_heights + 3) return nf;  // no room for a near field and a fit
  const double middle = 0.5 * (p.height[first] + p.height[last]);
  // Local windows: [j, end_j], near_field_window high, at least 3 heights, inside the window.
  struct Local {
    std::size_t begin, end;
    FitWithError fit;
  };
  std::vector<Local> locals;
  for (std::size_t j = first; j <= last && p.height[j] <= middle; ++j) {
    std::size_t e = j;
    while (e + 1 <= last && p.height[e + 1] <= p.height[j] + o.near_field_window * (1 + 1e-9)) ++e;
    e = std::max(e, j + 2);
    if (e > last) break;
    locals.push_back({j, e, fit_with_error(p, resampled, j, e)});
  }
  nf.local_windows = static_cast<int>(locals.size());
  const std::size_t latest_start = last + 1 - static_cast<std::size_t>(o.min_fit_heights);
  for (int iteration = 0; iteration < 50; ++iteration) {
    const FitWithError ref = fit_with_error(p, resampled, nf.start, last);
    const double g_ref = ref.fit.spatial_growth_rate, k_ref = ref.fit.wavenumber;
    const double sign = k_ref >= 0.0 ? 1.0 : -1.0;
    std::size_t start = first;
    bool found = false;
    double reached = p.height[first];  // top of the near field so far (the floor: none yet)
    for (const Local& l : locals) {
      if (p.height[l.begin] > reached + o.near_field_window * (1 + 1e-9)) break;  // a gap
      const double g = l.fit.fit.spatial_growth_rate, k = l.fit.fit.wavenumber;
      const double eg = std::hypot(l.fit.growth_error, ref.growth_error);
      const double ek = std::hypot(l.fit.wavenumber_error, ref.wavenumber_error);
      const double tolerance = o.near_field_tolerance * std::abs(k_ref);
      const bool decay = std::abs(g - g_ref) > std::max(o.near_field_sigmas * eg, tolerance);
      const bool phase = std::abs(k - k_ref) > std::max(o.near_field_sigmas * ek, tolerance) ||
                         sign * k + o.near_field_sigmas * l.fit.wavenumber_error <
                             std::abs(k_ref) / o.near_field_speed_factor;
      if (!(decay || phase)) continue;
      found = true;
      nf.top = std::max(nf.top, p.height[l.end]);
      reached = std::max(reached, p.height[l.end]);
      start = std::max(start, l.end + 1);
    }
    nf.found = nf.found || found;
    start = std::max(start, nf.start);
    if (start > latest_start) start = latest_start, nf.fills_window = true;
    if (start == nf.start) break;
    nf.start = start;
    if (nf.fills_window) break;
  }
  return nf;
}

BandSpeed band_speed(const SpaceTimeField& field, const HarmonicProfile& profile, std::size_t first,
                     std::size_t last, const std::vector<std::vector<int>>& draws,
                     const WaveStatisticsOptions& o) {
  assert(profile.height.size() == field.height.size());
  BandSpeed out{kNaN, kNaN, 0};
  const double dt = field.sample_interval();
  if (!(dt > 0.0)) return out;
  for (std::size_t n = 1; n < field.time.size(); ++n)  // lags need one uniform time grid
    if (std::abs(field.time[n] - field.time[n - 1] - dt) > 0.01 * dt) return out;
  const int lags = static_cast<int>(std::floor(0.5 / (profile.frequency * dt)));
  if (lags < 2) return out;
  const auto samples = static_cast<int>(field.time.size());
  const int nb = profile.blocks.count;
  struct Pair {
    double separation;
    std::vector<double> full;                // C(l), l = -lags .. lags, over every sample
    std::vector<std::vector<double>> block;  // [b][l]
  };
  std::vector<Pair> pairs;
  // z_i + Delta z must be inside the window (up to half its top height step).
  const double reach = field.height[last] +
                       (last > first ? 0.5 * (field.height[last] - field.height[last - 1]) : 0.0);
  for (std::size_t i = first; i <= last; ++i) {
    if (field.height[i] + o.band_separation > reach) break;
    std::size_t j = i;
    for (std::size_t c = i + 1; c <= last; ++c)
      if (std::abs(field.height[c] - field.height[i] - o.band_separation) <
          std::abs(field.height[j] - field.height[i] - o.band_separation))
        j = c;
    if (j == i || field.height[j] - field.height[i] < 0.5 * o.band_separation) continue;
    Pair pr{field.height[j] - field.height[i], std::vector<double>(2 * lags + 1, 0.0),
            std::vector<std::vector<double>>(nb, std::vector<double>(2 * lags + 1, 0.0))};
    const std::vector<double>& a = field.value[i];
    const std::vector<double>& b = field.value[j];
    for (int n = 0; n < samples; ++n) {
      if (!std::isfinite(a[n])) continue;
      const double an = a[n] - profile.mean[i];
      const int k = profile.blocks.index[n];
      for (int l = -lags; l <= lags; ++l) {
        const int m = n + l;
        if (m < 0 || m >= samples || !std::isfinite(b[m])) continue;
        const double prod = an * (b[m] - profile.mean[j]);
        pr.full[l + lags] += prod;
        if (k >= 0) pr.block[k][l + lags] += prod;
      }
    }
    pairs.push_back(std::move(pr));
  }
  // Travel time of the correlation maximum, parabola through the neighbouring lags; NaN when
  // the maximum is at the edge of the search (no ridge within half a period).
  auto travel_time = [&](const std::vector<double>& c) {
    const auto best = static_cast<int>(std::max_element(c.begin(), c.end()) - c.begin());
    if (best == 0 || best == 2 * lags) return kNaN;
    const double y0 = c[best - 1], y1 = c[best], y2 = c[best + 1];
    const double curvature = y0 - 2.0 * y1 + y2;
    const double shift = curvature < 0.0 ? std::clamp(0.5 * (y0 - y2) / curvature, -0.5, 0.5) : 0.0;
    return (best - lags + shift) * dt;
  };
  auto speed_of = [&](const std::vector<std::vector<double>>& correlations, int* used) {
    std::vector<double> slowness;
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const double tau = travel_time(correlations[q]);
      if (std::isfinite(tau)) slowness.push_back(tau / pairs[q].separation);
    }
    if (used) *used = static_cast<int>(slowness.size());
    const double s = median(slowness);
    return s != 0.0 && std::isfinite(s) ? 1.0 / s : kNaN;
  };
  std::vector<std::vector<double>> full;
  for (const Pair& pr : pairs) full.push_back(pr.full);
  out.speed = speed_of(full, &out.pairs);
  if (draws.size() < 2) return out;
  std::vector<double> speeds;
  for (const auto& d : draws) {
    std::vector<std::vector<double>> c(pairs.size(), std::vector<double>(2 * lags + 1, 0.0));
    for (std::size_t q = 0; q < pairs.size(); ++q)
      for (int b : d)
        for (int l = 0; l <= 2 * lags; ++l) c[q][l] += pairs[q].block[b][l];
    speeds.push_back(speed_of(c, nullptr));
  }
  out.speed_error = standard_deviation(speeds);
  return out;
}

NoiseReference noise_reference(const HarmonicProfile& still, double forced_record_duration) {
  if (!(forced_record_duration > 0.0))
    throw InputError("noise_reference: forced record of " + std::to_string(forced_record_duration) +
                     " s: allowed > 0");
  NoiseReference n;
  n.blocks = still.blocks.count;
  n.height = still.height;
  const double scale = std::sqrt(still.blocks.duration / forced_record_duration);
  for (double a : still.block_rms_amplitude) n.amplitude.push_back(a * scale);
  return n;
}

NoiseVerdict noise_verdict(const HarmonicProfile& forced, const NoiseReference& noise,
                           std::size_t first, std::size_t last, const WaveStatisticsOptions& o) {
  NoiseVerdict v;
  std::vector<double> steps;
  for (std::size_t i = 1; i < noise.height.size(); ++i)
    steps.push_back(noise.height[i] - noise.height[i - 1]);
  const double tolerance = steps.empty() ? 0.0 : 0.5 * median(steps) * (1 + 1e-9);
  for (std::size_t i = 0; i < forced.height.size(); ++i) {
    double best = std::numeric_limits<double>::infinity(), amplitude = kNaN;
    for (std::size_t k = 0; k < noise.height.size(); ++k)
      if (std::abs(noise.height[k] - forced.height[i]) < best)
        best = std::abs(noise.height[k] - forced.height[i]), amplitude = noise.amplitude[k];
    if (!(best <= tolerance)) amplitude = kNaN;
    v.noise_amplitude.push_back(amplitude);
    const double x = std::abs(forced.amplitude[i]);
    v.above_noise.push_back(std::isfinite(amplitude) && std::isfinite(x)
                                ? (x > o.noise_factor * amplitude ? 1 : 0)
                                : -1);
    if (i >= first && i <= last) {
      ++v.heights_in_window;
      if (v.above_noise.back() == 1) ++v.heights_above;
    }
  }
  const int needed =
      std::max(o.min_heights_above_noise,
               static_cast<int>(std::ceil(o.min_fraction_above_noise * v.heights_in_window)));
  v.not_above_noise = v.heights_above < needed;
  v.verdict = v.not_above_noise ? "not above noise" : "above noise";
  std::ostringstream c;
  c << "a height is above noise when |X| > " << o.noise_factor
    << " N, N = the still bed's rms block harmonic amplitude at f scaled to the forced "
       "record's length (sqrt(T_block / T_record)); not above noise: fewer than "
    << needed << " of the fit window's " << v.heights_in_window << " heights (max("
    << o.min_heights_above_noise << ", " << o.min_fraction_above_noise << " of them)) above noise";
  v.criterion = c.str();
  return v;
}

WaveAnalysis analyze_wave(const SpaceTimeField& field, const HarmonicProfile& p, double fit_bottom,
                          double fit_top, const WaveStatisticsOptions& o) {
  std::string why;
  if (!o.is_valid(&why)) throw InputError("wave statistics: " + why);
  WaveAnalysis a;
  std::vector<std::size_t> in;
  for (std::size_t i = 0; i < p.height.size(); ++i)
    if (p.height[i] >= fit_bottom && p.height[i] <= fit_top &&
        std::isfinite(std::abs(p.amplitude[i])))
      in.push_back(i);
  if (in.size() < 3) return a;
  a.fitted = true;
  a.candidate_first = in.front(), a.candidate_last = in.back();
  const int nb = p.blocks.count;
  std::vector<std::vector<int>> draws;
  std::vector<std::vector<std::complex<double>>> resampled;
  if (nb >= o.min_blocks) {
    draws = bootstrap_draws(nb, o.resamples, o.seed);
    for (const auto& d : draws) resampled.push_back(resampled_harmonics(p, d));
    a.bootstrapped = true;
    a.error_method = "block-bootstrap";
  } else {
    a.error_method = "formal: only " + std::to_string(nb) + " block(s) of " +
                     std::to_string(o.cycles_per_block) +
                     " cycles after the discard; a block bootstrap needs at least " +
                     std::to_string(o.min_blocks) + " (a longer record, or fewer cycles per block)";
  }
  // The near-field test compares fits within their errors: with formal errors, several times
  // too small on a chaotic bed, it would flag noise as near field. No bootstrap, no search.
  a.near_field.start = a.candidate_first;
  if (a.bootstrapped)
    a.near_field = locate_near_field(p, resampled, a.candidate_first, a.candidate_last, o);
  a.first = a.near_field.start, a.last = a.candidate_last;
  const FitWithError f = fit_with_error(p, {}, a.first, a.last);
  a.fit = f.fit;
  {
    const std::vector<double> z(p.height.begin() + a.first, p.height.begin() + a.last + 1);
    const std::vector<std::complex<double>> x(p.amplitude.begin() + a.first,
                                              p.amplitude.begin() + a.last + 1);
    a.unweighted = fit_spatial_wave(z, x, p.frequency);
  }
  if (a.bootstrapped) {
    const std::vector<double> z(p.height.begin() + a.first, p.height.begin() + a.last + 1);
    const std::vector<double> sigma(p.formal_error.begin() + a.first,
                                    p.formal_error.begin() + a.last + 1);
    std::vector<double> g, k, c;
    for (const auto& r : resampled) {
      const std::vector<std::complex<double>> x(r.begin() + a.first, r.begin() + a.last + 1);
      const SpatialWave w = fit_spatial_wave_weighted(z, x, sigma, p.frequency);
      g.push_back(w.spatial_growth_rate), k.push_back(w.wavenumber), c.push_back(w.phase_speed);
    }
    a.spatial_growth_rate_error = standard_deviation(g);
    a.wavenumber_error = standard_deviation(k);
    a.phase_speed_error = standard_deviation(c);
    a.phase_speed_low = percentile(c, 0.16), a.phase_speed_high = percentile(c, 0.84);
  } else {
    a.spatial_growth_rate_error = a.fit.spatial_growth_rate_error;
    a.wavenumber_error = a.fit.wavenumber_error;
    a.phase_speed_error = a.fit.phase_speed_error;
    a.phase_speed_low = a.phase_speed_high = kNaN;
  }
  a.band = band_speed(field, p, a.first, a.last, draws, o);
  return a;
}

}  // namespace voidwave
