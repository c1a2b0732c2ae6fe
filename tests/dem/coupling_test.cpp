// CFD-DEM coupling (dem/coupling.hpp, PHYSICS.md §3–§4): conservation of the exchange,
// the single-bead terminal velocity, restart.
#include "voidwave/dem/coupling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <numeric>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/voidage_map.hpp"
#include "voidwave/dem/initial_conditions.hpp"
#include "voidwave/dem/system.hpp"

namespace vd = voidwave::dem;
namespace fs = std::filesystem;

namespace {

vd::DemParameters bead_parameters(double width, double height, double k_n) {
  vd::DemParameters p;
  p.contact.normal_stiffness = k_n;
  p.contact.restitution = 0.9;
  p.contact.friction_coefficient = 0.3;
  p.container.width = width;
  p.container.height = height;
  return p;
}

vd::CouplingRequest request(double U, double W) {
  vd::CouplingRequest r;
  r.superficial_velocity = U;
  r.slab_depth = W;
  return r;
}

// A square lattice of touching beads (spacing d), `columns` across from the left wall and
// `rows` high from the piston: π/6 in the W = d slab.
vd::ParticleSet touching_lattice(int columns, int rows, double d) {
  vd::ParticleSet lattice;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) lattice.add(0.5 * d + i * d, 0.5 * d + j * d);
  return lattice;
}

}  // namespace

// One bead released at rest in still water (U = 0) in a 4 cm x 20 cm domain, in a slab
// W = 40 d deep (a row of beads 40 d apart in depth: the fluid it drags along is spread
// over 40x the volume of the seed's W = d slab). It reaches the Di Felice terminal
// velocity: the slip at the bead equals V_t (the law's definition) and its lab velocity
// approaches V_t.
TEST(CfdDem, SingleBeadReachesTheDiFeliceTerminalVelocity) {
  const vd::DemParameters p = bead_parameters(0.04, 0.20, 1000.0);
  vd::ParticleSet one;
  one.add(0.02, 0.18);
  vd::DemSystem bed(p, one, {1, 100});
  const vd::CouplingParameters cp =
      vd::coupling_parameters(p, bed.constants().time_step, request(0.0, 40e-3));
  vd::CfdDemCoupling coupling(bed, cp);
  const double vt = voidwave::difelice_terminal_velocity(cp.fluid.suspension);
  const auto steps_for = [&](double t) { return std::llround(t / bed.constants().time_step); };
  double v = 0.0;
  for (int k = 0; k < 50; ++k) {
    coupling.advance(bed, steps_for(0.01));
    const vd::ParticleSet s = bed.particles();
    v = s.velocity_z[0];
  }
  // Issue 5: within 2 %. Measured 0.019 % fast (0.13413 against 0.13410 m/s); 0.47 % fast
  // with the non-incremental projection used before 2026-12-15, whose predicted velocity,
  // at which the drag is taken, lagged the projected one (dem/fluid.hpp).
  EXPECT_NEAR(-v, vt, 0.02 * vt);
  // In its terminal state the drag balances the buoyant weight (the pressure-gradient force
  // carries the buoyancy, PHYSICS.md §3): to 1e-4 relative after 0.5 s (10 relaxation times).
  const double buoyant_weight = cp.fluid.suspension.density_difference() * voidwave::kGravity *
                                cp.fluid.suspension.particle_volume();
  EXPECT_NEAR(coupling.drag_z()[0], buoyant_weight, 1e-3 * buoyant_weight);
  EXPECT_NEAR(coupling.force_z()[0] - coupling.drag_z()[0],
              cp.fluid.suspension.fluid_density * voidwave::kGravity *
                  cp.fluid.suspension.particle_volume(),
              1e-3 * buoyant_weight);
}

