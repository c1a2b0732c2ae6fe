#pragma once
// Synthetic run directories for the fitting tests: fields made from known closures by
// voidwave's own closures, with stated noise, written as `voidwave dem` would write them.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

#include "voidwave/fitting/fit.hpp"

namespace voidwave::testing {

// The seed suspension (PHYSICS.md §1) at U = 0.03 m/s with `closures` TOML appended.
inline std::string synthetic_scene(const std::string& closures, double diameter = 1.0e-3) {
  return "[particles]\ndiameter = " + std::to_string(diameter) +
         "\ndensity = 2500.0\ncount = 500\n[fluid]\ndensity = 1000.0\nviscosity = 1.0e-3\n"
         "superficial_velocity = 0.030\n[base]\namplitude = 1.0e-3\nfrequency = "
         "2.0\n[channel]\nwidth = 0.02\n" +
         closures;
}

// Slabs of 1.5 mm at 40 heights, 200 times 0.02 s apart. phi(z,t) a travelling wave between
// 0.27 and 0.57; v(z,t) quadratic in z at each time, so that the three-point gradient of the
// reader is exact and the data carry no discretisation error. -sigma_zz = P_p(phi) -
// mu_p(phi) dv/dz + Gaussian noise `noise` [Pa], split 30 % kinetic (with the viscous
// part) and 70 % contact; every 100th sample carries an outlier spike of +40 noise
// standard deviations (a contact spike), which the Huber loss must resist.
inline void write_stress_run(const std::filesystem::path& dir, const fitting::ClosureFamily& family,
                             const std::vector<double>& truth, double noise,
                             const std::string& scene_closures, bool with_stress = true,
                             double diameter = 1.0e-3) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "scene.toml") << "# resolved scene\n"
                                    << synthetic_scene(scene_closures, diameter);
  std::ofstream f(dir / "fields.csv");
  f << "# synthetic DEM fields\nstep,time,height,solid_fraction,particle_velocity"
    << (with_stress ? ",stress_zz_kinetic,stress_zz_contact" : "") << "\n";
  std::mt19937_64 rng(20261215);
  std::normal_distribution<double> gauss(0.0, noise);
  const double L = 0.06, pi = std::numbers::pi;
  long sample = 0;
  for (int n = 0; n < 200; ++n) {
    const double t = 0.02 * n;
    for (int j = 0; j < 40; ++j) {
      const double z = (j + 0.5) * 0.0015, s = z / L;
      const double phi =
          0.42 + 0.12 * std::sin(2.0 * pi * (z / 0.03 - 2.0 * t)) + 0.03 * std::cos(1.4 * pi * t);
      const double v =
          0.08 * std::sin(4.0 * pi * t) * s * (1.0 - s) + 0.01 * std::cos(2.0 * pi * t) * s;
      const double dvdz =
          (0.08 * std::sin(4.0 * pi * t) * (1.0 - 2.0 * s) + 0.01 * std::cos(2.0 * pi * t)) / L;
      const double p = family.pressure(truth.data(), phi),
                   viscous = family.viscosity(truth.data(), phi) * dvdz;
      const double spike = (++sample % 100 == 0) ? 40.0 * noise : 0.0;
      const double kinetic = -(0.3 * p - viscous + gauss(rng) / std::sqrt(2.0) + spike);
      const double contact = -(0.7 * p + gauss(rng) / std::sqrt(2.0));
      f << n * 1000 << ',' << t << ',' << z << ',' << std::setprecision(15) << phi << ',' << v;
      if (with_stress) f << ',' << kinetic << ',' << contact;
      f << '\n';
    }
  }
}

// -log10 of the relative error: the number of correct significant digits (the log relative
// error of the NIST StRD tests that Ceres' own tests use).
inline double digits(double estimate, double truth) {
  return -std::log10(std::abs(estimate - truth) / std::abs(truth));
}

}  // namespace voidwave::testing
