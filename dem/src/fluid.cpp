// Volume-averaged fluid on a MAC grid, projection method (PHYSICS.md §4; fluid.hpp states
// the scheme, the boundary conditions and the stability bounds).
#include "voidwave/dem/fluid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "voidwave/common/error.hpp"

namespace voidwave::dem {

namespace {

std::string format(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

[[noreturn]] void reject(const std::string& field, double value, const std::string& rule) {
  throw InputError("FluidParameters." + field + " = " + format(value) + ": " + rule);
}

double kinematic_viscosity(const FluidParameters& p) {
  return p.suspension.fluid_viscosity / p.suspension.fluid_density;
}

void validate(const FluidParameters& p) {
  if (p.cells_x < 1) reject("cells_x", p.cells_x, "must be at least 1");
  if (p.cells_z < 1) reject("cells_z", p.cells_z, "must be at least 1");
  if (!(p.cell_width > 0.0) || !std::isfinite(p.cell_width))
    reject("cell_width", p.cell_width, "must be positive and finite [m]");
  if (!(p.cell_height > 0.0) || !std::isfinite(p.cell_height))
    reject("cell_height", p.cell_height, "must be positive and finite [m]");
  if (!(p.suspension.fluid_density > 0.0) || !std::isfinite(p.suspension.fluid_density))
    reject("suspension.fluid_density", p.suspension.fluid_density, "must be positive [kg/m^3]");
  if (!(p.suspension.fluid_viscosity > 0.0) || !std::isfinite(p.suspension.fluid_viscosity))
    reject("suspension.fluid_viscosity", p.suspension.fluid_viscosity,
           "must be positive [Pa s] (the explicit central advection needs viscosity: "
           "dt <= 2 nu / |u|^2)");
  if (!(p.superficial_velocity >= 0.0) || !std::isfinite(p.superficial_velocity))
    reject("superficial_velocity", p.superficial_velocity, "must be >= 0 and finite [m/s]");
  if (!(p.gravity >= 0.0) || !std::isfinite(p.gravity))
    reject("gravity", p.gravity, "must be >= 0 and finite [m/s^2]");
  if (!(p.time_step > 0.0) || !std::isfinite(p.time_step))
    reject("time_step", p.time_step, "must be positive and finite [s]");
  const double viscous = viscous_time_step_bound(p);
  if (p.time_step > viscous)
    reject("time_step", p.time_step,
           "exceeds the viscous stability bound of the explicit predictor, 1/(2 nu (1/dx^2 + "
           "1/dz^2)) = " +
               format(viscous) + " s");
  const double advective = advective_time_step_bound(p, p.superficial_velocity);
  if (p.time_step > advective)
    reject("time_step", p.time_step,
           "exceeds the advective stability bound of the explicit hybrid predictor at the "
           "inflow speed U, 1/(2 nu (1/dx^2 + 1/dz^2) + U (1/dx + 1/dz)) = " +
               format(advective) + " s (the interstitial speed U/eps is larger still)");
}

bool same_faces(const FluidSolver::FaceVoidage& a, const FluidSolver::FaceVoidage& b) {
  return a.x.size() == b.x.size() && a.z.size() == b.z.size() && a.x == b.x && a.z == b.z;
}

// The explicit hybrid predictor (fluid.hpp): ε^{n+1}_f u* on the interior faces from the
// solver's old state (velocities, mass fluxes ε^n_f u^n, voidages, pressure p^n) and the
// new face voidages, with the semi-implicit drag and the added mass's inertia.
struct Predictor {
  Predictor(const FluidSolver& solver, const FluidSolver::FaceVoidage& next_faces)
      : s(solver),
        nx(solver.parameters().cells_x),
        nz(solver.parameters().cells_z),
        dx(solver.parameters().cell_width),
        dz(solver.parameters().cell_height),
        dt(solver.parameters().time_step),
        nu(kinematic_viscosity(solver.parameters())),
        rho(solver.parameters().suspension.fluid_density),
        g(solver.parameters().gravity),
        side(solver.parameters().side_walls == SideWallCondition::no_slip ? -1.0 : 1.0),
        old_eps(solver.voidage()),
        old_f(solver.face_voidage()),
        new_f(next_faces),
        u(solver.x_velocity()),
        w(solver.z_velocity()),
        pn(solver.pressure()),
        incremental(solver.parameters().incremental_projection),
        mu(u.size()),
        mw(w.size()) {
    // Old mass fluxes ε^n_f u^n on every face.
    for (int j = 0; j < nz; ++j)
      for (int i = 0; i <= nx; ++i)
        mu[x_face_index(i, j)] = old_f.x[x_face_index(i, j)] * u[x_face_index(i, j)];
    for (int j = 0; j <= nz; ++j)
      for (int i = 0; i < nx; ++i)
        mw[z_face_index(i, j)] = old_f.z[z_face_index(i, j)] * w[z_face_index(i, j)];
  }
  // x-momentum on the interior x-faces.
  void x_momentum(const FluidSolver::FaceDrag& drag, bool inertia, Eigen::VectorXd& flux_x) const {
    for (int j = 0; j < nz; ++j)
      for (int i = 1; i < nx; ++i) {
        const int f = x_face_index(i, j);
        auto centre_flux = [&](int ic) {  // ε u u at the centre of cell (ic, j)
          const double m = 0.5 * (mu[x_face_index(ic, j)] + mu[x_face_index(ic + 1, j)]);
          return m * hybrid(m, u[x_face_index(ic, j)], u[x_face_index(ic + 1, j)], dx);
        };
        auto corner_flux = [&](int jc) {  // ε w u at the node (i, jc)
          const double m = 0.5 * (mw[z_face_index(i - 1, jc)] + mw[z_face_index(i, jc)]);
          return m * hybrid(m, u_at(i, jc - 1), u_at(i, jc), dz);
        };
        const double advection =
            (centre_flux(i) - centre_flux(i - 1)) / dx + (corner_flux(j + 1) - corner_flux(j)) / dz;
        const double uf = u[f];
        const double viscous = nu * ((eps_cell(i, j) * (u[x_face_index(i + 1, j)] - uf) -
                                      eps_cell(i - 1, j) * (uf - u[x_face_index(i - 1, j)])) /
                                         (dx * dx) +
                                     (eps_corner(i, j + 1) * (u_at(i, j + 1) - uf) -
                                      eps_corner(i, j) * (uf - u_at(i, j - 1))) /
                                         (dz * dz));
        // The old pressure gradient (incremental projection): −ε^{n+1}_f ∇p^n/ρ; the added
        // mass's A (u* − u^n) on the left (A = 0 without: the same bits as the formula
        // without it).
        const double grad_old =
            incremental
                ? new_f.x[f] * (pn[cell_index(i, j)] - pn[cell_index(i - 1, j)]) / (rho * dx)
                : 0.0;
        const double added = inertia ? drag.inertia_x[f] : 0.0;
        flux_x[f] = (mu[f] + dt * (-advection + viscous - grad_old + drag.momentum_x[f] / rho) +
                     added / rho * uf) /
                    (1.0 + (dt * drag.coefficient_x[f] + added) / (rho * new_f.x[f]));
      }
  }
  // z-momentum on the interior z-faces.
  void z_momentum(const FluidSolver::FaceDrag& drag, bool inertia, Eigen::VectorXd& flux_z) const {
    for (int j = 1; j < nz; ++j)
      for (int i = 0; i < nx; ++i) {
        const int f = z_face_index(i, j);
        auto centre_flux = [&](int jc) {  // ε w w at the centre of cell (i, jc)
          const double m = 0.5 * (mw[z_face_index(i, jc)] + mw[z_face_index(i, jc + 1)]);
          return m * hybrid(m, w[z_face_index(i, jc)], w[z_face_index(i, jc + 1)], dz);
        };
        auto corner_flux = [&](int ic) {  // ε u w at the node (ic, j); zero on the walls
          const double m = 0.5 * (mu[x_face_index(ic, j - 1)] + mu[x_face_index(ic, j)]);
          return m * hybrid(m, w_at(ic - 1, j), w_at(ic, j), dx);
        };
        const double advection =
            (corner_flux(i + 1) - corner_flux(i)) / dx + (centre_flux(j) - centre_flux(j - 1)) / dz;
        const double wf = w[f];
        const double viscous = nu * ((eps_corner(i + 1, j) * (w_at(i + 1, j) - wf) -
                                      eps_corner(i, j) * (wf - w_at(i - 1, j))) /
                                         (dx * dx) +
                                     (eps_cell(i, j) * (w[z_face_index(i, j + 1)] - wf) -
                                      eps_cell(i, j - 1) * (wf - w[z_face_index(i, j - 1)])) /
                                         (dz * dz));
        const double grad_old =
            incremental
                ? new_f.z[f] * (pn[cell_index(i, j)] - pn[cell_index(i, j - 1)]) / (rho * dz)
                : 0.0;
        const double added = inertia ? drag.inertia_z[f] : 0.0;
        flux_z[f] =
            (mw[f] +
             dt * (-advection + viscous - old_f.z[f] * g - grad_old + drag.momentum_z[f] / rho) +
             added / rho * wf) /
            (1.0 + (dt * drag.coefficient_z[f] + added) / (rho * new_f.z[f]));
      }
  }

  // Hybrid advected value (Spalding 1972): the central mean where the cell Péclet number of
  // the mass flux m is at most 2, the upwind value where it is larger (no wiggles, and the
  // advective bound becomes the CFL condition instead of 2ν/u²).
  double hybrid(double m, double behind, double ahead, double spacing) const {
    if (std::abs(m) * spacing <= 2.0 * nu) return 0.5 * (behind + ahead);
    return m > 0.0 ? behind : ahead;
  }
  double eps_cell(int i, int j) const { return old_eps[cell_index(i, j)]; }
  double eps_corner(int i, int j) const {  // node x = i dx, z = j dz: mean of the cells around
    double sum = 0.0;
    int n = 0;
    for (int jj = j - 1; jj <= j; ++jj)
      for (int ii = i - 1; ii <= i; ++ii)
        if (ii >= 0 && ii < nx && jj >= 0 && jj < nz) {
          sum += eps_cell(ii, jj);
          ++n;
        }
    return sum / n;
  }
  // Ghost values: u = 0 at the inlet (−u mirrored), ∂u/∂z = 0 at the outlet; w mirrored
  // with the side-wall sign.
  double u_at(int i, int j) const {
    if (j < 0) return -u[x_face_index(i, 0)];
    if (j >= nz) return u[x_face_index(i, nz - 1)];
    return u[x_face_index(i, j)];
  }
  double w_at(int i, int j) const {
    if (i < 0) return side * w[z_face_index(0, j)];
    if (i >= nx) return side * w[z_face_index(nx - 1, j)];
    return w[z_face_index(i, j)];
  }
  int cell_index(int i, int j) const { return s.cell_index(i, j); }
  int x_face_index(int i, int j) const { return s.x_face_index(i, j); }
  int z_face_index(int i, int j) const { return s.z_face_index(i, j); }

  const FluidSolver& s;
  const int nx, nz;
  const double dx, dz, dt, nu, rho, g, side;
  const Eigen::VectorXd& old_eps;
  const FluidSolver::FaceVoidage& old_f;
  const FluidSolver::FaceVoidage& new_f;
  const Eigen::VectorXd& u;
  const Eigen::VectorXd& w;
  const Eigen::VectorXd& pn;  // p^n [Pa]
  const bool incremental;
  Eigen::VectorXd mu, mw;  // ε^n_f u^n on the x- and z-faces
};

// The Poisson operator's face coefficients with added mass: ε_f²/(ε_f + A/ρ) on the faces
// that carry it, ε_f elsewhere.
FluidSolver::FaceVoidage faces_with_inertia(const FluidSolver::FaceVoidage& new_f,
                                            const FluidSolver::FaceDrag& drag, double rho) {
  FluidSolver::FaceVoidage with_inertia;
  with_inertia = new_f;
  for (Eigen::Index f = 0; f < new_f.x.size(); ++f)
    if (drag.inertia_x[f] > 0.0)
      with_inertia.x[f] = new_f.x[f] * new_f.x[f] / (new_f.x[f] + drag.inertia_x[f] / rho);
  for (Eigen::Index f = 0; f < new_f.z.size(); ++f)
    if (drag.inertia_z[f] > 0.0)
      with_inertia.z[f] = new_f.z[f] * new_f.z[f] / (new_f.z[f] + drag.inertia_z[f] / rho);
  return with_inertia;
}

}  // namespace

double viscous_time_step_bound(const FluidParameters& p) {
  const double dx = p.cell_width, dz = p.cell_height;
  return 1.0 / (2.0 * kinematic_viscosity(p) * (1.0 / (dx * dx) + 1.0 / (dz * dz)));
}

double advective_time_step_bound(const FluidParameters& p, double speed) {
  const double dx = p.cell_width, dz = p.cell_height;
  return 1.0 / (2.0 * kinematic_viscosity(p) * (1.0 / (dx * dx) + 1.0 / (dz * dz)) +
                speed * (1.0 / dx + 1.0 / dz));
}

FluidSolver::FluidSolver(const FluidParameters& params,
                         const Eigen::Ref<const Eigen::VectorXd>& initial_voidage)
    : params_(params) {
  validate(params_);
  check_voidage(initial_voidage, "initial_voidage");
  const int nx = params_.cells_x, nz = params_.cells_z;
  voidage_ = initial_voidage;
  faces_ = faces_from_cells(voidage_);
  x_velocity_ = Eigen::VectorXd::Zero((nx + 1) * nz);
  z_velocity_.resize(nx * (nz + 1));
  for (int j = 0; j <= nz; ++j)
    for (int i = 0; i < nx; ++i)
      z_velocity_[z_face_index(i, j)] = params_.superficial_velocity / faces_.z[z_face_index(i, j)];
  pressure_ = Eigen::VectorXd::Zero(nx * nz);

  // The five-point pattern, fixed for the solver's life: values come from assemble_poisson.
  std::vector<Eigen::Triplet<double>> pattern;
  pattern.reserve(5 * nx * nz);
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = cell_index(i, j);
      pattern.emplace_back(c, c, 1.0);
      if (i > 0) pattern.emplace_back(c, cell_index(i - 1, j), 0.0);
      if (i + 1 < nx) pattern.emplace_back(c, cell_index(i + 1, j), 0.0);
      if (j > 0) pattern.emplace_back(c, cell_index(i, j - 1), 0.0);
      if (j + 1 < nz) pattern.emplace_back(c, cell_index(i, j + 1), 0.0);
    }
  poisson_matrix_.resize(nx * nz, nx * nz);
  poisson_matrix_.setFromTriplets(pattern.begin(), pattern.end());
  poisson_matrix_.makeCompressed();
  poisson_solver_.analyzePattern(poisson_matrix_);
  ++poisson_statistics_.symbolic_analyses;
  assemble_poisson(faces_);
}

void FluidSolver::check_voidage(const Eigen::Ref<const Eigen::VectorXd>& voidage,
                                const std::string& name) const {
  const Eigen::Index cells = Eigen::Index(params_.cells_x) * params_.cells_z;
  if (voidage.size() != cells)
    throw InputError("FluidSolver: " + name + " has " + std::to_string(voidage.size()) +
                     " values, the grid has nx nz = " + std::to_string(cells) + " cells");
  for (Eigen::Index c = 0; c < cells; ++c)
    if (!(voidage[c] > 0.0 && voidage[c] <= 1.0))
      throw InputError("FluidSolver: " + name + "[" + std::to_string(c) +
                       "] (cell i = " + std::to_string(c % params_.cells_x) +
                       ", j = " + std::to_string(c / params_.cells_x) +
                       ") = " + format(voidage[c]) + ": the voidage must be in (0, 1]");
}

FluidSolver::FaceVoidage FluidSolver::faces_from_cells(const Eigen::VectorXd& voidage) const {
  const int nx = params_.cells_x, nz = params_.cells_z;
  FaceVoidage f{Eigen::VectorXd((nx + 1) * nz), Eigen::VectorXd(nx * (nz + 1))};
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i <= nx; ++i)
      f.x[x_face_index(i, j)] =
          i == 0    ? voidage[cell_index(0, j)]
          : i == nx ? voidage[cell_index(nx - 1, j)]
                    : 0.5 * (voidage[cell_index(i - 1, j)] + voidage[cell_index(i, j)]);
  for (int j = 0; j <= nz; ++j)
    for (int i = 0; i < nx; ++i)
      f.z[z_face_index(i, j)] =
          j == 0    ? voidage[cell_index(i, 0)]
          : j == nz ? voidage[cell_index(i, nz - 1)]
                    : 0.5 * (voidage[cell_index(i, j - 1)] + voidage[cell_index(i, j)]);
  return f;
}

