#pragma once
// Impulse response of the linearised model about the uniform state (PHYSICS.md §6), on a
// periodic line, mode by mode and exact in time: the teaching picture of convective versus
// absolute instability (issue 8, `voidwave demo convective`).
//
// The linearised equations. About phi0, v = 0, u0 = U/(1-phi0), with the fluid velocity
// eliminated by the mixture continuity, Fourier modes phi', v' ~ exp(ikz) of the solid
// fraction and the particle velocity obey
//   d phi'/dt = -i k phi0 v'                                              (particle continuity)
//   d v'/dt   = (c_k/(tau phi0) + i k b/phi0) phi' - (2 i a k + nu k^2 + 1/tau) v'
// (momentum divided by rho_T: drag relaxation towards the kinematic-wave velocity
// c_k phi'/phi0 on the time tau, particle pressure and fluid inertia through b and a,
// particle viscosity nu; a, b, nu, tau as in local.hpp). With d/dt = -i omega the
// determinant of this 2x2 system is (D)/rho_T, so its eigenvalues lambda = -i omega are
// LocalDispersion::frequencies(k) (tests/apps/demo_test.cpp checks it to 1e-10).
//
// A Gaussian pulse in phi' (v' = 0) is transformed with FFTW; each mode is advanced exactly,
// x(t) = V exp(Lambda t) V^-1 x(0) from the eigen-decomposition of M(k); the inverse
// transform of the k > 0 half (times 2) is the analytic signal, whose real part is phi'
// and whose modulus is the envelope of the wave packet. The k = 0 mode (the conserved mean
// of phi', particle volume) is left out of the envelope: it is no wave and would put a
// floor of sqrt(2 pi) sigma/L under the amplitude at the source.
#include <Eigen/Core>
#include <array>
#include <complex>
#include <memory>
#include <vector>

#include "voidwave/stability/local.hpp"

namespace voidwave::stability {

// The absolute/convective boundary in P' (Briggs–Bers, PHYSICS.md §6) of `bed` with every
// other coefficient held: the P' in (hyperbolicity threshold, bed.pressure_slope] where
// Im omega0 changes sign, by bisection on absolute_mode() to 1e-12 relative. Throws
// NumericalError unless the bed is convective at its own P' and absolute just above the
// hyperbolicity threshold (then the boundary is bracketed).
double absolute_boundary_pressure_slope(const UniformBed& bed);

// The bed with P'(phi0) replaced [Pa]; everything else (phi0, c_k, m, rho1, rho2', mu_p) held.
UniformBed with_pressure_slope(UniformBed bed, double pressure_slope);

// The impulse response along a ray z - z_s = v t grows as exp(sigma(v) t) (times t^-1/2),
// sigma(v) = Im(omega - v k) at the saddle of omega(k) - v k, dw/dk(k*) = v (Huerre &
// Monkewitz 1990, §3): the packet is where sigma > 0, between the edge rays sigma = 0.
struct RaySaddle {
  double velocity;     // v [m/s]
  complex frequency;   // omega(k*) [rad/s]
  complex wavenumber;  // k* [1/m]
  double growth_rate() const {
    return (frequency - velocity * wavenumber).imag();
  }  // sigma(v) [1/s]
};
// The saddle of ray v by Newton on (D) = 0, dD/dk + v dD/domega = 0 from `start` (a saddle
// of a nearby ray). NumericalError when Newton does not converge.
RaySaddle ray_saddle(const LocalDispersion& d, double velocity, const RaySaddle& start);
// The saddles of the two edge rays (sigma = 0), slower first: continued from the ray of the
// most unstable temporal mode (real k, sigma = max Im omega > 0, its group velocity) to
// either side until sigma changes sign, then bisected to 1e-12 relative in v. Both > 0:
// convective (the packet leaves the source); opposite signs: absolute. NumericalError when
// the bed is temporally stable or short waves grow (no finite most unstable k).
std::array<RaySaddle, 2> edge_rays(const LocalDispersion& d);

// M(k) of the system above: d/dt (phi', v') = M(k) (phi', v') for the mode exp(ikz).
Eigen::Matrix2cd linearised_operator(const LocalDispersion& d, double wavenumber);

struct ImpulseGrid {
  double length = 4.0;            // L: period of the line [m]
  int points = 16384;             // N: grid points (even)
  double source = 1.0;            // z_s: centre of the initial pulse [m], in [0, L)
  double pulse_width = 2e-3;      // sigma of the Gaussian [m]
  double pulse_amplitude = 1e-6;  // its peak phi' [-] (linear: only ratios matter)
  // Throws InputError naming the field, its value and the rule broken.
  void validate() const;
  double spacing() const { return length / points; }
};

struct ImpulseSnapshot {
  double time;                         // [s]
  std::vector<double> solid_fraction;  // phi'(z_j, t) [-]
  std::vector<double> envelope;        // |analytic signal| without the k = 0 mode [-]
  double envelope_max() const;
  double envelope_at(int j) const { return envelope[j]; }
};

class ImpulseResponse {
 public:
  ImpulseResponse(const LocalDispersion& d, const ImpulseGrid& grid);
  ~ImpulseResponse();
  ImpulseResponse(const ImpulseResponse&) = delete;
  ImpulseResponse& operator=(const ImpulseResponse&) = delete;

  const ImpulseGrid& grid() const { return grid_; }
  double height(int j) const { return j * grid_.spacing(); }  // z_j [m]
  int source_index() const;
  // Uses the object's FFTW buffer: one call at a time per object (not thread-safe).
  ImpulseSnapshot at(double time) const;

 private:
  ImpulseGrid grid_;
  // phi'_k(t) = c1 exp(lambda1 t) + c2 exp(lambda2 t) for k_j = 2 pi j/L, 0 <= j < N/2.
  std::vector<std::complex<double>> lambda1_, lambda2_, c1_, c2_;
  struct Fft;
  std::unique_ptr<Fft> fft_;
};

}  // namespace voidwave::stability