// Added mass (PHYSICS.md §3, closures.added_mass = C = 0.5): the same bead released at rest.
// Over the first fluid step the fluid is at rest and the bead's slip is zero, so the held
// force is the buoyancy alone and the bead accelerates at −Δρ g V_p/(m + m_a) with
// m_a = C ρ_f V_p/ε_p: its velocity after that step is m/(m + m_a) = 2500/(2500 + 500/ε_p)
// of the C = 0 bead's (ε_p = 1 − 2e-4 in the 40 d slab, so 0.83330). To 1e-6: the fluid of
// the slab, which took the bead's added mass as inertia, moves a little in the first step
// and adds m_a ∂u/∂t (measured 1.5e-7 of the ratio). The added mass slows the approach,
// not the end: the terminal velocity is V_t within the 2 % of issue 5.
TEST(CfdDem, AddedMassSlowsTheReleaseAndKeepsTheTerminalVelocity) {
  const vd::DemParameters p = bead_parameters(0.04, 0.20, 1000.0);
  double first[2] = {0.0, 0.0}, at20ms[2] = {0.0, 0.0}, last[2] = {0.0, 0.0}, eps_p = 0.0;
  for (int c = 0; c < 2; ++c) {
    vd::ParticleSet one;
    one.add(0.02, 0.18);
    vd::DemSystem bed(p, one, {1, 100});
    vd::CouplingRequest r = request(0.0, 40e-3);
    r.added_mass = c == 0 ? 0.0 : 0.5;
    const vd::CouplingParameters cp = vd::coupling_parameters(p, bed.constants().time_step, r);
    vd::CfdDemCoupling coupling(bed, cp);
    if (c == 1) {
      ASSERT_EQ(coupling.added_mass().size(), 1u);
      eps_p = cp.fluid.suspension.fluid_density * cp.fluid.suspension.particle_volume() * 0.5 /
              coupling.added_mass()[0];
    }
    coupling.advance(bed, cp.substeps);
    first[c] = bed.particles().velocity_z[0];
    coupling.advance(bed, 39 * cp.substeps);  // 20 ms
    at20ms[c] = bed.particles().velocity_z[0];
    coupling.advance(bed, std::llround(0.48 / bed.constants().time_step));
    last[c] = bed.particles().velocity_z[0];
  }
  EXPECT_GT(eps_p, 0.999);
  EXPECT_LT(eps_p, 1.0);
  EXPECT_NEAR(first[1] / first[0], 2500.0 / (2500.0 + 500.0 / eps_p), 1e-6);
  EXPECT_LT(std::abs(at20ms[1]), 0.95 * std::abs(at20ms[0]));  // measured 0.839
  const double vt = voidwave::difelice_terminal_velocity(
      vd::particle_suspension(vd::CouplingRequest{}.fluid, p.particles));
  EXPECT_NEAR(-last[1], vt, 0.02 * vt);
  EXPECT_NEAR(last[1], last[0], 2e-3 * vt);
  std::cout << std::setprecision(10) << "added mass: first-step ratio " << first[1] / first[0]
            << " (expected " << 2500.0 / (2500.0 + 500.0 / eps_p) << "), v(20 ms) ratio "
            << at20ms[1] / at20ms[0] << ", terminal " << -last[1] << " vs V_t " << vt << "\n";
}

namespace {

// A small bed: `count` seed beads from the loose lattice of the LAMMPS anchor, settled dry
// on the fixed base of a 2 cm channel, k_n = 100 N/m (dt = 5.0e-6 s: a unit-test budget;
// the overlap stays below 1 % of d in these shallow beds).
struct SmallBed {
  vd::DemParameters params;
  vd::DemSystem bed;
  SmallBed(std::int64_t count, double height, double friction = 0.3)
      : params([&] {
          auto p = bead_parameters(0.02, height, 100.0);
          p.contact.friction_coefficient = friction;
          return p;
        }()),
        bed(params,
            [&] {
              vd::LatticeParameters lat;
              lat.count = count;
              return vd::loose_lattice(lat);
            }(),
            {1, 100}) {
    vd::settle(bed, {1e-10, 20000, 30});
  }
  std::int64_t steps_for(double t) const { return std::llround(t / bed.constants().time_step); }
};

}  // namespace