FluidSolver::FaceVoidage FluidSolver::faces_for(const Eigen::VectorXd& voidage,
                                                const FaceVoidage* interior) const {
  FaceVoidage f = faces_from_cells(voidage);
  if (interior == nullptr) return f;
  const int nx = params_.cells_x, nz = params_.cells_z;
  if (interior->x.size() != f.x.size() || interior->z.size() != f.z.size())
    throw InputError("FluidSolver: the face voidages have " + std::to_string(interior->x.size()) +
                     "/" + std::to_string(interior->z.size()) + " values, the grid has " +
                     std::to_string(f.x.size()) + " x-faces and " + std::to_string(f.z.size()) +
                     " z-faces");
  auto check = [&](double e, const char* kind, int i, int j) {
    if (!(e > 0.0 && e <= 1.0))
      throw InputError(std::string("FluidSolver: the voidage of ") + kind +
                       " (i = " + std::to_string(i) + ", j = " + std::to_string(j) +
                       ") = " + format(e) + ": it must be in (0, 1]");
    return e;
  };
  for (int j = 0; j < nz; ++j)
    for (int i = 1; i < nx; ++i)
      f.x[x_face_index(i, j)] = check(interior->x[x_face_index(i, j)], "x-face", i, j);
  for (int j = 1; j < nz; ++j)
    for (int i = 0; i < nx; ++i)
      f.z[z_face_index(i, j)] = check(interior->z[z_face_index(i, j)], "z-face", i, j);
  return f;
}

