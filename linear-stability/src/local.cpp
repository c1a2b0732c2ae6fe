#include "voidwave/stability/local.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "voidwave/common/enum_names.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/fluid_forces.hpp"

namespace voidwave::stability {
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

// Roots of c3 z^3 + c2 z^2 + c1 z + c0, larger Im first. The double-root cubic of (D) is a
// singular perturbation in nu: with Pi = nu/(c^2 tau) small (a small particle viscosity or
// a stiff particle pressure) one root is huge, ~ -c2/c3, and two stay O(1/tau). Cardano's
// formula loses them to cancellation (measured on the seed bed: Re omega0 of the wrong sign
// at mu_p = 1e-12 Pa s, a spurious absolute instability at 1e-20; with P' ~ 2e6 Pa and
// mu_p ~ 1e-6 Pa s, a stiff contact pressure near packing, Im omega0 = -30 1/s instead of
// -3.4e-4: not a double root at all). Instead: Laguerre's method from z = 0, which
// converges (cubically) to a root of smallest modulus; forward deflation by it, stable for
// the smallest root; the quadratic left by the cancellation-free formula; Newton polishing
// of each root on the original cubic, kept where it lowers |p|. With c3 = 0 (nu below the
// smallest double) the third root is at infinity, returned as -i inf (never the largest Im).
std::array<complex, 3> cubic_roots(complex c3, complex c2, complex c1, complex c0) {
  const auto p = [&](complex z) { return ((c3 * z + c2) * z + c1) * z + c0; };
  if (c3 == complex(0.0)) {
    const std::array<complex, 2> q = quadratic_roots(c2, c1, c0);
    return {q[0], q[1], complex(0.0, -kInf)};
  }
  constexpr double eps = std::numeric_limits<double>::epsilon();
  complex z(0.0);
  for (int it = 0; it < 200; ++it) {
    const complex f = p(z);
    if (f == complex(0.0)) break;
    const complex g = ((3.0 * c3 * z + 2.0 * c2) * z + c1) / f;
    const complex h = g * g - (6.0 * c3 * z + 2.0 * c2) / f;
    const complex root = std::sqrt(2.0 * (3.0 * h - g * g));
    const complex den = std::abs(g + root) >= std::abs(g - root) ? g + root : g - root;
    // A zero denominator (a stationary point): a kick of the iterate's size, as in
    // Numerical Recipes' laguer.
    const complex step =
        den == complex(0.0) ? (1.0 + std::abs(z)) * std::polar(1.0, double(it)) : 3.0 / den;
    z -= step;
    if (std::abs(step) <= 4.0 * eps * std::abs(z)) break;
  }
  // p(x) = (x - z)(c3 x^2 + q1 x + q0): forward deflation.
  const complex q1 = c2 + z * c3, q0 = c1 + z * q1;
  const std::array<complex, 2> rest = quadratic_roots(c3, q1, q0);
  std::array<complex, 3> r{z, rest[0], rest[1]};
  for (complex& x : r) {
    for (int it = 0; it < 4; ++it) {
      const complex f = p(x), df = (3.0 * c3 * x + 2.0 * c2) * x + c1;
      if (f == complex(0.0) || df == complex(0.0)) break;
      const complex next = x - f / df;
      if (!(std::isfinite(next.real()) && std::isfinite(next.imag())) ||
          !(std::abs(p(next)) < std::abs(f)))
        break;
      x = next;
    }
  }
  for (complex& x : r)  // the huge root overflowed (c3 in the subnormal range): at infinity
    if (!(std::isfinite(x.real()) && std::isfinite(x.imag()))) x = complex(0.0, -kInf);
  std::sort(r.begin(), r.end(), [](complex x, complex y) { return x.imag() > y.imag(); });
  return r;
}

constexpr EnumNames<Classification, 4> kClassificationNames{
    {{Classification::stable, "stable"},
     {Classification::convective, "convective"},
     {Classification::absolute, "absolute"},
     {Classification::ill_posed, "ill-posed"}}};

std::string_view to_string(Classification c) { return name_of(kClassificationNames, c); }

UniformBed uniform_bed(const Suspension& s, const twofluid::Closures& c, double U) {
  UniformBed bed{};
  bed.solid_fraction = twofluid::uniform_solid_fraction(s, c, U);
  const double phi0 = bed.solid_fraction;
  const double eps0 = 1.0 - phi0;
  const twofluid::DragSlopes slopes = drag_slopes(s, c, phi0, U);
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
  require_computable(bed);
  return bed;
}

void require_computable(const UniformBed& bed) {
  // (D) needs finite coefficients and nu, tau > 0: the viscous and drag scales k_s, k_d, the
  // double-root cubic and the continuation divide by them. Only inputs far outside any
  // physical bed break this (an underflow: mu_p(phi0) below ~1e-300 Pa s, U ~ 1e-320 m/s;
  // an overflow of the drag law's slopes: fluid.viscosity in the subnormal range).
  const double rho_t = bed.rho_total();
  const double nu = bed.particle_viscosity / (bed.solid_fraction * rho_t);
  const double tau =
      rho_t * bed.superficial_velocity / (bed.slip_exponent * bed.density_difference * kGravity);
  const auto normal = [](double x) {
    return std::isfinite(x) && x >= std::numeric_limits<double>::min();
  };
  std::string what;
  if (!normal(nu))
    what = "the particle viscosity per unit mass nu = mu_p(phi0)/(phi0 rho_T) is not representable";
  else if (!normal(tau) || !std::isfinite(bed.kinematic_wave_speed) ||
           !std::isfinite(bed.slip_exponent))
    what = "the drag law's slopes at the uniform state are not representable";
  else if (!std::isfinite(bed.pressure_slope) || !std::isfinite(rho_t) ||
           !std::isfinite(bed.interstitial_velocity))
    what = "the closures at the uniform state are not finite";
  if (what.empty()) {
    // max_temporal_growth scans k over 6 decades either side of k_s = 1/sqrt(nu tau) and
    // k_d = 1/(c tau): those must be representable too (found by tests/stress: nu tau
    // underflowing gave k_s = inf, a scan of "infinitely many" points, std::length_error).
    const double u0 = bed.interstitial_velocity;
    const double a = bed.rho2 * u0 / rho_t, b = (bed.rho2 * u0 * u0 - bed.pressure_slope) / rho_t;
    const double ks = 1.0 / std::sqrt(nu * tau);
    const double kd =
        1.0 /
        (std::max({std::abs(bed.kinematic_wave_speed), std::abs(a), std::sqrt(std::abs(b))}) * tau);
    if (normal(1e-6 * std::min(ks, kd)) && std::isfinite(1e6 * std::max(ks, kd))) return;
    std::ostringstream w;
    w << "its viscous and drag wavenumbers k_s = 1/sqrt(nu tau) = " << ks
      << " 1/m and k_d = 1/(c tau) = " << kd
      << " 1/m are not representable six decades either side";
    what = w.str();
  }
  std::ostringstream m;
  m << std::setprecision(6) << "the uniform state at phi0 = " << bed.solid_fraction
    << " (U = " << bed.superficial_velocity << " m/s) cannot be analysed: " << what
    << " in double precision (mu_p(phi0) = " << bed.particle_viscosity << " Pa s, nu = " << nu
    << " m^2/s; drag relaxation time tau = " << tau << " s, c_k = " << bed.kinematic_wave_speed
    << " m/s, slip exponent m = " << bed.slip_exponent << "; P'(phi0) = " << bed.pressure_slope
    << " Pa). Such values lie far outside any physical bed: check fluid.superficial_velocity, "
       "fluid.viscosity and "
       "closures.particle_viscosity.*";
  throw InputError(m.str());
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
  // Coefficients divided by max(1, |w|): the roots are unchanged and w^2 cannot overflow
  // where the Briggs-Bers continuation starts (Im w up to ~ c^2/nu, huge for a small nu).
  const complex i(0.0, 1.0);
  const double scale = std::max(1.0, std::abs(w));
  const complex ws = w / scale;
  return quadratic_roots((b_ + i * nu_ * w) / scale, -2.0 * a_ * ws - i * (ck_ / tau_) / scale,
                         ws * w + i * ws / tau_);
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
  // Scan, ten points a decade, from 6 decades below to 6 above the two scales of (D): the
  // drag wavenumber k_d = 1/(c tau) (c the largest wave speed: where the kinematic waves
  // start to grow) and the viscous-drag wavenumber k_s = 1/sqrt(nu tau) (where viscosity
  // cuts the growth off); refine every local maximum of the scan, and compare with the two
  // limits: Im omega -> 0 as k -> 0, and -> b/nu as k -> inf. (Before: a window around k_s
  // alone, which for a small nu started on the growth plateau and read "maximum at the
  // first point" as long waves neutral, rate 0; and only the scan's largest point refined,
  // which with b > 0 took the short-wave limit b/nu for the maximum where an interior peak
  // 0.5 % higher fell between two points of the scan.)
  const double ks = 1.0 / std::sqrt(nu_ * tau_);
  const double kd = 1.0 / (std::max({std::abs(ck_), std::abs(a_), std::sqrt(std::abs(b_))}) * tau_);
  const double lo = std::log(std::min(ks, kd)) - 6.0 * std::log(10.0);
  const double hi = std::log(std::max(ks, kd)) + 6.0 * std::log(10.0);
  const int n = static_cast<int>(std::ceil(10.0 * (hi - lo) / std::log(10.0))) + 1;
  const double dx = (hi - lo) / (n - 1);
  std::vector<double> r(n);
  for (int j = 0; j < n; ++j) r[j] = temporal_growth_rate(std::exp(lo + j * dx));
  GrowthMaximum best{0.0, 0.0};  // long waves: sup 0 approached as k -> 0
  if (b_ > 0.0 && b_ / nu_ > best.rate)
    best = {b_ / nu_, kInf};  // short waves grow: sup at k -> inf
  for (int j = 1; j + 1 < n; ++j) {
    if (!(r[j] >= r[j - 1] && r[j] >= r[j + 1]) || !(r[j] > 0.0)) continue;
    double x = 0.0;
    const double rate = golden_max([&](double y) { return temporal_growth_rate(std::exp(y)); },
                                   lo + (j - 1) * dx, lo + (j + 1) * dx, 60, &x);
    if (rate > best.rate) best = {rate, std::exp(x)};
  }
  return best;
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
  // Measured: ~10 steps on the seed bed, ~90 from top = 1e300 (mu_p = 1e-300 Pa s), at most
  // ~220 on the stress test's reproducers (tests/stress/). 2e5 steps, or a k+ that is not
  // finite, is a stall (steps forced at 1e-13 top where the roots are not finite), not a
  // slow continuation: a NumericalError instead of an endless loop.
  for (long steps = 0; s > 0.0; ++steps) {
    if (steps > 200000 || !std::isfinite(std::abs(k))) {
      std::ostringstream m;
      m << std::setprecision(6)
        << "downstream_wavenumber: the Briggs-Bers continuation from Im omega = " << top
        << " 1/s stalled at Im omega = " << s << " 1/s after " << steps << " steps (k+ = " << k
        << " 1/m) at omega = " << omega << " rad/s; coefficients of (D): a = " << a_
        << " m/s, b = " << b_ << " m^2/s^2, nu = " << nu_ << " m^2/s, tau = " << tau_
        << " s, c_k = " << ck_ << " m/s";
      throw NumericalError(m.str());
    }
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
  std::array<complex, 3> w =
      cubic_roots(-4.0 * i * nu_, 4.0 * (a_ * a_ - b_ + nu_ / tau_),
                  4.0 * i * (a_ * ck_ - b_) / tau_, complex(-ck_ * ck_ / (tau_ * tau_)));
  // The coefficients alternate imaginary and real, so roots come in pairs w, -conj(w) of
  // equal Im: of a tied pair the one with Re >= 0 comes first.
  if (std::abs(w[0].imag() - w[1].imag()) <= 1e-12 * (std::abs(w[0]) + std::abs(w[1])) &&
      w[1].real() > w[0].real())
    std::swap(w[0], w[1]);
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

void require_well_posed(const LocalDispersion& d, const std::string& source) {
  if (d.hyperbolic()) return;
  std::ostringstream m;
  m << source << ": the model is ill-posed at phi0 = " << d.bed().solid_fraction
    << ": P'(phi0) = " << d.bed().pressure_slope
    << " Pa is below the hyperbolicity threshold rho1 rho2' u0^2/rho_T = "
    << d.hyperbolicity_threshold()
    << " Pa, so the dynamic wave speeds are complex and short waves grow without bound in the "
       "inviscid "
       "limit (results would depend on the grid); raise the particle pressure "
       "(closures.particle_pressure.*) "
       "or set closures.fluid_inertia = false to study the model without fluid inertia";
  throw InputError(m.str());
}

}  // namespace voidwave::stability