// A uniform bed deposits a uniform voidage (coupling.hpp): a square lattice of touching
// beads (spacing d) filling the 2 cm channel, 20 columns by 30 rows on the piston, is a
// solid fraction π/6 = 0.5236 in the W = d slab, in every fluid cell of the bed's interior,
// the cells at the walls and on the piston included. The kernel reflected at the walls and
// the piston continues the lattice across them (a bead touching the wall has its image d
// away, one lattice spacing), so no wall cell reads dilute: every cell within 0.1 %, and
// the particle volume to round-off. (The accessible kernel of fluid.wall_kernel, placed on
// centres mapped from [d/2, L − d/2] onto [0, L], reads this lattice 10 % dense at the
// walls and 5 % dilute in the core: it is made for beads spread uniformly over the width
// they can reach, the next test, which is what the seed bed's are.)
TEST(CfdDem, UniformBedDepositsAUniformVoidageUpToTheWalls) {
  vd::DemParameters p = bead_parameters(0.02, 0.06, 1000.0);
  p.integration.initial_overlap_tolerance = 1e-12;  // the lattice's round-off contacts
  const double d = p.particles.diameter;
  const vd::ParticleSet lattice = touching_lattice(20, 30, d);
  const double exact = std::numbers::pi / 6.0;
  vd::DemSystem bed(p, lattice, {1, 100});
  const vd::CouplingParameters cp =
      vd::coupling_parameters(p, bed.constants().time_step, request(0.0, d));
  vd::CfdDemCoupling coupling(bed, cp);
  const Eigen::VectorXd& eps = coupling.fluid().voidage();
  const int nx = cp.fluid.cells_x;
  const double h = cp.fluid.cell_height;
  // Rows whose cells lie in [0, 2 cm] above the piston (the bed is 3 cm: away from its top,
  // where the kernel spreads the surface over ±6 mm).
  double worst = 0.0;
  int cells = 0;
  for (int j = 0; j < cp.fluid.cells_z; ++j) {
    const double z0 = cp.grid_bottom + j * h;
    if (z0 < -1e-12 || z0 + h > 0.02 + 1e-12) continue;
    for (int i = 0; i < nx; ++i, ++cells)
      worst = std::max(worst, std::abs((1.0 - eps[j * nx + i]) / exact - 1.0));
  }
  EXPECT_EQ(cells, 8 * 8);
  EXPECT_LT(worst, 1e-3);
  const double cell = cp.fluid.cell_width * h * cp.slab_depth;
  EXPECT_NEAR((1.0 - eps.array()).sum() * cell, 600 * cp.fluid.suspension.particle_volume(),
              1e-12 * 600 * cp.fluid.suspension.particle_volume());
}

// The seed's coarse grid (PHYSICS.md §4 "Grid"; issue 16): 10 mm cells, two across the
// 2 cm channel, with 10 and 15 mm high cells, and kernels from σ = d up to the widest the
// scene allows (3σ = the channel width). The same touching-bead lattice (π/6 in the W = d
// slab) must read π/6 on every cell and every interior face inside the bed, and the cells
// must hold the beads' exact volume. Before the exact face deposition the interior face
// took the wall half cells' volume too (its weights normalised over the interior faces
// only): 2 π/6 = 1.05 on a two-column grid, a negative voidage (the seed grid's failure,
// -0.126 at σ = 3 mm); the interior-normalised switch still shows it. Tolerance 1e-3 as
// above: the lattice is continued exactly by the reflections, the rest is the kernel's
// integration over a discrete lattice (0.05 % at σ = d).
TEST(CfdDem, SeedGridDepositsTheExactVolumeOnCellsAndFaces) {
  vd::DemParameters p = bead_parameters(0.02, 0.12, 1000.0);
  p.integration.initial_overlap_tolerance = 1e-12;
  const double d = p.particles.diameter;
  const vd::ParticleSet lattice = touching_lattice(20, 80, d);
  const double exact = std::numbers::pi / 6.0;
  vd::DemSystem bed(p, lattice, {1, 100});
  for (const double cell_height : {10e-3, 15e-3})
    for (const double sigma : {1e-3, 3e-3, 4e-3, 0.02 / 3.0}) {
      SCOPED_TRACE("cell height " + std::to_string(cell_height) + " sigma " +
                   std::to_string(sigma));
      vd::CouplingRequest r = request(0.0, d);
      r.cell_size = 10e-3;
      r.cell_height = cell_height;
      r.smoothing_width = sigma;
      const vd::CouplingParameters cp = vd::coupling_parameters(p, bed.constants().time_step, r);
      ASSERT_EQ(cp.fluid.cells_x, 2);
      ASSERT_DOUBLE_EQ(cp.fluid.cell_height, cell_height);
      vd::CfdDemCoupling coupling(bed, cp);
      const Eigen::VectorXd& eps = coupling.fluid().voidage();
      const auto& faces = coupling.fluid().face_voidage();
      const int nx = cp.fluid.cells_x, nz = cp.fluid.cells_z;
      const double h = cp.fluid.cell_height, top = 80 * d - 3.0 * sigma;
      double worst_cell = 0.0, worst_face = 0.0;
      for (int j = 0; j < nz; ++j) {
        const double z0 = cp.grid_bottom + j * h;
        for (int i = 0; i <= nx; ++i) {
          const double e = faces.x[j * (nx + 1) + i];
          EXPECT_TRUE(e > 0.0 && e <= 1.0) << "x-face " << i << ", " << j << ": " << e;
          if (i > 0 && i < nx && z0 >= -1e-12 && z0 + h <= top)
            worst_face = std::max(worst_face, std::abs((1.0 - e) / exact - 1.0));
        }
        for (int i = 0; i < nx; ++i)
          if (z0 >= -1e-12 && z0 + h <= top)
            worst_cell = std::max(worst_cell, std::abs((1.0 - eps[j * nx + i]) / exact - 1.0));
      }
      for (int j = 1; j < nz; ++j)
        for (int i = 0; i < nx; ++i) {
          const double e = faces.z[j * nx + i];
          EXPECT_TRUE(e > 0.0 && e <= 1.0) << "z-face " << i << ", " << j << ": " << e;
        }
      EXPECT_LT(worst_cell, 1e-3);
      EXPECT_LT(worst_face, 1e-3);
      const double cell = cp.fluid.cell_width * h * cp.slab_depth;
      EXPECT_NEAR((1.0 - eps.array()).sum() * cell, 1600 * cp.fluid.suspension.particle_volume(),
                  1e-12 * 1600 * cp.fluid.suspension.particle_volume());
    }
  // The interior-normalised face deposition (runs before 2026-12-17) doubles the interior
  // x-face's solid fraction on this grid: the failure the exact deposition removes.
  vd::CouplingRequest r = request(0.0, d);
  r.cell_size = 10e-3;
  r.smoothing_width = 3e-3;
  r.exact_face_voidage = false;
  const vd::CouplingParameters cp = vd::coupling_parameters(p, bed.constants().time_step, r);
  EXPECT_THROW(vd::CfdDemCoupling(bed, cp), voidwave::InputError);
}

