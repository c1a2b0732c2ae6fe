// Unit tests of the DEM core: derived contact constants (PHYSICS.md §2), input
// validation, particle creation, blow-up detection, restart and thread independence.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>

#include "voidwave/dem/coarse_grain.hpp"
#include "voidwave/dem/contact_law.hpp"
#include "voidwave/dem/energy_guard.hpp"
#include "voidwave/dem/initial_conditions.hpp"
#include "voidwave/dem/output.hpp"
#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/system.hpp"

namespace vd = voidwave::dem;

namespace {

// The defaults' beads (1 mm glass) and restitution (0.9), the anchor's k_n and friction.
vd::DemParameters base_parameters() {
  vd::DemParameters p;
  p.contact.normal_stiffness = 1000.0;
  p.contact.friction_coefficient = 0.3;
  p.container = {0.01, 0.05};
  p.integration.steps_per_collision = 25.0;
  return p;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// 60 beads in 7 columns, 0.3 mm apart: they fall, collide and settle.
vd::ParticleSet loose_60() {
  vd::LatticeParameters l;
  l.count = 60;
  l.columns = 7;
  l.pitch = 1.3e-3;
  l.first_x = 0.9e-3;
  l.first_z = 1.0e-3;
  return vd::loose_lattice(l);
}

// A small vibrated bed that exercises friction, walls, the piston and neighbour rebuilds.
vd::DemSystem vibrated_bed(int threads) {
  auto p = base_parameters();
  p.piston = {1.5e-3, 15.0};  // Γ = Aω²/g ≈ 1.4: the bed lifts off and rearranges
  vd::DemSystem s(p, loose_60(), {threads, 50});
  return s;
}

}  // namespace

TEST(DemContactConstants, MatchClosedForms) {
  auto p = base_parameters();
  const auto k = vd::derive_contact_constants(p);
  const double m = 2500.0 * vd::kPi * 1e-9 / 6.0;
  const double m_eff = 0.5 * m;
  const double ln_e = std::log(0.9);
  // PHYSICS.md §2: η_n = 2√(m_eff k_n)(−ln e)/√(π² + ln² e) and
  // t_c = π/√(k_n/m_eff − (η_n/2m_eff)²). Both are closed forms: agreement to a few ulps.
  const double eta =
      2.0 * std::sqrt(m_eff * 1000.0) * (-ln_e) / std::sqrt(vd::kPi * vd::kPi + ln_e * ln_e);
  const double tc = vd::kPi / std::sqrt(1000.0 / m_eff - std::pow(eta / (2.0 * m_eff), 2));
  EXPECT_NEAR(k.normal_damping_particle / eta, 1.0, 1e-14);
  EXPECT_NEAR(k.collision_time_particle / tc, 1.0, 1e-13);
  EXPECT_NEAR(k.collision_time_wall / (std::sqrt(2.0) * tc), 1.0, 1e-13);
  EXPECT_NEAR(k.tangential_stiffness, 2.0 / 7.0 * 1000.0, 1e-12);
  EXPECT_NEAR(k.tangential_damping_particle, 0.5 * eta, 1e-18);
  // The LAMMPS anchor's numbers (params.lmp): m = 1.309e-6 kg, t_c ≈ 8.04e-5 s.
  EXPECT_NEAR(vd::particle_mass(p.particles), 1.3089969389957472e-6, 1e-20);
  EXPECT_NEAR(k.time_step, tc / 25.0, 1e-20);
  EXPECT_TRUE(k.warnings.empty());
}

TEST(DemContactConstants, CollisionTimeRoundTrips) {
  auto p = base_parameters();
  p.contact.normal_stiffness = 0.0;
  p.contact.collision_time = 1.0e-4;
  p.contact.restitution = 0.3;
  const auto k = vd::derive_contact_constants(p);
  EXPECT_NEAR(k.collision_time_particle / 1.0e-4, 1.0, 1e-14);  // closed form: round-off only
  EXPECT_NEAR(k.time_step, 1.0e-4 / 25.0, 1e-19);
}

TEST(DemContactConstants, TimeStepRules) {
  auto p = base_parameters();
  p.integration.steps_per_collision = 12.0;  // accepted with a warning (8 <= N < 20)
  EXPECT_EQ(vd::derive_contact_constants(p).warnings.size(), 1u);
  p.integration.time_step = 1.0e-5;  // t_c/dt ≈ 8.04: still accepted
  EXPECT_NO_THROW(vd::derive_contact_constants(p));
  p.integration.time_step = 2.0e-5;  // t_c/dt ≈ 4: refused, message names field and rule
  const auto msg = message_of([&] { vd::derive_contact_constants(p); });
  EXPECT_NE(msg.find("integration.time_step"), std::string::npos) << msg;
  EXPECT_NE(msg.find("below 8"), std::string::npos) << msg;
}

// The undamped frequencies bound the step too (parameters.cpp): at e = 0.9 and the default
// k_t/k_n = 2/7, w_t = w_n and N = 25 gives w dt = 0.13; at e = 1e-300 the damped t_c is
// 220 times longer and N = 50 gives w dt = 13.8 > pi/8 (such a bed gained energy on a still base).
TEST(DemContactConstants, UndampedFrequenciesBoundTheStep) {
  auto p = base_parameters();
  const auto k = vd::derive_contact_constants(p);
  const double wn = std::sqrt(k.normal_stiffness / (0.5 * vd::particle_mass(p.particles)));
  EXPECT_LT(wn * k.time_step, std::numbers::pi / 8.0);
  p.contact.restitution = 1e-300;
  p.integration.steps_per_collision = 50.0;
  const std::string m = message_of([&] { vd::derive_contact_constants(p); });
  EXPECT_NE(
      m.find("exceeds pi/8: the step does not resolve the contact's undamped normal oscillation"),
      std::string::npos)
      << m;
  p.contact.restitution = 0.9;
  p.contact.tangential_stiffness_ratio = 10.0;  // w_t = sqrt(35) w_n
  p.integration.steps_per_collision = 8.0;
  EXPECT_NE(
      message_of([&] { vd::derive_contact_constants(p); }).find("undamped tangential (rolling)"),
      std::string::npos);
}

TEST(DemContactConstants, BadFieldsAreNamed) {
  struct Case {
    std::function<void(vd::DemParameters&)> edit;
    std::string field;
  };
  const Case cases[] = {
      {[](auto& p) { p.contact.restitution = 0.0; }, "contact.restitution"},
      {[](auto& p) { p.contact.restitution = 1.2; }, "contact.restitution"},
      {[](auto& p) { p.contact.collision_time = 1e-4; }, "contact.collision_time"},
      {[](auto& p) { p.contact.friction_coefficient = -0.1; }, "contact.friction_coefficient"},
      {[](auto& p) { p.particles.diameter = -1.0; }, "particles.diameter"},
      {[](auto& p) { p.container.width = 1e-4; }, "container.width"},
      {[](auto& p) { p.piston.amplitude = 0.06; }, "piston.amplitude"},
      {[](auto& p) { p.integration.neighbour_skin = 0.0; }, "integration.neighbour_skin"},
  };
  for (const auto& c : cases) {
    auto p = base_parameters();
    c.edit(p);
    std::string msg;
    try {
      vd::derive_contact_constants(p);
    } catch (const vd::ParameterError& e) {
      msg = e.what();
    }
    EXPECT_NE(msg.find(c.field), std::string::npos) << "expected '" << c.field << "' in: " << msg;
  }
}

TEST(DemContactLaw, CoulombCapAndSlipReset) {
  const vd::SpringDashpotLaw<double> law{1000.0, 0.0, 300.0, 0.0, 0.5, 0.0};
  double xi = 0.0;
  // Overlap 1e-5 m: f_n = −0.01 N, cap 0.005 N. A slip of 1e-4 m would give 0.03 N.
  const auto f = vd::spring_dashpot_force<true, false>(law, 1e-5, 0.0, 1.0, 1e-4, xi);
  EXPECT_DOUBLE_EQ(f.normal, -0.01);
  EXPECT_DOUBLE_EQ(f.tangential, -0.005);
  EXPECT_DOUBLE_EQ(xi, 0.005 / 300.0);  // spring reset to exactly the cap
  // Cohesion raises the cap by c.
  const vd::SpringDashpotLaw<double> sticky{1000.0, 0.0, 300.0, 0.0, 0.5, 0.002};
  double xi2 = 0.0;
  const auto g = vd::spring_dashpot_force<true, true>(sticky, 1e-5, 0.0, 1.0, 1e-4, xi2);
  EXPECT_DOUBLE_EQ(g.tangential, -0.007);
}

TEST(DemLattice, ReproducesMakeLatticePy) {
  // Values printed by Python 3 for make_lattice.py's x (random.seed(12345)).
  const auto s = vd::loose_lattice({});
  ASSERT_EQ(s.size(), 2500u);
  EXPECT_DOUBLE_EQ(s.x[0], 0.0006166619872545341);
  EXPECT_DOUBLE_EQ(s.x[1], 0.0018260169169457068);
  EXPECT_DOUBLE_EQ(s.x[17], 0.00186621193929393);
  EXPECT_DOUBLE_EQ(s.x[1234], 0.0030889250231976788);
  EXPECT_DOUBLE_EQ(s.x[2499], 0.0043995053794693255);
  EXPECT_DOUBLE_EQ(s.z[2499], 0.625e-3 + 156 * 1.25e-3);  // top particle y = 0.195625
}

TEST(DemInput, RejectsOverlapOutsideAndBelowPiston) {
  const auto p = base_parameters();
  vd::ParticleSet overlap;
  overlap.add(0.003, 0.002);
  overlap.add(0.0039, 0.002);
  auto msg = message_of([&] { vd::DemSystem(p, overlap); });
  EXPECT_NE(msg.find("overlap by"), std::string::npos) << msg;

  vd::ParticleSet outside;
  outside.add(0.0003, 0.002);
  msg = message_of([&] { vd::DemSystem(p, outside); });
  EXPECT_NE(msg.find("outside the side walls"), std::string::npos) << msg;

  vd::ParticleSet below;
  below.add(0.005, 0.0002);
  msg = message_of([&] { vd::DemSystem(p, below); });
  EXPECT_NE(msg.find("below the piston"), std::string::npos) << msg;
}

TEST(DemRun, BlowUpNamesStepParticleAndCause) {
  auto p = base_parameters();
  p.integration.gravity = 0.0;
  vd::ParticleSet s;
  s.add(0.003, 0.01);
  s.add(0.0045, 0.01);
  s.velocity_x = {60.0, -60.0};  // far beyond what k_n = 1000 N/m can stop within d/2
  vd::DemSystem sys(p, s, {1, 1});
  try {
    sys.run(200);
    FAIL() << "no SimulationError";
  } catch (const vd::SimulationError& e) {
    const std::string msg = e.what();
    EXPECT_GE(e.particle_id(), 0);
    EXPECT_GT(e.step(), 0);
    EXPECT_NE(msg.find("overlaps"), std::string::npos) << msg;
    EXPECT_NE(msg.find("likely cause"), std::string::npos) << msg;
  }
}

TEST(DemRun, RestartContinuesBitwise) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto file = dir / ("voidwave_dem_restart_" + std::to_string(::getpid()) + ".ckpt");
  auto a = vibrated_bed(1);
  a.run(3000);
  a.save_checkpoint(file);
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".tmp"));  // renamed into place
  a.run(4000);
  auto b = vd::DemSystem::load_checkpoint(file, {1, 50});
  b.run(4000);
  std::filesystem::remove(file);
  EXPECT_GT(a.neighbour_rebuilds(), 3);  // the run crossed several rebuilds
  EXPECT_TRUE(a.bitwise_equal(b));
}

