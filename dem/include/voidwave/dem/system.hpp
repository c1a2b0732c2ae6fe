// DemSystem: the particle state of a 2D DEM bed and its time integration
// (PHYSICS.md §2).
//
// Numerics: velocity Verlet (kick–drift–force–kick, velocity-dependent forces evaluated
// with the half-step velocities, as LAMMPS fix nve/sphere does); Verlet neighbour list
// with a skin, built from a cell list after sorting the particles by cell (counting
// sort, z-major) and rebuilt when a particle has moved more than skin/2; walls are
// evaluated directly per particle every step. Pair forces are evaluated once per pair
// (half list, rows owned by the lower index); the reaction on the partner is stored with
// the pair and gathered per particle in a fixed order. Each pass runs over contiguous
// ranges of cell-sorted particles (i.e. blocks of cells) on the OpenMP threads.
//
// Reproducibility: every sum has a fixed order independent of the thread count, so
// results are bitwise identical for any number of threads (stronger than "equal up to
// round-off"), and a run restarted from a checkpoint continues bitwise identically.
//
// Storage order is the cell-sorted order and changes at neighbour rebuilds; particle
// identity is the id (0 … N−1, the order of the initial ParticleSet). particles()
// returns the state in id order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "voidwave/dem/errors.hpp"
#include "voidwave/dem/parameters.hpp"

namespace voidwave::dem {

// Particle state in id order.
struct ParticleSet {
  std::vector<double> x;           // centre, horizontal [m]
  std::vector<double> z;           // centre, vertical [m]
  std::vector<double> velocity_x;  // [m/s]
  std::vector<double> velocity_z;  // [m/s]
  std::vector<double> spin;        // angular velocity about y [rad/s]; the contact point
                                   // at offset (r_x, r_z) moves at spin·(r_z, −r_x)
  std::size_t size() const { return x.size(); }
  // Appends one particle at rest.
  void add(double x_m, double z_m);
};

struct Energies {
  double translational = 0.0;       // Σ ½ m v² [J]
  double rotational = 0.0;          // Σ ½ I ω² [J]
  double gravitational = 0.0;       // Σ m g z [J] (zero at z = 0)
  double normal_elastic = 0.0;      // Σ ½ k_n δ² over particle and wall contacts [J]
  double tangential_elastic = 0.0;  // Σ ½ k_t ξ² [J]
  double kinetic() const { return translational + rotational; }
  double total() const {
    return translational + rotational + gravitational + normal_elastic + tangential_elastic;
  }
};

struct ContactStatistics {
  std::int64_t particle_contacts = 0;    // particle–particle contacts (pairs)
  std::int64_t left_wall_contacts = 0;   // particles touching x = 0
  std::int64_t right_wall_contacts = 0;  // particles touching x = width
  std::int64_t base_contacts = 0;        // particles touching the piston
  double coordination = 0.0;             // 2 · particle_contacts / N [-]
  double coordination_with_walls = 0.0;  // (2 · particle_contacts + wall contacts) / N [-]
  double max_overlap = 0.0;              // over all contacts [m]
  double mean_overlap = 0.0;             // over particle–particle contacts [m]
  double base_force = 0.0;               // total normal force of the piston on the bed [N]
  double bed_top = 0.0;                  // max(z) + d/2 [m]
};

class DemSystem {
 public:
  // Validates the parameters and the initial particles (inside the walls and above the
  // piston, no overlap beyond integration.initial_overlap_tolerance); throws
  // ParameterError naming the cause. The piston of params.piston runs from t = 0.
  DemSystem(const DemParameters& params, const ParticleSet& initial,
            const ExecutionOptions& execution = {});

  // Restores a state written by save_checkpoint; continues bitwise identically.
  static DemSystem load_checkpoint(const std::filesystem::path& file,
                                   const ExecutionOptions& execution = {});
  // The same, and the attachment saved with it (empty if none). Without `attachment`, a
  // checkpoint that carries one (a CFD-DEM run's) is refused: its fluid state would be lost.
  static DemSystem load_checkpoint(const std::filesystem::path& file,
                                   const ExecutionOptions& execution, std::string* attachment);
  // Binary, written to a temporary file in the same directory then renamed: a killed
  // run never leaves a truncated checkpoint. Throws CheckpointError on I/O failure.
  // The file ends with a checksum: load_checkpoint refuses a corrupt or truncated one.
  void save_checkpoint(const std::filesystem::path& file) const;
  // With the caller's bytes stored in the same file (one atomic write: the CFD-DEM fluid
  // state and the DEM state can never disagree).
  void save_checkpoint(const std::filesystem::path& file, const std::string& attachment) const;

  // Advances `steps` time steps. Every execution.health_check_interval steps (and at the
  // end) the state is checked; NaN, overlap > d/2 or a particle outside the container
  // throws SimulationError naming step, particle id and the likely cause. The state is
  // then unusable; the last checkpoint on disk is untouched.
  void run(std::int64_t steps);

  // Switches the piston motion on with phase zero now (z_b = A sin(2πf (t − now))), e.g.
  // after a settle phase; amplitude 0 stops it (the base stays where it is at 0).
  void start_piston(const PistonMotion& piston);

