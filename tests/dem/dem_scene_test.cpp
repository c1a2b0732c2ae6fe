// Scene -> DEM parameters (dem/src/scene.cpp, common/schema/dem.toml): defaults,
// mapping, and bad inputs with the messages that name the cause.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "dem_command.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/dem/initial_conditions.hpp"
#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/scene.hpp"

namespace vd = voidwave::dem;
using voidwave::InputError;
using voidwave::Scene;

namespace {

// A tiny dry bed: 48 beads on a fixed base, a few thousand steps.
const std::string kTiny = R"(
[particles]
count = 48
[channel]
width = 0.01
[dem]
container_height = 0.03
settle = false
duration = 0.002
snapshot_interval = 0.001
statistics_interval = 0.001
png_interval = 0.0
checkpoint_interval = 0.0
)";

Scene tiny(const std::vector<std::string>& overrides = {}, const std::string& extra = "") {
  return Scene::from_string(kTiny + extra, "tiny.toml", overrides);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "no error";
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("voidwave_dem_scene_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Runs dem_command and returns the InputError message (or a note that there was none).
std::string command_error(const Scene& scene, const std::string& name) {
  const auto dir = temp_dir(name);
  std::ostringstream out, err;
  const std::string m =
      message_of([&] { voidwave::dem_command(scene, dir.string(), "", true, out, err); });
  std::filesystem::remove_all(dir);
  return m;
}

std::string lammps_data(const std::vector<std::pair<double, double>>& xz) {
  std::ostringstream s;
  s.precision(12);
  s << "test\n\n" << xz.size() << " atoms\n1 atom types\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < xz.size(); ++i)
    s << i + 1 << " 1 1.0e-3 2500.0 " << xz[i].first << " " << xz[i].second << " 0.0\n";
  return s.str();
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE((haystack).find(needle), std::string::npos) << "message: " << (haystack)

}  // namespace

TEST(DemScene, DefaultsMapToTheAnchorsParameters) {
  const Scene scene = Scene::from_string("[dem]\n", "empty-dem.toml");
  const vd::DemScene s = vd::dem_scene_from_scene(scene);
  const vd::DemParameters& p = s.parameters;
  EXPECT_EQ(p.particles.diameter, 1.0e-3);
  EXPECT_EQ(p.particles.density, 2500.0);
  // Neither k_n nor t_c: k_n = 1000 N/m, the LAMMPS anchor's.
  EXPECT_EQ(p.contact.normal_stiffness, 1000.0);
  EXPECT_EQ(p.contact.collision_time, 0.0);
  EXPECT_EQ(p.contact.restitution, 0.9);
  EXPECT_EQ(p.contact.friction_coefficient, 0.3);
  EXPECT_EQ(p.contact.cohesion, 0.0);
  EXPECT_EQ(p.contact.tangential_stiffness_ratio, 2.0 / 7.0);  // the TOML literal is exact
  EXPECT_EQ(p.contact.tangential_damping_ratio, 0.5);
  EXPECT_EQ(p.container.width, 0.02);
  EXPECT_EQ(p.container.height, 0.25);
  EXPECT_EQ(p.piston.amplitude, 0.0);  // no [base]: fixed base
  EXPECT_EQ(p.integration.time_step, 0.0);
  EXPECT_EQ(p.integration.steps_per_collision, 20.0);
  EXPECT_EQ(p.integration.neighbour_skin, 1.0e-4);
  EXPECT_EQ(s.execution.threads, 1);
  EXPECT_EQ(s.count, 2500);
  EXPECT_EQ(s.initial_condition, vd::InitialCondition::lattice);
  // The anchor's make_lattice.py: 16 columns, pitch 1.25 mm, jitter 0.05 mm, seed 12345.
  EXPECT_EQ(s.lattice.columns, 16);
  EXPECT_DOUBLE_EQ(s.lattice.pitch, 1.25e-3);
  EXPECT_DOUBLE_EQ(s.lattice.first_x, 0.625e-3);
  EXPECT_DOUBLE_EQ(s.lattice.jitter, 5.0e-5);
  EXPECT_EQ(s.lattice.seed, 12345u);
  EXPECT_TRUE(s.settle);
  EXPECT_EQ(s.settle_kinetic_energy, 1e-10);
  EXPECT_EQ(s.duration, 10.0);
  // Derived constants of the default: m = rho pi d^3/6 = 1.309e-6 kg, m_eff = m/2,
  // t_c = sqrt(pi^2 + ln^2 0.9) sqrt(m_eff / k_n) = 8.04e-5 s, dt = t_c / 20.
  const vd::ContactConstants k = vd::derive_contact_constants(p);
  const double m = 2500.0 * vd::kPi * 1e-9 / 6.0;
  const double tc =
      std::sqrt(vd::kPi * vd::kPi + std::log(0.9) * std::log(0.9)) * std::sqrt(0.5 * m / 1000.0);
  EXPECT_NEAR(k.collision_time_particle, tc, 1e-15);
  EXPECT_NEAR(k.time_step, tc / 20.0, 1e-17);
  EXPECT_NEAR(tc, 8.04e-5, 0.01e-5);
}

TEST(DemScene, KeysMapOneToOne) {
  const Scene scene = Scene::from_string(R"(
[particles]
diameter = 2.0e-3
density = 1200.0
count = 30
[channel]
width = 0.03
[base]
amplitude = 1.0e-3
frequency = 12.0
[dem]
collision_time = 2.0e-4
restitution = 0.5
friction_coefficient = 0.1
cohesion = 1e-6
tangential_stiffness_ratio = 0.5
tangential_damping_ratio = 0.25
time_step = 5.0e-6
neighbour_skin = 2.0e-4
threads = 2
container_height = 0.1
initial_condition = "random"
insertion_gap = 0.1
seed = 7
duration = 0.5
)",
                                         "mapped.toml");
  const vd::DemScene s = vd::dem_scene_from_scene(scene);
  const vd::DemParameters& p = s.parameters;
  EXPECT_EQ(p.particles.diameter, 2.0e-3);
  EXPECT_EQ(p.particles.density, 1200.0);
  EXPECT_EQ(p.contact.collision_time, 2.0e-4);
  EXPECT_EQ(p.contact.normal_stiffness, 0.0);
  EXPECT_EQ(p.contact.restitution, 0.5);
  EXPECT_EQ(p.contact.friction_coefficient, 0.1);
  EXPECT_EQ(p.contact.cohesion, 1e-6);
  EXPECT_EQ(p.contact.tangential_stiffness_ratio, 0.5);
  EXPECT_EQ(p.contact.tangential_damping_ratio, 0.25);
  EXPECT_EQ(p.integration.time_step, 5.0e-6);
  EXPECT_EQ(p.integration.neighbour_skin, 2.0e-4);
  EXPECT_EQ(p.container.width, 0.03);
  EXPECT_EQ(p.container.height, 0.1);
  EXPECT_EQ(p.piston.amplitude, 1.0e-3);
  EXPECT_EQ(p.piston.frequency, 12.0);
  EXPECT_EQ(s.execution.threads, 2);
  EXPECT_EQ(s.initial_condition, vd::InitialCondition::random);
  EXPECT_EQ(s.insertion.count, 30);
  EXPECT_EQ(s.insertion.x_min, 1.0e-3);
  EXPECT_EQ(s.insertion.x_max, 0.03 - 1.0e-3);
  EXPECT_EQ(s.insertion.z_max, 0.1 - 1.0e-3);  // absent dem.insertion_height
  EXPECT_DOUBLE_EQ(s.insertion.gap, 2.0e-4);
  EXPECT_EQ(s.insertion.seed, 7u);
  EXPECT_EQ(s.duration, 0.5);
  // t_c given: dt / t_c from the explicit time step, t_c/dt = 40.
  EXPECT_NEAR(vd::derive_contact_constants(p).steps_per_collision, 40.0, 1e-9);
  const vd::ParticleSet particles = vd::initial_particles(s);
  EXPECT_EQ(particles.size(), 30u);
  EXPECT_EQ(vd::dem_parameters_from_scene(scene).contact.restitution, 0.5);
}

TEST(DemScene, LatticeFromTheSceneReproducesTheAnchorLattice) {
  const vd::DemScene s = vd::dem_scene_from_scene(Scene::from_string("[dem]\n", "anchor.toml"));
  const vd::ParticleSet a = vd::initial_particles(s), b = vd::loose_lattice({});
  ASSERT_EQ(a.size(), 2500u);
  ASSERT_EQ(b.size(), 2500u);
  // pitch = 1.25 · 1e-3 may differ from the literal 1.25e-3 by one ulp: 1e-15 m.
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_NEAR(a.x[i], b.x[i], 1e-15);
    ASSERT_NEAR(a.z[i], b.z[i], 1e-15);
  }
}

