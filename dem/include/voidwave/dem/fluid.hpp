// The volume-averaged fluid of model A on its own (PHYSICS.md §4, seed eq. 12–13), 2D x–z:
//
//   ∂ε/∂t + ∇·(εu) = 0,
//   ρ_f [∂(εu)/∂t + ∇·(εuu)] = −ε∇p + ∇·(μ_f ε∇u) + ρ_f ε g − F,
//
// with the voidage ε(x, z, t) and the drag source F [N/m³] (the reaction of the particle
// forces, PHYSICS.md §3) given as input fields; the CFD-DEM coupling (issue 5) will provide
// them. g = (0, −g).
//
// Grid: a MAC (staggered) grid of nx × nz uniform cells dx × dz on [0, nx dx] × [0, nz dz];
// ε and p at cell centres, the x-velocity u on the vertical faces, the z-velocity w on the
// horizontal faces. Boundaries: side walls x = 0 and x = nx dx with u = 0 and w no-slip
// (w = 0) or free-slip (∂w/∂x = 0); uniform superficial inflow U through z = 0 (εw = U,
// u = 0); outflow at z = nz dz (zero normal gradient of u and w, reference pressure p = 0).
//
// Time step (projection method, incremental: van Kan 1986):
//   1. predictor, explicit (forward Euler) in advection (conservative fluxes of εuu with
//      the hybrid scheme: central where the cell Péclet number |εu|Δ/ν ≤ 2, upwind
//      where it is larger, as in the seed's liquid beds, Pe ≈ 100), viscous term, gravity,
//      the old pressure gradient and the old voidage; the coupling's drag semi-implicit
//      (step with FaceDrag):
//        ε^{n+1}_f u* = ε^n_f u^n + dt [−∇·(ε^n u^n u^n) + ν ∇·(ε^n ∇u^n) + ε^n_f g
//                                       − ε^{n+1}_f ∇p^n/ρ_f − F/ρ_f],
//      ν = μ_f/ρ_f, ε_f the face voidage (mean of the two cells, a boundary face its cell's,
//      or given by the coupling). With the old pressure gradient in it, u* differs from
//      u^{n+1} by dt ∇(p^{n+1} − p^n) only, so the drag the coupling evaluates at u* is the
//      drag at the new velocity to O(dt²); without it (Chorin's non-incremental form, used
//      before 2026-12-15, FluidParameters::incremental_projection = false) u* lagged
//      u^{n+1} by dt |∂p/∂z|/ρ_f over (1 + dt β/(ρ_f ε)), about 1 cm/s in the seed bed at
//      dt = 5e-4 s (|∂p/∂z| = ρ_f g + φ Δρ g/ε ≈ 2.1 ρ_f g), a fifth of the slip, and the
//      beds came out 5–8 % denser (results/cfd-dem-homogeneity/);
//   2. ε-weighted pressure Poisson for the increment φ = (p^{n+1} − p^n)/ρ_f:
//        ∇·(ε^{n+1}_f ∇φ) = [∇·(ε^{n+1}_f u*) + (ε^{n+1} − ε^n)/dt] / dt,
//      Neumann on walls and inlet, Dirichlet φ = 0 on the outlet face; solved with Eigen's
//      SimplicialLDLT, whose symbolic analysis (AMD ordering, elimination tree) is done
//      once at construction and reused: a new voidage only refactorises numerically, an
//      unchanged one not at all;
//   3. correction ε^{n+1}_f u^{n+1} = ε^{n+1}_f u* − dt ε^{n+1}_f ∇φ, so that the discrete
//      ∂ε/∂t + ∇·(εu) = 0 holds to the direct solver's round-off in every cell.
//
// Stability of the explicit predictor (forward Euler, upwind-limited advection and central
// diffusion):
//   viscous:   dt ≤ 1 / (2ν (1/dx² + 1/dz²))                          — at construction;
//   advective: dt ≤ 1 / (2ν (1/dx² + 1/dz²) + |u|/dx + |w|/dz)        — at construction
//              with the inflow speed U in both directions and at every step with the
//              current velocity (NumericalError naming the face).
// Both are the uniform-ε bounds: a non-uniform ε changes the viscous one by the ratio of
// corner to face voidage (a few per cent for the smoothed fields of PHYSICS.md §4), so
// keep a margin below them. For the seed grid (cells 2.5 mm, water) the viscous bound is
// 1.6 s and the advective one 0.024 s at w = 0.1 m/s.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cstdint>
#include <string>

#include "voidwave/common/properties.hpp"

