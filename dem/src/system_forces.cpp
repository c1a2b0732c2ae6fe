// DemSystem's force passes and time loop (system.hpp; the hot loop): the pair pass, the
// wall, piston and external forces with the kick, velocity Verlet over the threads.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "system_detail.hpp"
#include "voidwave/common/dispatch.hpp"
#include "voidwave/dem/contact_law.hpp"
#include "voidwave/dem/system.hpp"

namespace voidwave::dem {
namespace {

using detail::kSlotStride;

// The force kernels' unaliased views of the arrays they read and write (__restrict: no two
// views overlap, so the compiler may keep values in registers across the stores).
using Read = const double* __restrict;
using Write = double* __restrict;
using Indices = const std::int32_t* __restrict;

struct Range {
  std::size_t begin, end;
};

// Velocity Verlet's half kick of particle i by its total force (fx, fz, tq): v += h a. With
// external forces the per-particle inertia (added mass: 1/m and exactly 1 without) and
// gravity factor; the one expression of the kick, for the kick-drift and the force pass.
struct HalfKick {
  double h, g, inv_m, inv_i;
  const double* inv_mx;  // per particle, kExternal only
  const double* gfx;     // per particle, kExternal only
  template <bool kTangential, bool kExternal>
  void apply(std::size_t i, double fx, double fz, double tq, Write vx, Write vz, Write w) const {
    if constexpr (kExternal) {
      vx[i] += h * (fx * inv_mx[i]);
      vz[i] += h * (fz * inv_mx[i] - g * gfx[i]);
    } else {
      vx[i] += h * (fx * inv_m);
      vz[i] += h * (fz * inv_m - g);
    }
    if constexpr (kTangential) w[i] += h * (tq * inv_i);
  }
};

// The drift x += dt v of particle i; returns its squared displacement since the last rebuild
// (x0, z0). The arrays are the caller's views (arguments, so that they stay its __restrict
// views).
struct Drift {
  double dt;
  const double *x0, *z0;
  double operator()(std::size_t i, Write x, Write z, Read vx, Read vz) const {
    x[i] += dt * vx[i];
    z[i] += dt * vz[i];
    const double ddx = x[i] - x0[i], ddz = z[i] - z0[i];
    return ddx * ddx + ddz * ddz;
  }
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

// Calls f.template operator()<kTangential, kCohesion, kMovingPiston, kExternal>() once
// (common/dispatch.hpp).
template <class F>
void dispatch(bool tangential, bool cohesion, bool moving_piston, bool external, F&& f) {
  // Cohesion only acts through the tangential cap: no tangential law, no cohesion.
  dispatch_flags(std::forward<F>(f), tangential, cohesion && tangential, moving_piston, external);
}

}  // namespace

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
  // By role: the state, the neighbour list (CSR rows), the pairs' tangential springs, each
  // pair's reaction on its partner and each row's sum on i (written).
  Read x = x_.data(), z = z_.data(), vx = vx_.data(), vz = vz_.data(), w = spin_.data();
  Indices row = row_begin_.data(), partner = partner_.data();
  Write xi = xi_pair_.data();
  Write rx = reaction_x_.data(), rz = reaction_z_.data(), rt = reaction_torque_.data();
  Write row_fx = row_fx_.data(), row_fz = row_fz_.data(), row_t = row_torque_.data();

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

template <bool kTangential, bool kCohesion, bool kMovingPiston, bool kExternal, bool kKick,
          bool kDrift>
void DemSystem::force_pass(std::size_t begin, std::size_t end, double piston_z, double piston_vz,
                           double* max_d2) {
  static_assert(kKick || !kDrift, "the drift follows a kick");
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
  if constexpr (!kMovingPiston) {
    piston_z = 0.0;
    piston_vz = 0.0;
  }
  // By role: positions (drifted with kDrift), velocities (kicked), the incoming lists (CSR by
  // partner), the pair pass's output, the forces (written), the walls' and the piston's
  // tangential springs.
  Write x = x_.data(), z = z_.data();
  Write vx = vx_.data(), vz = vz_.data(), w = spin_.data();
  Indices in_begin = in_begin_.data(), in_pair = in_pair_.data();
  Read rx = reaction_x_.data(), rz = reaction_z_.data(), rt = reaction_torque_.data();
  Read row_fx = row_fx_.data(), row_fz = row_fz_.data(), row_t = row_torque_.data();
  Write out_fx = fx_.data(), out_fz = fz_.data(), out_t = torque_.data();
  Write xi_l = xi_left_.data(), xi_r = xi_right_.data(), xi_b = xi_piston_.data();
  const HalfKick kick{h, g, inv_m, inv_i, ext_inv_mass_.data(), ext_gravity_factor_.data()};
  const Drift drift{dt, x_ref_.data(), z_ref_.data()};
  double far = 0.0;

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
    // Piston z = z_b(t), moving at piston_vz: n = (0, −1), t = (1, 0).
    const double overlap_b = piston_z + r - z[i];
    if (overlap_b > 0.0) {
      const double approach = kMovingPiston ? piston_vz - vz[i] : -vz[i];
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
      kick.template apply<kTangential, kExternal>(i, fx, fz, tq, vx, vz, w);
      if constexpr (kDrift) {  // the next step's first half kick and drift
        kick.template apply<kTangential, kExternal>(i, fx, fz, tq, vx, vz, w);
        far = std::max(far, drift(i, x, z, vx, vz));
      }
    }
  }
  if constexpr (kDrift) *max_d2 = far;
}

void DemSystem::compute_initial_forces() {
  const bool tangential =
      params_.contact.friction_coefficient > 0.0 || params_.contact.cohesion > 0.0;
  const bool cohesion = params_.contact.cohesion > 0.0;
  const bool moving = piston_.moving();
  const double zb = piston_position_at(step_), vb = piston_velocity_at(step_);
  dispatch(tangential, cohesion, moving, has_external_, [&]<bool kT, bool kC, bool kM, bool kE>() {
    pair_pass<kT, kC>(0, size());
    force_pass<kT, kC, kM, kE, false>(0, size(), zb, vb);
  });
}

template <bool kTangential, bool kCohesion, bool kMovingPiston, bool kExternal>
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
      if (s == 0) {  // First half kick and drift (the later steps' end their force pass).
        const HalfKick kick{h, g, inv_m, inv_i, ext_inv_mass_.data(), ext_gravity_factor_.data()};
        const Drift drift{dt, x_ref_.data(), z_ref_.data()};
        Read fx = fx_.data(), fz = fz_.data(), tq = torque_.data();
        Write x = x_.data(), z = z_.data();
        Write vx = vx_.data(), vz = vz_.data(), w = spin_.data();
        double max_d2 = 0.0;
        for (std::size_t i = range.begin; i < range.end; ++i) {
          kick.template apply<kTangential, kExternal>(i, fx[i], fz[i], tq[i], vx, vz, w);
          max_d2 = std::max(max_d2, drift(i, x, z, vx, vz));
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
      if constexpr (kMovingPiston) {
        zb = piston_position_at(next);
        vb = piston_velocity_at(next);
      }
      // Every step but the last ends with the next one's kick-drift, fused into the force
      // pass (one pass over the particles a step, not two; bitwise the same operations). No
      // barrier here: force_pass and the kick-drift touch only this thread's particles, and
      // no thread writes shared data before the barrier that follows the kick-drift, which
      // every thread reaches only after its force_pass.
      if (s + 1 < steps) {
        force_pass<kTangential, kCohesion, kMovingPiston, kExternal, true, true>(
            range.begin, range.end, zb, vb, slot);
      } else {
        force_pass<kTangential, kCohesion, kMovingPiston, kExternal, true>(range.begin, range.end,
                                                                           zb, vb);
      }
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
  const bool moving = piston_.moving();
  while (steps > 0) {
    const std::int64_t chunk = std::min(steps, health_check_interval_);
    dispatch(tangential, cohesion, moving, has_external_,
             [&]<bool kT, bool kC, bool kM, bool kE>() { run_steps<kT, kC, kM, kE>(chunk); });
    steps -= chunk;
    check_health();
  }
}

}  // namespace voidwave::dem