void FluidSolver::assemble_poisson(const FaceVoidage& faces) {
  // Rows of −∇·(ε_f ∇φ): Neumann faces (walls, inlet) carry no term; the outlet face is
  // Dirichlet φ = 0 at distance dz/2, hence 2 ε_f / dz².
  const int nx = params_.cells_x, nz = params_.cells_z;
  const double ax = 1.0 / (params_.cell_width * params_.cell_width);
  const double az = 1.0 / (params_.cell_height * params_.cell_height);
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = cell_index(i, j);
      double diagonal = 0.0;
      auto couple = [&](int neighbour, double weight) {
        poisson_matrix_.coeffRef(c, neighbour) = -weight;
        diagonal += weight;
      };
      if (i > 0) couple(cell_index(i - 1, j), ax * faces.x[x_face_index(i, j)]);
      if (i + 1 < nx) couple(cell_index(i + 1, j), ax * faces.x[x_face_index(i + 1, j)]);
      if (j > 0) couple(cell_index(i, j - 1), az * faces.z[z_face_index(i, j)]);
      if (j + 1 < nz) couple(cell_index(i, j + 1), az * faces.z[z_face_index(i, j + 1)]);
      if (j + 1 == nz) diagonal += 2.0 * az * faces.z[z_face_index(i, nz)];
      poisson_matrix_.coeffRef(c, c) = diagonal;
    }
  poisson_solver_.factorize(poisson_matrix_);
  if (poisson_solver_.info() != Eigen::Success)
    throw NumericalError("FluidSolver: the pressure Poisson factorisation failed (Eigen info " +
                         std::to_string(int(poisson_solver_.info())) + ")");
  ++poisson_statistics_.numeric_factorisations;
  factorised_faces_ = faces;
}

