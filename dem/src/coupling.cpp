// CFD-DEM coupling (coupling.hpp states the scheme; PHYSICS.md §3–§4).
#include "voidwave/dem/coupling.hpp"

#include "voidwave/common/voidage_map.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/fluid_forces.hpp"

namespace voidwave::dem {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string format(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// Primitive of the triweight kernel 35/32 (1 − t²)³ on [−1, 1], P(−1) = 0, P(1) = 1.
double triweight_primitive(double t) {
  if (t <= -1.0) return 0.0;
  if (t >= 1.0) return 1.0;
  const double t2 = t * t;
  return 0.5 + (35.0 / 32.0) * t * (1.0 - t2 + t2 * t2 * (3.0 / 5.0) - t2 * t2 * t2 / 7.0);
}

// Di Felice drag coefficient β = |F_d| / |u_r| [kg/s] (PHYSICS.md §3); the law is finite
// (Stokes-like) as u_r → 0, where β takes its limit.
double drag_coefficient(const Suspension& s, double voidage, double slip_speed) {
  const double speed = std::max(slip_speed, 1e-12);
  return DiFeliceDrag::particle_force(s, voidage, speed) / speed;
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

// Byte stream helpers for serialize().
struct Out {
  std::string bytes;
  template <class T>
  void value(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class V>  // Eigen::VectorXd or std::vector<double>
  void vector(const V& v) {
    value(static_cast<std::int64_t>(v.size()));
    bytes.append(reinterpret_cast<const char*>(v.data()), sizeof(double) * v.size());
  }
};
struct In {
  const std::string& bytes;
  std::size_t at = 0;
  template <class T>
  T value() {
    if (at + sizeof(T) > bytes.size())
      throw InputError("CFD-DEM checkpoint: the fluid state is truncated");
    T v;
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  template <class V>
  V vector(std::int64_t expected) {
    const auto n = value<std::int64_t>();
    if (n != expected || at + sizeof(double) * static_cast<std::size_t>(n) > bytes.size())
      throw InputError("CFD-DEM checkpoint: a fluid field has " + std::to_string(n) +
                       " values where the scene's grid needs " + std::to_string(expected));
    V v(n);
    if (n > 0) std::memcpy(v.data(), bytes.data() + at, sizeof(double) * n);
    at += sizeof(double) * n;
    return v;
  }
};
constexpr std::uint64_t kStateMagic = 0x564443464c554944ull;  // "VDCFLUID"

}  // namespace

Suspension bead_suspension(const Suspension& fluid, const ParticleProperties& beads) {
  Suspension s = fluid;
  s.particle_diameter = beads.diameter;
  s.particle_density = beads.density;
  return s;
}

double coupling_time_step_bound(const Suspension& s, double superficial_velocity) {
  const double mass = s.particle_mass();
  const double packed_voidage = 0.4;
  const double slip = std::max(superficial_velocity, 1e-6) / packed_voidage;
  const double packed = drag_coefficient(s, packed_voidage, slip) / mass;
  const double terminal = difelice_terminal_velocity(s);
  const double isolated = drag_coefficient(s, 1.0, terminal) / mass;
  return 1.0 / std::max(packed, isolated);
}

std::string wash_out_warning(const Suspension& s, double superficial_velocity, double container_height) {
  const double vt = difelice_terminal_velocity(s);
  if (superficial_velocity < vt) return "";
  const double rise = std::max(superficial_velocity - vt, 1e-6);
  std::ostringstream m;
  m << "fluid.superficial_velocity = " << superficial_velocity << " m/s is not below the terminal velocity V_t = "
    << std::setprecision(4) << vt
    << " m/s: the bed cannot stay fluidized and washes out; the beads reach the top of the container "
       "(dem.container_height = "
    << container_height << " m) after about " << std::setprecision(3) << container_height / rise
    << " s, and the run stops there with an error";
  return m.str();
}

CouplingParameters coupling_parameters(const DemParameters& bed, double dem_time_step,
                                       const CouplingRequest& r) {
  CouplingParameters c;
  c.fluid.suspension = bead_suspension(r.fluid, bed.particles);
  c.fluid.superficial_velocity = r.superficial_velocity;
  c.fluid.side_walls = r.side_walls;
  c.fluid.incremental_projection = r.incremental_projection;
  c.fluid.gravity = bed.integration.gravity;
  const double width = bed.container.width;
  c.fluid.cells_x = std::max(1, static_cast<int>(std::lround(width / r.cell_size)));
  c.fluid.cell_width = width / c.fluid.cells_x;
  c.fluid.cell_height = r.cell_height > 0.0 ? r.cell_height : c.fluid.cell_width;
  const double h = c.fluid.cell_height;
  // At least one cell of liquid below the piston's lowest position: the lowest face the
  // kernel reaches is then an interior face (face weights never need renormalising).
  c.grid_bottom = -h * (std::ceil(bed.piston.amplitude / h - 1e-12) + 1.0);
  c.fluid.cells_z = static_cast<int>(std::ceil((bed.container.height - c.grid_bottom) / h - 1e-9));
  c.slab_depth = r.slab_depth;
  c.smoothing_width = r.smoothing_width;
  c.substeps = std::max(1, static_cast<int>(std::lround(r.fluid_time_step / dem_time_step)));
  c.fluid.time_step = c.substeps * dem_time_step;
  c.added_mass = r.added_mass;
  c.saffman_lift = r.saffman_lift;
  c.accessible_wall_kernel = r.accessible_wall_kernel;
  c.exact_face_voidage = r.exact_face_voidage;
  c.mapped_voidage = r.mapped_voidage;
  return c;
}

void CfdDemCoupling::set_constants(const DemSystem& bed) {
  suspension_ = bead_suspension(params_.fluid.suspension, bed.parameters().particles);
  particle_volume_ = suspension_.particle_volume();
  particle_mass_ = suspension_.particle_mass();
  cell_volume_ = params_.fluid.cell_width * params_.fluid.cell_height * params_.slab_depth;
  half_width_ = 3.0 * params_.smoothing_width;
}

CfdDemCoupling::CfdDemCoupling(DemSystem& bed, const CouplingParameters& params)
    : params_(params),
      fluid_([&] {
        validate(bed);
        return params.fluid;
      }(),
             Eigen::VectorXd::Ones(Eigen::Index(params.fluid.cells_x) * params.fluid.cells_z)) {
  start_step_ = bed.step();
  threads_ = bed.threads();
  set_constants(bed);
  const ParticleSet p = bed.particles();
  compute_weights(p, bed.piston_position());
  // Start from the bed's voidage: restore a plug-flow state on it.
  const Eigen::VectorXd eps = deposit_voidage(p).unaryExpr([this](double e) { return fluid_voidage(e); });
  FluidSolver::State st = fluid_.state();
  st.voidage = eps;
  const FluidSolver::FaceVoidage faces = deposit_face_voidage(p);
  st.face_x = faces.x;
  st.face_z = faces.z;
  fluid_.restore(st);  // completes the boundary faces from the cells
  st = fluid_.state();
  for (int j = 0; j <= params_.fluid.cells_z; ++j)
    for (int i = 0; i < params_.fluid.cells_x; ++i)
      st.z_velocity[fluid_.z_face_index(i, j)] =
          params_.fluid.superficial_velocity / st.face_z[fluid_.z_face_index(i, j)];
  fluid_.restore(st);
  exchange(bed);
}

CfdDemCoupling::CfdDemCoupling(DemSystem& bed, const CouplingParameters& params,
                               const std::string& bytes)
    : params_(params),
      threads_(bed.threads()),
      fluid_([&] {
        validate(bed);
        return params.fluid;
      }(),
             Eigen::VectorXd::Ones(Eigen::Index(params.fluid.cells_x) * params.fluid.cells_z)) {
  set_constants(bed);
  In in{bytes};
  if (in.value<std::uint64_t>() != kStateMagic)
    throw InputError("CFD-DEM checkpoint: no fluid state in it (a dry DEM checkpoint?)");
  const Eigen::Index cells = Eigen::Index(params_.fluid.cells_x) * params_.fluid.cells_z;
  const Eigen::Index xf = Eigen::Index(params_.fluid.cells_x + 1) * params_.fluid.cells_z;
  const Eigen::Index zf = Eigen::Index(params_.fluid.cells_x) * (params_.fluid.cells_z + 1);
  const auto nx = in.value<std::int32_t>(), nz = in.value<std::int32_t>();
  const auto substeps = in.value<std::int32_t>();
  if (nx != params_.fluid.cells_x || nz != params_.fluid.cells_z || substeps != params_.substeps)
    throw InputError("CFD-DEM checkpoint: its fluid grid is " + std::to_string(nx) + " x " +
                     std::to_string(nz) + " cells with " + std::to_string(substeps) +
                     " DEM steps per fluid step, the scene's " +
                     std::to_string(params_.fluid.cells_x) + " x " +
                     std::to_string(params_.fluid.cells_z) + " with " +
                     std::to_string(params_.substeps) + "; a restart continues the same physics");
  start_step_ = in.value<std::int64_t>();
  FluidSolver::State st;
  st.voidage = in.vector<Eigen::VectorXd>(cells);
  st.x_velocity = in.vector<Eigen::VectorXd>(xf);
  st.z_velocity = in.vector<Eigen::VectorXd>(zf);
  st.pressure = in.vector<Eigen::VectorXd>(cells);
  st.time = in.value<double>();
  st.steps = in.value<std::int64_t>();
  st.face_x = in.vector<Eigen::VectorXd>(xf);
  st.face_z = in.vector<Eigen::VectorXd>(zf);
  const auto n = static_cast<std::int64_t>(bed.size());
  force_x_ = in.vector<std::vector<double>>(n);
  force_z_ = in.vector<std::vector<double>>(n);
  drag_x_ = in.vector<std::vector<double>>(n);
  drag_z_ = in.vector<std::vector<double>>(n);
  beta_ = in.vector<std::vector<double>>(n);
  balance_.particles_x = in.value<double>();
  balance_.particles_z = in.value<double>();
  balance_.fluid_x = in.value<double>();
  balance_.fluid_z = in.value<double>();
  balance_.pressure_z = in.value<double>();
  max_stability_ = in.value<double>();
  if (extras_on()) {
    const auto np = static_cast<std::int64_t>(bed.size());
    for (auto* v : {&previous_vx_, &previous_vz_, &added_mass_, &am_x_, &am_z_, &lift_x_, &lift_z_})
      *v = in.vector<std::vector<double>>(np);
    for (double* b : {&balance_.extra_particles_x, &balance_.extra_particles_z,
                      &balance_.implicit_added_mass_x, &balance_.implicit_added_mass_z,
                      &balance_.extra_fluid_x, &balance_.extra_fluid_z})
      *b = in.value<double>();
  }
  if (in.at != bytes.size()) throw InputError("CFD-DEM checkpoint: trailing data after the fluid state");
  fluid_.restore(st);
}

std::string CfdDemCoupling::serialize() const {
  Out out;
  out.value(kStateMagic);
  out.value(static_cast<std::int32_t>(params_.fluid.cells_x));
  out.value(static_cast<std::int32_t>(params_.fluid.cells_z));
  out.value(static_cast<std::int32_t>(params_.substeps));
  out.value(start_step_);
  const FluidSolver::State st = fluid_.state();
  out.vector(st.voidage);
  out.vector(st.x_velocity);
  out.vector(st.z_velocity);
  out.vector(st.pressure);
  out.value(st.time);
  out.value(st.steps);
  out.vector(st.face_x);
  out.vector(st.face_z);
  out.vector(force_x_);
  out.vector(force_z_);
  out.vector(drag_x_);
  out.vector(drag_z_);
  out.vector(beta_);
  out.value(balance_.particles_x);
  out.value(balance_.particles_z);
  out.value(balance_.fluid_x);
  out.value(balance_.fluid_z);
  out.value(balance_.pressure_z);
  out.value(max_stability_);
  if (extras_on()) {  // only then: checkpoints of model-A runs keep their layout
    for (const auto* v : {&previous_vx_, &previous_vz_, &added_mass_, &am_x_, &am_z_, &lift_x_, &lift_z_})
      out.vector(*v);
    for (double b : {balance_.extra_particles_x, balance_.extra_particles_z,
                     balance_.implicit_added_mass_x, balance_.implicit_added_mass_z,
                     balance_.extra_fluid_x, balance_.extra_fluid_z})
      out.value(b);
  }
  return out.bytes;
}

void CfdDemCoupling::validate(const DemSystem& bed) const {
  const FluidParameters& f = params_.fluid;
  const DemParameters& dp = bed.parameters();
  const double d = dp.particles.diameter;
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw InputError("CouplingParameters." + field + " = " + format(value) + ": " + rule);
  };
  if (f.cells_x < 2) fail("fluid.cells_x", f.cells_x, "must be at least 2 (horizontal drag needs an interior x-face)");
  if (f.cells_z < 2) fail("fluid.cells_z", f.cells_z, "must be at least 2");
  if (f.cell_width < d) fail("fluid.cell_width", f.cell_width, "must be at least the particle diameter " + format(d) + " m (an unresolved CFD-DEM cell holds particles; PHYSICS.md §4 asks >= 2-3 d)");
  if (f.cell_height < d) fail("fluid.cell_height", f.cell_height, "must be at least the particle diameter " + format(d) + " m (PHYSICS.md §4 asks >= 2-3 d)");
  if (std::abs(f.cells_x * f.cell_width - dp.container.width) > 1e-9 * dp.container.width)
    fail("fluid.cells_x * cell_width", f.cells_x * f.cell_width, "must equal the container width " + format(dp.container.width) + " m");
  if (params_.grid_bottom > -dp.piston.amplitude - 0.5 * f.cell_height + 1e-12 * d)
    fail("grid_bottom", params_.grid_bottom, "must lie at least half a cell below the piston's lowest position -A = " + format(-dp.piston.amplitude) + " m");
  if (params_.grid_bottom + f.cells_z * f.cell_height < dp.container.height * (1.0 - 1e-12))
    fail("grid top", params_.grid_bottom + f.cells_z * f.cell_height, "must reach the container height " + format(dp.container.height) + " m");
  if (!(params_.slab_depth > 0.0)) fail("slab_depth", params_.slab_depth, "must be positive [m]");
  if (!(params_.smoothing_width > 0.0) || !std::isfinite(params_.smoothing_width))
    fail("smoothing_width", params_.smoothing_width, "must be positive [m]: a zero width counts particle centres, whose voidage jumps when a centre crosses a face and makes the d(eps)/dt term of the pressure equation unstable (PHYSICS.md §4)");
  const double h = 3.0 * params_.smoothing_width;
  if (h > dp.container.width)
    fail("smoothing_width", params_.smoothing_width, "must be at most a third of the channel width, " + format(dp.container.width / 3.0) + " m (the kernel's support 3 sigma is reflected once at each wall)");
  if (2.0 * h / std::min(f.cell_width, f.cell_height) + 3.0 > 60.0)
    fail("smoothing_width", params_.smoothing_width, "spans more than 60 cells; raise the cell size or lower the width");
  if (params_.substeps < 1) fail("substeps", params_.substeps, "must be >= 1");
  if (params_.mapped_voidage && extras_on())
    fail("added_mass", params_.added_mass, "(or fluid.saffman_lift) cannot be combined with fluid.voidage = mapped yet: their reactions are not weighted by the 3D number density; use fluid.voidage = slab");
  if (!(params_.added_mass >= 0.0 && params_.added_mass <= 10.0))
    fail("added_mass", params_.added_mass, "must lie in [0, 10] (0.5: an isolated sphere)");
  const double dt_dem = bed.constants().time_step;
  if (std::abs(f.time_step - params_.substeps * dt_dem) > 1e-9 * f.time_step)
    fail("fluid.time_step", f.time_step, "must equal substeps x DEM time step = " + format(params_.substeps * dt_dem) + " s");
  const double bound =
      coupling_time_step_bound(bead_suspension(f.suspension, dp.particles), f.superficial_velocity);
  if (f.time_step > bound)
    fail("fluid.time_step", f.time_step, "exceeds the coupling stability bound of the explicit particle drag, m_p/beta_p = " + format(bound) + " s (a packed bed at the inflow slip and a bead at its terminal slip); lower fluid.time_step");
}

void CfdDemCoupling::axis_weights(double s, double low, double length, int cells, bool faces,
                                  Weights1D& out) const {
  // The kernel lives on [low, length]: reflected at both ends (images 2 low − s and
  // 2 length − s), integrated over the cells or the face control volumes clipped to it.
  const double delta = length / cells;
  const double h = half_width_;
  const double lo = std::max(low, s - h), hi = std::min(length, s + h);
  int first, last;
  if (!faces) {
    first = std::max(0, static_cast<int>(std::floor(lo / delta)));
    last = std::min(cells - 1, static_cast<int>(std::floor(hi / delta)));
  } else {
    first = std::max(1, static_cast<int>(std::floor(lo / delta + 0.5)));
    last = std::min(cells - 1, static_cast<int>(std::floor(hi / delta + 0.5)));
  }
  out.first = first;
  out.count = std::max(0, last - first + 1);
  const double images[3] = {s, 2.0 * low - s, 2.0 * length - s};
  const bool use[3] = {true, s - low < h, length - s < h};
  const double offset = faces ? -0.5 : 0.0;
  auto primitive_sum = [&](double edge) {
    const double e = std::clamp(edge, low, length);
    double v = 0.0;
    for (int m = 0; m < 3; ++m)
      if (use[m]) v += triweight_primitive((e - images[m]) / h);
    return v;
  };
  double sum = 0.0;
  double lower = primitive_sum((first + offset) * delta);
  for (int k = 0; k < out.count; ++k) {
    const double upper = primitive_sum((first + k + 1 + offset) * delta);
    out.w[k] = upper - lower;
    sum += out.w[k];
    lower = upper;
  }
  // sum > 0 for a particle inside the grid (checked by compute_weights before).
  const double inv = sum > 0.0 ? 1.0 / sum : 0.0;
  // The kernel's whole mass on [low, length] (one, to round-off, for the cells, whose
  // control volumes tile it).
  const double total = primitive_sum(hi) - primitive_sum(lo);
  out.interior = faces && total > 0.0 ? sum / total : 1.0;
  for (int k = 0; k < out.count; ++k) out.w[k] *= inv;
}

void CfdDemCoupling::compute_weights(const ParticleSet& p, double base) {
  const FluidParameters& f = params_.fluid;
  const double lx = f.cells_x * f.cell_width, lz = f.cells_z * f.cell_height;
  const double low = base - params_.grid_bottom;  // the piston reflects the kernel
  weights_.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double sz = p.z[k] - params_.grid_bottom;
    if (!(sz > low && sz < lz) || !(p.x[k] > 0.0 && p.x[k] < lx))
      throw NumericalError("CFD-DEM coupling: particle " + std::to_string(k) + " at (x, z) = (" +
                           format(p.x[k]) + ", " + format(p.z[k]) + ") m is outside the fluid grid [0, " +
                           format(lx) + "] x [" + format(params_.grid_bottom) + ", " +
                           format(params_.grid_bottom + lz) + "] m above the piston at " +
                           format(base) + " m; raise dem.container_height");
  }
  const auto n = static_cast<std::int64_t>(p.size());
  // fluid.wall_kernel = "accessible": the centre's reachable range [d/2, L − d/2] mapped
  // onto [0, L] (a bead pressed into a wall by its overlap maps onto the wall).
  const double r = 0.5 * suspension_.particle_diameter;
  const bool mapped = params_.accessible_wall_kernel;
  const double stretch = lx / (lx - 2.0 * r);
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::int64_t kk = 0; kk < n; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const double sx = mapped ? std::clamp((p.x[k] - r) * stretch, 0.0, lx) : p.x[k];
    const double sz = p.z[k] - params_.grid_bottom;
    ParticleWeights& w = weights_[k];
    axis_weights(sx, 0.0, lx, f.cells_x, false, w.cx);
    axis_weights(sx, 0.0, lx, f.cells_x, true, w.fx);
    axis_weights(sz, low, lz, f.cells_z, false, w.cz);
    axis_weights(sz, low, lz, f.cells_z, true, w.fz);
  }
}

Eigen::VectorXd CfdDemCoupling::deposit_voidage(const ParticleSet& p) const {
  const int nx = params_.fluid.cells_x;
  Eigen::VectorXd solid = Eigen::VectorXd::Zero(Eigen::Index(nx) * params_.fluid.cells_z);
  const double scale = particle_volume_ / cell_volume_;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const ParticleWeights& w = weights_[k];
    for (int b = 0; b < w.cz.count; ++b) {
      const double wz = scale * w.cz.w[b];
      double* row = solid.data() + Eigen::Index(w.cz.first + b) * nx + w.cx.first;
      for (int a = 0; a < w.cx.count; ++a) row[a] += wz * w.cx.w[a];
    }
  }
  return Eigen::VectorXd::Ones(solid.size()) - solid;
}

