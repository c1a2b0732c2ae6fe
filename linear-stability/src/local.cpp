#include "voidwave/stability/local.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "voidwave/common/fluid_forces.hpp"

namespace voidwave {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Roots of c2 z^2 + c1 z + c0 (c2 != 0), without cancellation; larger Im first.
std::array<complex, 2> quadratic_roots(complex c2, complex c1, complex c0) {
  complex s = std::sqrt(c1 * c1 - 4.0 * c2 * c0);
  if (std::real(std::conj(c1) * s) < 0.0) s = -s;
  const complex q = -0.5 * (c1 + s);
  std::array<complex, 2> r;
  if (q == complex(0.0)) {
    r = {complex(0.0), complex(0.0)};
  } else {
    r = {q / c2, c0 / q};
  }
  if (r[1].imag() > r[0].imag()) std::swap(r[0], r[1]);
  return r;
}

// Golden-section maximum of g on [lo, hi] (g unimodal there).
template <class F>
double golden_max(F&& g, double lo, double hi, int iterations, double* argmax) {
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
  double g1 = g(x1), g2 = g(x2);
  for (int i = 0; i < iterations; ++i) {
    if (g1 < g2) {
      lo = x1, x1 = x2, g1 = g2, x2 = lo + r * (hi - lo), g2 = g(x2);
    } else {
      hi = x2, x2 = x1, g2 = g1, x1 = hi - r * (hi - lo), g1 = g(x1);
    }
  }
  *argmax = g1 > g2 ? x1 : x2;
  return std::max(g1, g2);
}

}  // namespace

std::string_view to_string(Classification c) {
  switch (c) {
    case Classification::stable: return "stable";
    case Classification::convective: return "convective";
    case Classification::absolute: return "absolute";
    case Classification::ill_posed: return "ill-posed";
  }
  return "?";
}

UniformBed uniform_bed(const Suspension& s, const Closures& c, double U) {
  UniformBed bed{};
  bed.solid_fraction = uniform_solid_fraction(s, c, U);
  const double phi0 = bed.solid_fraction;
  const double eps0 = 1.0 - phi0;
  const DragSlopes slopes = drag_slopes(s, c, phi0, U);
  bed.superficial_velocity = U;
  bed.interstitial_velocity = U / eps0;
  bed.kinematic_wave_speed = slopes.kinematic_wave_speed;
  bed.slip_exponent = slopes.slip_exponent;
  const double added = added_mass_density(c.added_mass, s.fluid_density, eps0);  // PHYSICS.md §6
  bed.rho1 = s.particle_density + added;
  bed.rho2 = c.fluid_inertia ? (s.fluid_density + added) * phi0 / eps0 : 0.0;
  bed.pressure_slope = c.pressure_slope(phi0);
  bed.particle_viscosity = c.viscosity(phi0);
  bed.density_difference = s.density_difference();
  return bed;
}

LocalDispersion::LocalDispersion(const UniformBed& bed) : bed_(bed) {
  const double rho_t = bed.rho_total();
  const double u0 = bed.interstitial_velocity;
  a_ = bed.rho2 * u0 / rho_t;
  b_ = (bed.rho2 * u0 * u0 - bed.pressure_slope) / rho_t;
  nu_ = bed.particle_viscosity / (bed.solid_fraction * rho_t);
  tau_ = rho_t * bed.superficial_velocity / (bed.slip_exponent * bed.density_difference * kGravity);
  ck_ = bed.kinematic_wave_speed;
}

complex LocalDispersion::residual(complex w, complex k) const {
  const complex i(0.0, 1.0);
  return w * w - 2.0 * a_ * w * k + b_ * k * k + i * nu_ * k * k * w + (i / tau_) * (w - ck_ * k);
}

std::array<complex, 2> LocalDispersion::frequencies(complex k) const {
  const complex i(0.0, 1.0);
  return quadratic_roots(1.0, -2.0 * a_ * k + i * (nu_ * k * k + 1.0 / tau_),
                         b_ * k * k - i * ck_ * k / tau_);
}

