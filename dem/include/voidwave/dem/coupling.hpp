// CFD-DEM coupling of model A (PHYSICS.md §3–§4, seed eq. 12–13): the DEM bed of
// DemSystem and the volume-averaged fluid of FluidSolver exchange the voidage, the Di
// Felice drag and the pressure-gradient force.
//
// Voidage (PHYSICS.md §4). Each particle's volume V_p is spread over the fluid cells by a
// smooth, compact kernel, the tensor product of two 1D triweight kernels
//   K(s) = 35/(32 h) (1 − s²/h²)³, |s| < h,  h = 3 σ  (standard deviation σ, the scene's
//   fluid.smoothing_width),
// integrated exactly over each cell (its primitive is a polynomial), reflected at the side
// walls, at the piston (a wall for the particles: no particle volume below it) and at the
// top of the grid, so that no volume leaves the bed, and
// normalised so that the weights of a particle sum to one to round-off:
//   φ_c = Σ_p V_p w_pc / (Δx Δz W),  ε_c = 1 − φ_c  (slab depth W).
// The kernel is C² in the particle position, so ε is continuous in time and the ∂ε/∂t term
// of the pressure equation stays (no centre counting, no dropped term). The fluid's face
// voidages are deposited the same way with the face weights below (not averaged from the
// cells), so that fluid and particle volume fractions add to one on every face where the
// pressure gradient acts: the two pressure forces then sum to −∇p exactly, and a steady
// bed's pressure drop is its buoyant weight (tests/dem/coupling_test.cpp).
//
// Interpolation and deposition use the same weights. For the face velocities the control
// volumes are the staggered cells around the interior faces (the faces whose velocity is
// solved), so a particle's face weights w_pf also sum to one. The fluid velocity at a
// particle is u_p = Σ_f w_pf u_f, the voidage ε_p = Σ_c w_pc ε_c.
//
// Forces on particle p (PHYSICS.md §3), in the slab of depth W:
//   drag       F_p = β_p (u*_p − v_p),  β_p = |F_d(ε_p, |u_r|)| / |u_r| (Di Felice,
//              common/drag.hpp, with the slip u_r = u_p − v_p of the fluid state before
//              the step), u*_p the predicted fluid velocity at which the fluid took the
//              reaction;
//   pressure   −V_p ∇p, ∇p interpolated from the face gradients of the projection's p
//              (which holds the hydrostatic part: the buoyancy is in it);
//   optional (PHYSICS.md §3, common/fluid_forces.hpp), from the fluid state u^n before the
//   step, held over the next N DEM steps like the rest:
//   added mass m_a (D_f u/Dt − dv/dt), m_a = C ρ_f V_p/ε_p (closures.added_mass = C):
//              the −m_a dv/dt part is implicit, an inertia m + m_a in the DEM's
//              translation (DemSystem::set_external_forces); the m_a D_f u/Dt part with
//              D_f u/Dt = (u_p(u^{n+1}) − u_p(u^n))/dt_f + (u_p·∇)u^n at the particle, its
//              ∂u/∂t implicit in the fluid step, whose inertia gains A = Σ m_a w/V_c per face
//              (fluid.hpp; explicit, it is unstable where C φ/ε² > 1);
//   lift       Saffman–Mei (fluid.saffman_lift), with the vorticity ω_y = ∂u_x/∂z − ∂u_z/∂x
//              at the particle.
//   The velocity gradients: ∂u_x/∂x, ∂u_z/∂z on the cells, ∂u_x/∂z, ∂u_z/∂x on the interior
//   grid nodes (both exact differences of the MAC faces), interpolated with the cell and the
//   face weights (a node sits on an x-face column and a z-face row).
// Reaction on the fluid per face: −(B_f u*_f − M_f) with B_f = Σ_p w_pf β_p / V_c and
// M_f = Σ_p w_pf β_p v_p / V_c (V_c = Δx Δz W), implicit in u* (fluid.hpp), so that
//   Σ_p F_p = Σ_f V_c (B_f u*_f − M_f)   to round-off at every fluid step
// (momentum_balance() returns both sides). The optional forces go to the fluid in the same
// step: −A (u^{n+1} − u^n)/dt_f implicitly, −(m_a (u·∇)u + F_L) as an explicit source, plus
// the impulse the implicit added mass took from the bead over the last fluid step,
// m_a (v^n − v^{n−1})/dt_f (a lag of one fluid step, impulse for impulse).
//
// Time stepping (sub-cycling). One fluid step of dt_f = N dt_DEM per N DEM steps:
//   1. the DEM runs N steps with the fluid forces held (explicit for the particles:
//      stable for dt_f < 2 m_p/β_p, checked before and during the run);
//   2. the voidage ε^{n+1} from the moved particles; β_p from the moved particles and the
//      fluid velocity u^n;
//   3. the fluid step u^n → u^{n+1} with ε^n → ε^{n+1} and the semi-implicit drag;
//   4. the new forces from u*, p^{n+1}, held over the next N DEM steps.
// The fluid steps fall at the DEM steps k_0 + m N (k_0 the coupling start) whatever the
// caller's chunks, so a run split at any step boundary and a restarted run are bitwise
// identical to an uninterrupted one.
//
// Frames (PHYSICS.md §4): the grid is fixed in the lab with the inflow U through its bottom
// z_0 one cell below the piston's lowest position (liquid only); the piston is a wall for
// the particles only (and for their kernel).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "voidwave/common/properties.hpp"
#include "voidwave/dem/fluid.hpp"
#include "voidwave/dem/system.hpp"