FluidSolver::FaceVoidage CfdDemCoupling::deposit_face_voidage(const ParticleSet& p) const {
  const int nx = params_.fluid.cells_x, nz = params_.fluid.cells_z;
  Eigen::VectorXd sx = Eigen::VectorXd::Zero(Eigen::Index(nx + 1) * nz);
  Eigen::VectorXd sz = Eigen::VectorXd::Zero(Eigen::Index(nx) * (nz + 1));
  const double scale = particle_volume_ / cell_volume_;
  const bool exact = params_.exact_face_voidage;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const ParticleWeights& w = weights_[k];
    // The volume in each face's own control volume (exact) or the interior-normalised
    // weights (the runs before 2026-12-17).
    const double share_x = exact ? scale * w.fx.interior : scale;
    const double share_z = exact ? scale * w.fz.interior : scale;
    for (int b = 0; b < w.cz.count; ++b) {
      const double wz = share_x * w.cz.w[b];
      double* row = sx.data() + Eigen::Index(w.cz.first + b) * (nx + 1) + w.fx.first;
      for (int a = 0; a < w.fx.count; ++a) row[a] += wz * w.fx.w[a];
    }
    for (int b = 0; b < w.fz.count; ++b) {
      const double wz = share_z * w.fz.w[b];
      double* row = sz.data() + Eigen::Index(w.fz.first + b) * nx + w.cx.first;
      for (int a = 0; a < w.cx.count; ++a) row[a] += wz * w.cx.w[a];
    }
  }
  FluidSolver::FaceVoidage faces{Eigen::VectorXd::Ones(sx.size()) - sx,
                                 Eigen::VectorXd::Ones(sz.size()) - sz};
  if (params_.mapped_voidage) {
    const auto map = [this](double e) { return fluid_voidage(e); };
    faces.x = faces.x.unaryExpr(map);
    faces.z = faces.z.unaryExpr(map);
  }
  return faces;
}