TEST(DemSceneErrors, UnknownKeyIsNamedWithASuggestion) {
  const std::string m = message_of([] { tiny({}, "restitutoin = 0.5\n"); });
  EXPECT_CONTAINS(m, "tiny.toml:");
  EXPECT_CONTAINS(m, "unknown key 'dem.restitutoin'");
  EXPECT_CONTAINS(m, "did you mean 'dem.restitution'");
}

TEST(DemSceneErrors, RestitutionOutOfRange) {
  const std::string m = message_of([] { tiny({"dem.restitution=1.5"}); });
  EXPECT_CONTAINS(m, "--set dem.restitution=1.5");
  EXPECT_CONTAINS(m, "dem.restitution = 1.5 is out of range: allowed (0, 1]");
}

TEST(DemSceneErrors, TimeStepTooLargeForTheCollision) {
  // t_c = 8.04e-5 s: dt = 2e-5 s gives t_c/dt = 4 < 8 (PHYSICS.md §2 refuses below 8).
  const std::string m = message_of([] { vd::dem_scene_from_scene(tiny({"dem.time_step=2e-5"})); });
  EXPECT_CONTAINS(m, "tiny.toml: dem.time_step = 2.0000000000000002e-05");
  EXPECT_CONTAINS(m, "is below 8");
  EXPECT_CONTAINS(m, "PHYSICS.md");
  const std::string n =
      message_of([] { vd::dem_scene_from_scene(tiny({"dem.steps_per_collision=5"})); });
  EXPECT_CONTAINS(n, "tiny.toml: dem.steps_per_collision = 5: t_c / dt below 8");
  // Between 8 and 20: accepted with a warning.
  const auto k = vd::derive_contact_constants(
      vd::dem_parameters_from_scene(tiny({"dem.steps_per_collision=12"})));
  ASSERT_EQ(k.warnings.size(), 1u);
  EXPECT_CONTAINS(k.warnings[0], "below 20");
}