void FluidSolver::step() {
  const Eigen::VectorXd same = voidage_;
  step(same, Eigen::VectorXd::Zero(x_velocity_.size()), Eigen::VectorXd::Zero(z_velocity_.size()));
}

void FluidSolver::step(const Eigen::Ref<const Eigen::VectorXd>& next_voidage,
                       const Eigen::Ref<const Eigen::VectorXd>& drag_x,
                       const Eigen::Ref<const Eigen::VectorXd>& drag_z) {
  if (drag_x.size() != x_velocity_.size() || drag_z.size() != z_velocity_.size())
    throw InputError("FluidSolver: drag_x/drag_z have " + std::to_string(drag_x.size()) + "/" +
                     std::to_string(drag_z.size()) +
                     " values, the grid has (nx+1) nz = " + std::to_string(x_velocity_.size()) +
                     " x-faces and nx (nz+1) = " + std::to_string(z_velocity_.size()) + " z-faces");
  FaceDrag explicit_drag{Eigen::VectorXd::Zero(drag_x.size()),
                         Eigen::VectorXd::Zero(drag_z.size()),
                         -drag_x,
                         -drag_z,
                         {},
                         {}};
  step(next_voidage, explicit_drag, nullptr);
}

void FluidSolver::restore(const State& s) {
  const Eigen::Index cells = Eigen::Index(params_.cells_x) * params_.cells_z;
  if (s.voidage.size() != cells || s.x_velocity.size() != x_velocity_.size() ||
      s.z_velocity.size() != z_velocity_.size() || s.pressure.size() != cells)
    throw InputError("FluidSolver::restore: the state's field sizes do not match the grid " +
                     std::to_string(params_.cells_x) + " x " + std::to_string(params_.cells_z));
  check_voidage(s.voidage, "restored voidage");
  voidage_ = s.voidage;
  x_velocity_ = s.x_velocity;
  z_velocity_ = s.z_velocity;
  pressure_ = s.pressure;
  time_ = s.time;
  steps_ = s.steps;
  const FaceVoidage given = s.faces();
  faces_ = faces_for(voidage_, s.face_x.size() > 0 ? &given : nullptr);
  if (!same_faces(faces_, factorised_faces_)) assemble_poisson(faces_);
}