// The side walls' excluded layer (coupling.hpp, fluid.wall_kernel): bead centres spread
// uniformly over the width they can reach, [d/2, L − d/2] (rows of 10 beads 1.9 d apart,
// each row offset by the golden-ratio sequence over one spacing), hold the core's solid
// fraction over L − d only: the reflected kernel (the exact bead volume) reads the channel
// short of the core by an excluded width Σ_i (1 − φ_i/φ_core) Δx = d (d/2 at each wall),
// most of it in the wall columns (the still seed bed's dilute wall columns,
// results/cfd-dem-homogeneity/); the accessible kernel reads every column at the core's.
// Tolerance 2 % (of d and of φ_core): 200 rows give each column ~170 beads per 2 cm, and
// the golden-ratio offsets spread them to a discrepancy of order 1/200. The total solid
// volume is the beads' in both.
TEST(CfdDem, AccessibleWallKernelReadsUniformlySpreadCentresUniform) {
  vd::DemParameters p = bead_parameters(0.02, 0.24, 1000.0);
  const double d = p.particles.diameter, spacing = 1.9 * d;
  vd::ParticleSet beads;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int j = 0; j < 200; ++j) {
    const double offset = spacing * std::fmod(j * golden, 1.0);
    for (int i = 0; i < 10; ++i) beads.add(0.5 * d + offset + i * spacing, 0.5 * d + j * 1.05 * d);
  }
  double ratio[2], excluded[2], worst[2];
  for (int accessible = 0; accessible < 2; ++accessible) {
    vd::DemSystem bed(p, beads, {1, 100});
    vd::CouplingParameters cp =
        vd::coupling_parameters(p, bed.constants().time_step, request(0.0, d));
    cp.accessible_wall_kernel = accessible == 1;
    vd::CfdDemCoupling coupling(bed, cp);
    const Eigen::VectorXd& eps = coupling.fluid().voidage();
    const int nx = cp.fluid.cells_x;
    const double h = cp.fluid.cell_height;
    ASSERT_EQ(nx, 8);
    std::vector<double> column(nx, 0.0);
    for (int j = 0; j < cp.fluid.cells_z; ++j) {
      const double z0 = cp.grid_bottom + j * h;
      if (z0 < 0.01 || z0 + h > 0.20) continue;  // inside the 21 cm stack, away from its ends
      for (int i = 0; i < nx; ++i) column[i] += 1.0 - eps[j * nx + i];
    }
    const double core =
        (column[3] + column[4]) / 2.0;  // 7.5-12.5 mm: beyond the kernel's reach of the walls
    ratio[accessible] = (column[0] + column[nx - 1]) / (2.0 * core);
    excluded[accessible] = 0.0;
    for (int i = 0; i < nx; ++i)
      excluded[accessible] += (1.0 - column[i] / core) * cp.fluid.cell_width;
    worst[accessible] = 0.0;
    for (int i = 0; i < nx; ++i)
      worst[accessible] = std::max(worst[accessible], std::abs(column[i] / core - 1.0));
    const double cell = cp.fluid.cell_width * h * cp.slab_depth;
    EXPECT_NEAR((1.0 - eps.array()).sum() * cell, 2000 * cp.fluid.suspension.particle_volume(),
                1e-12 * 2000 * cp.fluid.suspension.particle_volume());
  }
  std::printf(
      "wall columns / core: reflected %.4f, accessible %.4f; excluded width / d: %.4f, %.4f\n",
      ratio[0], ratio[1], excluded[0] / d, excluded[1] / d);
  EXPECT_NEAR(excluded[0], d, 0.02 * d);
  EXPECT_LT(ratio[0], 0.9);  // the wall columns read dilute ...
  EXPECT_NEAR(excluded[1], 0.0, 0.02 * d);
  EXPECT_LT(worst[1], 0.02);  // ... or, accessible, every column at the core's
}

