// DemSystem's diagnostics (system.hpp): the health check between chunks of steps, the
// energies, the contact statistics and the contact stress profile.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "system_detail.hpp"
#include "voidwave/dem/system.hpp"

namespace voidwave::dem {

using detail::str;

void DemSystem::check_health() const {
  const double r = radius_;
  const double d = params_.particles.diameter;
  const double width = params_.container.width;
  const double zb = piston_position_at(step_);
  const double gamma = piston_.amplitude * piston_.omega() * piston_.omega() /
                       std::max(params_.integration.gravity, 1e-300);
  auto cause = [&]() {
    return "; likely cause: a time step too large for the contact (t_c/dt = " +
           str(constants_.steps_per_collision) + ", k_n = " + str(constants_.normal_stiffness) +
           " N/m) or forcing too strong for it (piston A w^2/g = " + str(gamma) + ")";
  };
  auto fail = [&](std::size_t i, const std::string& what) {
    throw SimulationError("step " + std::to_string(step_) + " (t = " + str(time()) +
                              " s): particle " + std::to_string(id_[i]) + " " + what + cause(),
                          step_, id_[i]);
  };
  for (std::size_t i = 0; i < size(); ++i) {
    if (!std::isfinite(x_[i]) || !std::isfinite(z_[i]) || !std::isfinite(vx_[i]) ||
        !std::isfinite(vz_[i]) || !std::isfinite(spin_[i])) {
      fail(i, "has a non-finite position or velocity");
    }
    const double wall_overlap = std::max({r - x_[i], x_[i] + r - width, zb + r - z_[i]});
    if (wall_overlap > r) fail(i, "overlaps a wall by " + str(wall_overlap) + " m > d/2");
    if (z_[i] > params_.container.height) {
      fail(i, "left the container through the top (z = " + str(z_[i]) +
                  " m > container.height = " + str(params_.container.height) + " m)");
    }
    for (auto k = row_begin_[i]; k < row_begin_[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(partner_[static_cast<std::size_t>(k)]);
      const double overlap = d - std::hypot(x_[j] - x_[i], z_[j] - z_[i]);
      if (overlap > r) {
        fail(i, "overlaps particle " + std::to_string(id_[j]) + " by " + str(overlap) + " m > d/2");
      }
    }
  }
}

Energies DemSystem::energies() const {
  Energies e;
  const double inertia = 1.0 / inv_inertia_;
  const double g = params_.integration.gravity;
  const double kn = constants_.normal_stiffness, kt = constants_.tangential_stiffness;
  const double d = params_.particles.diameter, r = radius_;
  const double zb = piston_position_at(step_);
  for (std::size_t i = 0; i < size(); ++i) {
    e.translational += 0.5 * mass_ * (vx_[i] * vx_[i] + vz_[i] * vz_[i]);
    e.rotational += 0.5 * inertia * spin_[i] * spin_[i];
    e.gravitational += mass_ * g * z_[i];
    for (const double overlap : {r - x_[i], x_[i] + r - params_.container.width, zb + r - z_[i]}) {
      if (overlap > 0.0) e.normal_elastic += 0.5 * kn * overlap * overlap;
    }
    e.tangential_elastic +=
        0.5 * kt *
        (xi_left_[i] * xi_left_[i] + xi_right_[i] * xi_right_[i] + xi_piston_[i] * xi_piston_[i]);
    for (auto k = row_begin_[i]; k < row_begin_[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(partner_[static_cast<std::size_t>(k)]);
      const double overlap = d - std::hypot(x_[j] - x_[i], z_[j] - z_[i]);
      if (overlap > 0.0) e.normal_elastic += 0.5 * kn * overlap * overlap;
      const double xi = xi_pair_[static_cast<std::size_t>(k)];
      e.tangential_elastic += 0.5 * kt * xi * xi;
    }
  }
  return e;
}

ContactStatistics DemSystem::contact_statistics() const {
  ContactStatistics s;
  const double d = params_.particles.diameter, r = radius_;
  const double zb = piston_position_at(step_);
  const double vb = piston_velocity_at(step_);
  double sum_overlap = 0.0;
  s.bed_top = -1e300;
  for (std::size_t i = 0; i < size(); ++i) {
    s.bed_top = std::max(s.bed_top, z_[i] + r);
    const double ol = r - x_[i], orr = x_[i] + r - params_.container.width, ob = zb + r - z_[i];
    if (ol > 0.0) ++s.left_wall_contacts;
    if (orr > 0.0) ++s.right_wall_contacts;
    if (ob > 0.0) {
      ++s.base_contacts;
      s.base_force +=
          constants_.normal_stiffness * ob + constants_.normal_damping_wall * (vb - vz_[i]);
    }
    s.max_overlap = std::max({s.max_overlap, ol, orr, ob});
    for (auto k = row_begin_[i]; k < row_begin_[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(partner_[static_cast<std::size_t>(k)]);
      const double overlap = d - std::hypot(x_[j] - x_[i], z_[j] - z_[i]);
      if (overlap > 0.0) {
        ++s.particle_contacts;
        sum_overlap += overlap;
        s.max_overlap = std::max(s.max_overlap, overlap);
      }
    }
  }
  const auto n = static_cast<double>(size());
  s.coordination = 2.0 * static_cast<double>(s.particle_contacts) / n;
  s.coordination_with_walls =
      (2.0 * static_cast<double>(s.particle_contacts) +
       static_cast<double>(s.left_wall_contacts + s.right_wall_contacts + s.base_contacts)) /
      n;
  s.mean_overlap =
      s.particle_contacts > 0 ? sum_overlap / static_cast<double>(s.particle_contacts) : 0.0;
  return s;
}

std::vector<double> DemSystem::contact_stress_zz(double dz, std::size_t slabs, double depth) const {
  std::vector<double> sum(slabs, 0.0);
  // f_z l_z of one contact spread over [z_lo, z_hi] in proportion to the length in each slab.
  auto add = [&](double z_lo, double z_hi, double work) {
    if (!(z_hi > z_lo)) {  // a horizontal branch: all in the slab of its height
      const auto j = static_cast<long>(std::floor(z_lo / dz));
      if (j >= 0 && static_cast<std::size_t>(j) < slabs) sum[static_cast<std::size_t>(j)] += work;
      return;
    }
    const long lo = std::max(0L, static_cast<long>(std::floor(z_lo / dz)));
    const long hi =
        std::min(static_cast<long>(slabs) - 1, static_cast<long>(std::floor(z_hi / dz)));
    for (long j = lo; j <= hi; ++j) {
      const double a = std::max(z_lo, static_cast<double>(j) * dz);
      const double b = std::min(z_hi, static_cast<double>(j + 1) * dz);
      if (b > a) sum[static_cast<std::size_t>(j)] += work * (b - a) / (z_hi - z_lo);
    }
  };
  for (std::size_t i = 0; i < size(); ++i)
    for (auto k = row_begin_[i]; k < row_begin_[i + 1]; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      const auto j = static_cast<std::size_t>(partner_[kk]);
      if (reaction_x_[kk] == 0.0 && reaction_z_[kk] == 0.0) continue;
      // reaction = force on j from i; branch l = z_j − z_i: f_z l_z is symmetric in i, j.
      add(std::min(z_[i], z_[j]), std::max(z_[i], z_[j]), reaction_z_[kk] * (z_[j] - z_[i]));
    }
  const double zb = piston_position_at(step_), vb = piston_velocity_at(step_);
  for (std::size_t i = 0; i < size(); ++i) {
    const double ob = zb + radius_ - z_[i];
    if (ob > 0.0) {
      const double f =
          constants_.normal_stiffness * ob + constants_.normal_damping_wall * (vb - vz_[i]);
      add(zb, z_[i], f * (z_[i] - zb));  // force on the bead from the piston, branch up to it
    }
  }
  const double volume = params_.container.width * depth * dz;
  for (double& v : sum) v = -v / volume;
  return sum;
}

}  // namespace voidwave::dem
