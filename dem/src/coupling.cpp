// CFD-DEM coupling (coupling.hpp states the scheme; PHYSICS.md §3–§4).
#include "voidwave/dem/coupling.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>

#include "coupling_detail.hpp"
#include "voidwave/common/bytes.hpp"
#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/fluid_forces.hpp"
#include "voidwave/common/voidage_map.hpp"

namespace voidwave::dem {
namespace {

using detail::drag_coefficient;
using detail::format;

// Primitive of the triweight kernel 35/32 (1 − t²)³ on [−1, 1], P(−1) = 0, P(1) = 1.
double triweight_primitive(double t) {
  if (t <= -1.0) return 0.0;
  if (t >= 1.0) return 1.0;
  const double t2 = t * t;
  return 0.5 + (35.0 / 32.0) * t * (1.0 - t2 + t2 * t2 * (3.0 / 5.0) - t2 * t2 * t2 / 7.0);
}

constexpr std::uint64_t kStateMagic = 0x564443464c554944ull;  // "VDCFLUID"

}  // namespace

Suspension particle_suspension(const Suspension& fluid, const ParticleProperties& beads) {
  Suspension s = fluid;
  s.particle_diameter = beads.diameter;
  s.particle_density = beads.density;
  return s;
}

double coupling_time_step_bound(const Suspension& s, double superficial_velocity) {
  const double mass = s.particle_mass();
  // The densest fluidized state the bound covers, φ = 0.6 (coupling.hpp): ε = 1 − φ.
  constexpr double packed_voidage = 1.0 - 0.6;
  const double slip = std::max(superficial_velocity, 1e-6) / packed_voidage;
  const double packed = drag_coefficient(s, packed_voidage, slip) / mass;
  const double terminal = difelice_terminal_velocity(s);
  const double isolated = drag_coefficient(s, 1.0, terminal) / mass;
  return 1.0 / std::max(packed, isolated);
}

std::string wash_out_warning(const Suspension& s, double superficial_velocity,
                             double container_height) {
  const double vt = difelice_terminal_velocity(s);
  if (superficial_velocity < vt) return "";
  const double rise = std::max(superficial_velocity - vt, 1e-6);
  std::ostringstream m;
  m << "fluid.superficial_velocity = " << superficial_velocity
    << " m/s is not below the terminal velocity V_t = " << std::setprecision(4) << vt
    << " m/s: the bed cannot stay fluidized and washes out; the beads reach the top of the "
       "container "
       "(dem.container_height = "
    << container_height << " m) after about " << std::setprecision(3) << container_height / rise
    << " s, and the run stops there with an error";
  return m.str();
}

CouplingParameters coupling_parameters(const DemParameters& bed, double dem_time_step,
                                       const CouplingRequest& r) {
  CouplingParameters c;
  c.fluid.suspension = particle_suspension(r.fluid, bed.particles);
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
  suspension_ = particle_suspension(params_.fluid.suspension, bed.parameters().particles);
  particle_volume_ = suspension_.particle_volume();
  particle_mass_ = suspension_.particle_mass();
  cell_volume_ = params_.fluid.cell_width * params_.fluid.cell_height * params_.slab_depth;
  half_width_ = 3.0 * params_.smoothing_width;
}

CfdDemCoupling::CfdDemCoupling(DemSystem& bed, const CouplingParameters& params)
    : params_(params),
      fluid_(
          [&] {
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
  const Eigen::VectorXd eps =
      deposit_voidage(p).unaryExpr([this](double e) { return fluid_voidage(e); });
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
      fluid_(
          [&] {
            validate(bed);
            return params.fluid;
          }(),
          Eigen::VectorXd::Ones(Eigen::Index(params.fluid.cells_x) * params.fluid.cells_z)) {
  set_constants(bed);
  ByteReader in(bytes, [](const std::string& what) {
    throw InputError("CFD-DEM checkpoint: its fluid state is damaged or not on the scene's grid (" +
                     what + ")");
  });
  if (in.value<std::uint64_t>() != kStateMagic)
    throw InputError("CFD-DEM checkpoint: no fluid state in it (a dry DEM checkpoint?)");
  const Eigen::Index cells = Eigen::Index(params_.fluid.cells_x) * params_.fluid.cells_z;
  const Eigen::Index xf = Eigen::Index(params_.fluid.cells_x + 1) * params_.fluid.cells_z;
  const Eigen::Index zf = Eigen::Index(params_.fluid.cells_x) * (params_.fluid.cells_z + 1);
  const auto nx = in.value<std::int32_t>(), nz = in.value<std::int32_t>();
  const auto substeps = in.value<std::int32_t>();
  if (nx != params_.fluid.cells_x || nz != params_.fluid.cells_z || substeps != params_.substeps)
    throw InputError(
        "CFD-DEM checkpoint: its fluid grid is " + std::to_string(nx) + " x " + std::to_string(nz) +
        " cells with " + std::to_string(substeps) + " DEM steps per fluid step, the scene's " +
        std::to_string(params_.fluid.cells_x) + " x " + std::to_string(params_.fluid.cells_z) +
        " with " + std::to_string(params_.substeps) + "; a restart continues the same physics");
  start_step_ = in.value<std::int64_t>();
  FluidSolver::State st;
  st.voidage = in.array<Eigen::VectorXd>(cells);
  st.x_velocity = in.array<Eigen::VectorXd>(xf);
  st.z_velocity = in.array<Eigen::VectorXd>(zf);
  st.pressure = in.array<Eigen::VectorXd>(cells);
  st.time = in.value<double>();
  st.steps = in.value<std::int64_t>();
  st.face_x = in.array<Eigen::VectorXd>(xf);
  st.face_z = in.array<Eigen::VectorXd>(zf);
  const auto n = static_cast<std::int64_t>(bed.size());
  for (const bool extras : {false, true}) {
    if (extras && !extras_on()) break;  // checkpoints of model-A runs keep their layout
    for (std::vector<double>* v : saved_arrays(*this, extras))
      *v = in.array<std::vector<double>>(n);
    for (double* b : saved_sums(*this, extras)) *b = in.value<double>();
  }
  if (!in.at_end()) throw InputError("CFD-DEM checkpoint: trailing data after the fluid state");
  fluid_.restore(st);
}

std::string CfdDemCoupling::serialize() const {
  ByteWriter out;
  out.value(kStateMagic);
  out.value(static_cast<std::int32_t>(params_.fluid.cells_x));
  out.value(static_cast<std::int32_t>(params_.fluid.cells_z));
  out.value(static_cast<std::int32_t>(params_.substeps));
  out.value(start_step_);
  const FluidSolver::State st = fluid_.state();
  out.array(st.voidage);
  out.array(st.x_velocity);
  out.array(st.z_velocity);
  out.array(st.pressure);
  out.value(st.time);
  out.value(st.steps);
  out.array(st.face_x);
  out.array(st.face_z);
  for (const bool extras : {false, true}) {
    if (extras && !extras_on()) break;  // checkpoints of model-A runs keep their layout
    for (const std::vector<double>* v : saved_arrays(*this, extras)) out.array(*v);
    for (const double* b : saved_sums(*this, extras)) out.value(*b);
  }
  return out.bytes();
}

void CfdDemCoupling::validate(const DemSystem& bed) const {
  const FluidParameters& f = params_.fluid;
  const DemParameters& dp = bed.parameters();
  const double d = dp.particles.diameter;
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw InputError("CouplingParameters." + field + " = " + format(value) + ": " + rule);
  };
  if (f.cells_x < 2)
    fail("fluid.cells_x", f.cells_x,
         "must be at least 2 (horizontal drag needs an interior x-face)");
  if (f.cells_z < 2) fail("fluid.cells_z", f.cells_z, "must be at least 2");
  if (f.cell_width < d)
    fail("fluid.cell_width", f.cell_width,
         "must be at least the particle diameter " + format(d) +
             " m (an unresolved CFD-DEM cell holds particles; PHYSICS.md §4 asks >= 2-3 d)");
  if (f.cell_height < d)
    fail(
        "fluid.cell_height", f.cell_height,
        "must be at least the particle diameter " + format(d) + " m (PHYSICS.md §4 asks >= 2-3 d)");
  if (std::abs(f.cells_x * f.cell_width - dp.container.width) > 1e-9 * dp.container.width)
    fail("fluid.cells_x * cell_width", f.cells_x * f.cell_width,
         "must equal the container width " + format(dp.container.width) + " m");
  if (params_.grid_bottom > -dp.piston.amplitude - 0.5 * f.cell_height + 1e-12 * d)
    fail("grid_bottom", params_.grid_bottom,
         "must lie at least half a cell below the piston's lowest position -A = " +
             format(-dp.piston.amplitude) + " m");
  if (params_.grid_bottom + f.cells_z * f.cell_height < dp.container.height * (1.0 - 1e-12))
    fail("grid top", params_.grid_bottom + f.cells_z * f.cell_height,
         "must reach the container height " + format(dp.container.height) + " m");
  if (!(params_.slab_depth > 0.0)) fail("slab_depth", params_.slab_depth, "must be positive [m]");
  if (!(params_.smoothing_width > 0.0) || !std::isfinite(params_.smoothing_width))
    fail("smoothing_width", params_.smoothing_width,
         "must be positive [m]: a zero width counts particle centres, whose voidage jumps when a "
         "centre crosses a face and makes the d(eps)/dt term of the pressure equation unstable "
         "(PHYSICS.md §4)");
  const double h = 3.0 * params_.smoothing_width;
  if (h > dp.container.width)
    fail("smoothing_width", params_.smoothing_width,
         "must be at most a third of the channel width, " + format(dp.container.width / 3.0) +
             " m (the kernel's support 3 sigma is reflected once at each wall)");
  if (2.0 * h / std::min(f.cell_width, f.cell_height) + 3.0 > 60.0)
    fail("smoothing_width", params_.smoothing_width,
         "spans more than 60 cells; raise the cell size or lower the width");
  if (params_.substeps < 1) fail("substeps", params_.substeps, "must be >= 1");
  if (params_.mapped_voidage && extras_on())
    fail("added_mass", params_.added_mass,
         "(or fluid.saffman_lift) cannot be combined with fluid.voidage = mapped yet: their "
         "reactions are not weighted by the 3D number density; use fluid.voidage = slab");
  if (!(params_.added_mass >= 0.0 && params_.added_mass <= 10.0))
    fail("added_mass", params_.added_mass, "must lie in [0, 10] (0.5: an isolated sphere)");
  const double dt_dem = bed.constants().time_step;
  if (std::abs(f.time_step - params_.substeps * dt_dem) > 1e-9 * f.time_step)
    fail("fluid.time_step", f.time_step,
         "must equal substeps x DEM time step = " + format(params_.substeps * dt_dem) + " s");
  const double bound = coupling_time_step_bound(particle_suspension(f.suspension, dp.particles),
                                                f.superficial_velocity);
  if (f.time_step > bound)
    fail("fluid.time_step", f.time_step,
         "exceeds the coupling stability bound of the explicit particle drag, m_p/beta_p = " +
             format(bound) +
             " s (a packed bed at the inflow slip and a bead at its terminal slip); lower "
             "fluid.time_step");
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
      throw NumericalError(
          "CFD-DEM coupling: particle " + std::to_string(k) + " at (x, z) = (" + format(p.x[k]) +
          ", " + format(p.z[k]) + ") m is outside the fluid grid [0, " + format(lx) + "] x [" +
          format(params_.grid_bottom) + ", " + format(params_.grid_bottom + lz) +
          "] m above the piston at " + format(base) + " m; raise dem.container_height");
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

}  // namespace voidwave::dem