// The exchange is equal and opposite at every fluid step (coupling.hpp): the drag summed
// over the particles equals the reaction summed over the grid to round-off; the voidage
// holds the particle volume to round-off.
TEST(CfdDem, DragReactionBalancesAtEveryStepAndVolumeIsConserved) {
  SmallBed b(200, 0.06);
  const vd::CouplingParameters cp =
      vd::coupling_parameters(b.params, b.bed.constants().time_step, request(0.030, 1e-3));
  vd::CfdDemCoupling coupling(b.bed, cp);
  const double volume = 200 * cp.fluid.suspension.particle_volume();
  const double cell = cp.fluid.cell_width * cp.fluid.cell_height * cp.slab_depth;
  double worst = 0.0, worst_volume = 0.0, drag_scale = 0.0;
  for (int k = 0; k < 400; ++k) {  // 400 fluid steps, 0.04 s of the expanding bed
    coupling.advance(b.bed, cp.substeps);
    const vd::MomentumBalance& m = coupling.momentum_balance();
    drag_scale = std::max(drag_scale, std::abs(m.particles_z));
    worst =
        std::max({worst, std::abs(m.particles_z - m.fluid_z), std::abs(m.particles_x - m.fluid_x)});
    const Eigen::VectorXd& eps = coupling.fluid().voidage();
    worst_volume = std::max(worst_volume, std::abs((1.0 - eps.array()).sum() * cell - volume));
  }
  EXPECT_EQ(coupling.fluid_steps(), 401);  // the first at construction
  // Sums of 200 particle terms against sums of ~1000 face terms: 1e-13 relative is a few
  // hundred ulps of the largest term.
  EXPECT_LT(worst, 1e-13 * drag_scale) << "drag scale " << drag_scale;
  EXPECT_LT(worst_volume, 1e-13 * volume);
  EXPECT_LT(coupling.fluid().mass_residual(), 1e-10);  // 1/s: the projection's round-off
}

