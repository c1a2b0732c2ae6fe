// The CFD-DEM exchange (coupling.hpp "Time stepping"): the sub-cycled DEM steps, then per
// fluid step the voidage, the particles' drag coefficients and optional forces, their
// reaction on the fluid, the fluid step and the forces given back to the particles.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "coupling_detail.hpp"
#include "voidwave/common/dispatch.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/fluid_forces.hpp"
#include "voidwave/common/voidage_map.hpp"
#include "voidwave/dem/coupling.hpp"

namespace voidwave::dem {
namespace {

using detail::drag_coefficient;
using detail::format;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Σ_b wz_b Σ_a wx_a field[(wz.first + b) stride + wx.first + a]: a field on cells, faces or
// nodes at one particle, with its 1D weights along x and z.
template <class W>
double interpolate(const double* field, int stride, const W& wx, const W& wz) {
  double v = 0.0;
  for (int b = 0; b < wz.count; ++b) {
    const double* row = field + Eigen::Index(wz.first + b) * stride + wx.first;
    double acc = 0.0;
    for (int a = 0; a < wx.count; ++a) acc += wx.w[a] * row[a];
    v += wz.w[b] * acc;
  }
  return v;
}

// Adds a particle's per-volume quantity to the face fields with its face weights:
// value_x w_z w_x on the x-faces (cz ⊗ fx), value_z w_z w_x on the z-faces (fz ⊗ cx).
template <class P>
void deposit_on_faces(const P& pw, int nx, double value_x, double value_z, Eigen::VectorXd& out_x,
                      Eigen::VectorXd& out_z) {
  for (int b = 0; b < pw.cz.count; ++b) {
    const Eigen::Index base = Eigen::Index(pw.cz.first + b) * (nx + 1) + pw.fx.first;
    const double wb = value_x * pw.cz.w[b];
    for (int a = 0; a < pw.fx.count; ++a) out_x[base + a] += wb * pw.fx.w[a];
  }
  for (int b = 0; b < pw.fz.count; ++b) {
    const Eigen::Index base = Eigen::Index(pw.fz.first + b) * nx + pw.cx.first;
    const double wb = value_z * pw.fz.w[b];
    for (int a = 0; a < pw.cx.count; ++a) out_z[base + a] += wb * pw.cx.w[a];
  }
}

}  // namespace

// The fields of one exchange, passed from step to step.
struct CfdDemCoupling::Exchange {
  ParticleSet p;  // the bed's particles after the N DEM steps
  std::size_t n = 0;
  bool mapped = false;   // fluid.voidage = mapped
  bool extras = false;   // extras_on()
  Eigen::VectorXd slab;  // 1 − φ_slab per cell
  Eigen::VectorXd bulk;  // the fluid's voidage (mapped; else empty)
  const Eigen::VectorXd& eps() const { return mapped ? bulk : slab; }  // the fluid's voidage
  std::vector<double> eps_at, ux_at, uz_at;        // ε_p, u_p at the particles (extras)
  std::vector<double> source_x, source_z;          // the optional forces' source on the fluid [N]
  FluidSolver::FaceDrag drag;                      // the particles' reaction on the faces
  Eigen::VectorXd source_faces_x, source_faces_z;  // the source on the faces (extras)
};

void CfdDemCoupling::extra_forces(const ParticleSet& p, const std::vector<double>& ux_at,
                                  const std::vector<double>& uz_at,
                                  const std::vector<double>& eps_at, std::vector<double>& source_x,
                                  std::vector<double>& source_z) {
  const FluidParameters& f = params_.fluid;
  const int nx = f.cells_x, nz = f.cells_z;
  const double dx = f.cell_width, dz = f.cell_height, dt = f.time_step;
  const Eigen::VectorXd& u = fluid_.x_velocity();
  const Eigen::VectorXd& w = fluid_.z_velocity();
  const std::size_t n = p.size();
  if (previous_vx_.size() != n) {  // the first exchange: no history yet
    previous_vx_ = p.velocity_x;
    previous_vz_ = p.velocity_z;
    added_mass_.assign(n, 0.0);
  }
  // The velocity gradients of u^n: ∂u_x/∂x, ∂u_z/∂z on the cells; ∂u_x/∂z, ∂u_z/∂x on the
  // interior nodes (i, j), 1 ≤ i < nx, 1 ≤ j < nz, laid out with stride nx + 1.
  Eigen::VectorXd dxux(Eigen::Index(nx) * nz), dzuz(Eigen::Index(nx) * nz);
  Eigen::VectorXd dzux = Eigen::VectorXd::Zero(Eigen::Index(nx + 1) * (nz + 1));
  Eigen::VectorXd dxuz = Eigen::VectorXd::Zero(Eigen::Index(nx + 1) * (nz + 1));
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Index c = Eigen::Index(j) * nx + i, xf = Eigen::Index(j) * (nx + 1) + i;
      dxux[c] = (u[xf + 1] - u[xf]) / dx;
      dzuz[c] = (w[c + nx] - w[c]) / dz;
    }
  for (int j = 1; j < nz; ++j)
    for (int i = 1; i < nx; ++i) {
      const Eigen::Index node = Eigen::Index(j) * (nx + 1) + i, zf = Eigen::Index(j) * nx + i;
      dzux[node] = (u[node] - u[node - (nx + 1)]) / dz;
      dxuz[node] = (w[zf] - w[zf - 1]) / dx;
    }
  const double c_am = params_.added_mass;
  for (auto* zeroed :
       {&am_x_, &am_z_, &lift_x_, &lift_z_, &implicit_x_, &implicit_z_, &source_x, &source_z})
    zeroed->assign(n, 0.0);
  std::vector<double> mass(n, 0.0);
  const auto count = static_cast<std::int64_t>(n);
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::int64_t kk = 0; kk < count; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const ParticleWeights& pw = weights_[k];
    const double ux = ux_at[k], uz = uz_at[k];
    const double dux_dz = interpolate(dzux.data(), nx + 1, pw.fx, pw.fz);
    const double duz_dx = interpolate(dxuz.data(), nx + 1, pw.fx, pw.fz);
    if (c_am > 0.0) {
      const double dux_dx = interpolate(dxux.data(), nx, pw.cx, pw.cz);
      const double duz_dz = interpolate(dzuz.data(), nx, pw.cx, pw.cz);
      // The convective part (u·∇)u of D_f u/Dt; the ∂u/∂t part is implicit in the fluid's
      // step (its inertia A) and added after it (exchange()).
      mass[k] = particle_volume_ * added_mass_density(c_am, suspension_.fluid_density, eps_at[k]);
      am_x_[k] = mass[k] * (ux * dux_dx + uz * dux_dz);
      am_z_[k] = mass[k] * (ux * duz_dx + uz * duz_dz);
      // The impulse the implicit part took from the bead over the last fluid step.
      implicit_x_[k] = added_mass_[k] * (p.velocity_x[k] - previous_vx_[k]) / dt;
      implicit_z_[k] = added_mass_[k] * (p.velocity_z[k] - previous_vz_[k]) / dt;
    }
    if (params_.saffman_lift) {
      const PlaneForce l = saffman_mei_lift(suspension_, ux - p.velocity_x[k], uz - p.velocity_z[k],
                                            dux_dz - duz_dx);
      lift_x_[k] = l.x;
      lift_z_[k] = l.z;
    }
    source_x[k] = implicit_x_[k] - am_x_[k] - lift_x_[k];
    source_z[k] = implicit_z_[k] - am_z_[k] - lift_z_[k];
  }
  added_mass_ = std::move(mass);
  previous_vx_ = p.velocity_x;
  previous_vz_ = p.velocity_z;
}

