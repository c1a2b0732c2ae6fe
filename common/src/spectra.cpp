#include "voidwave/common/spectra.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "voidwave/common/error.hpp"
#include "voidwave/common/fftw.hpp"

namespace voidwave {
namespace {

// A real-to-complex FFTW plan of fixed size with its own aligned buffers.
class RealFft {
 public:
  explicit RealFft(std::size_t n)
      : in_(fftw_alloc_real(n)),
        out_(fftw_alloc_complex(n / 2 + 1)),
        plan_(fftw_plan_dft_r2c_1d(static_cast<int>(n), in_.get(), out_.get(), FFTW_ESTIMATE)) {
    if (!in_ || !out_ || !plan_) throw std::runtime_error("FFTW: plan creation failed");
  }
  double* input() { return in_.get(); }
  void execute() { fftw_execute(plan_.get()); }
  std::complex<double> output(std::size_t k) const { return {out_[k][0], out_[k][1]}; }

 private:
  FftwBuffer<double> in_;
  FftwBuffer<fftw_complex> out_;
  FftwPlan plan_;  // last: destroyed before the buffers
};

struct LinearFit {
  double slope, slope_error, intercept;
};
LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (x.size() < 3) throw InputError("fit: need at least 3 points");
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i];
  const double mx = sx / n, my = sy / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  const double slope = sxy / sxx, intercept = my - slope * mx;
  double ss = 0;
  for (std::size_t i = 0; i < x.size(); ++i) ss += std::pow(y[i] - intercept - slope * x[i], 2);
  return {slope, std::sqrt(ss / (n - 2) / sxx), intercept};
}

}  // namespace

double PowerSpectrum::peak_frequency(double min_frequency) const {
  std::size_t best = 0;
  for (std::size_t k = 1; k < density.size(); ++k)
    if (frequency[k] >= min_frequency && (best == 0 || density[k] > density[best])) best = k;
  if (!(density[best] > 0.0)) return std::numeric_limits<double>::quiet_NaN();  // no signal
  if (best == 0 || best + 1 >= density.size()) return frequency[best];
  const double a = density[best - 1], b = density[best], c = density[best + 1];
  const double curvature = a - 2.0 * b + c;
  if (!(curvature < 0.0)) return frequency[best];  // a plateau: no parabola to refine on
  const double shift = std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
  return frequency[best] + shift * resolution();
}

PowerSpectrum welch_psd(const std::vector<double>& x, double fs, std::size_t m) {
  if (m < 8 || m > x.size())
    throw InputError("welch_psd: segment of " + std::to_string(m) + " samples for a signal of " +
                     std::to_string(x.size()) + ": allowed [8, signal length]");
  RealFft fft(m);
  std::vector<double> w(m);
  double w2 = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    w[j] = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * j / m));  // periodic Hann
    w2 += w[j] * w[j];
  }
  PowerSpectrum s;
  const std::size_t nf = m / 2 + 1;
  s.frequency.resize(nf);
  s.density.assign(nf, 0.0);
  for (std::size_t k = 0; k < nf; ++k) s.frequency[k] = k * fs / m;
  for (std::size_t start = 0; start + m <= x.size(); start += m / 2) {
    double mean = 0.0;
    for (std::size_t j = 0; j < m; ++j) mean += x[start + j];
    mean /= static_cast<double>(m);
    for (std::size_t j = 0; j < m; ++j) fft.input()[j] = (x[start + j] - mean) * w[j];
    fft.execute();
    for (std::size_t k = 0; k < nf; ++k) {
      const double one_sided = (k == 0 || (m % 2 == 0 && k == m / 2)) ? 1.0 : 2.0;
      s.density[k] += one_sided * std::norm(fft.output(k)) / (fs * w2);
    }
    ++s.segments;
  }
  for (double& d : s.density) d /= s.segments;
  return s;
}