// fluid.voidage = mapped (PHYSICS.md §4 (b), common/voidage_map.hpp): the touching-bead
// lattice (π/6 in the W = d slab, a disc area fraction π/4) reads φ_3D = (2/√(π√3))(π/4)^{3/2}
// = 0.5985 in every interior cell and face (the same 1e-3 as the slab test above: the map
// is smooth, its slope 1.5 φ_3D/φ, so the slab's 1e-3 becomes 1.5e-3); on the expanding bed
// the fluid takes Σ_p w_p F_p to round-off (as the slab balance above) with w_p = φ_3D/φ_slab
// at each bead. The optional forces are refused with it (their reactions are not weighted).
TEST(CfdDem, MappedVoidageReadsTheBulkSolidFractionAndBalancesTheWeightedReaction) {
  {
    vd::DemParameters p = bead_parameters(0.02, 0.06, 1000.0);
    p.integration.initial_overlap_tolerance = 1e-12;
    const double d = p.particles.diameter;
    const vd::ParticleSet lattice = touching_lattice(20, 30, d);
    vd::DemSystem bed(p, lattice, {1, 100});
    vd::CouplingRequest r = request(0.0, d);
    r.mapped_voidage = true;
    const vd::CouplingParameters cp = vd::coupling_parameters(p, bed.constants().time_step, r);
    vd::CfdDemCoupling coupling(bed, cp);
    const double exact =
        2.0 / std::sqrt(std::numbers::pi * std::sqrt(3.0)) * std::pow(std::numbers::pi / 4.0, 1.5);
    EXPECT_NEAR(voidwave::bulk_solid_fraction(std::numbers::pi / 6.0, 1.0), exact, 1e-15);
    EXPECT_NEAR(voidwave::bulk_solid_fraction(2.0 * 0.82 / 3.0, 1.0), 0.6366, 1e-4);  // §4: 0.64
    const Eigen::VectorXd& eps = coupling.fluid().voidage();
    const auto& faces = coupling.fluid().face_voidage();
    const int nx = cp.fluid.cells_x;
    const double h = cp.fluid.cell_height;
    double worst = 0.0;
    for (int j = 0; j < cp.fluid.cells_z; ++j) {
      const double z0 = cp.grid_bottom + j * h;
      if (z0 < -1e-12 || z0 + h > 0.02 + 1e-12) continue;
      for (int i = 0; i < nx; ++i)
        worst = std::max(worst, std::abs((1.0 - eps[j * nx + i]) / exact - 1.0));
      for (int i = 1; i < nx; ++i)
        worst = std::max(worst, std::abs((1.0 - faces.x[j * (nx + 1) + i]) / exact - 1.0));
    }
    EXPECT_LT(worst, 1.5e-3);
  }
  SmallBed b(200, 0.06);
  vd::CouplingRequest r = request(0.030, 1e-3);
  r.mapped_voidage = true;
  const vd::CouplingParameters cp =
      vd::coupling_parameters(b.params, b.bed.constants().time_step, r);
  vd::CfdDemCoupling coupling(b.bed, cp);
  double worst = 0.0, drag_scale = 0.0;
  for (int k = 0; k < 100; ++k) {
    coupling.advance(b.bed, cp.substeps);
    const vd::MomentumBalance& m = coupling.momentum_balance();
    drag_scale = std::max(drag_scale, std::abs(m.particles_z));
    worst =
        std::max({worst, std::abs(m.particles_z - m.fluid_z), std::abs(m.particles_x - m.fluid_x)});
  }
  EXPECT_GT(drag_scale, 0.0);
  EXPECT_LT(worst, 1e-13 * drag_scale) << "drag scale " << drag_scale;
  // Not combined with the optional forces (their reactions are not weighted).
  r.added_mass = 0.5;
  const vd::CouplingParameters bad =
      vd::coupling_parameters(b.params, b.bed.constants().time_step, r);
  EXPECT_THROW(vd::CfdDemCoupling(b.bed, bad), voidwave::InputError);
}

// With added mass and lift on, the fluid takes exactly what the particles get: the source
// it summed over the faces equals −(explicit forces − implicit added-mass impulse rate)
// summed over the particles, to round-off (the face weights of each bead sum to one), and
// the drag balance holds as before. A restart from serialize() continues bitwise.
TEST(CfdDem, AddedMassAndLiftReachTheFluidAndRestartBitwise) {
  SmallBed b(200, 0.06);
  vd::CouplingRequest r = request(0.030, 1e-3);
  r.added_mass = 0.5;
  r.saffman_lift = true;
  const vd::CouplingParameters cp =
      vd::coupling_parameters(b.params, b.bed.constants().time_step, r);
  vd::CfdDemCoupling coupling(b.bed, cp);
  double worst = 0.0, worst_drag = 0.0, scale = 0.0, lift = 0.0, implicit = 0.0, late = 0.0;
  for (int k = 0; k < 200; ++k) {
    coupling.advance(b.bed, cp.substeps);
    const vd::MomentumBalance& m = coupling.momentum_balance();
    const double px = m.extra_particles_x - m.implicit_added_mass_x;
    const double pz = m.extra_particles_z - m.implicit_added_mass_z;
    scale = std::max({scale, std::abs(m.extra_particles_z), std::abs(m.implicit_added_mass_z)});
    if (k >= 100)
      late = std::max({late, std::abs(m.extra_particles_z), std::abs(m.implicit_added_mass_z)});
    worst = std::max({worst, std::abs(m.extra_fluid_x + px), std::abs(m.extra_fluid_z + pz)});
    worst_drag = std::max(worst_drag, std::abs(m.particles_z - m.fluid_z));
    implicit = std::max(implicit, std::abs(m.implicit_added_mass_z));
    for (std::size_t i = 0; i < 200; ++i)
      lift = std::max(lift, std::hypot(coupling.lift_x()[i], coupling.lift_z()[i]));
  }
  EXPECT_GT(scale, 0.0);
  // Stability: the fluid's ∂u/∂t is implicit in its step (fluid.hpp), so once the start-up
  // (the flow switched on under a settled bed, which the added mass resists with up to 0.4
  // of the bed's weight in the first steps) has passed, the summed added-mass forces are a
  // small share of the weight: below 1 % over the last 100 steps (measured 0.3 %).
  // Explicit, the fluid oscillated with period two steps at ±0.2 m/s and the summed force
  // stayed at six times the bed's weight.
  const double weight = 200 * cp.fluid.suspension.particle_mass() * voidwave::kGravity;
  EXPECT_LT(late, 0.01 * weight) << "weight " << weight;
  EXPECT_GT(implicit, 0.0);  // the expanding bed accelerates: the implicit part acts
  EXPECT_GT(lift, 0.0);      // the wall shear of the no-slip channel
  EXPECT_LT(worst, 1e-12 * scale) << "scale " << scale;
  std::printf(
      "added mass + lift, 200 beads: summed optional forces up to %.2g of the weight, %.2g "
      "over the last 100 steps\n",
      scale / weight, late / weight);
  EXPECT_LT(worst_drag, 1e-12 * std::abs(coupling.momentum_balance().particles_z));
  // Every added mass is C ρ_f V_p/ε_p with ε_p in the bed's range.
  const double vp = cp.fluid.suspension.particle_volume();
  for (double ma : coupling.added_mass()) {
    EXPECT_GT(ma, 0.5 * 1000.0 * vp);
    EXPECT_LT(ma, 0.5 * 1000.0 * vp / 0.35);
  }
  // Restart: the coupling's bytes and the bed's checkpoint continue bitwise.
  const fs::path ckpt = fs::temp_directory_path() / "voidwave_added_mass.ckpt";
  b.bed.save_checkpoint(ckpt, coupling.serialize());
  std::string bytes;
  vd::DemSystem again = vd::DemSystem::load_checkpoint(ckpt, {1, 100}, &bytes);
  vd::CfdDemCoupling resumed(again, cp, bytes);
  coupling.advance(b.bed, 10 * cp.substeps + 3);
  resumed.advance(again, 10 * cp.substeps + 3);
  EXPECT_TRUE(again.bitwise_equal(b.bed));
  EXPECT_EQ(resumed.serialize(), coupling.serialize());
  fs::remove(ckpt);
}