std::array<complex, 2> LocalDispersion::wavenumbers(complex w) const {
  const complex i(0.0, 1.0);
  return quadratic_roots(b_ + i * nu_ * w, -2.0 * a_ * w - i * ck_ / tau_, w * w + i * w / tau_);
}

double LocalDispersion::hyperbolicity_threshold() const {
  return bed_.rho1 * bed_.rho2 * bed_.interstitial_velocity * bed_.interstitial_velocity /
         bed_.rho_total();
}

double LocalDispersion::dynamic_wave_speed_plus() const {
  return hyperbolic() ? a_ + std::sqrt(a_ * a_ - b_) : kNaN;
}
double LocalDispersion::dynamic_wave_speed_minus() const {
  return hyperbolic() ? a_ - std::sqrt(a_ * a_ - b_) : kNaN;
}

double LocalDispersion::wallis_threshold() const {
  const double dc = ck_ - bed_.interstitial_velocity;
  return bed_.rho1 * ck_ * ck_ + bed_.rho2 * dc * dc;
}

double LocalDispersion::neutral_wavenumber() const {
  const double cp = dynamic_wave_speed_plus();
  if (!(cp > 0.0) || !(ck_ > cp)) return kNaN;
  return std::sqrt((ck_ / cp - 1.0) / (nu_ * tau_));
}

double LocalDispersion::temporal_growth_rate(double k) const { return frequencies(k)[0].imag(); }

GrowthMaximum LocalDispersion::max_temporal_growth() const {
  // Scan 12 decades around the viscous-drag scale k_s = 1/sqrt(nu tau), then refine.
  const double ks = 1.0 / std::sqrt(nu_ * tau_);
  constexpr int n = 121;
  const double lo = std::log(ks) - 6.0 * std::log(10.0), hi = std::log(ks) + 6.0 * std::log(10.0);
  const double dx = (hi - lo) / (n - 1);
  int best = 0;
  double best_rate = -kInf;
  for (int j = 0; j < n; ++j) {
    const double r = temporal_growth_rate(std::exp(lo + j * dx));
    if (r > best_rate) best_rate = r, best = j;
  }
  if (best == n - 1 && b_ > 0.0) return {b_ / nu_, kInf};  // short waves grow: sup at k -> inf
  if (best == 0) return {0.0, 0.0};  // long waves neutral-stable: sup 0 approached as k -> 0
  double x = 0.0;
  const double rate = golden_max([&](double y) { return temporal_growth_rate(std::exp(y)); },
                                 lo + (best - 1) * dx, lo + (best + 1) * dx, 60, &x);
  return {rate, std::exp(x)};
}

SpatialMode LocalDispersion::downstream_wavenumber(double omega) const {
  // For real k, Im omega <= M^2/nu with M = max(|c_k - a|, |a|) when a^2 >= b (bound from
  // the real and imaginary parts of (D)); above it no spatial root is real, and for
  // Im omega -> inf one root lies in each half plane. Start safely above and follow k+ down.
  const double m = std::max(std::abs(ck_ - a_), std::abs(a_));
  const double top = 2.0 * m * m / nu_ + 1.0 / tau_ + std::abs(omega);
  const complex i(0.0, 1.0);
  double s = top;
  complex k = wavenumbers(omega + i * s)[0];
  double h = 0.5 * s;
  bool pinched = false;
  while (s > 0.0) {
    h = std::min(h, s);
    const std::array<complex, 2> r = wavenumbers(omega + i * (s - h));
    const int near = std::abs(r[0] - k) <= std::abs(r[1] - k) ? 0 : 1;
    const double step = std::abs(r[near] - k), separation = std::abs(r[0] - r[1]);
    if (step <= 0.25 * separation || h < 1e-13 * top) {
      if (step > 0.25 * separation) pinched = true;  // roots merged: k+ and k- pinch
      k = r[near];
      s -= h;
      h *= 2.0;
    } else {
      h *= 0.5;
    }
  }
  return {k, pinched};
}