TEST(DemRun, ThreadCountDoesNotChangeBits) {
  // Every sum has a fixed order (see system.hpp), so the results are bitwise equal for
  // any thread count, not merely equal to round-off.
  auto one = vibrated_bed(1);
  auto two = vibrated_bed(2);
  auto three = vibrated_bed(3);
  one.run(3000);
  two.run(3000);
  three.run(3000);
  EXPECT_GT(one.neighbour_rebuilds(), 3);
  EXPECT_TRUE(one.bitwise_equal(two));
  EXPECT_TRUE(one.bitwise_equal(three));
}

TEST(DemRun, CheckpointErrors) {
  const auto file = std::filesystem::temp_directory_path() / "voidwave_not_a_checkpoint";
  {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    std::fputs("hello", f);
    std::fclose(f);
  }
  EXPECT_THROW(vd::DemSystem::load_checkpoint(file), vd::CheckpointError);
  std::filesystem::remove(file);
  EXPECT_THROW(vd::DemSystem::load_checkpoint(file), vd::CheckpointError);
}

TEST(DemInitialConditions, RandomInsertionKeepsGapsAndIsReproducible) {
  vd::RandomInsertionParameters q;
  q.count = 300;
  q.z_max = 0.05;
  const auto a = vd::random_insertion(q);
  const auto b = vd::random_insertion(q);
  ASSERT_EQ(a.size(), 300u);
  EXPECT_EQ(a.x, b.x);  // same seed, same draws
  double closest = 1.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_GE(a.x[i], q.x_min);
    EXPECT_LE(a.z[i], q.z_max);
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      closest = std::min(closest, std::hypot(a.x[i] - a.x[j], a.z[i] - a.z[j]));
    }
  }
  EXPECT_GE(closest, q.diameter + q.gap);  // exact: the acceptance test is this inequality
  // A bed from random insertion is accepted by DemSystem (no overlaps, inside the walls).
  auto p = base_parameters();
  p.container = {0.02, 0.06};
  EXPECT_NO_THROW(vd::DemSystem(p, a));
  q.count = 100000;  // cannot fit
  q.max_attempts = 100000;
  EXPECT_THROW(vd::random_insertion(q), vd::ParameterError);
}