void FluidSolver::step(const Eigen::Ref<const Eigen::VectorXd>& next_voidage, const FaceDrag& drag,
                       const FaceVoidage* next_faces) {
  check_voidage(next_voidage, "next_voidage");
  if (drag.coefficient_x.size() != x_velocity_.size() ||
      drag.momentum_x.size() != x_velocity_.size() ||
      drag.coefficient_z.size() != z_velocity_.size() ||
      drag.momentum_z.size() != z_velocity_.size())
    throw InputError("FluidSolver: the face drag fields have " +
                     std::to_string(drag.coefficient_x.size()) + "/" +
                     std::to_string(drag.coefficient_z.size()) +
                     " values, the grid has (nx+1) nz = " + std::to_string(x_velocity_.size()) +
                     " x-faces and nx (nz+1) = " + std::to_string(z_velocity_.size()) + " z-faces");
  const bool inertia = drag.inertia_x.size() > 0 || drag.inertia_z.size() > 0;
  if (inertia &&
      (drag.inertia_x.size() != x_velocity_.size() || drag.inertia_z.size() != z_velocity_.size()))
    throw InputError(
        "FluidSolver: the face inertia fields have " + std::to_string(drag.inertia_x.size()) + "/" +
        std::to_string(drag.inertia_z.size()) + " values, the grid " +
        std::to_string(x_velocity_.size()) + "/" + std::to_string(z_velocity_.size()) + " faces");

  check_advective_bound();
  const Eigen::VectorXd new_eps = next_voidage;
  const FaceVoidage new_f = faces_for(new_eps, next_faces);
  const int nx = params_.cells_x, nz = params_.cells_z;
  const double dt = params_.time_step;
  const double rho = params_.suspension.fluid_density;

  Eigen::VectorXd flux_x = Eigen::VectorXd::Zero(x_velocity_.size());  // ε^{n+1}_f u* on x-faces
  Eigen::VectorXd flux_z = Eigen::VectorXd::Zero(z_velocity_.size());  // ε^{n+1}_f w* on z-faces
  {
    const Predictor predictor(*this, new_f);
    predictor.x_momentum(drag, inertia, flux_x);
    predictor.z_momentum(drag, inertia, flux_z);
  }
  drag_velocity_x_ = Eigen::VectorXd::Zero(x_velocity_.size());
  drag_velocity_z_ = Eigen::VectorXd::Zero(z_velocity_.size());
  for (int j = 0; j < nz; ++j)
    for (int i = 1; i < nx; ++i)
      drag_velocity_x_[x_face_index(i, j)] =
          flux_x[x_face_index(i, j)] / new_f.x[x_face_index(i, j)];
  for (int j = 1; j < nz; ++j)
    for (int i = 0; i < nx; ++i)
      drag_velocity_z_[z_face_index(i, j)] =
          flux_z[z_face_index(i, j)] / new_f.z[z_face_index(i, j)];
  // Inlet: ε w = U. Outlet: ∂w*/∂z = 0, then projected like any interior face.
  for (int i = 0; i < nx; ++i) {
    flux_z[z_face_index(i, 0)] = params_.superficial_velocity;
    const double w_below = flux_z[z_face_index(i, nz - 1)] / new_f.z[z_face_index(i, nz - 1)];
    flux_z[z_face_index(i, nz)] = new_f.z[z_face_index(i, nz)] * w_below;
  }
  const FaceVoidage with_inertia = inertia ? faces_with_inertia(new_f, drag, rho) : FaceVoidage();
  const FaceVoidage& kappa = inertia ? with_inertia : new_f;
  const Eigen::VectorXd phi = solve_pressure_poisson(kappa, flux_x, flux_z, new_eps);
  project(phi, kappa, new_f, new_eps, flux_x, flux_z);

  const Eigen::VectorXd previous = voidage_;
  voidage_ = new_eps;
  faces_ = new_f;
  if (params_.incremental_projection)
    pressure_ += rho * phi;  // p^{n+1} = p^n + ρ δφ
  else
    pressure_ = rho * phi;
  time_ += dt;
  ++steps_;
  mass_residual_ = mass_residual(previous);
}

