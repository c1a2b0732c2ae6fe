#include "voidwave/dem/system.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

#include "voidwave/dem/contact_law.hpp"

namespace voidwave::dem {
namespace {

constexpr std::size_t kSlotStride = 8;  // doubles per thread slot: one cache line

struct Range {
  std::size_t begin, end;
};

Range thread_range(std::size_t n, int thread, int threads) {
  const auto t = static_cast<std::size_t>(thread);
  const auto nt = static_cast<std::size_t>(threads);
  return {n * t / nt, n * (t + 1) / nt};
}

// Sense-reversing barrier that spins briefly and then yields the core. On a machine
// shared with other jobs a descheduled thread would otherwise leave its partner spinning
// in the OpenMP barrier for a whole time slice (measured: 89 % of a 2-thread run, 15×
// slower than serial, with one core busy elsewhere). The acquire/release pairs make every
// write before arrive_and_wait() visible to all threads after it.
class StepBarrier {
 public:
  explicit StepBarrier(int threads) : threads_(threads) {}
  void arrive_and_wait() {
    if (threads_ == 1) return;
    const bool sense = !sense_.load(std::memory_order_relaxed);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == threads_ - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      sense_.store(sense, std::memory_order_release);
      return;
    }
    for (int spins = 0; sense_.load(std::memory_order_acquire) != sense; ++spins) {
      if (spins < kSpins) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      } else {
        std::this_thread::yield();
      }
    }
  }

 private:
  static constexpr int kSpins = 4000;  // ~10-50 µs: longer than a step's load imbalance
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<bool> sense_{false};
  int threads_;
};

template <class T>
void permute(std::vector<T>& v, const std::vector<std::int32_t>& order, std::vector<T>& tmp) {
  tmp.resize(v.size());
  for (std::size_t p = 0; p < order.size(); ++p) tmp[p] = v[static_cast<std::size_t>(order[p])];
  v.swap(tmp);
}

