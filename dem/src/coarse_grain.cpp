#include "voidwave/dem/coarse_grain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace voidwave::dem {

double sphere_slab_volume(double r, double zc, double z1, double z2) {
  const double a = std::max(z1 - zc, -r), b = std::min(z2 - zc, r);
  if (!(b > a)) return 0.0;
  auto primitive = [r](double s) { return r * r * s - s * s * s / 3.0; };
  return std::numbers::pi * (primitive(b) - primitive(a));
}

BandAverage band_average(const ParticleSet& p, double diameter, double width, double depth,
                         double z1, double z2) {
  const double r = 0.5 * diameter;
  double volume = 0.0, momentum = 0.0;
  for (std::size_t i = 0; i < p.z.size(); ++i) {
    const double v = sphere_slab_volume(r, p.z[i], z1, z2);
    volume += v;
    momentum += v * p.velocity_z[i];
  }
  return {volume / (width * depth * (z2 - z1)),
          volume > 0.0 ? momentum / volume : std::numeric_limits<double>::quiet_NaN()};
}

double settled_solid_fraction(const ParticleSet& p, double diameter, double width, double depth) {
  if (p.z.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double top = *std::max_element(p.z.begin(), p.z.end()) + 0.5 * diameter;
  return band_average(p, diameter, width, depth, 0.2 * top, 0.8 * top).solid_fraction;
}

std::vector<BandAverage> slab_profile(const ParticleSet& p, double diameter, double width,
                                      double depth, double dz, double top) {
  const int n = static_cast<int>(std::floor(top / dz));
  const double r = 0.5 * diameter;
  std::vector<double> volume(n, 0.0), momentum(n, 0.0);
  for (std::size_t i = 0; i < p.z.size(); ++i) {  // each sphere touches only the slabs it spans
    const int lo = std::max(0, static_cast<int>(std::floor((p.z[i] - r) / dz)));
    const int hi = std::min(n - 1, static_cast<int>(std::floor((p.z[i] + r) / dz)));
    for (int j = lo; j <= hi; ++j) {
      const double v = sphere_slab_volume(r, p.z[i], j * dz, (j + 1) * dz);
      volume[j] += v;
      momentum[j] += v * p.velocity_z[i];
    }
  }
  std::vector<BandAverage> out(n);
  for (int j = 0; j < n; ++j)
    out[j] = {volume[j] / (width * depth * dz),
              volume[j] > 0.0 ? momentum[j] / volume[j] : std::numeric_limits<double>::quiet_NaN()};
  return out;
}

std::vector<double> slab_kinetic_stress_zz(const ParticleSet& p, double diameter, double density,
                                           double width, double depth, double dz,
                                           const std::vector<BandAverage>& profile) {
  const int n = static_cast<int>(profile.size());
  const double r = 0.5 * diameter;
  const double volume_p = std::numbers::pi * diameter * diameter * diameter / 6.0;
  const double mass = density * volume_p;
  std::vector<double> sum(n, 0.0);
  for (std::size_t i = 0; i < p.z.size(); ++i) {
    const int lo = std::max(0, static_cast<int>(std::floor((p.z[i] - r) / dz)));
    const int hi = std::min(n - 1, static_cast<int>(std::floor((p.z[i] + r) / dz)));
    for (int j = lo; j <= hi; ++j) {
      const double share = sphere_slab_volume(r, p.z[i], j * dz, (j + 1) * dz) / volume_p;
      const double fluctuation = p.velocity_z[i] - profile[j].particle_velocity;
      if (share > 0.0) sum[j] += share * mass * fluctuation * fluctuation;
    }
  }
  for (double& v : sum) v = -v / (width * depth * dz);
  return sum;
}

std::vector<double> slab_atom_stress_zz(const ParticleSet& p, double diameter, double width,
                                        double depth, double dz, std::size_t slabs,
                                        const std::vector<double>& atom_stress_volume) {
  const int n = static_cast<int>(slabs);
  const double r = 0.5 * diameter;
  const double volume_p = std::numbers::pi * diameter * diameter * diameter / 6.0;
  std::vector<double> sum(slabs, 0.0);
  for (std::size_t i = 0; i < p.z.size(); ++i) {
    const int lo = std::max(0, static_cast<int>(std::floor((p.z[i] - r) / dz)));
    const int hi = std::min(n - 1, static_cast<int>(std::floor((p.z[i] + r) / dz)));
    for (int j = lo; j <= hi; ++j)
      sum[j] +=
          sphere_slab_volume(r, p.z[i], j * dz, (j + 1) * dz) / volume_p * atom_stress_volume[i];
  }
  for (double& v : sum) v /= width * depth * dz;
  return sum;
}

}  // namespace voidwave::dem