TEST(DemSceneErrors, StiffnessAndCollisionTimeConflict) {
  const std::string m = message_of([] {
    vd::dem_scene_from_scene(tiny({"dem.collision_time=1e-4", "dem.normal_stiffness=2000"}));
  });
  EXPECT_CONTAINS(m,
                  "tiny.toml: dem.collision_time = 0.0001 s and dem.normal_stiffness = 2000 N/m "
                  "are both given");
  EXPECT_CONTAINS(m, "give one of them");
  const std::string n = message_of([] {
    vd::dem_scene_from_scene(tiny({"dem.time_step=1e-6", "dem.steps_per_collision=30"}));
  });
  EXPECT_CONTAINS(n, "dem.time_step = 1e-06 s and dem.steps_per_collision = 30 are both given");
}

TEST(DemSceneErrors, PistonAmplitudeThroughTheTop) {
  const std::string m = message_of(
      [] { vd::dem_scene_from_scene(tiny({}, "[base]\namplitude = 0.03\nfrequency = 5.0\n")); });
  EXPECT_CONTAINS(m, "tiny.toml: base.amplitude = 0.0299999");
  EXPECT_CONTAINS(m, "must stay below dem.container_height");
}

// CFD-DEM scenes (issue 5 bad inputs): each refused before any work with the key, the
// value and the allowed range; U above the terminal velocity is a warning that says when.
const char* const kFluid =
    "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-3\nsuperficial_velocity = 0.03\n";

TEST(DemSceneErrors, FluidCellSmallerThanABead) {
  const std::string m =
      message_of([] { vd::dem_scene_from_scene(tiny({"fluid.cell_size=5e-4"}, kFluid)); });
  EXPECT_CONTAINS(m,
                  "tiny.toml: fluid.cell_size = 0.0005 m is smaller than a bead "
                  "(particles.diameter = 0.001 m)");
  EXPECT_CONTAINS(m, ">= 2-3 d");
}