  // Extra force on each particle (id order) [N], held until the next call, e.g. the
  // fluid force f_fluid of PHYSICS.md §2 eq. (1) set by a coupling between run() calls.
  // Without a call (or after clear_external_forces) the term is compiled out.
  // `added_mass` (id order) [kg], if given, is the implicit added mass m_a of each particle
  // (PHYSICS.md §3): its translation then obeys (m + m_a) dv/dt = f_c + m g + f_ext (the
  // explicit part m_a Du_f/Dt belongs in f_ext); rotation is unchanged (a sphere's added
  // moment of inertia is zero). Without it m_a = 0, bitwise the same as before.
  void set_external_forces(const std::vector<double>& force_x, const std::vector<double>& force_z,
                           const std::vector<double>* added_mass = nullptr);
  void clear_external_forces();

  double time() const { return static_cast<double>(step_) * constants_.time_step; }  // [s]
  std::int64_t step() const { return step_; }
  std::size_t size() const { return x_.size(); }
  int threads() const { return threads_; }
  double piston_position() const;  // z_b [m]
  double piston_velocity() const;  // dz_b/dt [m/s]
  std::int64_t neighbour_rebuilds() const { return rebuilds_; }

  const DemParameters& parameters() const { return params_; }
  const ContactConstants& constants() const { return constants_; }

  ParticleSet particles() const;
  Energies energies() const;
  // Contact part of the particle stress σ_zz (PHYSICS.md §8, the virial) in the horizontal
  // slabs [j dz, (j+1) dz), j < slabs: −(1/V) Σ_c f_z l_z over the particle–particle and
  // piston contacts of the last step (f the force on the upper body, l the branch vector
  // from the lower centre, or the contact point on the piston, to the upper centre), each
  // split over the slabs in proportion to the length of its branch vector in them;
  // V = width × depth × dz [Pa]. Negative in compression. Zero before the first step after
  // construction (a checkpoint stores the pair forces of its last step).
  std::vector<double> contact_stress_zz(double dz, std::size_t slabs, double depth) const;
  ContactStatistics contact_statistics() const;

  // Bitwise comparison of the complete dynamic state (tests, restart checks).
  bool bitwise_equal(const DemSystem& other) const;

 private:
  DemSystem(const DemParameters& params, const ExecutionOptions& execution);
  template <bool kTangential, bool kCohesion, bool kMovingPiston, bool kExternal>
  void run_steps(std::int64_t steps);
  // kKick: the second half kick; kDrift (with kKick): then the next step's first half kick
  // and drift, the same operations in the same order as run_steps' own kick-drift pass, and
  // the largest squared displacement since the last rebuild into *max_d2.
  template <bool kTangential, bool kCohesion, bool kMovingPiston, bool kExternal, bool kKick,
            bool kDrift = false>
  void force_pass(std::size_t begin, std::size_t end, double piston_z, double piston_vz,
                  double* max_d2 = nullptr);
  template <bool kTangential, bool kCohesion>
  void pair_pass(std::size_t begin, std::size_t end);
  void compute_initial_forces();
  void rebuild_neighbour_list();
  // After a neighbour list is built or read: its incoming lists (in_begin_, in_pair_) and the
  // force passes' per-pair and per-row buffers, zeroed.
  void prepare_pair_buffers();
  void check_health() const;
  void validate_initial_state() const;
  double piston_position_at(std::int64_t step) const;
  double piston_velocity_at(std::int64_t step) const;

  DemParameters params_;
  ContactConstants constants_;
  int threads_ = 1;
  std::int64_t health_check_interval_ = 100;

  // Derived per-particle constants (monodisperse).
  double radius_ = 0.0, mass_ = 0.0, inv_mass_ = 0.0, inv_inertia_ = 0.0;
  // Cell grid for the neighbour search.
  double cell_size_ = 0.0, grid_z0_ = 0.0;
  int cells_x_ = 1, cells_z_ = 1;

  std::int64_t step_ = 0;
  std::int64_t rebuilds_ = 0;
  PistonMotion piston_;          // the motion now (start_piston may change it from params_)
  double piston_on_time_ = 0.0;  // t_on [s]

  // Particle state, storage (cell-sorted) order.
  std::vector<std::int64_t> id_;
  std::vector<double> x_, z_, vx_, vz_, spin_;
  std::vector<double> fx_, fz_, torque_;                // total contact force / torque
  std::vector<double> row_fx_, row_fz_, row_torque_;    // pair-pass partial sums
  std::vector<double> x_ref_, z_ref_;                   // positions at the last rebuild
  std::vector<double> xi_left_, xi_right_, xi_piston_;  // wall tangential history [m]
  bool has_external_ = false;
  std::vector<double> ext_fx_, ext_fz_;  // external force, storage order [N]
  // With external forces: 1/(m + m_a) [1/kg] and m/(m + m_a) [-] per particle (storage
  // order); 1/m and exactly 1 without added mass, so the kick is bitwise unchanged.
  std::vector<double> ext_inv_mass_, ext_gravity_factor_;

  // Half neighbour list (CSR by row i, partners j > i) and per-pair data.
  std::vector<std::int32_t> row_begin_, partner_;
  std::vector<double> xi_pair_;                                    // tangential history [m]
  std::vector<double> reaction_x_, reaction_z_, reaction_torque_;  // on the partner
  // Incoming lists: for particle j the pairs k where it is the partner, ascending k.
  std::vector<std::int32_t> in_begin_, in_pair_;
  std::vector<double> thread_max_displacement_;  // one padded slot per thread
};

}  // namespace voidwave::dem
