// DemSystem (system.hpp): construction and validation, the piston, external forces, the
// particle state and its bitwise comparison. The neighbour list, the force passes and the
// time loop, and the diagnostics are in system_neighbours, system_forces and
// system_diagnostics.cpp.
#include "voidwave/dem/system.hpp"

#include <omp.h>

#include <cmath>
#include <cstring>
#include <string>

#include "system_detail.hpp"

namespace voidwave::dem {
namespace {

using detail::kSlotStride;
using detail::str;

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

void ParticleSet::add(double x_m, double z_m) {
  x.push_back(x_m);
  z.push_back(z_m);
  velocity_x.push_back(0.0);
  velocity_z.push_back(0.0);
  spin.push_back(0.0);
}

DemSystem::DemSystem(const DemParameters& params, const ExecutionOptions& execution)
    : params_(params), constants_(derive_contact_constants(params)) {
  if (execution.threads < 0) {
    throw ParameterError("execution.threads = " + std::to_string(execution.threads) +
                         ": must be >= 0 (0: OpenMP default)");
  }
  if (execution.health_check_interval <= 0) {
    throw ParameterError("execution.health_check_interval = " +
                         std::to_string(execution.health_check_interval) + ": must be > 0");
  }
  threads_ = execution.threads > 0 ? execution.threads : omp_get_max_threads();
  health_check_interval_ = execution.health_check_interval;
  radius_ = 0.5 * params_.particles.diameter;
  mass_ = particle_mass(params_.particles);
  inv_mass_ = 1.0 / mass_;
  inv_inertia_ = 1.0 / particle_moment_of_inertia(params_.particles);
  cell_size_ = params_.particles.diameter + params_.integration.neighbour_skin;
  cells_x_ = std::max(1, static_cast<int>(params_.container.width / cell_size_));
  cells_z_ = std::max(1, static_cast<int>(params_.container.height / cell_size_));
  grid_z0_ = 0.0;
  thread_max_displacement_.assign(static_cast<std::size_t>(threads_) * kSlotStride, 0.0);
}

DemSystem::DemSystem(const DemParameters& params, const ParticleSet& initial,
                     const ExecutionOptions& execution)
    : DemSystem(params, execution) {
  const std::size_t n = initial.size();
  if (initial.z.size() != n || initial.velocity_x.size() != n || initial.velocity_z.size() != n ||
      initial.spin.size() != n) {
    throw ParameterError(
        "initial particles: x, z, velocity_x, velocity_z and spin must "
        "have the same length");
  }
  if (n == 0) throw ParameterError("initial particles: the set is empty");
  if (n > static_cast<std::size_t>(INT32_MAX / 16)) {
    throw ParameterError("initial particles: " + std::to_string(n) + " exceeds the limit");
  }
  id_.resize(n);
  for (std::size_t i = 0; i < n; ++i) id_[i] = static_cast<std::int64_t>(i);
  x_ = initial.x;
  z_ = initial.z;
  vx_ = initial.velocity_x;
  vz_ = initial.velocity_z;
  spin_ = initial.spin;
  for (auto* zeroed : {&fx_, &fz_, &torque_, &xi_left_, &xi_right_, &xi_piston_})
    zeroed->assign(n, 0.0);
  piston_ = params_.piston;
  piston_on_time_ = 0.0;
  validate_initial_state();
  rebuild_neighbour_list();
  // Overlaps: every pair closer than d + skin is in the list.
  const double d = params_.particles.diameter;
  const double tol = params_.integration.initial_overlap_tolerance;
  for (std::size_t i = 0; i < n; ++i) {
    for (auto k = row_begin_[i]; k < row_begin_[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(partner_[static_cast<std::size_t>(k)]);
      const double dist = std::hypot(x_[j] - x_[i], z_[j] - z_[i]);
      if (d - dist > tol) {
        throw ParameterError("initial particles " + std::to_string(id_[i]) + " and " +
                             std::to_string(id_[j]) + " overlap by " + str(d - dist) +
                             " m (centres " + str(dist) + " m apart, d = " + str(d) +
                             " m); integration.initial_overlap_tolerance = " + str(tol) + " m");
      }
    }
  }
  compute_initial_forces();
}

void DemSystem::validate_initial_state() const {
  const double r = radius_;
  const double tol = params_.integration.initial_overlap_tolerance;
  const double w = params_.container.width;
  const double zb = piston_position_at(step_);
  for (std::size_t i = 0; i < size(); ++i) {
    const std::string who = "initial particle " + std::to_string(id_[i]) + " at (x, z) = (" +
                            str(x_[i]) + ", " + str(z_[i]) + ") m";
    if (!std::isfinite(x_[i]) || !std::isfinite(z_[i]) || !std::isfinite(vx_[i]) ||
        !std::isfinite(vz_[i]) || !std::isfinite(spin_[i])) {
      throw ParameterError(who + ": non-finite position or velocity");
    }
    if (x_[i] - r < -tol || x_[i] + r > w + tol) {
      throw ParameterError(who +
                           " is outside the side walls: needs d/2 <= x <= width - d/2 "
                           "(width = " +
                           str(w) + " m, d/2 = " + str(r) + " m)");
    }
    if (z_[i] - r < zb - tol) {
      throw ParameterError(who + " is below the piston: needs z >= z_b + d/2 = " + str(zb + r) +
                           " m");
    }
    if (z_[i] > params_.container.height) {
      throw ParameterError(who + " is above container.height = " + str(params_.container.height) +
                           " m");
    }
  }
}

double DemSystem::piston_position_at(std::int64_t step) const {
  if (piston_.amplitude == 0.0 || piston_.frequency == 0.0) return 0.0;
  return piston_.position(static_cast<double>(step) * constants_.time_step - piston_on_time_);
}

double DemSystem::piston_velocity_at(std::int64_t step) const {
  if (piston_.amplitude == 0.0 || piston_.frequency == 0.0) return 0.0;
  return piston_.velocity(static_cast<double>(step) * constants_.time_step - piston_on_time_);
}

double DemSystem::piston_position() const { return piston_position_at(step_); }
double DemSystem::piston_velocity() const { return piston_velocity_at(step_); }

void DemSystem::start_piston(const PistonMotion& piston) {
  DemParameters check = params_;
  check.piston = piston;
  (void)derive_contact_constants(check);  // validates amplitude and frequency
  piston_ = piston;
  piston_on_time_ = time();
}

void DemSystem::set_external_forces(const std::vector<double>& fx, const std::vector<double>& fz,
                                    const std::vector<double>* added_mass) {
  if (fx.size() != size() || fz.size() != size() || (added_mass && added_mass->size() != size())) {
    throw ParameterError("set_external_forces: " + std::to_string(fx.size()) + " / " +
                         std::to_string(fz.size()) + " forces" +
                         (added_mass ? " / " + std::to_string(added_mass->size()) + " added masses"
                                     : std::string()) +
                         " for " + std::to_string(size()) + " particles");
  }
  if (!has_external_) {
    ext_fx_.assign(size(), 0.0);
    ext_fz_.assign(size(), 0.0);
  }
  ext_inv_mass_.assign(size(), inv_mass_);
  ext_gravity_factor_.assign(size(), 1.0);
  for (std::size_t i = 0; i < size(); ++i) {
    const auto k = static_cast<std::size_t>(id_[i]);
    if (!std::isfinite(fx[k]) || !std::isfinite(fz[k])) {
      throw ParameterError("set_external_forces: non-finite force on particle " +
                           std::to_string(k));
    }
    if (added_mass) {
      const double ma = (*added_mass)[k];
      if (!(ma >= 0.0) || !std::isfinite(ma))
        throw ParameterError("set_external_forces: added mass " + std::to_string(ma) +
                             " kg on particle " + std::to_string(k) + " (must be >= 0 and finite)");
      if (ma > 0.0) {
        ext_inv_mass_[i] = 1.0 / (mass_ + ma);
        ext_gravity_factor_[i] = mass_ / (mass_ + ma);
      }
    }
    // The next half kick uses the total force of the current time: keep it consistent.
    fx_[i] += fx[k] - ext_fx_[i];
    fz_[i] += fz[k] - ext_fz_[i];
    ext_fx_[i] = fx[k];
    ext_fz_[i] = fz[k];
  }
  has_external_ = true;
}

void DemSystem::clear_external_forces() {
  if (!has_external_) return;
  for (std::size_t i = 0; i < size(); ++i) {
    fx_[i] -= ext_fx_[i];
    fz_[i] -= ext_fz_[i];
  }
  ext_fx_.clear();
  ext_fz_.clear();
  ext_inv_mass_.clear();
  ext_gravity_factor_.clear();
  has_external_ = false;
}

ParticleSet DemSystem::particles() const {
  const std::size_t n = size();
  ParticleSet out;
  out.x.resize(n);
  out.z.resize(n);
  out.velocity_x.resize(n);
  out.velocity_z.resize(n);
  out.spin.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(id_[i]);
    out.x[k] = x_[i];
    out.z[k] = z_[i];
    out.velocity_x[k] = vx_[i];
    out.velocity_z[k] = vz_[i];
    out.spin[k] = spin_[i];
  }
  return out;
}

bool DemSystem::bitwise_equal(const DemSystem& o) const {
  return step_ == o.step_ && same_bits(id_, o.id_) && same_bits(x_, o.x_) && same_bits(z_, o.z_) &&
         same_bits(vx_, o.vx_) && same_bits(vz_, o.vz_) && same_bits(spin_, o.spin_) &&
         same_bits(fx_, o.fx_) && same_bits(fz_, o.fz_) && same_bits(torque_, o.torque_) &&
         same_bits(xi_left_, o.xi_left_) && same_bits(xi_right_, o.xi_right_) &&
         same_bits(xi_piston_, o.xi_piston_) && same_bits(row_begin_, o.row_begin_) &&
         same_bits(partner_, o.partner_) && same_bits(xi_pair_, o.xi_pair_) &&
         same_bits(x_ref_, o.x_ref_) && same_bits(z_ref_, o.z_ref_) &&
         same_bits(ext_fx_, o.ext_fx_) && same_bits(ext_fz_, o.ext_fz_) &&
         same_bits(ext_inv_mass_, o.ext_inv_mass_) &&
         same_bits(ext_gravity_factor_, o.ext_gravity_factor_);
}

}  // namespace voidwave::dem