TEST(DemSceneErrors, ZeroSmoothingWidth) {
  const std::string m = message_of([] { tiny({"fluid.smoothing_width=0"}, kFluid); });
  EXPECT_CONTAINS(m, "fluid.smoothing_width");
  EXPECT_CONTAINS(m, "0");
  EXPECT_CONTAINS(m, "fluid.smoothing_width = 0 is out of range: allowed (0, 1] m");
  const std::string n =
      message_of([] { vd::dem_scene_from_scene(tiny({"fluid.smoothing_width=0.01"}, kFluid)); });
  EXPECT_CONTAINS(
      n, "fluid.smoothing_width = 0.01 m: its kernel support 3 sigma exceeds channel.width");
  EXPECT_CONTAINS(n, "(0, channel.width / 3]");
}

TEST(DemSceneErrors, FluidStepBeyondTheCouplingBound) {
  const std::string m =
      message_of([] { vd::dem_scene_from_scene(tiny({"fluid.time_step=0.02"}, kFluid)); });
  EXPECT_CONTAINS(m, "fluid.time_step = 0.02 s exceeds the coupling stability bound");
  EXPECT_CONTAINS(m, "m_p/beta_p = 0.0074");  // a packed bed (eps = 0.4) at U = 0.03
}

// The optional forces of PHYSICS.md §3 reach the coupling from the same keys the 1D models
// read (closures.added_mass) and from fluid.saffman_lift; both are off by default (model A).
TEST(DemScene, AddedMassAndLiftKeysReachTheCoupling) {
  const vd::DemScene off = vd::dem_scene_from_scene(tiny({}, kFluid));
  EXPECT_EQ(off.coupling.added_mass, 0.0);
  EXPECT_FALSE(off.coupling.saffman_lift);
  const vd::DemScene on = vd::dem_scene_from_scene(
      tiny({"closures.added_mass=0.5", "fluid.saffman_lift=true"}, kFluid));
  EXPECT_EQ(on.coupling.added_mass, 0.5);
  EXPECT_TRUE(on.coupling.saffman_lift);
  const std::string m =
      message_of([] { vd::dem_scene_from_scene(tiny({"closures.added_mass=-1"}, kFluid)); });
  EXPECT_CONTAINS(m, "closures.added_mass");
}

TEST(DemSceneErrors, SuperficialVelocityAboveTerminalWarnsOfWashOut) {
  const auto dir = temp_dir("washout");
  std::ostringstream out, err;
  const Scene scene = tiny({"fluid.superficial_velocity=0.2", "dem.duration=1e-3",
                            "dem.fluidize_time=0", "dem.settle=false"},
                           kFluid);
  try {
    voidwave::dem_command(scene, dir.string(), "", true, out, err);
  } catch (const std::exception&) {
  }
  std::filesystem::remove_all(dir);
  EXPECT_CONTAINS(err.str(),
                  "warning: fluid.superficial_velocity = 0.2 m/s is not below the terminal "
                  "velocity V_t = 0.1341 m/s");
  EXPECT_CONTAINS(err.str(), "washes out");
  EXPECT_CONTAINS(err.str(), "after about");
}

TEST(DemSceneErrors, NotADemScene) {
  const std::string m =
      command_error(Scene::from_string("[particles]\ncount = 10\n", "nodem.toml"), "nodem");
  EXPECT_CONTAINS(m, "nodem.toml: the scene has no [dem] section");
}

TEST(DemSceneErrors, OverlappingFileParticles) {
  const auto dir = temp_dir("overlap");
  const auto file = dir / "overlap.data";
  std::ofstream(file) << lammps_data({{0.003, 0.002}, {0.0035, 0.002}});
  const std::string m = command_error(tiny({"particles.count=2", "dem.initial_condition=file",
                                            "dem.initial_file=\"" + file.string() + "\""}),
                                      "overlap_run");
  EXPECT_CONTAINS(m,
                  "tiny.toml: dem.initial_condition: initial particles 0 and 1 overlap by 0.0005");
  EXPECT_CONTAINS(m, "dem.initial_overlap_tolerance = 1e-05");
  std::filesystem::remove_all(dir);
}

TEST(DemSceneErrors, FileParticlesOutsideTheWalls) {
  const auto dir = temp_dir("outside");
  const auto file = dir / "outside.data";
  std::ofstream(file) << lammps_data({{0.003, 0.002}, {0.0098, 0.002}});  // width 0.01, r = 0.5 mm
  const std::string m = command_error(tiny({"particles.count=2", "dem.initial_condition=file",
                                            "dem.initial_file=\"" + file.string() + "\""}),
                                      "outside_run");
  EXPECT_CONTAINS(m, "initial particle 1 at (x, z) = (0.0098, 0.002) m is outside the side walls");
  EXPECT_CONTAINS(m, "width = 0.01");
  // The file holds 2 particles: particles.count must agree.
  const std::string n = command_error(
      tiny({"dem.initial_condition=file", "dem.initial_file=\"" + file.string() + "\""}),
      "count_run");
  EXPECT_CONTAINS(n, "holds 2 particles but particles.count = 48");
  std::filesystem::remove_all(dir);
}