// Threads change nothing (issue 9: determinism): the per-particle passes are parallel, the
// deposition serial in particle order, the DEM bitwise thread-independent.
TEST(CfdDem, OneAndTwoThreadsGiveTheSameBits) {
  std::string state[2];
  vd::ParticleSet after[2];
  for (int t = 0; t < 2; ++t) {
    vd::DemParameters p = bead_parameters(0.02, 0.06, 100.0);
    vd::LatticeParameters lat;
    lat.count = 200;
    vd::DemSystem bed(p, vd::loose_lattice(lat), {t + 1, 100});
    bed.run(2000);
    vd::CfdDemCoupling coupling(
        bed, vd::coupling_parameters(p, bed.constants().time_step, request(0.03, 1e-3)));
    coupling.advance(bed, 20 * coupling.parameters().substeps + 7);
    state[t] = coupling.serialize();
    after[t] = bed.particles();
  }
  EXPECT_EQ(state[0], state[1]);
  EXPECT_EQ(after[0].z, after[1].z);
  EXPECT_EQ(after[0].velocity_z, after[1].velocity_z);
}

// Homogeneous beds (issue 5): the bed-averaged solid fraction against the Di Felice
// equilibrium phi0(U) and Richardson-Zaki; the pressure drop across the bed against its
// buoyant weight per area. 500 beads (a 2.5-3 cm bed), 2.5 s: fluidized after 1 s, the
// averages over the last 1.5 s.
//
// Measured (this test's output, 2026-12-15, incremental projection, dem/fluid.hpp):
// U = 0.030 m/s, friction 0.3: phi = 0.4270 (−0.2 % / +1.4 % against Di Felice / R-Z);
// dp = 190.8 Pa against 192.6 Pa, the piston carrying 2.3 Pa (the bottom layer straddles
// the fluid cell at the piston: a boundary share that falls as dz/H) and the walls −0.1 Pa.
// U = 0.018, frictionless: 0.5290 (+2.1 % / +1.8 %), within the 3 %. U = 0.018 with
// friction 0.3: 0.5381 (+3.8 %), the piston carrying 4.1 Pa and the walls −1.5 Pa: in the
// W = d slab Di Felice's 0.518 is a disc area fraction of 0.78, where frictional discs
// jam, so this case asserts 5 % and the issue note names it. (With the non-incremental
// projection used before, 0.432, 0.535 and 0.557: its drag lagged, results/cfd-dem-homogeneity/.)
struct BedCase {
  double superficial_velocity, friction, difelice, richardson_zaki, tolerance;
};
class HomogeneousBed : public ::testing::TestWithParam<BedCase> {};