TEST(DemOutput, SnapshotSeriesAndCsv) {
  auto p = base_parameters();
  vd::ParticleSet s;
  s.add(0.002, 0.003);
  s.add(0.005, 0.004);
  s.velocity_x = {0.25, -0.5};
  vd::DemSystem sys(p, s);
  const std::string vtp = vd::particles_vtp(sys);
  EXPECT_NE(vtp.find("NumberOfPoints=\"2\""), std::string::npos);
  EXPECT_NE(vtp.find("0.0050000000000000001 0 0.0040000000000000001"), std::string::npos) << vtp;
  EXPECT_NE(vtp.find("-0.5 0 0"), std::string::npos);
  const std::string pvd = vd::pvd_collection({{0.0, "p_0.vtp"}, {0.5, "p_1.vtp"}});
  EXPECT_NE(pvd.find("timestep=\"0.5\" part=\"0\" file=\"p_1.vtp\""), std::string::npos);
  const std::string head = vd::energies_csv_header("scene: test\nk_n = 1000");
  EXPECT_EQ(head.rfind("# scene: test\n# k_n = 1000\n", 0), 0u);
  const std::string row = vd::energies_csv_row(sys);
  // time, translational energy ½ m (0.25² + 0.5²) with m = 1.309e-6 kg.
  const double m = vd::particle_mass(p.particles);
  EXPECT_EQ(row.rfind("0,", 0), 0u) << row;
  EXPECT_NEAR(std::stod(row.substr(2)), 0.5 * m * (0.0625 + 0.25), 1e-9 * m);
}