namespace voidwave::dem {

enum class SideWallCondition { no_slip, free_slip };

// SI units on every field. Defaults: the seed channel (2 cm × 20 cm, water) on cells of
// 2.5 d with d = 1 mm (PHYSICS.md §4: cells ≥ 2–3 d), fluidized at U = 0.030 m/s.
struct FluidParameters {
  Suspension suspension{};              // ρ_f and μ_f are used (PHYSICS.md §1)
  int cells_x = 8;                      // nx [-], ≥ 1
  int cells_z = 80;                     // nz [-], ≥ 1
  double cell_width = 2.5e-3;           // dx [m], > 0
  double cell_height = 2.5e-3;          // dz [m], > 0
  double superficial_velocity = 0.030;  // U [m/s] through the bottom, ≥ 0
  SideWallCondition side_walls = SideWallCondition::no_slip;
  double time_step = 1.0e-4;  // dt [s], > 0 and within both stability bounds
  double gravity = kGravity;  // g [m/s²] along −z, ≥ 0
  // The old pressure gradient in the predictor (incremental projection, the default);
  // false: Chorin's non-incremental form, which the runs before 2026-12-15 used.
  bool incremental_projection = true;
};

// The two bounds of the explicit predictor for these parameters [s] (header comment).
double viscous_time_step_bound(const FluidParameters& p);
double advective_time_step_bound(const FluidParameters& p, double speed);  // speed [m/s]

struct PoissonStatistics {
  std::int64_t symbolic_analyses = 0;       // sparsity pattern analysed (once)
  std::int64_t numeric_factorisations = 0;  // one per change of the voidage
  std::int64_t solves = 0;                  // one per step
};

class FluidSolver {
 public:
  // initial_voidage: ε per cell, index i + nx j (i across, j up), each in (0, 1].
  // Starts from the plug flow u = 0, εw = U. Throws InputError naming the field, its value
  // and the rule broken.
  FluidSolver(const FluidParameters& params,
              const Eigen::Ref<const Eigen::VectorXd>& initial_voidage);

  // One step dt to the new voidage ε^{n+1} (per cell) with the drag source F [N/m³] on the
  // faces: drag_x on the x-faces (index i + (nx+1) j, i = 0..nx), drag_z on the z-faces
  // (index i + nx j, j = 0..nz). Values on faces whose velocity is prescribed (side walls,
  // inlet, outlet) are ignored: the coupling deposits onto interior faces. Throws
  // InputError for fields of the wrong size or a voidage outside (0, 1], NumericalError
  // when the current velocity breaks the advective bound.
  void step(const Eigen::Ref<const Eigen::VectorXd>& next_voidage,
            const Eigen::Ref<const Eigen::VectorXd>& drag_x,
            const Eigen::Ref<const Eigen::VectorXd>& drag_z);
  void step();  // same voidage, no drag

  // Semi-implicit drag (the CFD-DEM coupling, dem/coupling.hpp): the momentum source on a
  // face is −(β u* − m) [N/m³] with the face's drag coefficient β ≥ 0 [kg/(m³ s)] and
  // particle momentum term m = Σ β_p v_p / V [N/m³], taken at the predicted velocity u*
  // (implicit in the predictor: ε^{n+1}_f u* (1 + dt β/(ρ_f ε^{n+1}_f)) = … + dt m/ρ_f), so
  // the drag relaxation time ρ_f ε/β does not limit dt. The explicit step above is β = 0,
  // m = −F. The u* of the last step (drag_velocity_x/_z) is what the coupling gives back
  // to the particles, so that the exchange is equal and opposite to round-off.
  //
  // Added mass (optional, coupling.hpp): the particles' added mass per volume A = Σ m_a w/V
  // [kg/m³] on each face adds to the fluid's inertia, implicit in the predictor and in the
  // projection: (ρ ε^{n+1}_f u* − ρ ε^n_f u^n + A (u* − u^n))/dt = …, and the correction
  // ε_f u^{n+1} = ε_f u* − dt ε_f²/(ε_f + A/ρ) ∇φ (the Poisson operator's face coefficient
  // becomes ε_f²/(ε_f + A/ρ)). The fluid thus takes −A (u^{n+1} − u^n)/dt, which the coupling
  // gives the particles back. Explicit, this exchange is unstable where C φ/ε² > 1 (a period-2
  // oscillation of the fluid: the added-mass instability of partitioned coupling). Empty
  // inertia fields: none.
  struct FaceDrag {
    Eigen::VectorXd coefficient_x, coefficient_z;  // β on x-faces / z-faces [kg/(m³ s)]
    Eigen::VectorXd momentum_x, momentum_z;        // m on x-faces / z-faces [N/m³]
    Eigen::VectorXd inertia_x, inertia_z;          // A on x-faces / z-faces [kg/m³]; optional
  };
  //
  // Face voidages: by default the mean of the two cells (a boundary face takes its cell's).
  // The coupling passes its own for the interior faces (the particle volume deposited with
  // the face weights it uses for the pressure force), so that at every face the fluid's ε_f
  // and the particles' solid fraction add up to one: the pressure forces on fluid and
  // particles then sum to −∇p exactly, and the bed's pressure drop is its weight.
  struct FaceVoidage {
    Eigen::VectorXd x, z;  // per x-face / z-face; only the interior faces are read
  };
  void step(const Eigen::Ref<const Eigen::VectorXd>& next_voidage, const FaceDrag& drag,
            const FaceVoidage* next_faces = nullptr);
  const FaceVoidage& face_voidage() const { return faces_; }
  const Eigen::VectorXd& drag_velocity_x() const { return drag_velocity_x_; }  // u* [m/s]
  const Eigen::VectorXd& drag_velocity_z() const { return drag_velocity_z_; }  // w* [m/s]