void CfdDemCoupling::exchange(DemSystem& bed) {
  const auto t0 = Clock::now();
  Exchange x;
  x.p = bed.particles();
  x.n = x.p.size();
  compute_weights(x.p, bed.piston_position());
  x.slab = deposit_voidage(x.p);
  check_solid_fraction(bed, x.slab);
  x.mapped = params_.mapped_voidage;
  if (x.mapped) x.bulk = x.slab.unaryExpr([this](double e) { return fluid_voidage(e); });
  x.extras = extras_on();
  const bool added_mass = params_.added_mass > 0.0;  // implies extras
  dispatch_flags(
      [&]<bool kMapped, bool kExtras, bool kAddedMass>() {
        particle_drag_coefficients<kMapped, kExtras>(x);
        if constexpr (kExtras)
          extra_forces(x.p, x.ux_at, x.uz_at, x.eps_at, x.source_x, x.source_z);
        deposit_reaction<kMapped, kExtras, kAddedMass>(bed, x);
      },
      x.mapped, x.extras, added_mass);
  timers_.coupling += seconds_since(t0);

  step_fluid(x);

  const auto t2 = Clock::now();
  fluid_momentum_balance(x);
  dispatch_flags(
      [&]<bool kMapped, bool kExtras, bool kAddedMass, bool kPressureGradient>() {
        particle_forces<kMapped, kExtras, kAddedMass, kPressureGradient>(x);
      },
      x.mapped, x.extras, added_mass, params_.pressure_gradient_force);
  bed.set_external_forces(force_x_, force_z_, params_.added_mass > 0.0 ? &added_mass_ : nullptr);
  timers_.coupling += seconds_since(t2);
}