TEST(DemRun, TangentialHistorySurvivesNeighbourRebuilds) {
  // A settled frictional bed rides a piston at Γ = Aω²/g = 0.32 (no lift-off), so it moves
  // nearly rigidly while its sticking contacts hold static tangential forces (k_t ξ).
  // With a 0.05 mm skin the lists are rebuilt (and re-sorted) every ~0.1 mm of travel;
  // with a 1 mm skin never (the piston travels ±0.2 mm). The two runs differ only in the order of
  // the force sums (round-off) unless the history is lost or mismatched at a rebuild, which would
  // let the bed creep and rearrange (mutation check: dropping the transfer gives ≈ 1e-6 m).
  auto p = base_parameters();
  vd::LatticeParameters l;
  l.count = 40;
  l.columns = 6;
  l.pitch = 1.3e-3;
  l.first_x = 1.2e-3;
  l.first_z = 0.7e-3;
  vd::DemSystem settler(p, vd::loose_lattice(l), {1, 1000});
  vd::settle(settler, {1.0e-13, 10000, 20});
  const vd::ParticleSet settled = settler.particles();
  auto run = [&](double skin) {
    auto q = p;
    q.integration.neighbour_skin = skin;
    q.integration.initial_overlap_tolerance = 1.0e-5;
    vd::DemSystem sys(q, settled, {1, 1000});
    sys.run(20000);  // rebuild the static tangential forces from ξ = 0
    sys.start_piston({0.2e-3, 20.0});
    sys.run(static_cast<std::int64_t>(0.1 / sys.constants().time_step));  // two cycles
    EXPECT_GT(sys.energies().tangential_elastic, 0.0);
    return std::make_pair(sys.particles(), sys.neighbour_rebuilds());
  };
  const auto [a, rebuilds_a] = run(0.5e-4);
  const auto [b, rebuilds_b] = run(1.0e-3);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max({worst, std::abs(a.x[i] - b.x[i]), std::abs(a.z[i] - b.z[i])});
  }
  std::printf("rebuilds %lld vs %lld, max position difference %.3e m\n",
              static_cast<long long>(rebuilds_a), static_cast<long long>(rebuilds_b), worst);
  EXPECT_GT(rebuilds_a, 20);
  EXPECT_LE(rebuilds_b, 2);
  EXPECT_LT(worst, 3.0e-5);
}