double CfdDemCoupling::fluid_voidage(double slab_voidage) const {
  if (!params_.mapped_voidage) return slab_voidage;
  return 1.0 - bulk_solid_fraction(1.0 - slab_voidage,
                                   params_.slab_depth / suspension_.particle_diameter);
}

double CfdDemCoupling::row_mean(const Eigen::VectorXd& cells, int j) const {
  const int nx = params_.fluid.cells_x;
  return cells.segment(Eigen::Index(j) * nx, nx).mean();
}

void CfdDemCoupling::extra_forces(const ParticleSet& p, const std::vector<double>& ux_at,
                                  const std::vector<double>& uz_at, const std::vector<double>& eps_at,
                                  std::vector<double>& source_x, std::vector<double>& source_z) {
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
  am_x_.assign(n, 0.0);
  am_z_.assign(n, 0.0);
  lift_x_.assign(n, 0.0);
  lift_z_.assign(n, 0.0);
  implicit_x_.assign(n, 0.0);
  implicit_z_.assign(n, 0.0);
  source_x.assign(n, 0.0);
  source_z.assign(n, 0.0);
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
      const PlaneForce l = saffman_mei_lift(suspension_, ux - p.velocity_x[k],
                                            uz - p.velocity_z[k], dux_dz - duz_dx);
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
  const ParticleSet p = bed.particles();
  const std::size_t n = p.size();
  const FluidParameters& f = params_.fluid;
  const int nx = f.cells_x;
  compute_weights(p, bed.piston_position());
  const Eigen::VectorXd slab = deposit_voidage(p);
  {
    Eigen::Index worst = 0;
    const Eigen::VectorXd& eps = slab;
    if (eps.minCoeff(&worst) < 0.25)
      throw NumericalError(
          "CFD-DEM coupling at t = " + format(bed.time()) + " s (DEM step " +
          std::to_string(bed.step()) + "): the solid fraction " + format(1.0 - eps[worst]) +
          " in fluid cell (i = " + std::to_string(worst % nx) + ", j = " + std::to_string(worst / nx) +
          ", z = " + format(params_.grid_bottom + (worst / nx + 0.5) * f.cell_height) +
          " m) exceeds 0.75: beads overlap far beyond packing (dem.normal_stiffness too soft or "
          "the DEM step too large) or channel.depth is thinner than the beads");
  }
  const bool mapped = params_.mapped_voidage;
  const Eigen::VectorXd bulk =
      mapped ? Eigen::VectorXd(slab.unaryExpr([this](double e) { return fluid_voidage(e); }))
             : Eigen::VectorXd();
  const Eigen::VectorXd& eps = mapped ? bulk : slab;  // the fluid's voidage
  const double w_over_d = params_.slab_depth / suspension_.particle_diameter;
  reaction_weight_.assign(mapped ? n : 0, 1.0);
  const Eigen::VectorXd& u = fluid_.x_velocity();
  const Eigen::VectorXd& w = fluid_.z_velocity();
  const Eigen::Index nxf = u.size(), nzf = w.size();
  FluidSolver::FaceDrag drag{Eigen::VectorXd::Zero(nxf), Eigen::VectorXd::Zero(nzf),
                             Eigen::VectorXd::Zero(nxf), Eigen::VectorXd::Zero(nzf), {}, {}};
  beta_.assign(n, 0.0);
  const bool extras = extras_on();
  std::vector<double> eps_at(extras ? n : 0), ux_at(extras ? n : 0), uz_at(extras ? n : 0);
  const double inv_cell = 1.0 / cell_volume_;
  const auto count = static_cast<std::int64_t>(n);
  // Interpolation and drag coefficients: independent per particle.
#pragma omp parallel for num_threads(threads_) schedule(static)
  for (std::int64_t kk = 0; kk < count; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const ParticleWeights& pw = weights_[k];
    const double eps_p = interpolate(eps.data(), nx, pw.cx, pw.cz);
    if (mapped)  // the 3D number density this bead stands for (voidage_map.hpp)
      reaction_weight_[k] =
          bulk_number_weight(1.0 - interpolate(slab.data(), nx, pw.cx, pw.cz), w_over_d);
    const double ux = interpolate(u.data(), nx + 1, pw.fx, pw.cz);
    const double uz = interpolate(w.data(), nx, pw.cx, pw.fz);
    const double slip = std::hypot(ux - p.velocity_x[k], uz - p.velocity_z[k]);
    beta_[k] = drag_coefficient(suspension_, eps_p, slip);
    if (extras) {
      eps_at[k] = eps_p;
      ux_at[k] = ux;
      uz_at[k] = uz;
    }
  }
  std::vector<double> source_x, source_z;  // the optional forces' source on the fluid [N]
  if (extras) extra_forces(p, ux_at, uz_at, eps_at, source_x, source_z);
  // Deposition onto the faces, in particle order (a fixed order: bitwise reproducible).
  Eigen::VectorXd source_faces_x, source_faces_z;
  if (extras) {
    source_faces_x = Eigen::VectorXd::Zero(nxf);
    source_faces_z = Eigen::VectorXd::Zero(nzf);
  }
  if (params_.added_mass > 0.0) {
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
    const double bv = (mapped ? beta * reaction_weight_[k] : beta) * inv_cell;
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
    if (params_.added_mass > 0.0) {  // the fluid's implicit added-mass inertia A (fluid.hpp)
      const double av = added_mass_[k] * inv_cell;
      deposit_on_faces(pw, nx, av, av, drag.inertia_x, drag.inertia_z);
    }
    if (extras)  // −(B u* − M) takes the source as part of M
      deposit_on_faces(pw, nx, source_x[k] * inv_cell, source_z[k] * inv_cell, source_faces_x,
                       source_faces_z);
  }
  if (extras) {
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
  timers_.coupling += seconds_since(t0);

  {  // the face voidages are timed with the fluid step (results/cfd-dem-speed/)
    const auto t1 = Clock::now();
    const FluidSolver::FaceVoidage faces = deposit_face_voidage(p);
    if (params_.added_mass > 0.0) {  // u^n, for the fluid's share −A (u^{n+1} − u^n)/dt
      before_x_ = u;
      before_z_ = w;
    }
    fluid_.step(eps, drag, &faces);
    timers_.fluid += seconds_since(t1);
  }

  const auto t2 = Clock::now();
  const Eigen::VectorXd& us = fluid_.drag_velocity_x();
  const Eigen::VectorXd& ws = fluid_.drag_velocity_z();
  const Eigen::VectorXd& pr = fluid_.pressure();
  // The exchange as the fluid took it: Σ_f V_c (B u* − M).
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
      balance_.extra_fluid_x -= cell_volume_ * (drag.inertia_x.array() * (un - before_x_).array()).sum() / f.time_step;
      balance_.extra_fluid_z -= cell_volume_ * (drag.inertia_z.array() * (wn - before_z_).array()).sum() / f.time_step;
    }
  }
  force_x_.assign(n, 0.0);
  force_z_.assign(n, 0.0);
  drag_x_.assign(n, 0.0);
  drag_z_.assign(n, 0.0);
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
    const double px = params_.pressure_gradient_force ? -particle_volume_ * gx : 0.0;
    const double pz = params_.pressure_gradient_force ? -particle_volume_ * gz : 0.0;
    pressure_z[k] = pz;
    force_x_[k] = drag_x_[k] + px;
    force_z_[k] = drag_z_[k] + pz;
    if (params_.added_mass > 0.0) {  // + m_a ∂u/∂t, with the step the fluid took
      const Eigen::VectorXd& un = fluid_.x_velocity();
      const Eigen::VectorXd& wn = fluid_.z_velocity();
      const double inv_dt = 1.0 / f.time_step;
      am_x_[k] += added_mass_[k] * (interpolate(un.data(), nx + 1, pw.fx, pw.cz) -
                                    interpolate(before_x_.data(), nx + 1, pw.fx, pw.cz)) * inv_dt;
      am_z_[k] += added_mass_[k] * (interpolate(wn.data(), nx, pw.cx, pw.fz) -
                                    interpolate(before_z_.data(), nx, pw.cx, pw.fz)) * inv_dt;
    }
    if (extras) {
      force_x_[k] += am_x_[k] + lift_x_[k];
      force_z_[k] += am_z_[k] + lift_z_[k];
    }
  }
  if (extras) {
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
    const double wk = mapped ? reaction_weight_[k] : 1.0;
    balance_.particles_x += wk * drag_x_[k];
    balance_.particles_z += wk * drag_z_[k];
    balance_.pressure_z += pressure_z[k];
  }
  bed.set_external_forces(force_x_, force_z_, params_.added_mass > 0.0 ? &added_mass_ : nullptr);
  timers_.coupling += seconds_since(t2);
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