namespace voidwave::dem {

struct CouplingParameters {
  FluidParameters fluid;                // grid, U, walls; fluid.time_step = substeps × dt_DEM
  double grid_bottom = 0.0;             // z_0: lab height of the grid's bottom (inflow) face [m]
  double slab_depth = 1.0e-3;           // W [m] (PHYSICS.md §4; default d)
  double smoothing_width = 2e-3;        // σ of the kernel [m] (support ±3σ)
  int substeps = 50;                    // N DEM steps per fluid step
  bool pressure_gradient_force = true;  // −V_p ∇p (model A); off only for tests
  double added_mass = 0.0;              // C (closures.added_mass; 0: none, model A)
  bool saffman_lift = false;            // Saffman–Mei lift (fluid.saffman_lift)
  // fluid.wall_kernel: false (reflected, the default): the kernel sits on the bead centre,
  // mirrored at the side walls: the exact bead volume per cell (PHYSICS.md §4), which
  // leaves out the walls' excluded layers (no centre within d/2 of a wall): centres spread
  // uniformly over [d/2, L − d/2] read the channel short of the core's solid fraction by a
  // width d, most of it in the wall columns (0.85 of the core at Δx = 2.5 d, σ = 2 d).
  // true (accessible): the kernel sits at x' = (x − d/2) L/(L − d), the centre mapped onto
  // [0, L], so such beads read uniform up to the walls; the same weights interpolate the
  // fluid to the bead (the exchange stays conservative), the total solid volume is unchanged.
  bool accessible_wall_kernel = false;
  // fluid.face_voidage: true (exact, the default): a face's voidage is the particle volume
  // in its own control volume (the boundary faces' half cells keep theirs); false
  // (interior-normalised): the face weights normalised over the interior faces, which moves
  // the volume of the wall half cells onto the first interior face (1.5× its solid
  // fraction with 8 columns, 2× with 2 columns: a negative face voidage on the seed's
  // 10 mm grid); it reproduces the runs made before 2026-12-17.
  bool exact_face_voidage = true;
  // fluid.voidage: false (slab, the default): the fluid's voidage is 1 − φ_slab of the
  // kernel deposition; true (mapped, PHYSICS.md §4 (b), common/voidage_map.hpp): the
  // fluid's cells and faces hold ε = 1 − φ_3D(φ_slab), each bead feels the drag at its
  // interpolated ε and −V_p ∇p, and its drag reaction on the fluid is weighted by
  // w = φ_3D/φ_slab at the bead, so that Σ_p w_p F_p is the fluid's source to round-off.
  bool mapped_voidage = false;
};

// Time split of a coupled run [s of wall clock].
struct CouplingTimers {
  double dem = 0.0;       // DemSystem::run
  double fluid = 0.0;     // FluidSolver::step (predictor, Poisson, projection)
  double coupling = 0.0;  // kernel weights, voidage, interpolation, drag, deposition
};

struct MomentumBalance {
  double particles_x = 0.0, particles_z = 0.0;  // Σ_p w_p F_p (drag; w_p = 1 but mapped) [N]
  double fluid_x = 0.0, fluid_z = 0.0;          // Σ_f V_c (B_f u*_f − M_f) [N]
  double pressure_z = 0.0;                      // Σ_p −V_p ∂p/∂z [N]
  // Optional forces: on the particles Σ_p (m_a D_f u/Dt + F_L) (explicit parts) and
  // Σ_p m_a (v^n − v^{n−1})/dt_f (the implicit part's impulse rate over the last step); the
  // fluid took their difference with the opposite sign.
  double extra_particles_x = 0.0, extra_particles_z = 0.0;          // [N]
  double implicit_added_mass_x = 0.0, implicit_added_mass_z = 0.0;  // [N]
  double extra_fluid_x = 0.0, extra_fluid_z = 0.0;                  // [N]
};

class CfdDemCoupling {
 public:
  // Builds the fluid on the voidage of the particles of `bed` (plug flow εw = U) and the
  // first forces (one fluid step at constant voidage), and sets them on `bed`. Throws
  // InputError for inconsistent parameters (a grid that does not cover the container, a
  // cell smaller than a particle, a zero smoothing width, a time step beyond the coupling
  // bound) naming the field, the value and the rule.
  CfdDemCoupling(DemSystem& bed, const CouplingParameters& params);