// The explicit hybrid predictor's advective bound at the current velocity (NumericalError
// naming the worst face).
void FluidSolver::check_advective_bound() const {
  const int nx = params_.cells_x;
  const double dx = params_.cell_width, dz = params_.cell_height, dt = params_.time_step;
  const double nu = kinematic_viscosity(params_);
  Eigen::Index at_u = 0, at_w = 0;
  const double umax = x_velocity_.cwiseAbs().maxCoeff(&at_u);
  const double wmax = z_velocity_.cwiseAbs().maxCoeff(&at_w);
  const double rate = 2.0 * nu * (1.0 / (dx * dx) + 1.0 / (dz * dz)) + umax / dx + wmax / dz;
  if (!std::isfinite(rate) || dt * rate > 1.0) {
    const bool w_worse = wmax / dz >= umax / dx;
    const Eigen::Index at = w_worse ? at_w : at_u;
    const int row = w_worse ? nx : nx + 1;
    throw NumericalError(
        "FluidSolver: at t = " + format(time_) + " s the velocity (|u| = " + format(umax) +
        ", |w| = " + format(wmax) + " m/s, largest at the " + (w_worse ? "z" : "x") +
        "-face i = " + std::to_string(at % row) + ", j = " + std::to_string(at / row) +
        ") breaks the advective bound of the explicit hybrid predictor: dt = " + format(dt) +
        " s > 1/(2 nu (1/dx^2 + 1/dz^2) + |u|/dx + |w|/dz) = " + format(1.0 / rate) +
        " s; reduce the fluid time step (or enlarge the cells)");
  }
}

