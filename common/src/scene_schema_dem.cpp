// Scene keys of the CFD-DEM solver (PHYSICS.md §2): sections and keys that `voidwave dem`
// reads. Kept apart from the continuum keys (scene_schema.cpp); the same rules apply: SI
// units, every default justified in its help text.
//
// [dem] is optional: present, the scene is a DEM scene. Its keys are flat (dem.restitution,
// not [dem.contact]) because a sub-table of an optional section would need to be written to
// get its defaults. The particles ([particles]), the channel width ([channel]) and the piston
// ([base]) are the shared keys of scene_schema.cpp; [fluid] needs the CFD-DEM coupling.
// Keys marked derived have no written default: the module derives them (the rule is in the
// help text) and prints the value it used.
#include <limits>

#include "voidwave/common/scene.hpp"

namespace voidwave {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr ValueRange kPositive{0.0, kInf, true, false};
constexpr ValueRange kNonNegative{0.0, kInf, false, false};
const KeyCondition kLattice{"dem.initial_condition", {"lattice"}};
const KeyCondition kRandom{"dem.initial_condition", {"random"}};
const KeyCondition kFile{"dem.initial_condition", {"file"}};
const KeyCondition kLatticeOrRandom{"dem.initial_condition", {"lattice", "random"}};
}  // namespace

std::vector<SectionSpec> dem_scene_sections() {
  return {{"dem", false,
           "the particle (DEM) model of PHYSICS.md §2; present: the scene is a DEM scene "
           "(`voidwave dem`)"}};
}