TEST(DemRun, ExternalForces) {
  // A constant external force F on a free sphere: velocity Verlet integrates constant
  // accelerations exactly, so z(t) = z0 + ½ (F/m − g) t² to round-off (1e-15 m here).
  auto p = base_parameters();
  vd::ParticleSet s;
  s.add(0.005, 0.02);
  s.add(0.002, 0.03);
  vd::DemSystem sys(p, s, {1, 100});
  const double m = vd::particle_mass(p.particles);
  const double g = p.integration.gravity;
  sys.set_external_forces({0.0, 0.0}, {m * g, 3.0 * m * g});  // 0: hovers; 1: rises at 2g
  sys.run(1000);
  const double t = sys.time();
  const auto q = sys.particles();
  EXPECT_NEAR(q.z[0], 0.02, 1e-15);
  EXPECT_NEAR(q.z[1], 0.03 + 0.5 * (2.0 * g) * t * t, 1e-14);
  // Checkpoints carry the external forces; clearing them restores free fall.
  const auto file = std::filesystem::temp_directory_path() /
                    ("voidwave_dem_external_" + std::to_string(::getpid()) + ".ckpt");
  sys.save_checkpoint(file);
  auto restored = vd::DemSystem::load_checkpoint(file, {1, 100});
  std::filesystem::remove(file);
  EXPECT_TRUE(restored.bitwise_equal(sys));
  sys.clear_external_forces();
  const double v0 = sys.particles().velocity_z[0];
  sys.run(100);
  EXPECT_NEAR(sys.particles().velocity_z[0], v0 - g * 100 * sys.constants().time_step, 1e-15);
  EXPECT_THROW(sys.set_external_forces({0.0}, {0.0}), vd::ParameterError);
}

TEST(DemRun, NonFiniteStateStopsAndLastCheckpointSurvives) {
  auto p = base_parameters();
  vd::ParticleSet s;
  s.add(0.005, 0.02);
  vd::DemSystem sys(p, s, {1, 10});
  sys.run(20);
  const auto file = std::filesystem::temp_directory_path() /
                    ("voidwave_dem_blowup_" + std::to_string(::getpid()) + ".ckpt");
  sys.save_checkpoint(file);
  const auto saved = vd::DemSystem::load_checkpoint(file, {1, 10});
  // A finite but absurd force overflows the velocity to inf and the position to NaN.
  sys.set_external_forces({0.0}, {1.0e305});
  try {
    sys.run(100);
    FAIL() << "no SimulationError";
  } catch (const vd::SimulationError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.particle_id(), 0);
    EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
    EXPECT_NE(msg.find("step 30"), std::string::npos) << msg;  // first check after 20
  }
  // The checkpoint on disk is the state before the blow-up.
  const auto reloaded = vd::DemSystem::load_checkpoint(file, {1, 10});
  std::filesystem::remove(file);
  EXPECT_TRUE(reloaded.bitwise_equal(saved));
  EXPECT_EQ(reloaded.step(), 20);
}

// The settled packing (coarse_grain.hpp, PHYSICS.md §4 "One definition of φ"): a square
// lattice of touching beads, 20 across a 2 cm channel and 50 high, is π/6 in the W = d slab;
// its band 0.2-0.8 of the bed height (10 d to 40 d, 30 whole rows) reads exactly that. A
// hexagonal lattice (rows of 20 and 19 beads, √3/2 d apart) is π/(3√3) × 19.5/20 in the
// slab; its band cuts two rows of ~40, whose partial volumes are off by at most half a
// row's share each way: 1.5 % relative.
TEST(CoarseGrain, SettledSolidFractionIsTheInteriorPackingInTheSlabDefinition) {
  const double d = 1e-3, width = 0.02;
  vd::ParticleSet square;
  for (int j = 0; j < 50; ++j)
    for (int i = 0; i < 20; ++i) square.add(0.5 * d + i * d, 0.5 * d + j * d);
  EXPECT_NEAR(vd::settled_solid_fraction(square, d, width, d), std::numbers::pi / 6.0, 1e-12);
  vd::ParticleSet hex;
  const double dz = 0.5 * std::sqrt(3.0) * d;
  for (int j = 0; j < 80; ++j)
    for (int i = 0; i < (j % 2 == 0 ? 20 : 19); ++i)
      hex.add((j % 2 == 0 ? 0.5 : 1.0) * d + i * d, 0.5 * d + j * dz);
  const double expected = std::numbers::pi / (3.0 * std::sqrt(3.0)) * 19.5 / 20.0;
  EXPECT_NEAR(vd::settled_solid_fraction(hex, d, width, d), expected, 1.5e-2 * expected);
  EXPECT_TRUE(std::isnan(vd::settled_solid_fraction(vd::ParticleSet{}, d, width, d)));
}