  // Restores the state written by serialize() for the same parameters (checkpoints);
  // `bed` must be the restored DemSystem. Throws InputError on a mismatch.
  CfdDemCoupling(DemSystem& bed, const CouplingParameters& params, const std::string& bytes);
  std::string serialize() const;

  // Advances the bed by `steps` DEM steps with a fluid step every `substeps`.
  // Throws NumericalError (fluid bounds, voidage, coupling bound) naming time, place and
  // fix; SimulationError from the DEM.
  void advance(DemSystem& bed, std::int64_t steps);

  const FluidSolver& fluid() const { return fluid_; }
  const CouplingParameters& parameters() const { return params_; }
  const CouplingTimers& timers() const { return timers_; }
  const MomentumBalance& momentum_balance() const { return balance_; }
  std::int64_t fluid_steps() const { return fluid_.steps(); }
  std::int64_t start_step() const { return start_step_; }
  double max_drag_stability_number() const { return max_stability_; }  // max dt_f β_p/m_p

  // Per-particle fluid force (drag + pressure gradient), id order [N], as set on the bed.
  const std::vector<double>& force_x() const { return force_x_; }
  const std::vector<double>& force_z() const { return force_z_; }
  const std::vector<double>& drag_x() const { return drag_x_; }
  const std::vector<double>& drag_z() const { return drag_z_; }
  // The optional forces (id order) [N]: explicit added mass m_a D_f u/Dt and lift; the
  // added mass m_a [kg] of each particle (empty without closures.added_mass).
  const std::vector<double>& added_mass_force_x() const { return am_x_; }
  const std::vector<double>& added_mass_force_z() const { return am_z_; }
  const std::vector<double>& lift_x() const { return lift_x_; }
  const std::vector<double>& lift_z() const { return lift_z_; }
  const std::vector<double>& added_mass() const { return added_mass_; }