std::array<complex, 3> LocalDispersion::double_root_frequencies() const {
  // disc_k = B^2 - 4AC = 0, A = b + i nu w, B = -(2 a w + i c_k/tau), C = w^2 + i w/tau:
  // -4i nu w^3 + 4(a^2 - b + nu/tau) w^2 + 4i(a c_k - b)/tau w - c_k^2/tau^2 = 0.
  const complex i(0.0, 1.0);
  const complex c3 = -4.0 * i * nu_, c2 = 4.0 * (a_ * a_ - b_ + nu_ / tau_),
                c1 = 4.0 * i * (a_ * ck_ - b_) / tau_, c0 = -ck_ * ck_ / (tau_ * tau_);
  // Cardano on the monic depressed cubic, then Newton polishing on the original.
  const complex p = c2 / c3, q = c1 / c3, r = c0 / c3;
  const complex P = q - p * p / 3.0, Q = 2.0 * p * p * p / 27.0 - p * q / 3.0 + r;
  const complex root = std::sqrt(Q * Q / 4.0 + P * P * P / 27.0);
  complex u = -Q / 2.0 + root;
  if (std::abs(-Q / 2.0 - root) > std::abs(u)) u = -Q / 2.0 - root;
  const complex C = std::pow(u, 1.0 / 3.0);
  const complex xi(-0.5, std::sqrt(3.0) / 2.0);
  std::array<complex, 3> w;
  complex rot(1.0);
  for (int j = 0; j < 3; ++j, rot *= xi) {
    const complex t = C == complex(0.0) ? complex(0.0) : C * rot - P / (3.0 * C * rot);
    complex z = t - p / 3.0;
    for (int it = 0; it < 3; ++it) {
      const complex f = ((c3 * z + c2) * z + c1) * z + c0;
      const complex df = (3.0 * c3 * z + 2.0 * c2) * z + c1;
      if (df == complex(0.0)) break;
      z -= f / df;
    }
    w[j] = z;
  }
  std::sort(w.begin(), w.end(), [](complex x, complex y) { return x.imag() > y.imag(); });
  return w;
}

AbsoluteMode LocalDispersion::absolute_mode() const {
  const complex w0 = double_root_frequencies()[0];
  const complex i(0.0, 1.0);
  // Double root of A k^2 + B k + C: k0 = -B/(2A).
  const complex k0 = (2.0 * a_ * w0 + i * ck_ / tau_) / (2.0 * (b_ + i * nu_ * w0));
  return {w0, k0};
}

Classification LocalDispersion::classify() const {
  if (!hyperbolic()) return Classification::ill_posed;
  const bool unstable = ck_ > dynamic_wave_speed_plus() || b_ > 0.0;
  if (!unstable) return Classification::stable;
  return absolute_mode().frequency.imag() > 0.0 ? Classification::absolute
                                                : Classification::convective;
}

double absolute_growth_rate_by_saddle_search(const LocalDispersion& d) {
  // Im omega(k_r + i k_i) over both branches; max over k_r, then min over k_i.
  const double ks = 1.0 / std::sqrt(d.nu() * d.tau());
  const double kc = d.neutral_wavenumber();
  const double K = 20.0 * std::max(ks, std::isnan(kc) ? 0.0 : kc);
  auto im = [&](double kr, double ki) { return d.frequencies(complex(kr, ki))[0].imag(); };
  auto max_over_kr = [&](double ki) {
    constexpr int n = 401;
    double best = -kInf, best_kr = 0.0;
    for (int j = 0; j < n; ++j) {
      const double kr = -K + 2.0 * K * j / (n - 1);
      const double v = im(kr, ki);
      if (v > best) best = v, best_kr = kr;
    }
    const double dk = 2.0 * K / (n - 1);
    double arg = 0.0;
    return golden_max([&](double kr) { return im(kr, ki); }, best_kr - dk, best_kr + dk, 60, &arg);
  };
  constexpr int n = 201;
  double best = kInf, best_ki = 0.0;
  for (int j = 0; j < n; ++j) {
    const double ki = -K + 2.0 * K * j / (n - 1);
    const double v = max_over_kr(ki);
    if (v < best) best = v, best_ki = ki;
  }
  const double dk = 2.0 * K / (n - 1);
  double arg = 0.0;
  return -golden_max([&](double ki) { return -max_over_kr(ki); }, best_ki - dk, best_ki + dk, 60,
                     &arg);
}

}  // namespace voidwave
