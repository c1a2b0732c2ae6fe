#include "voidwave/stability/impulse.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "voidwave/common/error.hpp"
#include "voidwave/common/fftw.hpp"

namespace voidwave::stability {

Eigen::Matrix2cd linearised_operator(const LocalDispersion& d, double k) {
  // PHYSICS.md §6, the system in impulse.hpp; its determinant in omega = i lambda is (D)/rho_T.
  const complex i(0.0, 1.0);
  const double phi0 = d.bed().solid_fraction, ck = d.bed().kinematic_wave_speed;
  Eigen::Matrix2cd m;
  m(0, 0) = 0.0;
  m(0, 1) = -i * k * phi0;
  m(1, 0) = ck / (d.tau() * phi0) + i * k * d.b() / phi0;
  m(1, 1) = -(2.0 * i * d.a() * k + d.nu() * k * k + 1.0 / d.tau());
  return m;
}

RaySaddle ray_saddle(const LocalDispersion& d, double v, const RaySaddle& start) {
  // (D)/rho_T = w^2 - 2a w k + b k^2 + i nu k^2 w + (i/tau)(w - c_k k) (local.hpp); the saddle
  // of w(k) - v k is where D = 0 and D_k + v D_w = 0 (dw/dk = -D_k/D_w = v).
  const complex i(0.0, 1.0);
  const double a = d.a(), b = d.b(), nu = d.nu(), tau = d.tau(), ck = d.bed().kinematic_wave_speed;
  complex w = start.frequency, k = start.wavenumber;
  for (int it = 0; it < 60; ++it) {
    const complex dw = 2.0 * w - 2.0 * a * k + i * nu * k * k + i / tau;
    const complex dk = -2.0 * a * w + 2.0 * b * k + 2.0 * i * nu * k * w - i * ck / tau;
    const complex dwk = -2.0 * a + 2.0 * i * nu * k, dkk = 2.0 * b + 2.0 * i * nu * w;
    const complex g1 = d.residual(w, k), g2 = dk + v * dw;
    // Newton on (g1, g2) in (w, k): [[D_w, D_k], [D_wk + 2v, D_kk + v D_wk]].
    const complex j11 = dw, j12 = dk, j21 = dwk + 2.0 * v, j22 = dkk + v * dwk;
    const complex det = j11 * j22 - j12 * j21;
    const complex step_w = (g1 * j22 - j12 * g2) / det, step_k = (j11 * g2 - j21 * g1) / det;
    w -= step_w, k -= step_k;
    if (!std::isfinite(std::abs(w)) || !std::isfinite(std::abs(k))) break;
    // Converged to round-off relative to the saddle's own scale.
    if (std::abs(step_k) <= 1e-13 * std::abs(k) + 1e-300 &&
        std::abs(step_w) <= 1e-13 * std::abs(w) + 1e-300)
      return {v, w, k};
  }
  std::ostringstream m;
  m << "ray_saddle: Newton did not converge at ray velocity v = " << v
    << " m/s from k = " << start.wavenumber << " 1/m, omega = " << start.frequency << " rad/s";
  throw NumericalError(m.str());
}

std::array<RaySaddle, 2> edge_rays(const LocalDispersion& d) {
  const GrowthMaximum peak = d.max_temporal_growth();
  if (!(peak.rate > 0.0) || !std::isfinite(peak.wavenumber))
    throw NumericalError("edge_rays: no finite most unstable wavenumber (max Im omega = " +
                         std::to_string(peak.rate) + " 1/s at k = " +
                         std::to_string(peak.wavenumber) + " 1/m): no growing packet to bound");
  // The peak ray: k real, v = dw/dk (real there), by Newton from the temporal maximum.
  const complex k0(peak.wavenumber, 0.0);
  const complex w0 = d.frequencies(k0)[0];
  const double h = 1e-6 * peak.wavenumber;
  const double v0 = ((d.frequencies(k0 + h)[0] - d.frequencies(k0 - h)[0]) / (2.0 * h)).real();
  const RaySaddle top = ray_saddle(d, v0, {v0, w0, k0});
  // Steps in v: a tenth of the fastest characteristic speed, halved where Newton fails.
  const double scale =
      std::max({std::abs(d.dynamic_wave_speed_plus()), std::abs(d.dynamic_wave_speed_minus()),
                std::abs(d.bed().kinematic_wave_speed), std::abs(v0)});
  std::array<RaySaddle, 2> edges{top, top};
  for (int side = 0; side < 2; ++side) {
    const double direction = side == 0 ? -1.0 : 1.0;
    RaySaddle inside = top;
    double step = 0.1 * scale;
    RaySaddle outside = inside;
    bool crossed = false;
    for (int n = 0;; ++n) {
      if (step < 1e-12 * scale) break;
      if (n > 10000)
        throw NumericalError("edge_rays: the continuation from v = " + std::to_string(v0) +
                             " m/s found no edge on the " + (side == 0 ? "slow" : "fast") +
                             " side");
      try {
        const RaySaddle next = ray_saddle(d, inside.velocity + direction * step, inside);
        // A saddle that jumped (by more than half its distance from k = 0) is another one
        // (past v = c_k Newton falls onto the imaginary k axis): a smaller step.
        if (std::abs(next.wavenumber - inside.wavenumber) > 0.5 * std::abs(inside.wavenumber)) {
          step *= 0.5;
          continue;
        }
        if (next.growth_rate() <= 0.0) {
          outside = next, crossed = true;
          break;
        }
        inside = next;
        step *= 1.5;
      } catch (const NumericalError&) {
        step *= 0.5;
      }
    }
    if (!crossed) {
      // The steps shrank to nothing against a limit ray: on the fast side the saddle reaches
      // k = 0, omega = 0 at v = c_k, where sigma touches zero (the long-wave end of (D)).
      if (!(inside.growth_rate() <= 1e-6 * peak.rate))
        throw NumericalError("edge_rays: the continuation from v = " + std::to_string(v0) +
                             " m/s stopped at v = " + std::to_string(inside.velocity) +
                             " m/s with sigma = " + std::to_string(inside.growth_rate()) +
                             " 1/s > 0 on the " + (side == 0 ? "slow" : "fast") + " side");
      edges[side] = inside;
      continue;
    }
    // Bisection between the last growing and the first decaying ray.
    while (std::abs(outside.velocity - inside.velocity) > 1e-12 * scale) {
      const RaySaddle mid = ray_saddle(d, 0.5 * (inside.velocity + outside.velocity), inside);
      (mid.growth_rate() > 0.0 ? inside : outside) = mid;
    }
    edges[side] = inside;
  }
  return edges;
}

UniformBed with_pressure_slope(UniformBed bed, double pressure_slope) {
  bed.pressure_slope = pressure_slope;
  return bed;
}

double absolute_boundary_pressure_slope(const UniformBed& bed) {
  const LocalDispersion d(bed);
  if (d.classify() != Classification::convective)
    throw NumericalError("absolute boundary: the bed is " + std::string(to_string(d.classify())) +
                         " at P' = " + std::to_string(bed.pressure_slope) + " Pa, not convective");
  auto growth = [&](double p) {
    return LocalDispersion(with_pressure_slope(bed, p)).absolute_mode().frequency.imag();
  };
  double lo = d.hyperbolicity_threshold(), hi = bed.pressure_slope;
  // Just above the threshold (at it, a^2 = b: the inviscid model is degenerate).
  lo *= 1.0 + 1e-9;
  if (!(growth(lo) > 0.0))
    throw NumericalError(
        "absolute boundary: the bed is not absolutely unstable just above the "
        "hyperbolicity threshold " +
        std::to_string(lo) + " Pa: no boundary to bracket");
  while (hi - lo > 1e-12 * hi) {
    const double mid = 0.5 * (lo + hi);
    (growth(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void ImpulseGrid::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    std::ostringstream m;
    m << "impulse grid: " << field << " = " << value << ": " << rule;
    throw InputError(m.str());
  };
  if (!(length > 0.0) || !std::isfinite(length)) fail("length", length, "must be > 0 m");
  if (points < 8 || points % 2 != 0) fail("points", points, "must be even and >= 8");
  if (!(source >= 0.0 && source < length)) fail("source", source, "must lie in [0, length)");
  // Four points per sigma resolve the pulse's spectrum exp(-k^2 sigma^2/2) to its
  // exp(-(pi/ (L/N) sigma)^2/2) ~ 1e-34 tail at the Nyquist wavenumber.
  if (!(pulse_width >= 4.0 * spacing()))
    fail("pulse_width", pulse_width, "must be >= 4 grid spacings");
  if (!(pulse_width * 20.0 <= length)) fail("pulse_width", pulse_width, "must be <= length/20");
  if (!(pulse_amplitude > 0.0)) fail("pulse_amplitude", pulse_amplitude, "must be > 0");
}

double ImpulseSnapshot::envelope_max() const {
  return *std::max_element(envelope.begin(), envelope.end());
}

// Complex FFTW plans of fixed size (forward and backward share the buffer).
struct ImpulseResponse::Fft {
  explicit Fft(int n)
      : data(fftw_alloc_complex(n)),
        forward(fftw_plan_dft_1d(n, data.get(), data.get(), FFTW_FORWARD, FFTW_ESTIMATE)),
        backward(fftw_plan_dft_1d(n, data.get(), data.get(), FFTW_BACKWARD, FFTW_ESTIMATE)) {
    if (!data || !forward || !backward) throw NumericalError("FFTW: plan creation failed");
  }
  FftwBuffer<fftw_complex> data;
  FftwPlan forward, backward;  // after the buffer: destroyed before it
};

ImpulseResponse::ImpulseResponse(const LocalDispersion& d, const ImpulseGrid& grid) : grid_(grid) {
  grid_.validate();
  const int n = grid_.points;
  fft_ = std::make_unique<Fft>(n);
  // Initial pulse, centred on the nearest periodic image of the source.
  const double sigma = grid_.pulse_width, length = grid_.length;
  for (int j = 0; j < n; ++j) {
    double x = height(j) - grid_.source;
    x -= length * std::round(x / length);
    fft_->data[j][0] = grid_.pulse_amplitude * std::exp(-0.5 * x * x / (sigma * sigma));
    fft_->data[j][1] = 0.0;
  }
  fftw_execute(fft_->forward.get());
  const int half = n / 2;
  lambda1_.resize(half), lambda2_.resize(half), c1_.resize(half), c2_.resize(half);
  for (int j = 0; j < half; ++j) {
    const double k = 2.0 * std::numbers::pi * j / length;
    const complex phi_hat = complex(fft_->data[j][0], fft_->data[j][1]) / static_cast<double>(n);
    const Eigen::ComplexEigenSolver<Eigen::Matrix2cd> eig(linearised_operator(d, k));
    if (eig.info() != Eigen::Success)
      throw NumericalError("impulse response: eigen-decomposition failed at k = " +
                           std::to_string(k));
    const Eigen::Matrix2cd& v = eig.eigenvectors();
    // Distinct eigenvalues for every real k unless (D) has a double root on the real k
    // axis; there V is singular and the closed form below does not apply.
    const complex det = v.determinant();
    if (!(std::abs(det) > 1e-12))
      throw NumericalError("impulse response: defective 2x2 system at k = " + std::to_string(k));
    const Eigen::Vector2cd w = v.inverse() * Eigen::Vector2cd(phi_hat, 0.0);
    lambda1_[j] = eig.eigenvalues()(0), lambda2_[j] = eig.eigenvalues()(1);
    c1_[j] = v(0, 0) * w(0), c2_[j] = v(0, 1) * w(1);
  }
}

ImpulseResponse::~ImpulseResponse() = default;

int ImpulseResponse::source_index() const {
  return static_cast<int>(std::lround(grid_.source / grid_.spacing())) % grid_.points;
}

ImpulseSnapshot ImpulseResponse::at(double t) const {
  const int n = grid_.points, half = n / 2;
  // Analytic signal: 2 x the k > 0 half; k = 0 (the conserved mean) and k < 0 left out.
  for (int j = 0; j < n; ++j) fft_->data[j][0] = fft_->data[j][1] = 0.0;
  for (int j = 1; j < half; ++j) {
    const complex x =
        2.0 * (c1_[j] * std::exp(lambda1_[j] * t) + c2_[j] * std::exp(lambda2_[j] * t));
    fft_->data[j][0] = x.real(), fft_->data[j][1] = x.imag();
  }
  fftw_execute(fft_->backward.get());
  const complex mean = c1_[0] * std::exp(lambda1_[0] * t) + c2_[0] * std::exp(lambda2_[0] * t);
  ImpulseSnapshot s{t, std::vector<double>(n), std::vector<double>(n)};
  for (int j = 0; j < n; ++j) {
    s.solid_fraction[j] = fft_->data[j][0] + mean.real();
    s.envelope[j] = std::hypot(fft_->data[j][0], fft_->data[j][1]);
  }
  return s;
}

}  // namespace voidwave::stability