// One key per block, as in scene_schema.cpp.
// clang-format off
std::vector<KeySpec> dem_scene_keys() {
  return {
      // Contact law (PHYSICS.md §2): given by physics, k_n or t_c, and e.
      {"dem.collision_time", ValueKind::number, "s",
       "duration t_c of a head-on particle-particle impact; give it or dem.normal_stiffness, "
       "not both; both absent: k_n = 1000 N/m",
       "", true, {0.0, 1.0, true, false}},
      {"dem.normal_stiffness", ValueKind::number, "N/m",
       "normal spring k_n; give it or dem.collision_time, not both; both absent: 1000 N/m, the "
       "LAMMPS anchor's (t_c = 8.0e-5 s for the seed beads; the packed 12 cm seed bed overlaps "
       "by <= 0.2 % of d, within the 1 % bound of PHYSICS.md §2)",
       "", true, {0.0, 1e12, true, false}},
      {"dem.restitution", ValueKind::number, "",
       "normal restitution e, sets eta_n (PHYSICS.md §2); default 0.9, the LAMMPS anchor's "
       "(glass beads)",
       "0.9", false, {0.0, 1.0, true, false}},
      {"dem.friction_coefficient", ValueKind::number, "",
       "Coulomb friction tan(phi); default 0.3, the LAMMPS anchor's (glass on glass); 0 switches "
       "the tangential history off",
       "0.3", false, {0.0, 10.0, false, false}},
      {"dem.cohesion", ValueKind::number, "N",
       "cohesion c added to the Coulomb cap; default 0: dry glass beads are cohesionless", "0.0",
       false, {0.0, 1.0, false, false}},
      {"dem.tangential_stiffness_ratio", ValueKind::number, "",
       "k_t / k_n; default 2/7, the LAMMPS default and anchor (equal normal and tangential "
       "oscillation periods of a sphere)",
       "0.2857142857142857", false, {0.0, 10.0, true, false}},
      {"dem.tangential_damping_ratio", ValueKind::number, "",
       "eta_t / eta_n; default 0.5, the LAMMPS default and anchor", "0.5", false,
       {0.0, 10.0, false, false}},

      // Integration.
      {"dem.steps_per_collision", ValueKind::number, "",
       "N = t_c / dt; give it or dem.time_step, not both; both absent: 50 (PHYSICS.md §2 asks "
       "N >= 20, warns below 20, refuses below 8; 50 keeps the restitution within 1 %)",
       "", true, {1.0, 1e6, false, false}},
      {"dem.time_step", ValueKind::number, "s",
       "time step dt; give it or dem.steps_per_collision, not both; must give t_c / dt >= 8",
       "", true, {0.0, 1.0, true, false}},
      {"dem.neighbour_skin", ValueKind::number, "m",
       "Verlet-list skin; default 1.0e-4 m, the LAMMPS anchor's (0.1 d: rebuilds rare in a "
       "settled bed, lists short); results do not depend on it",
       "1.0e-4", false, {0.0, 0.1, true, false}},
      {"dem.threads", ValueKind::integer, "",
       "OpenMP threads (0: OMP_NUM_THREADS or all cores); default 1: a bed of a few thousand "
       "beads fits one core and runs fastest there on a shared machine (DESIGN.md \"Scale\": "
       "ensembles fill the other cores); results are bitwise the same for any value",
       "1", false, {0.0, 1024.0, false, false}},

      // Container.
      {"dem.container_height", ValueKind::number, "m",
       "highest centre a particle may reach (the column is open above the bed); default 0.25 m, "
       "the LAMMPS anchor's box",
       "0.25", false, {0.0, 100.0, true, false}},

      // Initial condition.
      {"dem.initial_condition", ValueKind::string, "",
       "lattice: loose square lattice with x-jitter (the LAMMPS anchor's make_lattice.py, the "
       "default); random: random sequential insertion; file: a LAMMPS data file "
       "(atom_style sphere)",
       "\"lattice\"", false, {}, {"lattice", "random", "file"}},
      {"dem.initial_file", ValueKind::string, "",
       "LAMMPS data file of the particles (relative paths: to the working directory); its "
       "atom count must equal particles.count",
       "", false, {}, {}, kFile},
      {"dem.initial_overlap_tolerance", ValueKind::number, "m",
       "overlap accepted between initial particles; default 1.0e-5 m, 1 % of the seed d, the "
       "packed-bed bound of PHYSICS.md §2 (a settled bed read from a file overlaps by ~ m g/k_n)",
       "1.0e-5", false, {0.0, 0.05, false, false}},
      {"dem.lattice_spacing", ValueKind::number, "",
       "lattice pitch / d; default 1.25, the LAMMPS anchor's (1.25 mm at d = 1 mm)", "1.25",
       false, {1.0, 100.0, false, false}, {}, kLattice},
      {"dem.lattice_jitter", ValueKind::number, "",
       "half-width of the uniform x-jitter / d; default 0.05, the LAMMPS anchor's (breaks the "
       "lattice symmetry)",
       "0.05", false, {0.0, 0.5, false, true}, {}, kLattice},
      {"dem.lattice_columns", ValueKind::integer, "",
       "particles per lattice row; absent: as many as fit, floor(channel.width / pitch) (16 for "
       "the seed, as the anchor)",
       "", true, {1.0, 1e6, false, false}, {}, kLattice},
      {"dem.insertion_gap", ValueKind::number, "",
       "minimum surface gap / d between inserted particles; default 0.01 (no initial contacts, "
       "the bed starts loose)",
       "0.01", false, {0.0, 10.0, false, false}, {}, kRandom},
      {"dem.insertion_height", ValueKind::number, "m",
       "top of the insertion region for the centres; absent: dem.container_height - d/2",
       "", true, {0.0, 100.0, true, false}, {}, kRandom},
      {"dem.seed", ValueKind::integer, "",
       "random seed of the lattice jitter (Python random.seed) or of the insertion "
       "(mt19937_64); default 12345, the LAMMPS anchor's",
       "12345", false, {0.0, 4294967295.0, false, false}, {}, kLatticeOrRandom},

      // Settle phase (the LAMMPS anchor's in.settle), fixed base.
      {"dem.settle", ValueKind::boolean, "",
       "let the bed settle on the fixed base before the piston starts; default true", "true"},
      {"dem.settle_kinetic_energy", ValueKind::number, "J",
       "settled when the total kinetic energy falls below this; default 1e-10 J, the LAMMPS "
       "anchor's in.settle",
       "1e-10", false, kPositive},
      {"dem.settle_check_interval", ValueKind::number, "s",
       "simulated time between kinetic-energy checks; default 0.1 s, the anchor's 20000 steps of "
       "5e-6 s",
       "0.1", false, {0.0, 1e6, true, false}},
      {"dem.settle_max_time", ValueKind::number, "s",
       "longest settle phase; default 3 s, the anchor's 30 checks (a warning, not an error, "
       "if the bed is still moving then)",
       "3.0", false, {0.0, 1e6, true, false}},

      // Run and outputs.
      // CFD-DEM (issue 5, dem/coupling.hpp): read when the scene has both [dem] and [fluid].
      {"dem.fluidize_time", ValueKind::number, "s",
       "CFD-DEM: time at the inflow U on the still base after the dry settle and before the "
       "piston starts (and the outputs' clock); default 3 s: a settled 500-bead bed expands "
       "in 0.8 s (tests/dem/coupling_test.cpp), the seed's 2500 beads over a 4x taller bed",
       "3.0", false, {0.0, 1e6, false, false}},
      {"fluid.cell_size", ValueKind::number, "m",
       "CFD-DEM: side of the square fluid cells (the channel width is divided into a whole "
       "number of them); absent: 2.5 particles.diameter, PHYSICS.md §4 (cells >= 2-3 d); "
       "smaller than a bead is refused",
       "", true, {0.0, 1.0, true, false}},
      {"fluid.cell_height", ValueKind::number, "m",
       "CFD-DEM: height of the fluid cells (rectangular cells, PHYSICS.md §4 'Grid': the "
       "seed's Eulerian cells were 10 mm wide and 10-15 mm high); absent: the cell width "
       "(square cells); the allowed range is [particles.diameter, channel.height / 2]",
       "", true, {0.0, 1.0, true, false}},
      {"fluid.face_voidage", ValueKind::string, "",
       "CFD-DEM: how the fluid's face voidages are deposited (dem/coupling.hpp); default "
       "exact: the beads' volume in each face's own control volume; interior-normalised: the "
       "face weights normalised over the interior faces, which puts the wall half cells' "
       "volume on the first interior face (1.5x its solid fraction with 8 columns, a "
       "negative voidage with 2); it reproduces the runs made before 2026-12-17",
       "\"exact\"", false, {}, {"exact", "interior-normalised"}},
      {"fluid.voidage", ValueKind::string, "",
       "CFD-DEM: the voidage the fluid and the drag see (PHYSICS.md §4, common/voidage_map.hpp); "
       "default slab: 1 - phi in the slab of depth W, the definition every DEM output uses; "
       "mapped: 1 - phi_3D with phi_3D = (2/sqrt(pi sqrt 3)) (3 phi W/(2 d))^(3/2) (Hoomans et al. "
       "1996), each bead's drag reaction weighted by phi_3D/phi; the fields, probes, stresses "
       "and settled packing are then written in phi_3D (stresses per 3D volume)",
       "\"slab\"", false, {}, {"slab", "mapped"}},
      {"fluid.smoothing_width", ValueKind::number, "m",
       "CFD-DEM: standard deviation sigma of the voidage kernel (triweight, support 3 sigma, "
       "dem/coupling.hpp); absent: 2 particles.diameter: the kernel's full width at half "
       "maximum, 2.7 sigma = 5.5 d, spans two cells of 2.5 d (PHYSICS.md §4: width >= cell size); "
       "at most a third of the channel width",
       "", true, {0.0, 1.0, true, false}},
      {"fluid.time_step", ValueKind::number, "s",
       "CFD-DEM: fluid step, rounded to a whole number of DEM steps (DEM sub-cycling); "
       "default 5e-4 s: 1/30 of the particle drag relaxation time m_p/beta_p (0.015 s in the "
       "seed bed) and 1/50 of the hybrid advection bound at 0.1 m/s; above the coupling bound "
       "m_p/beta_p is refused",
       "5e-4", false, {0.0, 1.0, true, false}},
      {"fluid.side_walls", ValueKind::string, "",
       "CFD-DEM: fluid condition on the side walls; default no_slip (the channel's glass "
       "walls); free_slip removes the wall shear",
       "\"no_slip\"", false, {}, {"no_slip", "free_slip"}},
      {"fluid.projection", ValueKind::string, "",
       "CFD-DEM: the fluid's projection method (dem/fluid.hpp); default incremental: the "
       "predictor carries the old pressure gradient, so the drag taken at the predicted "
       "velocity is the drag at the new one to O(dt^2); non-incremental: Chorin's form, whose "
       "predicted velocity lags by dt grad(p)/rho_f and leaves the seed bed about 5 % too "
       "dense at fluid.time_step = 5e-4 s (results/cfd-dem-homogeneity/); it reproduces the "
       "runs made before 2026-12-15",
       "\"incremental\"", false, {}, {"incremental", "non-incremental"}},
      {"fluid.wall_kernel", ValueKind::string, "",
       "CFD-DEM: how the voidage kernel meets the side walls (dem/coupling.hpp); default "
       "reflected: the kernel is mirrored at the wall, so a wall cell holds the beads' exact "
       "volume (PHYSICS.md §4), and with bead centres spread uniformly over the width they can "
       "reach, [d/2, width - d/2], a wall cell of 2.5 d reads 20 % dilute (the wall's excluded "
       "layer); accessible: the kernel is placed at the centre mapped from [d/2, width - d/2] "
       "onto [0, width], so that such a suspension reads uniform up to the walls (the excluded "
       "layer is left out of the voidage the drag sees; total solid volume unchanged); a "
       "sub-grid wall model outside PHYSICS.md, results/cfd-dem-homogeneity/",
       "\"reflected\"", false, {}, {"reflected", "accessible"}},
      {"fluid.saffman_lift", ValueKind::boolean, "",
       "CFD-DEM: the Saffman lift with Mei's correction on each bead (PHYSICS.md §3 makes it "
       "optional; common/fluid_forces.hpp); default false: model A of the seed has none, and "
       "the 1D models, which have no lateral direction, cannot carry it",
       "false", false},
      {"dem.duration", ValueKind::number, "s",
       "simulated time after the settle phase (piston on); default 10 s, as twofluid.end_time "
       "(20 cycles at 2 Hz), so that the models compare; 0 ends the run at the piston start "
       "with a checkpoint from which --restart may begin a production with another [base]",
       "10.0", false, {0.0, 1e6, false, false}},
      {"dem.snapshot_interval", ValueKind::number, "s",
       "VTK particle snapshots (.vtp + .pvd); default 0.1 s (5 per 2 Hz cycle, ~0.5 MB each "
       "for 2500 beads); 0: none",
       "0.1", false, kNonNegative},
      {"dem.statistics_interval", ValueKind::number, "s",
       "rows of energies.csv and contacts.csv; default 1e-3 s (500 per 2 Hz cycle, resolves "
       "lift-off and impact on the piston); 0: none",
       "1e-3", false, kNonNegative},
      {"dem.field_interval", ValueKind::number, "s",
       "rows of fields.csv and probes.csv (coarse-grained solid fraction and vertical velocity, "
       "the columns the twofluid model writes and `voidwave analyze` reads); default 0.01 s, 50 "
       "per 2 Hz cycle as in twofluid; 0: none",
       "0.01", false, kNonNegative},
      {"dem.field_slab", ValueKind::number, "m",
       "height of the horizontal slabs of fields.csv; default 2 mm, two seed beads (the "
       "smoothing width of 2-3 d of PHYSICS.md §4)",
       "2.0e-3", false, {0.0, 1.0, true, false}},
      {"dem.probe_heights", ValueKind::number_list, "m",
       "centres of the probe bands above the mean piston position; default 5 cm, the seed's band",
       "[0.05]", false, {0.0, 100.0, false, false}},
      {"dem.probe_thickness", ValueKind::number, "m",
       "thickness of each probe band; default 5 mm (five beads: a solid fraction resolved to a "
       "few per cent without smearing a 2-3 cm wave)",
       "5.0e-3", false, {0.0, 1.0, true, false}},
      {"dem.png_interval", ValueKind::number, "s",
       "PNG snapshots through gnuplot (skipped with a warning without gnuplot); default 0.5 s, "
       "one per 2 Hz cycle, same phase; 0: none",
       "0.5", false, kNonNegative},
      {"dem.checkpoint_interval", ValueKind::number, "s",
       "checkpoints (dem.ckpt, written atomically; also at the end); default 1 s of simulated "
       "time (about a minute of wall time for the seed bed); 0: only at the end",
       "1.0", false, kNonNegative},
  };
}
// clang-format on

}  // namespace voidwave