TEST_P(HomogeneousBed, ExpandsToTheDiFeliceEquilibriumAndCarriesItsWeight) {
  const BedCase c = GetParam();
  SmallBed b(500, 0.08, c.friction);
  const vd::CouplingParameters cp = vd::coupling_parameters(b.params, b.bed.constants().time_step,
                                                            request(c.superficial_velocity, 1e-3));
  vd::CfdDemCoupling coupling(b.bed, cp);
  coupling.advance(b.bed, b.steps_for(1.0));
  const double vp = cp.fluid.suspension.particle_volume(), w = b.params.container.width;
  const double g = voidwave::kGravity, rho_f = cp.fluid.suspension.fluid_density;
  const double area = w * cp.slab_depth;
  const double buoyant = 500 * cp.fluid.suspension.density_difference() * g * vp / area;
  const double weight = 500 * cp.fluid.suspension.particle_mass() * g;
  const int nz = cp.fluid.cells_z;
  const double h = cp.fluid.cell_height;
  double phi_sum = 0.0, dp_sum = 0.0, base_sum = 0.0, wall_sum = 0.0;
  int samples = 0;
  for (int k = 0; k < 30; ++k) {
    coupling.advance(b.bed, b.steps_for(0.05));
    const vd::ParticleSet p = b.bed.particles();
    // Bed height H = 2 mean(z) (exact for a uniform bed), the solid fraction of the
    // interior slab 0.2 H .. 0.8 H (away from the base and the surface layers).
    const double mean_z = std::accumulate(p.z.begin(), p.z.end(), 0.0) / p.size();
    double inside = 0.0;
    const double z1 = 0.4 * mean_z, z2 = 1.6 * mean_z;
    for (double z : p.z) inside += (z >= z1 && z < z2) ? 1.0 : 0.0;
    phi_sum += inside * vp / (area * (z2 - z1));
    // Across the bed: between the centres of the bottom and the top row of cells (liquid
    // only, below the piston and above the bed), less the liquid's hydrostatic pressure.
    const double p_bottom = coupling.row_mean(coupling.fluid().pressure(), 0);
    const double p_top = coupling.row_mean(coupling.fluid().pressure(), nz - 1);
    dp_sum += p_bottom - p_top - rho_f * g * (nz - 1) * h;
    const double base = b.bed.contact_statistics().base_force;
    double fluid_force = 0.0;
    for (double f : coupling.force_z()) fluid_force += f;
    base_sum += base / area;
    wall_sum += (weight - fluid_force - base) / area;  // the particles' momentum balance
    ++samples;
  }
  const double phi = phi_sum / samples, dp = dp_sum / samples, base = base_sum / samples,
               walls = wall_sum / samples;
  std::printf(
      "U = %.3f, friction %.1f: phi = %.4f (Di Felice %.4f, R-Z %.4f), dp = %.2f Pa, "
      "buoyant weight %.2f Pa, piston %.2f Pa, walls %.2f Pa\n",
      c.superficial_velocity, c.friction, phi, c.difelice, c.richardson_zaki, dp, buoyant, base,
      walls);
  EXPECT_NEAR(phi, c.difelice, c.tolerance * c.difelice);
  EXPECT_NEAR(phi, c.richardson_zaki, c.tolerance * c.richardson_zaki);
  // The mixture's momentum balance: the fluid's pressure drop carries what the piston and
  // the walls do not, to 1 % (time-averaged over 1.5 s of a fluctuating bed: the bed's
  // acceleration averages out to 0.3 % here).
  EXPECT_NEAR(dp + base + walls, buoyant, 0.01 * buoyant);
  // The piston's and walls' share: a boundary layer of one fluid cell in a 3 cm bed.
  EXPECT_LT(base + std::abs(walls), 0.05 * buoyant);
}

// phi0 from PHYSICS.md §1 (Di Felice, our calculation; tests/common/drag_verification_test.cpp);
// Richardson-Zaki with n(Re_t = 134) = 4.45 Re_t^-0.1 = 2.74: 1 - (U/V_t)^(1/n).
INSTANTIATE_TEST_SUITE_P(
    CfdDem, HomogeneousBed,
    ::testing::Values(
        BedCase{0.030, 0.3, 0.428005, 1.0 - std::pow(0.030 / 0.134104, 1.0 / 2.7389), 0.03},
        BedCase{0.018, 0.0, 0.518195, 1.0 - std::pow(0.018 / 0.134104, 1.0 / 2.7389), 0.03},
        BedCase{0.018, 0.3, 0.518195, 1.0 - std::pow(0.018 / 0.134104, 1.0 / 2.7389), 0.05}));
