#include "voidwave/stability/impulse.hpp"

#include <fftw3.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "voidwave/common/error.hpp"

namespace voidwave {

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

// RAII complex FFTW plans of fixed size (forward and backward share the buffer).
struct ImpulseResponse::Fft {
  explicit Fft(int n)
      : n(n),
        data(fftw_alloc_complex(n)),
        forward(fftw_plan_dft_1d(n, data, data, FFTW_FORWARD, FFTW_ESTIMATE)),
        backward(fftw_plan_dft_1d(n, data, data, FFTW_BACKWARD, FFTW_ESTIMATE)) {
    if (!data || !forward || !backward) throw NumericalError("FFTW: plan creation failed");
  }
  ~Fft() {
    fftw_destroy_plan(forward);
    fftw_destroy_plan(backward);
    fftw_free(data);
  }
  Fft(const Fft&) = delete;
  Fft& operator=(const Fft&) = delete;
  int n;
  fftw_complex* data;
  fftw_plan forward, backward;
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
  fftw_execute(fft_->forward);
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
  fftw_execute(fft_->backward);
  const complex mean = c1_[0] * std::exp(lambda1_[0] * t) + c2_[0] * std::exp(lambda2_[0] * t);
  ImpulseSnapshot s{t, std::vector<double>(n), std::vector<double>(n)};
  for (int j = 0; j < n; ++j) {
    s.solid_fraction[j] = fft_->data[j][0] + mean.real();
    s.envelope[j] = std::hypot(fft_->data[j][0], fft_->data[j][1]);
  }
  return s;
}

}  // namespace voidwave