Harmonic fit_harmonic(const std::vector<double>& t, const std::vector<double>& y, double f) {
  // Normal equations of y ~ c0 + a cos(wt) + b sin(wt); X = a + i b (Re[X e^{-iwt}] = a cos + b
  // sin).
  const double w = 2.0 * std::numbers::pi * f;
  double m[3][3] = {}, r[3] = {};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double b[3] = {1.0, std::cos(w * t[i]), std::sin(w * t[i])};
    for (int p = 0; p < 3; ++p) {
      r[p] += b[p] * y[i];
      for (int q = 0; q < 3; ++q) m[p][q] += b[p] * b[q];
    }
  }
  // Solve the 3x3 system by Gaussian elimination (symmetric positive definite).
  double a[3][4];
  for (int p = 0; p < 3; ++p) {
    for (int q = 0; q < 3; ++q) a[p][q] = m[p][q];
    a[p][3] = r[p];
  }
  for (int c = 0; c < 3; ++c)
    for (int p = c + 1; p < 3; ++p) {
      const double f2 = a[p][c] / a[c][c];
      for (int q = c; q < 4; ++q) a[p][q] -= f2 * a[c][q];
    }
  double sol[3];
  for (int p = 2; p >= 0; --p) {
    double v = a[p][3];
    for (int q = p + 1; q < 3; ++q) v -= a[p][q] * sol[q];
    sol[p] = v / a[p][p];
  }
  double ss = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i)
    ss += std::pow(y[i] - sol[0] - sol[1] * std::cos(w * t[i]) - sol[2] * std::sin(w * t[i]), 2);
  const double n = static_cast<double>(t.size());
  // For many samples over whole cycles, var(a) = var(b) = 2 sigma^2 / n.
  const double sigma2 = ss / std::max(n - 3.0, 1.0);
  return {{sol[1], sol[2]}, std::sqrt(2.0 * sigma2 / n)};
}

PhaseAverage phase_average(const std::vector<double>& t, const std::vector<double>& y, double f,
                           int bins, double t0) {
  if (bins < 1)
    throw InputError("phase_average: bins = " + std::to_string(bins) + ": allowed >= 1");
  PhaseAverage a;
  std::vector<double> sum(bins, 0.0), sum2(bins, 0.0);
  std::vector<int> count(bins, 0);
  double first = 1e300, last = -1e300;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t0 || !std::isfinite(y[i])) continue;  // undefined samples (an empty slab's v)
    const double cycles = (t[i] - t0) * f;
    const int b = std::min(bins - 1, static_cast<int>((cycles - std::floor(cycles)) * bins));
    sum[b] += y[i], sum2[b] += y[i] * y[i], ++count[b];
    first = std::min(first, cycles), last = std::max(last, cycles);
  }
  a.cycles = last > first ? static_cast<int>(std::floor(last - first)) : 0;
  for (int b = 0; b < bins; ++b) {
    a.phase.push_back(2.0 * std::numbers::pi * (b + 0.5) / bins);
    const double mean = count[b] ? sum[b] / count[b] : std::nan("");
    a.mean.push_back(mean);
    a.spread.push_back(count[b] > 1 ? std::sqrt(std::max(0.0, sum2[b] / count[b] - mean * mean))
                                    : std::nan(""));
    a.samples.push_back(count[b]);
  }
  return a;
}

double unwrap_angle(double angle, std::optional<double> previous, double& offset) {
  double a = angle + offset;
  if (previous) {
    while (a - *previous > std::numbers::pi)
      a -= 2 * std::numbers::pi, offset -= 2 * std::numbers::pi;
    while (a - *previous < -std::numbers::pi)
      a += 2 * std::numbers::pi, offset += 2 * std::numbers::pi;
  }
  return a;
}

SpatialWave fit_spatial_wave(const std::vector<double>& z,
                             const std::vector<std::complex<double>>& x, double f) {
  std::vector<double> ln, ph;
  double unwrap = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ln.push_back(std::log(std::abs(x[i])));
    ph.push_back(
        unwrap_angle(std::arg(x[i]), i > 0 ? std::optional(ph.back()) : std::nullopt, unwrap));
  }
  const LinearFit g = fit_line(z, ln), k = fit_line(z, ph);
  const double w = 2.0 * std::numbers::pi * f;
  return {g.slope,       g.slope_error, k.slope,
          k.slope_error, w / k.slope,   w / (k.slope * k.slope) * k.slope_error};
}

Dispersion dispersion(const std::vector<std::vector<double>>& r, double dt, double tau_min,
                      double tau_max) {
  if (r.empty()) throw InputError("dispersion: no particles");
  const std::size_t n = r.front().size();
  Dispersion d;
  std::vector<double> lx, ly;
  for (std::size_t lag = 1; lag < n / 2; ++lag) {
    double s = 0.0;
    long c = 0;
    for (const auto& p : r)
      for (std::size_t o = 0; o + lag < n; o += std::max<std::size_t>(1, lag / 4))
        s += std::pow(p[o + lag] - p[o], 2), ++c;
    d.lag.push_back(lag * dt);
    d.msd.push_back(s / c);
    if (lag * dt >= tau_min && lag * dt <= tau_max) lx.push_back(lag * dt), ly.push_back(s / c);
  }
  d.coefficient = fit_line(lx, ly).slope / 2.0;
  return d;
}

}  // namespace voidwave