// A cell more than 3/4 solid: the beads overlap far beyond packing (NumericalError).
void CfdDemCoupling::check_solid_fraction(const DemSystem& bed, const Eigen::VectorXd& slab) const {
  const FluidParameters& f = params_.fluid;
  const int nx = f.cells_x;
  Eigen::Index worst = 0;
  const Eigen::VectorXd& eps = slab;
  if (eps.minCoeff(&worst) < 0.25)
    throw NumericalError(
        "CFD-DEM coupling at t = " + format(bed.time()) + " s (DEM step " +
        std::to_string(bed.step()) + "): the solid fraction " + format(1.0 - eps[worst]) +
        " in fluid cell (i = " + std::to_string(worst % nx) +
        ", j = " + std::to_string(worst / nx) +
        ", z = " + format(params_.grid_bottom + (worst / nx + 0.5) * f.cell_height) +
        " m) exceeds 0.75: beads overlap far beyond packing (dem.normal_stiffness too soft or "
        "the DEM step too large) or channel.depth is thinner than the beads");
}

// Interpolation and drag coefficients: independent per particle (β_p, the reaction
// weights; ε_p, u_p for the optional forces).
template <bool kMapped, bool kExtras>
void CfdDemCoupling::particle_drag_coefficients(Exchange& x) {
  const ParticleSet& p = x.p;
  const std::size_t n = x.n;
  const int nx = params_.fluid.cells_x;
  const Eigen::VectorXd& slab = x.slab;
  const Eigen::VectorXd& eps = x.eps();
  const double w_over_d = params_.slab_depth / suspension_.particle_diameter;
  reaction_weight_.assign(kMapped ? n : 0, 1.0);
  const Eigen::VectorXd& u = fluid_.x_velocity();
  const Eigen::VectorXd& w = fluid_.z_velocity();
  beta_.assign(n, 0.0);
  x.eps_at.assign(kExtras ? n : 0, 0.0);
  x.ux_at.assign(kExtras ? n : 0, 0.0);
  x.uz_at.assign(kExtras ? n : 0, 0.0);
  std::vector<double>& eps_at = x.eps_at;
  std::vector<double>& ux_at = x.ux_at;
  std::vector<double>& uz_at = x.uz_at;
  const auto count = static_cast<std::int64_t>(n);
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::int64_t kk = 0; kk < count; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const ParticleWeights& pw = weights_[k];
    const double eps_p = interpolate(eps.data(), nx, pw.cx, pw.cz);
    if constexpr (kMapped)  // the 3D number density this bead stands for (voidage_map.hpp)
      reaction_weight_[k] =
          bulk_number_weight(1.0 - interpolate(slab.data(), nx, pw.cx, pw.cz), w_over_d);
    const double ux = interpolate(u.data(), nx + 1, pw.fx, pw.cz);
    const double uz = interpolate(w.data(), nx, pw.cx, pw.fz);
    const double slip = std::hypot(ux - p.velocity_x[k], uz - p.velocity_z[k]);
    beta_[k] = drag_coefficient(suspension_, eps_p, slip);
    if constexpr (kExtras) {
      eps_at[k] = eps_p;
      ux_at[k] = ux;
      uz_at[k] = uz;
    }
  }
}