// --- the dry-DEM energy guard (dem/energy_guard.hpp, issue 19) -----------------------------

// A real bed inside the guard: 60 beads settling from a loose lattice on the still base
// (energy falls), then vibrated at Gamma = 1.4 (kinetic energy below the bouncing-bead
// bound), checked every 100 steps.
TEST(DemEnergyGuard, ADissipativeBedStaysInside) {
  vd::DemParameters p = base_parameters();  // the still base: as run_scene settles
  vd::DemSystem s(p, loose_60(), {1, 50});
  p.piston = {1.5e-3, 15.0};
  vd::EnergyGuard guard(p, s.size(), s.constants().steps_per_collision);
  guard.reset(s.energies(), false, s.time());
  const double e0 = s.energies().total();
  for (int k = 0; k < 400; ++k) {
    s.run(100);
    ASSERT_NO_THROW(guard.check(s.energies(), s.time())) << "step " << s.step();
  }
  EXPECT_LT(s.energies().total(), e0);
  s.start_piston(p.piston);
  guard.reset(s.energies(), true, s.time());
  double peak = 0.0;
  for (int k = 0; k < 400; ++k) {
    s.run(100);
    peak = std::max(peak, s.energies().kinetic());
    ASSERT_NO_THROW(guard.check(s.energies(), s.time())) << "step " << s.step();
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_LT(peak, 0.1 * guard.kinetic_bound());  // the bound is not tight, but not vacuous
}

// The bounds as stated in the header, and the refusals they give.
TEST(DemEnergyGuard, TripsOnGrowthAndNamesTheCause) {
  vd::DemParameters p = base_parameters();
  p.piston = {1.5e-3, 15.0};
  const std::size_t n = 60;
  vd::EnergyGuard guard(p, n, vd::derive_contact_constants(p).steps_per_collision);
  const double m = vd::particle_mass(p.particles), g = p.integration.gravity;
  EXPECT_NEAR(guard.still_tolerance(), 0.01 * 60 * m * g * 1e-3, 1e-18);
  const double aw = 1.5e-3 * 2.0 * std::numbers::pi * 15.0;
  const double vb = 1.9 / 0.1 * aw + std::sqrt(2.0 * g * 0.05);
  EXPECT_NEAR(guard.kinetic_bound(), 10.0 * 60 * 0.5 * m * vb * vb, 1e-12 * guard.kinetic_bound());
  vd::Energies e;
  e.gravitational = 1e-3;
  guard.reset(e, false, 0.0);
  e.translational = 0.9 * guard.still_tolerance();
  EXPECT_NO_THROW(guard.check(e, 0.1));
  e.translational = 1.1 * guard.still_tolerance();
  const std::string m1 = message_of([&] { guard.check(e, 0.2); });
  EXPECT_NE(
      m1.find(
          "dry DEM energy guard: on the still base the bed's energy rose from 0.001 J (t = 0 s)"),
      std::string::npos)
      << m1;
  EXPECT_NE(m1.find("t_c/dt = 25; raise dem.steps_per_collision"), std::string::npos) << m1;
  guard.reset(e, true, 0.0);  // a moving piston may add energy, up to the kinetic bound
  e.translational = 0.9 * guard.kinetic_bound();
  EXPECT_NO_THROW(guard.check(e, 0.3));
  e.translational = 1.1 * guard.kinetic_bound();
  EXPECT_NE(
      message_of([&] { guard.check(e, 0.4); }).find("exceeds 10 times the bouncing-bead bound"),
      std::string::npos);
  p.contact.restitution = 1.0;  // no bound: Fermi acceleration is physical
  vd::EnergyGuard elastic(p, n, vd::derive_contact_constants(p).steps_per_collision);
  elastic.reset(e, true, 0.0);
  e.translational = 1e30;
  EXPECT_NO_THROW(elastic.check(e, 0.5));
}