  // The complete dynamic state (checkpoints): restoring it continues bitwise identically.
  struct State {
    Eigen::VectorXd voidage, x_velocity, z_velocity, pressure;
    double time = 0.0;
    std::int64_t steps = 0;
    Eigen::VectorXd face_x, face_z;  // face voidages; empty: from the cells
    FaceVoidage faces() const { return {face_x, face_z}; }
  };
  State state() const {
    return {voidage_, x_velocity_, z_velocity_, pressure_, time_, steps_, faces_.x, faces_.z};
  }
  void restore(const State& s);

  const FluidParameters& parameters() const { return params_; }
  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }

  int cell_index(int i, int j) const { return i + params_.cells_x * j; }
  int x_face_index(int i, int j) const { return i + (params_.cells_x + 1) * j; }
  int z_face_index(int i, int j) const { return i + params_.cells_x * j; }

  const Eigen::VectorXd& voidage() const { return voidage_; }        // ε per cell [-]
  const Eigen::VectorXd& x_velocity() const { return x_velocity_; }  // u per x-face [m/s]
  const Eigen::VectorXd& z_velocity() const { return z_velocity_; }  // w per z-face [m/s]
  const Eigen::VectorXd& pressure() const { return pressure_; }      // p per cell [Pa]

  // max over cells of |(ε^{n+1} − ε^n)/dt + ∇·(ε^{n+1} u^{n+1})| after the last step [1/s]:
  // the discrete mass balance, round-off after the projection.
  double mass_residual() const { return mass_residual_; }
  // The same balance for the current state and a given previous voidage (per cell).
  double mass_residual(const Eigen::Ref<const Eigen::VectorXd>& previous_voidage) const;

  const PoissonStatistics& poisson_statistics() const { return poisson_statistics_; }

 private:
  void check_voidage(const Eigen::Ref<const Eigen::VectorXd>& voidage,
                     const std::string& name) const;
  void assemble_poisson(const FaceVoidage& faces);
  FaceVoidage faces_from_cells(const Eigen::VectorXd& voidage) const;
  FaceVoidage faces_for(const Eigen::VectorXd& voidage, const FaceVoidage* interior) const;
  // The steps of step() besides the predictor (fluid.cpp's Predictor): the advective bound
  // at the current velocity, the pressure Poisson solve for the predicted fluxes, the
  // projection.
  void check_advective_bound() const;
  Eigen::VectorXd solve_pressure_poisson(const FaceVoidage& kappa, const Eigen::VectorXd& flux_x,
                                         const Eigen::VectorXd& flux_z,
                                         const Eigen::VectorXd& new_eps);
  void project(const Eigen::VectorXd& phi, const FaceVoidage& kappa, const FaceVoidage& new_f,
               const Eigen::VectorXd& new_eps, Eigen::VectorXd& flux_x, Eigen::VectorXd& flux_z);

  FluidParameters params_;
  Eigen::VectorXd voidage_;
  FaceVoidage faces_;
  Eigen::VectorXd x_velocity_;
  Eigen::VectorXd z_velocity_;
  Eigen::VectorXd pressure_;
  Eigen::VectorXd drag_velocity_x_, drag_velocity_z_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  double mass_residual_ = 0.0;

  // −∇·(ε_f ∇·), symmetric positive definite (Dirichlet outlet); pattern fixed at construction.
  Eigen::SparseMatrix<double> poisson_matrix_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> poisson_solver_;
  FaceVoidage factorised_faces_;  // the face voidages of the current numeric factorisation
  PoissonStatistics poisson_statistics_;
};

}  // namespace voidwave::dem