// Issue 19: particles.count was accepted up to 1e9 (~420 GiB), which the kernel killed
// while the lattice was built. The estimate (dem/src/scene.cpp, measured bytes a bead and a
// cell) refuses it before any allocation; the seed's 2500 beads need ~20 MB.
TEST(DemSceneErrors, BedPastHalfThePhysicalMemoryIsRefusedWithTheEstimate) {
  const std::string m = message_of([] {
    vd::dem_scene_from_scene(tiny({"particles.count=1000000000", "dem.container_height=100"}));
  });
  EXPECT_CONTAINS(m, "tiny.toml: particles.count = 1000000000 in a 0.01 x 100 m container, ");
  EXPECT_CONTAINS(m, "would need ~419 GiB of memory (450 B a bead");  // 1e9 x 450 B + 1e6 x 16 B
  EXPECT_CONTAINS(m, "(half the physical memory); use fewer beads");
  EXPECT_EQ(message_of([] { vd::dem_scene_from_scene(tiny({"particles.count=2500"})); }),
            "no error");
  // The CSV rows held until the end count too: 1e6 s of statistics every 1e-6 s (1e12 rows).
  const std::string r = message_of([] {
    vd::dem_scene_from_scene(tiny({"dem.duration=1e6", "dem.statistics_interval=1e-6"}));
  });
  EXPECT_CONTAINS(r, "1e+12 statistics rows");
  EXPECT_CONTAINS(r, "or longer output intervals");
}

TEST(DemSceneErrors, LatticeAboveTheContainer) {
  // 48 beads in 8 columns: 6 rows up to z = 6.9 mm, above a 5 mm container.
  const std::string m = command_error(tiny({"dem.container_height=0.005"}), "tall");
  EXPECT_CONTAINS(m, "is above dem.container_height = 0.005");
}

// Found by tests/stress/stress_commands.py: initial particles outside the walls or a
// missing data file were refused (exit 2) after scene.toml was written; now before.
TEST(DemSceneErrors, BadInitialParticlesAreRefusedBeforeAnythingIsWritten) {
  for (const std::vector<std::string>& o : std::vector<std::vector<std::string>>{
           {"dem.lattice_columns=100"},
           {"dem.initial_condition=file", "dem.initial_file=missing.data"}}) {
    const auto dir = temp_dir("refused_early") / "out";
    std::ostringstream out, err;
    const std::string m =
        message_of([&] { voidwave::dem_command(tiny(o), dir.string(), "", true, out, err); });
    EXPECT_CONTAINS(m, "tiny.toml: dem.initial_condition: ");
    EXPECT_FALSE(std::filesystem::exists(dir)) << o[0];
    std::filesystem::remove_all(dir.parent_path());
  }
}

// Found by tests/stress/stress_commands.py, accepted before: scales beyond double
// precision (t_c and dt infinite and NaN outputs at k_n = 5e-324 N/m; an infinite
// tangential energy at k_t/k_n = 5e-324; an int64 overflow of the step count at
// dt = 5e-324 s), and CFD-DEM beads lighter than the liquid (the drag law's Newton failed).
TEST(DemSceneErrors, ScalesBeyondDoublePrecisionAndFloatingBeadsAreRefused) {
  for (const std::string& o : {std::string("dem.normal_stiffness=5e-324"),
                               std::string("dem.tangential_stiffness_ratio=5e-324"),
                               std::string("dem.time_step=5e-324")}) {
    const std::string m = message_of([&] { vd::dem_scene_from_scene(tiny({o})); });
    EXPECT_CONTAINS(m, "beyond double precision");
  }
  const std::string n =
      message_of([] { vd::dem_scene_from_scene(tiny({"dem.time_step=1e-290"})); });
  EXPECT_CONTAINS(n, "steps, beyond 2^53");
  const std::string f =
      message_of([] { vd::dem_scene_from_scene(tiny({"particles.density=900"}, kFluid)); });
  EXPECT_CONTAINS(f, "particles.density = 900 kg/m^3 must exceed fluid.density = 1000 kg/m^3");
}