std::string str(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Calls f.template operator()<kTangential, kCohesion, kMovingBase, kExternal>() once:
// the physics switches are resolved here, outside every loop (STYLE.md habit 2).
template <bool... kFlags, class F>
void dispatch_flags(F&& f) {
  f.template operator()<kFlags...>();
}

template <bool... kFlags, class F, class... Rest>
void dispatch_flags(F&& f, bool first, Rest... rest) {
  if (first) {
    dispatch_flags<kFlags..., true>(std::forward<F>(f), rest...);
  } else {
    dispatch_flags<kFlags..., false>(std::forward<F>(f), rest...);
  }
}

template <class F>
void dispatch(bool tangential, bool cohesion, bool moving_base, bool external, F&& f) {
  // Cohesion only acts through the tangential cap: no tangential law, no cohesion.
  dispatch_flags(std::forward<F>(f), tangential, cohesion && tangential, moving_base, external);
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
  fx_.assign(n, 0.0);
  fz_.assign(n, 0.0);
  torque_.assign(n, 0.0);
  xi_left_.assign(n, 0.0);
  xi_right_.assign(n, 0.0);
  xi_base_.assign(n, 0.0);
  piston_amplitude_ = params_.piston.amplitude;
  piston_angular_frequency_ = 2.0 * kPi * params_.piston.frequency;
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
  const double zb = base_position_at(step_);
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

double DemSystem::base_position_at(std::int64_t step) const {
  if (piston_amplitude_ == 0.0 || piston_angular_frequency_ == 0.0) return 0.0;
  const double t = static_cast<double>(step) * constants_.time_step - piston_on_time_;
  return piston_amplitude_ * std::sin(piston_angular_frequency_ * t);
}

double DemSystem::base_velocity_at(std::int64_t step) const {
  if (piston_amplitude_ == 0.0 || piston_angular_frequency_ == 0.0) return 0.0;
  const double t = static_cast<double>(step) * constants_.time_step - piston_on_time_;
  return piston_amplitude_ * piston_angular_frequency_ * std::cos(piston_angular_frequency_ * t);
}

double DemSystem::piston_position() const { return base_position_at(step_); }
double DemSystem::piston_velocity() const { return base_velocity_at(step_); }

void DemSystem::start_piston(const PistonParameters& piston) {
  DemParameters check = params_;
  check.piston = piston;
  (void)derive_contact_constants(check);  // validates amplitude and frequency
  piston_amplitude_ = piston.amplitude;
  piston_angular_frequency_ = 2.0 * kPi * piston.frequency;
  piston_on_time_ = time();
}

void DemSystem::set_external_forces(const std::vector<double>& fx, const std::vector<double>& fz,
                                    const std::vector<double>* added_mass) {
  if (fx.size() != size() || fz.size() != size() || (added_mass && added_mass->size() != size())) {
    throw ParameterError("set_external_forces: " + std::to_string(fx.size()) + " / " +
                         std::to_string(fz.size()) + " forces" +
                         (added_mass ? " / " + std::to_string(added_mass->size()) + " added masses" : std::string()) +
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

// ---------------------------------------------------------------------------------
// Neighbour list

void DemSystem::rebuild_neighbour_list() {
  const std::size_t n = size();
  const bool tangential =
      params_.contact.friction_coefficient > 0.0 || params_.contact.cohesion > 0.0;

  // 1. Contact history of the old list, bucketed by the lower particle id.
  std::vector<std::int32_t> hist_begin;
  std::vector<std::pair<std::int64_t, double>> hist;
  if (tangential && !partner_.empty()) {
    hist_begin.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      for (auto k = row_begin_[i]; k < row_begin_[i + 1]; ++k) {
        if (xi_pair_[static_cast<std::size_t>(k)] == 0.0) continue;
        const auto j = static_cast<std::size_t>(partner_[static_cast<std::size_t>(k)]);
        ++hist_begin[static_cast<std::size_t>(std::min(id_[i], id_[j])) + 1];
      }
    }
    for (std::size_t a = 0; a < n; ++a) hist_begin[a + 1] += hist_begin[a];
    hist.resize(static_cast<std::size_t>(hist_begin[n]));
    std::vector<std::int32_t> fill(hist_begin.begin(), hist_begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      for (auto k = row_begin_[i]; k < row_begin_[i + 1]; ++k) {
        const double xi = xi_pair_[static_cast<std::size_t>(k)];
        if (xi == 0.0) continue;
        const auto j = static_cast<std::size_t>(partner_[static_cast<std::size_t>(k)]);
        const auto lo = static_cast<std::size_t>(std::min(id_[i], id_[j]));
        hist[static_cast<std::size_t>(fill[lo]++)] = {std::max(id_[i], id_[j]), xi};
      }
    }
  }

  // 2. Stable counting sort by cell (z-major), then permute the particle arrays.
  const double cell_w = params_.container.width / cells_x_;
  const double cell_h = params_.container.height / cells_z_;
  const std::size_t n_cells = static_cast<std::size_t>(cells_x_) * cells_z_;
  std::vector<std::int32_t> cell(n);
  std::vector<std::int32_t> cell_begin(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::clamp(static_cast<int>(std::floor(x_[i] / cell_w)), 0, cells_x_ - 1);
    const int cz =
        std::clamp(static_cast<int>(std::floor((z_[i] - grid_z0_) / cell_h)), 0, cells_z_ - 1);
    cell[i] = cz * cells_x_ + cx;
    ++cell_begin[static_cast<std::size_t>(cell[i]) + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_begin[c + 1] += cell_begin[c];
  std::vector<std::int32_t> order(n);
  {
    std::vector<std::int32_t> fill(cell_begin.begin(), cell_begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[i])]++)] =
          static_cast<std::int32_t>(i);
    }
  }
  {
    std::vector<double> tmp;
    for (auto* v :
         {&x_, &z_, &vx_, &vz_, &spin_, &fx_, &fz_, &torque_, &xi_left_, &xi_right_, &xi_base_}) {
      permute(*v, order, tmp);
    }
    if (has_external_) {
      permute(ext_fx_, order, tmp);
      permute(ext_fz_, order, tmp);
      permute(ext_inv_mass_, order, tmp);
      permute(ext_gravity_factor_, order, tmp);
    }
    std::vector<std::int64_t> tmp_id;
    permute(id_, order, tmp_id);
    std::vector<std::int32_t> tmp_cell;
    permute(cell, order, tmp_cell);
  }

  // 3. Half list: own cell (partners after i) and the four forward cells.
  const double cut = params_.particles.diameter + params_.integration.neighbour_skin;
  const double cut2 = cut * cut;
  row_begin_.assign(n + 1, 0);
  partner_.clear();
  partner_.reserve(n * 4);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cell[i];
    const int cx = c % cells_x_;
    const int cz = c / cells_x_;
    auto scan = [&](std::size_t from, std::size_t to) {
      for (std::size_t j = from; j < to; ++j) {
        const double dx = x_[j] - x_[i];
        const double dz = z_[j] - z_[i];
        if (dx * dx + dz * dz < cut2) partner_.push_back(static_cast<std::int32_t>(j));
      }
    };
    scan(i + 1, static_cast<std::size_t>(cell_begin[static_cast<std::size_t>(c) + 1]));
    const int forward[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
    for (const auto& f : forward) {
      const int nx = cx + f[0];
      const int nz = cz + f[1];
      if (nx < 0 || nx >= cells_x_ || nz >= cells_z_) continue;
      const auto nc = static_cast<std::size_t>(nz * cells_x_ + nx);
      scan(static_cast<std::size_t>(cell_begin[nc]), static_cast<std::size_t>(cell_begin[nc + 1]));
    }
    row_begin_[i + 1] = static_cast<std::int32_t>(partner_.size());
  }
  const std::size_t n_pairs = partner_.size();
  xi_pair_.assign(n_pairs, 0.0);
  reaction_x_.assign(n_pairs, 0.0);
  reaction_z_.assign(n_pairs, 0.0);
  reaction_torque_.assign(n_pairs, 0.0);
  row_fx_.assign(n, 0.0);
  row_fz_.assign(n, 0.0);
  row_torque_.assign(n, 0.0);

  // 4. Carry the tangential history over by particle ids.
  if (!hist.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      for (auto k = row_begin_[i]; k < row_begin_[i + 1]; ++k) {
        const auto j = static_cast<std::size_t>(partner_[static_cast<std::size_t>(k)]);
        const auto lo = static_cast<std::size_t>(std::min(id_[i], id_[j]));
        const std::int64_t hi = std::max(id_[i], id_[j]);
        for (auto h = hist_begin[lo]; h < hist_begin[lo + 1]; ++h) {
          if (hist[static_cast<std::size_t>(h)].first == hi) {
            xi_pair_[static_cast<std::size_t>(k)] = hist[static_cast<std::size_t>(h)].second;
            break;
          }
        }
      }
    }
  }
  build_incoming_lists();
  x_ref_ = x_;
  z_ref_ = z_;
  ++rebuilds_;
}

void DemSystem::build_incoming_lists() {
  const std::size_t n = size();
  in_begin_.assign(n + 1, 0);
  for (const auto j : partner_) ++in_begin_[static_cast<std::size_t>(j) + 1];
  for (std::size_t j = 0; j < n; ++j) in_begin_[j + 1] += in_begin_[j];
  in_pair_.resize(partner_.size());
  std::vector<std::int32_t> fill(in_begin_.begin(), in_begin_.end() - 1);
  for (std::size_t k = 0; k < partner_.size(); ++k) {
    in_pair_[static_cast<std::size_t>(fill[static_cast<std::size_t>(partner_[k])]++)] =
        static_cast<std::int32_t>(k);
  }
}

// ---------------------------------------------------------------------------------
// Force passes (the hot loop)

template <bool kTangential, bool kCohesion>
void DemSystem::pair_pass(std::size_t begin, std::size_t end) {
  const double d = params_.particles.diameter;
  const double d2 = d * d;
  const double r = radius_;
  const double dt = constants_.time_step;
  const SpringDashpotLaw<double> law{
      constants_.normal_stiffness,          constants_.normal_damping_particle,
      constants_.tangential_stiffness,      constants_.tangential_damping_particle,
      params_.contact.friction_coefficient, params_.contact.cohesion};
  const double* __restrict x = x_.data();
  const double* __restrict z = z_.data();
  const double* __restrict vx = vx_.data();
  const double* __restrict vz = vz_.data();
  const double* __restrict w = spin_.data();
  const std::int32_t* __restrict row = row_begin_.data();
  const std::int32_t* __restrict partner = partner_.data();
  double* __restrict xi = xi_pair_.data();
  double* __restrict rx = reaction_x_.data();
  double* __restrict rz = reaction_z_.data();
  double* __restrict rt = reaction_torque_.data();
  double* __restrict row_fx = row_fx_.data();
  double* __restrict row_fz = row_fz_.data();
  double* __restrict row_t = row_torque_.data();

  for (std::size_t i = begin; i < end; ++i) {
    const double xi_x = x[i], xi_z = z[i], vxi = vx[i], vzi = vz[i];
    const double wi = kTangential ? w[i] : 0.0;
    double fx = 0.0, fz = 0.0, tq = 0.0;
    const auto k_end = static_cast<std::size_t>(row[i + 1]);
    for (auto k = static_cast<std::size_t>(row[i]); k < k_end; ++k) {
      const auto j = static_cast<std::size_t>(partner[k]);
      const double dx = x[j] - xi_x;
      const double dz = z[j] - xi_z;
      const double rsq = dx * dx + dz * dz;
      if (rsq >= d2) {
        rx[k] = 0.0;
        rz[k] = 0.0;
        if constexpr (kTangential) {
          xi[k] = 0.0;
          rt[k] = 0.0;
        }
        continue;
      }
      const double dist = std::sqrt(rsq);
      const double inv = 1.0 / dist;
      const double nx = dx * inv, nz = dz * inv;
      const double dvx = vxi - vx[j], dvz = vzi - vz[j];
      const double approach = dvx * nx + dvz * nz;
      double slip = 0.0;
      if constexpr (kTangential) slip = dvz * nx - dvx * nz - r * (wi + w[j]);
      double unused = 0.0;
      const ContactForce<double> f = spring_dashpot_force<kTangential, kCohesion>(
          law, d - dist, approach, slip, dt, kTangential ? xi[k] : unused);
      const double fxk = f.normal * nx - f.tangential * nz;
      const double fzk = f.normal * nz + f.tangential * nx;
      fx += fxk;
      fz += fzk;
      rx[k] = -fxk;
      rz[k] = -fzk;
      if constexpr (kTangential) {
        const double t = -r * f.tangential;
        tq += t;
        rt[k] = t;
      }
    }
    row_fx[i] = fx;
    row_fz[i] = fz;
    if constexpr (kTangential) row_t[i] = tq;
  }
}

template <bool kTangential, bool kCohesion, bool kMovingBase, bool kExternal, bool kKick>
void DemSystem::force_pass(std::size_t begin, std::size_t end, double base_z, double base_vz) {
  const double r = radius_;
  const double width = params_.container.width;
  const double dt = constants_.time_step;
  const double h = 0.5 * dt;
  const double g = params_.integration.gravity;
  const double inv_m = inv_mass_, inv_i = inv_inertia_;
  const SpringDashpotLaw<double> law{
      constants_.normal_stiffness,          constants_.normal_damping_wall,
      constants_.tangential_stiffness,      constants_.tangential_damping_wall,
      params_.contact.friction_coefficient, params_.contact.cohesion};
  if constexpr (!kMovingBase) {
    base_z = 0.0;
    base_vz = 0.0;
  }
  const double* __restrict x = x_.data();
  const double* __restrict z = z_.data();
  double* __restrict vx = vx_.data();
  double* __restrict vz = vz_.data();
  double* __restrict w = spin_.data();
  const std::int32_t* __restrict in_begin = in_begin_.data();
  const std::int32_t* __restrict in_pair = in_pair_.data();
  const double* __restrict rx = reaction_x_.data();
  const double* __restrict rz = reaction_z_.data();
  const double* __restrict rt = reaction_torque_.data();
  const double* __restrict row_fx = row_fx_.data();
  const double* __restrict row_fz = row_fz_.data();
  const double* __restrict row_t = row_torque_.data();
  double* __restrict out_fx = fx_.data();
  double* __restrict out_fz = fz_.data();
  double* __restrict out_t = torque_.data();
  double* __restrict xi_l = xi_left_.data();
  double* __restrict xi_r = xi_right_.data();
  double* __restrict xi_b = xi_base_.data();

  for (std::size_t i = begin; i < end; ++i) {
    double fx = row_fx[i], fz = row_fz[i];
    double tq = kTangential ? row_t[i] : 0.0;
    const auto k_end = static_cast<std::size_t>(in_begin[i + 1]);
    for (auto k = static_cast<std::size_t>(in_begin[i]); k < k_end; ++k) {
      const auto p = static_cast<std::size_t>(in_pair[k]);
      fx += rx[p];
      fz += rz[p];
      if constexpr (kTangential) tq += rt[p];
    }
    const double wr = kTangential ? w[i] * r : 0.0;
    double unused = 0.0;
    // Left wall x = 0: n = (−1, 0), t = (0, −1).
    const double overlap_l = r - x[i];
    if (overlap_l > 0.0) {
      const auto f = spring_dashpot_force<kTangential, kCohesion>(
          law, overlap_l, -vx[i], -vz[i] - wr, dt, kTangential ? xi_l[i] : unused);
      fx -= f.normal;
      fz -= f.tangential;
      if constexpr (kTangential) tq -= r * f.tangential;
    } else if constexpr (kTangential) {
      xi_l[i] = 0.0;
    }
    // Right wall x = width: n = (1, 0), t = (0, 1).
    const double overlap_r = x[i] + r - width;
    if (overlap_r > 0.0) {
      const auto f = spring_dashpot_force<kTangential, kCohesion>(
          law, overlap_r, vx[i], vz[i] - wr, dt, kTangential ? xi_r[i] : unused);
      fx += f.normal;
      fz += f.tangential;
      if constexpr (kTangential) tq -= r * f.tangential;
    } else if constexpr (kTangential) {
      xi_r[i] = 0.0;
    }
    // Piston z = z_b(t), moving at base_vz: n = (0, −1), t = (1, 0).
    const double overlap_b = base_z + r - z[i];
    if (overlap_b > 0.0) {
      const double approach = kMovingBase ? base_vz - vz[i] : -vz[i];
      const auto f = spring_dashpot_force<kTangential, kCohesion>(
          law, overlap_b, approach, vx[i] - wr, dt, kTangential ? xi_b[i] : unused);
      fx += f.tangential;
      fz -= f.normal;
      if constexpr (kTangential) tq -= r * f.tangential;
    } else if constexpr (kTangential) {
      xi_b[i] = 0.0;
    }
    if constexpr (kExternal) {
      fx += ext_fx_[i];
      fz += ext_fz_[i];
    }
    out_fx[i] = fx;
    out_fz[i] = fz;
    out_t[i] = tq;
    if constexpr (kKick) {
      if constexpr (kExternal) {  // per-particle inertia (added mass); 1/m and 1 without
        vx[i] += h * (fx * ext_inv_mass_[i]);
        vz[i] += h * (fz * ext_inv_mass_[i] - g * ext_gravity_factor_[i]);
      } else {
        vx[i] += h * (fx * inv_m);
        vz[i] += h * (fz * inv_m - g);
      }
      if constexpr (kTangential) w[i] += h * (tq * inv_i);
    }
  }
}

void DemSystem::compute_initial_forces() {
  const bool tangential =
      params_.contact.friction_coefficient > 0.0 || params_.contact.cohesion > 0.0;
  const bool cohesion = params_.contact.cohesion > 0.0;
  const bool moving = piston_amplitude_ > 0.0 && piston_angular_frequency_ > 0.0;
  const double zb = base_position_at(step_), vb = base_velocity_at(step_);
  dispatch(tangential, cohesion, moving, has_external_, [&]<bool kT, bool kC, bool kM, bool kE>() {
    pair_pass<kT, kC>(0, size());
    force_pass<kT, kC, kM, kE, false>(0, size(), zb, vb);
  });
}

template <bool kTangential, bool kCohesion, bool kMovingBase, bool kExternal>
void DemSystem::run_steps(std::int64_t steps) {
  const std::size_t n = size();
  const double dt = constants_.time_step;
  const double h = 0.5 * dt;
  const double g = params_.integration.gravity;
  const double inv_m = inv_mass_, inv_i = inv_inertia_;
  const double half_skin = 0.5 * params_.integration.neighbour_skin;
  const double rebuild_d2 = half_skin * half_skin;
  const std::int64_t step0 = step_;

  // One pass structure for any thread count; with one thread no parallel region (and no
  // futex wake-up) is entered and the barrier returns at once.
  std::optional<StepBarrier> barrier;
  auto body = [&]() {
    const int tid = omp_get_thread_num();
    const int nth = omp_get_num_threads();
#pragma omp single
    barrier.emplace(nth);
    const Range range = thread_range(n, tid, nth);
    double* slot = thread_max_displacement_.data() + static_cast<std::size_t>(tid) * kSlotStride;
    for (std::int64_t s = 0; s < steps; ++s) {
      {  // First half kick and drift.
        double* __restrict x = x_.data();
        double* __restrict z = z_.data();
        double* __restrict vx = vx_.data();
        double* __restrict vz = vz_.data();
        double* __restrict w = spin_.data();
        const double* __restrict fx = fx_.data();
        const double* __restrict fz = fz_.data();
        const double* __restrict tq = torque_.data();
        const double* __restrict inv_mx = ext_inv_mass_.data();
        const double* __restrict gfx = ext_gravity_factor_.data();
        const double* __restrict x0 = x_ref_.data();
        const double* __restrict z0 = z_ref_.data();
        double max_d2 = 0.0;
        for (std::size_t i = range.begin; i < range.end; ++i) {
          if constexpr (kExternal) {
            vx[i] += h * (fx[i] * inv_mx[i]);
            vz[i] += h * (fz[i] * inv_mx[i] - g * gfx[i]);
          } else {
            vx[i] += h * (fx[i] * inv_m);
            vz[i] += h * (fz[i] * inv_m - g);
          }
          if constexpr (kTangential) w[i] += h * (tq[i] * inv_i);
          x[i] += dt * vx[i];
          z[i] += dt * vz[i];
          const double ddx = x[i] - x0[i], ddz = z[i] - z0[i];
          max_d2 = std::max(max_d2, ddx * ddx + ddz * ddz);
        }
        *slot = max_d2;
      }
      barrier->arrive_and_wait();
      double max_d2 = 0.0;
      for (int t = 0; t < nth; ++t) {
        max_d2 =
            std::max(max_d2, thread_max_displacement_[static_cast<std::size_t>(t) * kSlotStride]);
      }
      if (max_d2 > rebuild_d2) {  // the same decision on every thread
        if (tid == 0) rebuild_neighbour_list();
        barrier->arrive_and_wait();
      }
      pair_pass<kTangential, kCohesion>(range.begin, range.end);
      barrier->arrive_and_wait();
      const std::int64_t next = step0 + s + 1;
      double zb = 0.0, vb = 0.0;
      if constexpr (kMovingBase) {
        zb = base_position_at(next);
        vb = base_velocity_at(next);
      }
      force_pass<kTangential, kCohesion, kMovingBase, kExternal, true>(range.begin, range.end, zb,
                                                                       vb);
      // No barrier here: force_pass and the next kick-drift touch only this thread's
      // particles, and no thread writes shared data before the barrier that follows the
      // next kick-drift, which every thread reaches only after its force_pass.
    }
  };
  if (threads_ == 1) {
    body();
  } else {
#pragma omp parallel num_threads(threads_)
    body();
  }
  step_ += steps;
}

void DemSystem::run(std::int64_t steps) {
  if (steps < 0) throw ParameterError("run: steps = " + std::to_string(steps) + ": must be >= 0");
  const bool tangential =
      params_.contact.friction_coefficient > 0.0 || params_.contact.cohesion > 0.0;
  const bool cohesion = params_.contact.cohesion > 0.0;
  const bool moving = piston_amplitude_ > 0.0 && piston_angular_frequency_ > 0.0;
  while (steps > 0) {
    const std::int64_t chunk = std::min(steps, health_check_interval_);
    dispatch(tangential, cohesion, moving, has_external_,
             [&]<bool kT, bool kC, bool kM, bool kE>() { run_steps<kT, kC, kM, kE>(chunk); });
    steps -= chunk;
    check_health();
  }
}

// ---------------------------------------------------------------------------------
// Diagnostics

void DemSystem::check_health() const {
  const double r = radius_;
  const double d = params_.particles.diameter;
  const double width = params_.container.width;
  const double zb = base_position_at(step_);
  const double gamma = piston_amplitude_ * piston_angular_frequency_ * piston_angular_frequency_ /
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

Energies DemSystem::energies() const {
  Energies e;
  const double inertia = 1.0 / inv_inertia_;
  const double g = params_.integration.gravity;
  const double kn = constants_.normal_stiffness, kt = constants_.tangential_stiffness;
  const double d = params_.particles.diameter, r = radius_;
  const double zb = base_position_at(step_);
  for (std::size_t i = 0; i < size(); ++i) {
    e.translational += 0.5 * mass_ * (vx_[i] * vx_[i] + vz_[i] * vz_[i]);
    e.rotational += 0.5 * inertia * spin_[i] * spin_[i];
    e.gravitational += mass_ * g * z_[i];
    for (const double overlap : {r - x_[i], x_[i] + r - params_.container.width, zb + r - z_[i]}) {
      if (overlap > 0.0) e.normal_elastic += 0.5 * kn * overlap * overlap;
    }
    e.tangential_elastic +=
        0.5 * kt *
        (xi_left_[i] * xi_left_[i] + xi_right_[i] * xi_right_[i] + xi_base_[i] * xi_base_[i]);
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
  const double zb = base_position_at(step_);
  const double vb = base_velocity_at(step_);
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
    const long hi = std::min(static_cast<long>(slabs) - 1, static_cast<long>(std::floor(z_hi / dz)));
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
  const double zb = base_position_at(step_), vb = base_velocity_at(step_);
  for (std::size_t i = 0; i < size(); ++i) {
    const double ob = zb + radius_ - z_[i];
    if (ob > 0.0) {
      const double f = constants_.normal_stiffness * ob + constants_.normal_damping_wall * (vb - vz_[i]);
      add(zb, z_[i], f * (z_[i] - zb));  // force on the bead from the piston, branch up to it
    }
  }
  const double volume = params_.container.width * depth * dz;
  for (double& v : sum) v = -v / volume;
  return sum;
}

bool DemSystem::bitwise_equal(const DemSystem& o) const {
  return step_ == o.step_ && same_bits(id_, o.id_) && same_bits(x_, o.x_) && same_bits(z_, o.z_) &&
         same_bits(vx_, o.vx_) && same_bits(vz_, o.vz_) && same_bits(spin_, o.spin_) &&
         same_bits(fx_, o.fx_) && same_bits(fz_, o.fz_) && same_bits(torque_, o.torque_) &&
         same_bits(xi_left_, o.xi_left_) && same_bits(xi_right_, o.xi_right_) &&
         same_bits(xi_base_, o.xi_base_) && same_bits(row_begin_, o.row_begin_) &&
         same_bits(partner_, o.partner_) && same_bits(xi_pair_, o.xi_pair_) &&
         same_bits(x_ref_, o.x_ref_) && same_bits(z_ref_, o.z_ref_) &&
         same_bits(ext_fx_, o.ext_fx_) && same_bits(ext_fz_, o.ext_fz_) &&
         same_bits(ext_inv_mass_, o.ext_inv_mass_) &&
         same_bits(ext_gravity_factor_, o.ext_gravity_factor_);
}

}  // namespace voidwave::dem