// Pressure Poisson: −∇·(κ_f ∇φ) = −[∇·(ε_f u*) + ∂ε/∂t] / dt, κ_f = ε_f (with added
// mass ε_f²/(ε_f + A/ρ) on the faces that carry it).
Eigen::VectorXd FluidSolver::solve_pressure_poisson(const FaceVoidage& kappa,
                                                    const Eigen::VectorXd& flux_x,
                                                    const Eigen::VectorXd& flux_z,
                                                    const Eigen::VectorXd& new_eps) {
  const int nx = params_.cells_x, nz = params_.cells_z;
  const double dx = params_.cell_width, dz = params_.cell_height, dt = params_.time_step;
  const Eigen::VectorXd& old_eps = voidage_;
  if (!same_faces(kappa, factorised_faces_)) assemble_poisson(kappa);
  Eigen::VectorXd rhs(nx * nz);
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = cell_index(i, j);
      const double divergence = (flux_x[x_face_index(i + 1, j)] - flux_x[x_face_index(i, j)]) / dx +
                                (flux_z[z_face_index(i, j + 1)] - flux_z[z_face_index(i, j)]) / dz;
      rhs[c] = -(divergence + (new_eps[c] - old_eps[c]) / dt) / dt;
    }
  const Eigen::VectorXd phi = poisson_solver_.solve(rhs);
  ++poisson_statistics_.solves;
  if (poisson_solver_.info() != Eigen::Success || !phi.allFinite())
    throw NumericalError("FluidSolver: the pressure Poisson solve failed at t = " + format(time_));
  return phi;
}