// The particles' reaction on the faces (coefficient B and momentum M, the added mass's
// inertia A, the optional forces' source), in particle order, and the explicit drag's
// stability number (NumericalError above 1).
template <bool kMapped, bool kExtras, bool kAddedMass>
void CfdDemCoupling::deposit_reaction(const DemSystem& bed, Exchange& x) {
  const ParticleSet& p = x.p;
  const std::size_t n = x.n;
  const FluidParameters& f = params_.fluid;
  const int nx = f.cells_x;
  const Eigen::Index nxf = fluid_.x_velocity().size(), nzf = fluid_.z_velocity().size();
  x.drag = {Eigen::VectorXd::Zero(nxf),
            Eigen::VectorXd::Zero(nzf),
            Eigen::VectorXd::Zero(nxf),
            Eigen::VectorXd::Zero(nzf),
            {},
            {}};
  FluidSolver::FaceDrag& drag = x.drag;
  const std::vector<double>& source_x = x.source_x;
  const std::vector<double>& source_z = x.source_z;
  Eigen::VectorXd& source_faces_x = x.source_faces_x;
  Eigen::VectorXd& source_faces_z = x.source_faces_z;
  const double inv_cell = 1.0 / cell_volume_;
  // Deposition onto the faces, in particle order (a fixed order: bitwise reproducible).
  if constexpr (kExtras) {
    source_faces_x = Eigen::VectorXd::Zero(nxf);
    source_faces_z = Eigen::VectorXd::Zero(nzf);
  }
  if constexpr (kAddedMass) {
    drag.inertia_x = Eigen::VectorXd::Zero(nxf);
    drag.inertia_z = Eigen::VectorXd::Zero(nzf);
  }
  double worst_stability = 0.0;
  std::size_t worst_particle = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const ParticleWeights& pw = weights_[k];
    const double beta = beta_[k];
    const double stability = f.time_step * beta / particle_mass_;
    if (stability > worst_stability) {
      worst_stability = stability;
      worst_particle = k;
    }
    const double bv = (kMapped ? beta * reaction_weight_[k] : beta) * inv_cell;
    for (int b = 0; b < pw.cz.count; ++b) {
      const Eigen::Index base = Eigen::Index(pw.cz.first + b) * (nx + 1) + pw.fx.first;
      const double wb = bv * pw.cz.w[b];
      for (int a = 0; a < pw.fx.count; ++a) {
        const double c = wb * pw.fx.w[a];
        drag.coefficient_x[base + a] += c;
        drag.momentum_x[base + a] += c * p.velocity_x[k];
      }
    }
    for (int b = 0; b < pw.fz.count; ++b) {
      const Eigen::Index base = Eigen::Index(pw.fz.first + b) * nx + pw.cx.first;
      const double wb = bv * pw.fz.w[b];
      for (int a = 0; a < pw.cx.count; ++a) {
        const double c = wb * pw.cx.w[a];
        drag.coefficient_z[base + a] += c;
        drag.momentum_z[base + a] += c * p.velocity_z[k];
      }
    }
    if constexpr (kAddedMass) {  // the fluid's implicit added-mass inertia A (fluid.hpp)
      const double av = added_mass_[k] * inv_cell;
      deposit_on_faces(pw, nx, av, av, drag.inertia_x, drag.inertia_z);
    }
    if constexpr (kExtras)  // −(B u* − M) takes the source as part of M
      deposit_on_faces(pw, nx, source_x[k] * inv_cell, source_z[k] * inv_cell, source_faces_x,
                       source_faces_z);
  }
  if constexpr (kExtras) {
    drag.momentum_x += source_faces_x;
    drag.momentum_z += source_faces_z;
  }
  max_stability_ = std::max(max_stability_, worst_stability);
  if (worst_stability > 1.0)
    throw NumericalError(
        "CFD-DEM coupling at t = " + format(bed.time()) + " s: particle " +
        std::to_string(worst_particle) + " at (x, z) = (" + format(p.x[worst_particle]) + ", " +
        format(p.z[worst_particle]) + ") m has dt_f beta_p / m_p = " + format(worst_stability) +
        " > 1: the explicit particle drag is unstable at fluid.time_step = " + format(f.time_step) +
        " s; lower fluid.time_step below " + format(f.time_step / worst_stability) + " s");
}