TEST(DemSceneErrors, KeysOfAnotherInitialCondition) {
  const std::string m =
      message_of([] { tiny({}, "initial_condition = \"random\"\nlattice_spacing = 1.5\n"); });
  EXPECT_CONTAINS(m,
                  "dem.lattice_spacing applies only when dem.initial_condition = \"lattice\" (here "
                  "\"random\")");
  const std::string n = message_of([] { tiny({"dem.initial_condition=file"}); });
  EXPECT_CONTAINS(n, "missing key 'dem.initial_file'");
}

TEST(DemSceneErrors, MissingFileAndBadRestart) {
  const std::string m = command_error(
      tiny({"dem.initial_condition=file", "dem.initial_file=\"/nonexistent/x.data\""}), "nofile");
  EXPECT_CONTAINS(m, "cannot open LAMMPS data file /nonexistent/x.data");
  std::ostringstream out, err;
  const auto dir = temp_dir("norestart");
  const std::string n = message_of(
      [&] { voidwave::dem_command(tiny(), dir.string(), "/nonexistent.ckpt", true, out, err); });
  std::filesystem::remove_all(dir);
  EXPECT_CONTAINS(
      n, "tiny.toml: --restart /nonexistent.ckpt: its companion file /nonexistent.ckpt.json");
}

TEST(DemScenes, DryBedSceneIsSmallAndShaken) {
  const Scene scene =
      Scene::from_file(std::filesystem::path(VOIDWAVE_SOURCE_DIR) / "scenes/dry-bed.toml");
  const vd::DemScene s = vd::dem_scene_from_scene(scene);
  vd::require_dem_scene(scene);
  EXPECT_EQ(s.count, 320);
  EXPECT_EQ(s.lattice.columns, 16);
  // Gamma = A (2 pi f)^2 / g = 1.36 > 1: the bed lifts off the piston every cycle.
  const double w = 2.0 * vd::kPi * s.parameters.piston.frequency;
  EXPECT_NEAR(s.parameters.piston.amplitude * w * w / 9.81, 1.36, 0.01);
  // About 0.5 s simulated at dt = 1.6e-6 s: 3.1e5 steps of 320 beads, ~3 s on one core.
  const auto k = vd::derive_contact_constants(s.parameters);
  EXPECT_LT((s.duration + s.settle_max_time) / k.time_step * 320, 3e8);
  EXPECT_TRUE(k.warnings.empty());
}

TEST(DemScenes, AnchorSceneHasTheLammpsParameters) {
  const Scene scene = Scene::from_file(std::filesystem::path(VOIDWAVE_SOURCE_DIR) /
                                       "scenes/dem-anchor-settle.toml");
  const vd::DemScene s = vd::dem_scene_from_scene(scene);
  const auto k = vd::derive_contact_constants(s.parameters);
  // params.lmp: k_n = 1000 N/m, dt = 5e-6 s, gamma_n(pp) = 2 zeta sqrt(k_n / m_eff) per unit
  // mass, i.e. eta_n = m_eff gamma_n = 2 zeta sqrt(m_eff k_n).
  EXPECT_EQ(k.normal_stiffness, 1000.0);
  EXPECT_EQ(k.time_step, 5.0e-6);
  const double m = 2500.0 * vd::kPi * 1e-9 / 6.0;
  const double zeta = -std::log(0.9) / std::sqrt(vd::kPi * vd::kPi + std::log(0.9) * std::log(0.9));
  EXPECT_NEAR(k.normal_damping_particle, 2.0 * zeta * std::sqrt(0.5 * m * 1000.0), 1e-15);
  EXPECT_NEAR(k.steps_per_collision, 16.08, 0.01);
  ASSERT_EQ(k.warnings.size(), 1u);  // t_c/dt below 20, the anchor's choice
  // The anchor's settle: 20000-step chunks, at most 30.
  EXPECT_NEAR(s.settle_check_interval / k.time_step, 20000.0, 1e-6);
  EXPECT_NEAR(s.settle_max_time / s.settle_check_interval, 30.0, 1e-9);
  const vd::ParticleSet a = vd::initial_particles(s), b = vd::loose_lattice({});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a.x[i], b.x[i], 1e-15);
}