// Correction with the same face gradients as the operator, then u = (ε u)/ε_f.
void FluidSolver::project(const Eigen::VectorXd& phi, const FaceVoidage& kappa,
                          const FaceVoidage& new_f, const Eigen::VectorXd& new_eps,
                          Eigen::VectorXd& flux_x, Eigen::VectorXd& flux_z) {
  const int nx = params_.cells_x, nz = params_.cells_z;
  const double dx = params_.cell_width, dz = params_.cell_height, dt = params_.time_step;
  for (int j = 0; j < nz; ++j)
    for (int i = 1; i < nx; ++i) {
      const int f = x_face_index(i, j);
      const double eps_f = new_f.x[x_face_index(i, j)];
      flux_x[f] -= dt * kappa.x[f] * (phi[cell_index(i, j)] - phi[cell_index(i - 1, j)]) / dx;
      x_velocity_[f] = flux_x[f] / eps_f;
    }
  for (int j = 1; j <= nz; ++j)
    for (int i = 0; i < nx; ++i) {
      const int f = z_face_index(i, j);
      const double eps_f = new_f.z[z_face_index(i, j)];
      const double above = j == nz ? -phi[cell_index(i, nz - 1)] / (0.5 * dz)
                                   : (phi[cell_index(i, j)] - phi[cell_index(i, j - 1)]) / dz;
      flux_z[f] -= dt * kappa.z[f] * above;
      z_velocity_[f] = flux_z[f] / eps_f;
    }
  for (int i = 0; i < nx; ++i)
    z_velocity_[z_face_index(i, 0)] = params_.superficial_velocity / new_eps[cell_index(i, 0)];
}

double FluidSolver::mass_residual(const Eigen::Ref<const Eigen::VectorXd>& previous_voidage) const {
  const int nx = params_.cells_x, nz = params_.cells_z;
  const double dx = params_.cell_width, dz = params_.cell_height, dt = params_.time_step;
  double worst = 0.0;
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      const double divergence =
          (faces_.x[x_face_index(i + 1, j)] * x_velocity_[x_face_index(i + 1, j)] -
           faces_.x[x_face_index(i, j)] * x_velocity_[x_face_index(i, j)]) /
              dx +
          (faces_.z[z_face_index(i, j + 1)] * z_velocity_[z_face_index(i, j + 1)] -
           faces_.z[z_face_index(i, j)] * z_velocity_[z_face_index(i, j)]) /
              dz;
      const int c = cell_index(i, j);
      worst = std::max(worst, std::abs((voidage_[c] - previous_voidage[c]) / dt + divergence));
    }
  return worst;
}

}  // namespace voidwave::dem