  // The mean over a horizontal row j of the cell field (profiles).
  double row_mean(const Eigen::VectorXd& cells, int j) const;

 private:
  struct Weights1D {  // one particle's weights along one axis
    int first = 0, count = 0;
    double w[64];
    // Faces: the share of the kernel inside the interior faces' control volumes (the
    // weights w sum to one over them, for the momentum exchange; the volume deposited on
    // the faces is w × interior, the rest lies in the boundary faces' half cells). Cells: 1.
    double interior = 1.0;
  };
  struct ParticleWeights {
    Weights1D cx, fx, cz, fz;  // cells and faces in x; cells and faces in z
  };
  void validate(const DemSystem& bed) const;
  void set_constants(const DemSystem& bed);
  void compute_weights(const ParticleSet& p, double base);
  void axis_weights(double s, double low, double length, int cells, bool faces,
                    Weights1D& out) const;
  Eigen::VectorXd deposit_voidage(const ParticleSet& p) const;                // slab: 1 − φ_slab
  FluidSolver::FaceVoidage deposit_face_voidage(const ParticleSet& p) const;  // the fluid's
  // The fluid's voidage of a slab voidage (fluid.voidage; the identity for slab).
  double fluid_voidage(double slab_voidage) const;
  // One exchange (coupling_exchange.cpp), in the steps of "Time stepping" above; Exchange
  // holds its particle and face fields from step to step.
  struct Exchange;
  void exchange(DemSystem& bed);
  void check_solid_fraction(const DemSystem& bed, const Eigen::VectorXd& slab) const;
  // The per-particle passes take the scene's switches as template arguments, resolved once
  // per exchange (common/dispatch.hpp): fluid.voidage = mapped, the optional forces
  // (extras_on()), added mass, the pressure-gradient force.
  template <bool kMapped, bool kExtras>
  void particle_drag_coefficients(Exchange& x);
  template <bool kMapped, bool kExtras, bool kAddedMass>
  void deposit_reaction(const DemSystem& bed, Exchange& x);
  void step_fluid(const Exchange& x);
  void fluid_momentum_balance(const Exchange& x);
  template <bool kMapped, bool kExtras, bool kAddedMass, bool kPressureGradient>
  void particle_forces(const Exchange& x);
  // The optional forces from u^n at the particles (u_p, ε_p given): am_x_/am_z_, lift_x_/
  // lift_z_, the implicit added mass's impulse rate and the source on the fluid per
  // particle; then the history for the next exchange.
  void extra_forces(const ParticleSet& p, const std::vector<double>& ux_at,
                    const std::vector<double>& uz_at, const std::vector<double>& eps_at,
                    std::vector<double>& source_x, std::vector<double>& source_z);

  CouplingParameters params_;
  int threads_ = 1;  // the bed's OpenMP threads (per-particle passes; deposition is serial)
  FluidSolver fluid_;
  std::int64_t start_step_ = 0;
  double particle_volume_ = 0.0, particle_mass_ = 0.0, cell_volume_ = 0.0, half_width_ = 0.0;
  Suspension suspension_;
  std::vector<ParticleWeights> weights_;
  std::vector<double> beta_;             // β_p of the last exchange [kg/s]
  std::vector<double> reaction_weight_;  // w_p of the last exchange (mapped; else empty)
  std::vector<double> force_x_, force_z_, drag_x_, drag_z_;
  // Optional forces (extras_on()): the particles' velocity and added mass at the last
  // exchange, the forces.
  bool extras_on() const { return params_.added_mass > 0.0 || params_.saffman_lift; }
  Eigen::VectorXd before_x_, before_z_;  // u^n during an exchange (added mass)
  std::vector<double> previous_vx_, previous_vz_, added_mass_, am_x_, am_z_, lift_x_, lift_z_;
  std::vector<double> implicit_x_, implicit_z_;  // m_a (v^n − v^{n−1})/dt_f [N]
  CouplingTimers timers_;
  MomentumBalance balance_;
  double max_stability_ = 0.0;