// The fluid step with the particles' reaction; the face voidages are timed with it
// (results/cfd-dem-speed/).
void CfdDemCoupling::step_fluid(const Exchange& x) {
  const ParticleSet& p = x.p;
  const Eigen::VectorXd& u = fluid_.x_velocity();
  const Eigen::VectorXd& w = fluid_.z_velocity();
  const auto t1 = Clock::now();
  const FluidSolver::FaceVoidage faces = deposit_face_voidage(p);
  if (params_.added_mass > 0.0) {  // u^n, for the fluid's share −A (u^{n+1} − u^n)/dt
    before_x_ = u;
    before_z_ = w;
  }
  fluid_.step(x.eps(), x.drag, &faces);
  timers_.fluid += seconds_since(t1);
}

// The exchange as the fluid took it: Σ_f V_c (B u* − M).
void CfdDemCoupling::fluid_momentum_balance(const Exchange& x) {
  const FluidParameters& f = params_.fluid;
  const bool extras = x.extras;
  const FluidSolver::FaceDrag& drag = x.drag;
  const Eigen::VectorXd& source_faces_x = x.source_faces_x;
  const Eigen::VectorXd& source_faces_z = x.source_faces_z;
  const Eigen::Index nxf = drag.coefficient_x.size(), nzf = drag.coefficient_z.size();
  const Eigen::VectorXd& us = fluid_.drag_velocity_x();
  const Eigen::VectorXd& ws = fluid_.drag_velocity_z();
  balance_ = {};
  for (Eigen::Index k = 0; k < nxf; ++k)
    balance_.fluid_x += cell_volume_ * (drag.coefficient_x[k] * us[k] - drag.momentum_x[k]);
  for (Eigen::Index k = 0; k < nzf; ++k)
    balance_.fluid_z += cell_volume_ * (drag.coefficient_z[k] * ws[k] - drag.momentum_z[k]);
  if (extras) {  // the drag part alone, and the source the fluid took (with its sign)
    balance_.extra_fluid_x = cell_volume_ * source_faces_x.sum();  // the explicit part, in M
    balance_.extra_fluid_z = cell_volume_ * source_faces_z.sum();
    balance_.fluid_x += balance_.extra_fluid_x;
    balance_.fluid_z += balance_.extra_fluid_z;
    if (params_.added_mass > 0.0) {  // the implicit −A (u^{n+1} − u^n)/dt
      const Eigen::VectorXd& un = fluid_.x_velocity();
      const Eigen::VectorXd& wn = fluid_.z_velocity();
      balance_.extra_fluid_x -=
          cell_volume_ * (drag.inertia_x.array() * (un - before_x_).array()).sum() / f.time_step;
      balance_.extra_fluid_z -=
          cell_volume_ * (drag.inertia_z.array() * (wn - before_z_).array()).sum() / f.time_step;
    }
  }
}