  // What a checkpoint holds after the fluid state, in its order (serialize and the restoring
  // constructor read these lists): the per-particle arrays, then the sums; the optional
  // forces' (`extras`) after them, only when extras_on(). Self: this class, const or not.
  template <class Self>
  static auto saved_arrays(Self& c, bool extras) {
    using Array = decltype(&c.force_x_);
    if (extras)
      return std::vector<Array>{&c.previous_vx_, &c.previous_vz_, &c.added_mass_, &c.am_x_,
                                &c.am_z_,        &c.lift_x_,      &c.lift_z_};
    return std::vector<Array>{&c.force_x_, &c.force_z_, &c.drag_x_, &c.drag_z_, &c.beta_};
  }
  template <class Self>
  static auto saved_sums(Self& c, bool extras) {
    using Sum = decltype(&c.max_stability_);
    auto& b = c.balance_;
    if (extras)
      return std::vector<Sum>{&b.extra_particles_x,     &b.extra_particles_z,
                              &b.implicit_added_mass_x, &b.implicit_added_mass_z,
                              &b.extra_fluid_x,         &b.extra_fluid_z};
    return std::vector<Sum>{&b.particles_x, &b.particles_z, &b.fluid_x,
                            &b.fluid_z,     &b.pressure_z,  &c.max_stability_};
  }
};

// The grid and sub-cycling for a bed: cells of about `cell_size` wide fitting the width
// exactly and `cell_height` high (0: square cells), the bottom at the first multiple of the cell
// below the piston's lowest position −A, the top at or above the container height; N =
// round(fluid_time_step / dt_DEM) ≥ 1 and fluid.time_step = N dt_DEM exactly.
struct CouplingRequest {
  Suspension fluid;                     // ρ_f, μ_f (the particle fields are the bed's)
  double superficial_velocity = 0.030;  // U [m/s]
  double cell_size = 2.5e-3;            // [m]
  double cell_height = 0.0;             // [m]; 0: the cell width (square cells)
  double slab_depth = 1.0e-3;           // W [m]
  double smoothing_width = 2e-3;        // σ [m]
  double fluid_time_step = 1e-4;        // requested dt_f [s]
  SideWallCondition side_walls = SideWallCondition::no_slip;
  double added_mass = 0.0;  // C
  bool saffman_lift = false;
  bool incremental_projection = true;   // fluid.projection (fluid.hpp)
  bool accessible_wall_kernel = false;  // fluid.wall_kernel = "accessible"
  bool exact_face_voidage = true;       // fluid.face_voidage = "exact"
  bool mapped_voidage = false;          // fluid.voidage = "mapped"
};
CouplingParameters coupling_parameters(const DemParameters& bed, double dem_time_step,
                                       const CouplingRequest& request);

// The liquid of `fluid` (ρ_f, μ_f) with the beads of the DEM (d, ρ_p): the suspension the
// drag law needs.
Suspension particle_suspension(const Suspension& fluid, const ParticleProperties& beads);

// The explicit-drag bound for the particles: the largest β_p/m_p of a bead in the
// fluidized states the scene can reach (a packed bed at φ = 0.6 with the interstitial slip
// U/ε, and an isolated bead at its terminal slip), so dt_f must stay below 1/(that) [s].
double coupling_time_step_bound(const Suspension& s, double superficial_velocity);

// A bed fluidized at U stays in the container only while U is below the beads' terminal
// velocity V_t (Di Felice): at U >= V_t it washes out, its beads rising at about
// U/eps - V_t >= U - V_t, the first reaching the top (container_height [m]) by
// H / (U - V_t). Empty when U < V_t, else the warning the dem command prints (with the keys).
std::string wash_out_warning(const Suspension& s, double superficial_velocity,
                             double container_height);

}  // namespace voidwave::dem