// The forces on the particles from u*, p^{n+1} (and the optional forces), and their sums
// in particle order for the momentum balance.
template <bool kMapped, bool kExtras, bool kAddedMass, bool kPressureGradient>
void CfdDemCoupling::particle_forces(const Exchange& x) {
  const ParticleSet& p = x.p;
  const std::size_t n = x.n;
  const FluidParameters& f = params_.fluid;
  const int nx = f.cells_x;
  const auto count = static_cast<std::int64_t>(n);
  const Eigen::VectorXd& us = fluid_.drag_velocity_x();
  const Eigen::VectorXd& ws = fluid_.drag_velocity_z();
  const Eigen::VectorXd& pr = fluid_.pressure();
  for (auto* zeroed : {&force_x_, &force_z_, &drag_x_, &drag_z_}) zeroed->assign(n, 0.0);
  const double dx = f.cell_width, dz = f.cell_height;
  std::vector<double> pressure_z(n, 0.0);
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::int64_t kk = 0; kk < count; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const ParticleWeights& pw = weights_[k];
    double ux = 0.0, uz = 0.0, gx = 0.0, gz = 0.0;
    for (int b = 0; b < pw.cz.count; ++b) {
      const int j = pw.cz.first + b;
      double acc = 0.0, gacc = 0.0;
      for (int a = 0; a < pw.fx.count; ++a) {
        const int i = pw.fx.first + a;
        acc += pw.fx.w[a] * us[Eigen::Index(j) * (nx + 1) + i];
        gacc += pw.fx.w[a] * (pr[Eigen::Index(j) * nx + i] - pr[Eigen::Index(j) * nx + i - 1]);
      }
      ux += pw.cz.w[b] * acc;
      gx += pw.cz.w[b] * gacc / dx;
    }
    for (int b = 0; b < pw.fz.count; ++b) {
      const int j = pw.fz.first + b;
      double acc = 0.0, gacc = 0.0;
      for (int a = 0; a < pw.cx.count; ++a) {
        const int i = pw.cx.first + a;
        acc += pw.cx.w[a] * ws[Eigen::Index(j) * nx + i];
        gacc += pw.cx.w[a] * (pr[Eigen::Index(j) * nx + i] - pr[Eigen::Index(j - 1) * nx + i]);
      }
      uz += pw.fz.w[b] * acc;
      gz += pw.fz.w[b] * gacc / dz;
    }
    drag_x_[k] = beta_[k] * (ux - p.velocity_x[k]);
    drag_z_[k] = beta_[k] * (uz - p.velocity_z[k]);
    const double px = kPressureGradient ? -particle_volume_ * gx : 0.0;
    const double pz = kPressureGradient ? -particle_volume_ * gz : 0.0;
    pressure_z[k] = pz;
    force_x_[k] = drag_x_[k] + px;
    force_z_[k] = drag_z_[k] + pz;
    if constexpr (kAddedMass) {  // + m_a ∂u/∂t, with the step the fluid took
      const Eigen::VectorXd& un = fluid_.x_velocity();
      const Eigen::VectorXd& wn = fluid_.z_velocity();
      const double inv_dt = 1.0 / f.time_step;
      am_x_[k] += added_mass_[k] *
                  (interpolate(un.data(), nx + 1, pw.fx, pw.cz) -
                   interpolate(before_x_.data(), nx + 1, pw.fx, pw.cz)) *
                  inv_dt;
      am_z_[k] += added_mass_[k] *
                  (interpolate(wn.data(), nx, pw.cx, pw.fz) -
                   interpolate(before_z_.data(), nx, pw.cx, pw.fz)) *
                  inv_dt;
    }
    if constexpr (kExtras) {
      force_x_[k] += am_x_[k] + lift_x_[k];
      force_z_[k] += am_z_[k] + lift_z_[k];
    }
  }
  if constexpr (kExtras) {
    balance_.extra_particles_x = balance_.extra_particles_z = 0.0;
    balance_.implicit_added_mass_x = balance_.implicit_added_mass_z = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      balance_.extra_particles_x += am_x_[k] + lift_x_[k];
      balance_.extra_particles_z += am_z_[k] + lift_z_[k];
      balance_.implicit_added_mass_x += implicit_x_[k];
      balance_.implicit_added_mass_z += implicit_z_[k];
    }
  }
  for (std::size_t k = 0; k < n; ++k) {  // sums in particle order
    const double wk = kMapped ? reaction_weight_[k] : 1.0;
    balance_.particles_x += wk * drag_x_[k];
    balance_.particles_z += wk * drag_z_[k];
    balance_.pressure_z += pressure_z[k];
  }
}

void CfdDemCoupling::advance(DemSystem& bed, std::int64_t steps) {
  const std::int64_t n = params_.substeps;
  while (steps > 0) {
    const std::int64_t since = (bed.step() - start_step_) % n;
    const std::int64_t chunk = std::min(steps, n - since);
    const auto t0 = Clock::now();
    bed.run(chunk);
    timers_.dem += seconds_since(t0);
    steps -= chunk;
    if ((bed.step() - start_step_) % n == 0) exchange(bed);
  }
}

}  // namespace voidwave::dem
