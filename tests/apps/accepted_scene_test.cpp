// Issue 19, "every accepted scene runs or is refused up front": scenes the reader accepts
// that used to fail after the start (exit 3), crash (exit 1) or run out of memory, each now
// refused before any work with exit code 2 and a message naming key, value and fix, or
// made to run; and the particle-volume guard of twofluid (exit 3 when it trips).
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/stability/map.hpp"
#include "voidwave/twofluid/column.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave {
namespace {

using test_support::CliRun;
using test_support::run;

std::filesystem::path temp_dir(const std::string& stem) {
  const auto dir =
      std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

// --- 1. central schemes on a piston bed ---------------------------------------------------

// They failed on the seed bed at t ~ 3e-6 to 1e-5 s (phi at -1e-8 above the free surface,
// CVODE flag -10, exit 3) on every grid; now refused by the scene-to-run check, before the
// steady-bed start-up: no run header on stderr, no file written.
TEST(AcceptedScene, CentralSchemeOnAPistonBedIsRefusedUpFront) {
  const auto dir = temp_dir("voidwave_central_piston");
  for (const std::string scheme : {"central2", "central4"}) {
    for (const std::string command : {"twofluid", "global"}) {
      std::vector<std::string> args{"twofluid"};
      if (command == "global") args = {"stability", "global"};
      args.insert(args.end(), {"--set", "twofluid.scheme=" + scheme, "--out", dir.string()});
      const CliRun r = run(args);
      EXPECT_EQ(r.code, kExitInputError) << command << " " << scheme << ": " << r.err;
      EXPECT_NE(
          r.err.find("twofluid.scheme = \"" + scheme +
                     "\": central schemes are not bounded at the free surface of a piston bed "
                     "(phi -> 0 above it); use twofluid.scheme = \"muscl\", or twofluid.boundary = "
                     "\"periodic\""),
          std::string::npos)
          << r.err;
      EXPECT_TRUE(r.out.empty()) << r.out;
      EXPECT_EQ(r.err.find("twofluid: piston bed"), std::string::npos)
          << "the run started: " << r.err;
      EXPECT_EQ(r.err.find("base state of the unforced bed"), std::string::npos)
          << "the run started: " << r.err;
      EXPECT_FALSE(std::filesystem::exists(dir)) << "work started: " << dir;
    }
  }
}

TEST(AcceptedScene, CentralSchemesStillRunAPeriodicColumn) {
  const auto dir = temp_dir("voidwave_central_periodic");
  for (const std::string scheme : {"central2", "central4"}) {
    const CliRun r = run({"twofluid", "--set", "twofluid.scheme=" + scheme, "--set",
                          "twofluid.boundary=periodic", "--set", "twofluid.initial_amplitude=0.01",
                          "--set", "twofluid.end_time=0.1", "--out", dir.string(), "--json"});
    ASSERT_EQ(r.code, 0) << scheme << ": " << r.err;
    EXPECT_GT(nlohmann::json::parse(r.out)["solver"]["steps"].get<long>(), 0);
  }
  std::filesystem::remove_all(dir);
}

// --- 2. the Jacobian colouring of periodic columns ----------------------------------------

// The colours band_colouring promises: proper (cells at most d apart, circularly on a
// ring, differ) and as few as the graph allows: min(n, d + 1) on an open row; on a ring
// n if n <= 2d + 1 (a complete graph), else ceil(n / floor(n / (d + 1))), the chromatic
// number of the ring's d-th power. Every length up to 1100 cells, the stencils of muscl and
// central2 (d = 6) and central4 (d = 8). The greedy colouring it replaces needed more than
// 16 colours (32 Jet components) on 512 and 800 cells of central4.
TEST(AcceptedScene, BandColouringIsProperAndMinimalOnEveryGrid) {
  for (int d : {6, 8}) {
    for (bool periodic : {false, true}) {
      for (int n = 8; n <= 1100; ++n) {
        const std::vector<int> c = twofluid::band_colouring(n, d, periodic);
        ASSERT_EQ(static_cast<int>(c.size()), n);
        for (int i = 0; i < n; ++i)
          for (int o = 1; o <= d; ++o) {
            const int j = periodic ? (i + o) % n : i + o;
            if (j >= n || j == i) continue;
            ASSERT_NE(c[i], c[j]) << "n = " << n << ", d = " << d << (periodic ? " ring" : " row")
                                  << ": cells " << i << " and " << j;
          }
        const int colours = *std::max_element(c.begin(), c.end()) + 1;
        const int q = n / (d + 1);
        const int fewest = !periodic ? std::min(n, d + 1) : n <= 2 * d + 1 ? n : (n + q - 1) / q;
        ASSERT_EQ(colours, fewest) << "n = " << n << ", d = " << d << (periodic ? " ring" : " row");
      }
    }
  }
}

// The grids that failed with "Jacobian colouring needs more than 32 colours" (exit 1), and
// the 17-cell ring (34 colours: two Jacobian passes): a few time steps each.
TEST(AcceptedScene, PeriodicCentral4RunsOnAnyGrid) {
  const auto dir = temp_dir("voidwave_central4_grids");
  for (int cells : {512, 800, 17}) {
    const CliRun r =
        run({"twofluid", "--set", "twofluid.boundary=periodic", "--set", "twofluid.scheme=central4",
             "--set", "twofluid.length=0.04", "--set", "twofluid.initial_amplitude=0.01", "--set",
             "twofluid.cells=" + std::to_string(cells), "--set", "twofluid.end_time=0.01", "--set",
             "twofluid.output_interval=0.01", "--out", dir.string(), "--json"});
    ASSERT_EQ(r.code, 0) << cells << " cells: " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["solver"]["steps"].get<long>(), 2) << cells;
    EXPECT_GE(j["solver"]["jacobian_evaluations"].get<long>(), 1) << cells;
    EXPECT_LT(j["particle_volume_drift"].get<double>(), 1e-12) << cells;
  }
  std::filesystem::remove_all(dir);
}

// --- 3. stability maps too large to hold --------------------------------------------------

// 10^5 x 10^5 points died of std::bad_alloc (exit 1) after allocating; now refused with the
// estimate before any work.
TEST(AcceptedScene, MapTooLargeIsRefusedWithTheEstimate) {
  const auto dir = temp_dir("voidwave_huge_map");
  const CliRun r = run({"stability", "map", "--x", "fluid.superficial_velocity=0.01:0.05:100000",
                        "--y", "base.frequency=0.5:5:100000", "--out", dir.string()});
  EXPECT_EQ(r.code, kExitInputError) << r.err;
  for (const std::string fragment : {"--x fluid.superficial_velocity (100000 values) x --y "
                                     "base.frequency (100000 values) = 1e+10 points would "
                                     "need ~4.86e+03 GiB of memory",
                                     "the limit is 1e+07 points", "use fewer points"})
    EXPECT_NE(r.err.find(fragment), std::string::npos) << fragment << "\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "map.csv"));
}

TEST(AcceptedScene, MapBudgetLimits) {
  const stability::MapAxis u{"fluid.superficial_velocity", 0.01, 0.05, 3162},
      f{"base.frequency", 0.5, 5.0, 3162};
  EXPECT_NO_THROW(stability::require_map_fits(u, f, 0.0));  // 9.998e6 points: under the cap
  stability::MapAxis f2 = f;
  f2.count = 3163;  // 1.0001e7 points
  EXPECT_THROW(stability::require_map_fits(u, f2, 0.0), InputError);
  // The memory bound, here 100 MB: 10^6 points need 522 MB.
  const stability::MapAxis a{"fluid.superficial_velocity", 0.01, 0.05, 1000},
      b{"base.frequency", 0.5, 5.0, 1000};
  EXPECT_NO_THROW(stability::require_map_fits(a, b, 1e9));
  try {
    stability::require_map_fits(a, b, 1e8);
    FAIL() << "10^6 points in 100 MB";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1e+06 points would need ~0.486 GiB of memory"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("and 0.0931 GiB of memory (half the physical memory)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_GT(physical_memory_bytes(), 1e8);  // sysconf works here
}

// --- 4. the particle-volume guard -------------------------------------------------------

TEST(AcceptedScene, ParticleVolumeGuardTripsAboveItsBound) {
  // A doctored state: the seed-like periodic column with one cell's phi raised by 1e-6,
  // a relative change of the total 1e-6 / (0.428 * 64) = 3.7e-8 > 1e-8.
  twofluid::ColumnParameters p;
  p.boundary = twofluid::Boundary::periodic;
  p.length = 0.05;
  p.cells = 64;
  const twofluid::TwoFluidColumn col(p);
  std::vector<double> y = col.cosine_state(0.428, 0.01, 1);
  const double v0 = col.particle_volume(y.data());
  EXPECT_EQ(twofluid::check_particle_volume(0.5, v0, v0), 0.0);
  y[20] += 1e-9;  // 3.7e-11 relative: round-off would be 1e-15, far below, still passes
  EXPECT_LT(twofluid::check_particle_volume(0.5, col.particle_volume(y.data()), v0),
            twofluid::kParticleVolumeDriftBound);
  y[20] += 1e-6;
  try {
    twofluid::check_particle_volume(1.5, col.particle_volume(y.data()), v0);
    FAIL() << "a drift of 3.7e-8 passed";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    for (const char* fragment :
         {"at t = 1.5 s the total particle volume has drifted by 3.65e-08 relative",
          "the bound is 1e-08", "conservation broke", "report the scene"})
      EXPECT_NE(m.find(fragment), std::string::npos) << fragment << "\n" << m;
  }
  EXPECT_THROW(twofluid::check_particle_volume(1.0, std::nan(""), v0), NumericalError);
}

// The seed scene run (piston, forced at 2 Hz, 10 s): the guard checks every output; the
// drift at the end is ~1e-15 (run.hpp: the round-off of the sum), 1e-7 of the bound.
TEST(AcceptedScene, SeedRunDriftIsFarBelowTheGuard) {
  const auto dir = temp_dir("voidwave_seed_drift");
  const CliRun r = run({"twofluid", "--out", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const double drift = nlohmann::json::parse(r.out)["particle_volume_drift"].get<double>();
  EXPECT_LT(drift, 1e-5 * twofluid::kParticleVolumeDriftBound);
  std::filesystem::remove_all(dir);
}

// The fields of a run are held in memory until it ends: a million outputs of 10^5 cells
// (10^11 rows, ~1e4 GiB) are refused before the steady-bed start-up, with the estimate.
TEST(AcceptedScene, TwofluidOutputsPastHalfThePhysicalMemoryAreRefused) {
  const auto dir = temp_dir("voidwave_tf_outputs");
  // (20000 cells: at 1e5 the empty cells' viscous rate, ~1/h^2, passes 1/min_step and that
  // refusal, require_resolvable_rates, comes first.)
  const CliRun r =
      run({"twofluid", "--set", "twofluid.cells=20000", "--set", "twofluid.end_time=1000", "--set",
           "twofluid.output_interval=0.0002", "--out", dir.string()});
  EXPECT_EQ(r.code, kExitInputError) << r.err;
  EXPECT_NE(
      r.err.find("<built-in seed scene>: twofluid.end_time / twofluid.output_interval = 5e+06 "
                 "outputs of twofluid.cells = 20000 rows each"),
      std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("(half the physical memory); use a longer twofluid.output_interval"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("twofluid: piston bed"), std::string::npos) << "the run started: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// Found by tests/stress/stress_commands.py: a probe above a periodic column (the default
// 0.05 m in a 0.04 m column) or above a piston column wrote NaN rows (exit 0). A periodic
// column is read modulo its length (z = 0.09 m is z = 0.01 m); a piston probe outside
// [A, L - A] is refused up front.
TEST(AcceptedScene, ProbesAbovePeriodicColumnsWrapAndOutsidePistonColumnsAreRefused) {
  const auto dir = temp_dir("voidwave_probes");
  const CliRun r = run({"twofluid", "--set", "twofluid.boundary=periodic", "--set",
                        "twofluid.length=0.04", "--set", "twofluid.initial_amplitude=0.01", "--set",
                        "twofluid.probe_heights=[0.01, 0.09]", "--set", "twofluid.end_time=0.01",
                        "--set", "twofluid.output_interval=0.01", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const CsvTable t = read_csv(dir / "probes.csv");
  ASSERT_EQ(t.rows.size(), 4u);
  for (std::size_t k = 0; k < 4; k += 2) {
    EXPECT_TRUE(std::isfinite(t.rows[k][2]));
    EXPECT_EQ(t.rows[k][2], t.rows[k + 1][2]);  // phi at 0.01 m and at 0.09 m = 0.01 m + 2 L
    EXPECT_EQ(t.rows[k][3], t.rows[k + 1][3]);
  }
  std::filesystem::remove_all(dir);
  const CliRun q =
      run({"twofluid", "--set", "twofluid.probe_heights=[0.05, 30]", "--out", dir.string()});
  EXPECT_EQ(q.code, kExitInputError);
  EXPECT_NE(
      q.err.find(
          "twofluid.probe_heights holds 30 m, outside the column: the allowed range is [0.0015, "),
      std::string::npos)
      << q.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// arkode-imex on the built-in seed bed stopped at t = 0.09 s (flag -3, exit 3): above the
// bed mu_p / (rho_p (phi + dilute_floor)) ~ 400 m^2/s, which the implicit stages damp but
// the pair's embedded error estimate does not; the step needed more than 7 error-test
// failures to shrink (twofluid/src/integrator.cpp). 0.2 s passes the old failure twice over;
// the column holds its particles as the cvode-bdf run does, to the guard's round-off.
TEST(AcceptedScene, ArkodeImexRunsTheSeedBed) {
  const auto dir = temp_dir("voidwave_seed_imex");
  const CliRun r = run({"twofluid", "--set", "twofluid.method=arkode-imex", "--set",
                        "twofluid.end_time=0.2", "--out", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["time_reached"].get<double>(), 0.2);
  EXPECT_LT(j["particle_volume_drift"].get<double>(), 1e-5 * twofluid::kParticleVolumeDriftBound);
  std::filesystem::remove_all(dir);
}

// The muscl piston bed whose nearly empty freeboard (phi ~ 1e-29, where the viscous
// diffusivity mu_p / (rho phi_min) is ~400 m^2/s) needed more than CVODE's default 7
// error-test failures in one step to shrink to a step it accepts: it stopped at t = 0.31 s
// with flag -3 (and so did the seed DEM scene with its fitted response closures, and trial
// closures inside the waveform fit); with 50 allowed, as for arkode-imex, it runs. The
// runs that never needed more than 7 are unchanged (the limit is only reached on a failure).
TEST(AcceptedScene, CvodeRecoversFromTheFreeboardsErrorTestFailures) {
  const auto dir = temp_dir("voidwave_freeboard");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "small.toml")
      << "[particles]\ndiameter = 0.001\ndensity = 2500.0\ncount = 1000\n"
         "[fluid]\ndensity = 1000.0\nviscosity = 1.0e-3\nsuperficial_velocity = 0.030\n"
         "[base]\namplitude = 1.0e-4\nfrequency = 2.0\n[channel]\nwidth = 0.02\n"
         "[closures.particle_pressure]\nmodel = \"linear\"\nslope = 6.0\n"
         "[closures.particle_viscosity]\nmodel = \"constant\"\nvalue = 1.0\n"
         "[twofluid]\nscheme = \"muscl\"\ncells = 64\nend_time = 0.6\noutput_interval = 0.02\n"
         "checkpoint_interval = 0.0\n";
  const CliRun r =
      run({"twofluid", (dir / "small.toml").string(), "--out", (dir / "run").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["time_reached"].get<double>(), 0.6);
  EXPECT_LT(j["particle_volume_drift"].get<double>(), twofluid::kParticleVolumeDriftBound);
  std::filesystem::remove_all(dir);
}

// --- 4b. explicit fixed steps and beds that leave the domain (stress_commands.py) ---------

// Gershgorin's bound holds: on a small seed column the largest |eigenvalue| of the
// Jacobian (dense, Eigen) is at most the largest row sum of |J|, for the whole right-hand
// side (arkode-erk) and for the transport alone (arkode-imex's explicit part).
TEST(AcceptedScene, GershgorinRadiusBoundsTheJacobiansSpectrum) {
  const twofluid::TwoFluidRun run = twofluid::twofluid_run_from_scene(
      Scene::builtin_seed({"twofluid.cells=24", "twofluid.length=0.3"}));
  const twofluid::TwoFluidColumn column(run.column);
  const std::vector<double> y = column.bed_state(run.uniform_solid_fraction, run.solid_height);
  for (const twofluid::RhsPart part : {twofluid::RhsPart::all, twofluid::RhsPart::transport}) {
    const int n = column.size();
    std::vector<double> values(column.jacobian_row_indices().size());
    ASSERT_EQ(column.jacobian(0.0, y.data(), values.data(), part), 0);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
    const std::vector<int>& starts = column.jacobian_column_starts();
    for (int j = 0; j < n; ++j)
      for (int k = starts[j]; k < starts[j + 1]; ++k)
        J(column.jacobian_row_indices()[k], j) = values[k];
    const double spectral_radius = J.eigenvalues().cwiseAbs().maxCoeff();
    const double radius = twofluid::gershgorin_radius(column, y, part);
    EXPECT_GT(spectral_radius, 0.0);
    EXPECT_LE(spectral_radius, radius * (1.0 + 1e-12));
  }
}

// arkode-erk with twofluid.fixed_step above 2 / (Gershgorin radius) blew up (ERKStepEvolve
// flag -11, exit 3; 19 stress draws, shrunk to fixed_step = 1 s): now refused before any
// work with the allowed range; a step at half the bound runs.
TEST(AcceptedScene, ExplicitFixedStepAboveTheStabilityBoundIsRefusedUpFront) {
  const auto dir = temp_dir("voidwave_fixed_step");
  const std::vector<std::string> keys{"twofluid.method=arkode-erk", "twofluid.cells=32",
                                      "twofluid.end_time=0.02", "twofluid.output_interval=0.01",
                                      "twofluid.checkpoint_interval=0"};
  const twofluid::TwoFluidRun base = twofluid::twofluid_run_from_scene(Scene::builtin_seed(keys));
  const twofluid::TwoFluidColumn column(base.column);
  const double bound = twofluid::kExplicitStabilityLimit /
                       twofluid::gershgorin_radius(
                           column, column.bed_state(base.uniform_solid_fraction, base.solid_height),
                           twofluid::RhsPart::all);
  ASSERT_TRUE(std::isfinite(bound) && bound > 0.0);
  auto args = [&](double step) {
    std::vector<std::string> a{"twofluid", "--out", dir.string(), "--json"};
    for (const std::string& k : keys) a.insert(a.end(), {"--set", k});
    std::ostringstream s;
    s << std::setprecision(17) << step;
    a.insert(a.end(), {"--set", "twofluid.fixed_step=" + s.str()});
    return a;
  };
  const CliRun refused = run(args(1.5 * bound));
  EXPECT_EQ(refused.code, kExitInputError) << refused.err;
  EXPECT_NE(refused.err.find("twofluid.fixed_step = "), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("is above the stability bound of the explicit method arkode-erk"),
            std::string::npos)
      << refused.err;
  EXPECT_TRUE(refused.out.empty());
  EXPECT_FALSE(std::filesystem::exists(dir)) << "work started";
  const CliRun runs = run(args(0.5 * bound));
  ASSERT_EQ(runs.code, 0) << runs.err;
  EXPECT_EQ(nlohmann::json::parse(runs.out)["time_reached"].get<double>(), 0.02);
  std::filesystem::remove_all(dir);
}

// A particle pressure stiff enough to spread the steady bed's surface over the whole domain
// (stress draws with P' ~ 1e3-1e6 Pa) stopped at the run's lid guard (exit 3, "the bed
// reaches the top 5 % of the domain") at the first output, or timed out in the start-up:
// now the start-up checks the bed every simulated second and refuses (exit 2) before
// anything is written, naming twofluid.length.
TEST(AcceptedScene, ASteadyBedThatFillsTheDomainIsRefusedBeforeAnythingIsWritten) {
  const auto dir = temp_dir("voidwave_spread_bed");
  const CliRun r = run({"twofluid", "--set", "closures.particle_pressure.model=linear", "--set",
                        "closures.particle_pressure.slope=1e5", "--set", "twofluid.cells=64",
                        "--out", dir.string()});
  EXPECT_EQ(r.code, kExitInputError) << r.err;
  EXPECT_NE(r.err.find("the steady bed of the start-up (PHYSICS.md §5) reaches z = "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("raise twofluid.length above"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "fields.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
  std::filesystem::remove_all(dir);
}

// Found by the long stress run of 01a7e75 (issue 19), each refused before any work now: a
// periodic column shorter than 10 beads (5e-324 m: zero-width cells, NaN at t = 0), no
// dilute floor above a piston bed (0/0 in the empty cells, CVODE flag -9), and rates past
// 1 / min_step: a divergent mu_p of ~1e15 Pa s in the bed, or a dilute floor of 1e-12 in the
// empty cells (CVODE at h = 1e-14 s, ARK-IMEX flag -11). The messages say where and what to change.
TEST(AcceptedScene, UnresolvableScenesOfTheStressRunAreRefusedWithTheKeyToChange) {
  const auto dir = temp_dir("voidwave_unresolvable");
  const struct {
    std::vector<std::string> set;
    std::vector<std::string> said;
  } cases[] = {
      {{"twofluid.boundary=periodic", "twofluid.length=5e-324"},
       {"twofluid.length = 4.94066e-324 m is", "allowed twofluid.length >= 0.01 m"}},
      {{"twofluid.dilute_floor=0"},
       {"twofluid.dilute_floor = 0 on a piston bed", "allowed (0, 0.01], default 1e-6"}},
      {{"closures.particle_viscosity.model=divergent", "closures.particle_viscosity.value=2.56",
        "closures.particle_viscosity.exponent=20", "closures.packing_fraction=0.5"},
       {"the model's fastest rate at the initial state is up to", "beyond 1/min_step = 1e+14 1/s",
        "In the bed mu_p(phi) = ", "lower closures.particle_viscosity"}},
      {{"twofluid.dilute_floor=1e-12"},
       {"It is the viscous diffusion of the empty cells",
        "raise twofluid.dilute_floor (default 1e-6)"}},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args{"twofluid"};
    for (const std::string& kv : c.set) args.insert(args.end(), {"--set", kv});
    args.insert(args.end(), {"--out", dir.string()});
    const CliRun r = run(args);
    EXPECT_EQ(r.code, kExitInputError) << c.set[0] << ": " << r.err;
    for (const std::string& f : c.said)
      EXPECT_NE(r.err.find(f), std::string::npos) << f << " in " << r.err;
    EXPECT_EQ(r.err.find("twofluid: piston bed"), std::string::npos)
        << "the run started: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir)) << c.set[0] << ": work started";
  }
  // The seed bed itself is five orders of magnitude inside the bound.
  const twofluid::TwoFluidRun seed = twofluid::twofluid_run_from_scene(Scene::builtin_seed({}));
  const twofluid::TwoFluidColumn column(seed.column);
  const double radius = twofluid::gershgorin_radius(
      column, column.bed_state(seed.uniform_solid_fraction, seed.solid_height),
      twofluid::RhsPart::all);
  EXPECT_GT(radius, 1e8);
  EXPECT_LT(radius, 1e10);
}

// A stiff P_p throws the surface of the start-up's step-shaped bed against the lid within
// milliseconds (phi at packing in the top cell, CVODE flag -10 before the first whole-second
// check): the failing state is checked too, and the scene is refused as one whose steady
// bed does not fit. The start-up runs at the default tolerances at most: at the run's
// atol 1e-3 the same kind of bed blew up to |v| ~ 1e10 m/s instead (issue 19).
TEST(AcceptedScene, AStartUpThatFailsAtTheLidIsTheSteadyBedRefusal) {
  const auto dir = temp_dir("voidwave_lid_startup");
  for (const char* atol : {"1e-9", "1e-3"}) {
    const CliRun r =
        run({"twofluid", "--set", "closures.particle_pressure.model=kinetic", "--set",
             "closures.particle_pressure.scale=2.5e5", "--set",
             "closures.particle_pressure.exponent=2e-5", "--set", "twofluid.cells=97", "--set",
             std::string("twofluid.absolute_tolerance=") + atol, "--out", dir.string()});
    EXPECT_EQ(r.code, kExitInputError) << atol << ": " << r.err;
    EXPECT_NE(r.err.find("the steady bed of the start-up (PHYSICS.md §5) reaches z = "),
              std::string::npos)
        << atol << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "fields.csv"));
  }
  std::filesystem::remove_all(dir);
}

// Integrator tolerances at the schema's old edges failed after the start (exit 3): an
// absolute tolerance of 5e-324 made CVODE's error weights infinite (flag -10 at t = 0), one
// of 0.88-1 or a relative one of 0.1 let phi leave [0, phi_max). The reader now refuses
// them with the range and the reason, before any work.
TEST(AcceptedScene, IntegratorTolerancesOutsideWhatDoublePrecisionAndPhiAllowAreRefused) {
  const auto dir = temp_dir("voidwave_tolerances");
  for (const std::string& set : {std::string("twofluid.absolute_tolerance=5e-324"),
                                 std::string("twofluid.absolute_tolerance=1"),
                                 std::string("twofluid.relative_tolerance=0.1"),
                                 std::string("twofluid.relative_tolerance=1e-15")}) {
    const CliRun r = run({"twofluid", "--set", set, "--out", dir.string()});
    EXPECT_EQ(r.code, kExitInputError) << set << ": " << r.err;
    EXPECT_NE(r.err.find("is out of range: allowed ["), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir)) << set << ": work started";
  }
}

// --- 5. found by the stress test of `voidwave stability` (tests/stress/README.md) --------

// Scenes inside the schema's ranges whose suspension or uniform state is beyond double
// precision: exit 3 (the terminal velocity's Newton iteration), NaN in the JSON (exit 0),
// or a stalled k+ continuation (timeout) before; now refused up front with the values.
TEST(AcceptedScene, SuspensionsBeyondDoublePrecisionAreRefused) {
  const struct {
    std::vector<std::string> sets;
    std::string fragment;
  } cases[] = {
      {{"fluid.viscosity=5e-324"},  // was: exit 0, NaN in c_k, m, tau, omega0
       "fluid.viscosity = 4.94066e-324 Pa s: the beads' weight 7.70476e-06 N, Stokes velocity inf "
       "m/s, viscous "
       "velocity mu_f/(rho_f d) 4.94066e-324 m/s and Archimedes number inf must each lie in "
       "[1e-150, 1e150]"},
      {{"fluid.density=5e-324"},  // was: exit 3, difelice_terminal_velocity: Newton did not
                                  // converge
       "fluid.density = 4.94066e-324 kg/m^3, fluid.viscosity = 0.001 Pa s: the beads' weight"},
      {{"particles.diameter=1e-300"},  // was: exit 3, the same
       "particles.diameter = 1e-300 m, particles.density = 2500 kg/m^3"},
      {{"closures.particle_viscosity.value=5e-324"},  // was: a timeout (k+ continuation from Im w =
                                                      // inf)
       "cannot be analysed: the particle viscosity per unit mass nu = mu_p(phi0)/(phi0 rho_T) is "
       "not representable "
       "in double precision (mu_p(phi0) = 4.94066e-324 Pa s, nu = 0 m^2/s"},
      {{"fluid.superficial_velocity=5e-324", "closures.packing_fraction=0.9999999999999999",
        "closures.particle_pressure.model=linear"},  // was: a timeout
       "(U = 4.94066e-324 m/s) cannot be analysed: the drag law's slopes at the uniform state are "
       "not representable"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args{"stability", "--json"};
    for (const std::string& set : c.sets) args.insert(args.end(), {"--set", set});
    const CliRun r = run(args);
    EXPECT_EQ(r.code, kExitInputError) << c.sets[0] << ": " << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.fragment << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

// The finite-precision limit of small viscosities now runs: mu_p = 1e-200 Pa s stalled the
// k+ continuation (w^2 overflowed, the continuation crept by 1e-13 of its start).
TEST(AcceptedScene, TinyParticleViscosityRuns) {
  const CliRun r =
      run({"stability", "--json", "--set", "closures.particle_viscosity.value=1e-200"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["classification"], "convective");
  EXPECT_TRUE(j["forcing"][0]["spatial_growth_rate"].is_number());
  EXPECT_TRUE(j["absolute_frequency_im"].is_number());
}

// A map whose axis reaches such values marks those points "no uniform state" (code 4)
// instead of stopping the process: d = 1e-300 m threw a NumericalError inside the OpenMP
// loop (std::terminate, exit 134), and mu_p = 1e-300 Pa s stalled the continuation.
TEST(AcceptedScene, MapThroughDegenerateSuspensions) {
  const auto dir = temp_dir("voidwave_degenerate_map");
  const CliRun r =
      run({"stability", "map", "--x", "particles.diameter=1e-300:1e-3:2", "--y",
           "closures.particle_viscosity.value=1e-300:1:2", "--out", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points"].get<int>(), 4);
  EXPECT_EQ(j["counts"]["no uniform state"].get<int>(), 2);  // d = 1e-300 m
  EXPECT_EQ(j["counts"]["convective"].get<int>(), 2);  // the seed beads, mu_p = 1e-300 and 1 Pa s
  std::filesystem::remove_all(dir);
}

// Every reproducer the stress test saved (tests/stress/regressions/) now passes the same
// contract in-process: exit 0 with finite JSON numbers (null only where documented), or
// exit 2 with a message and nothing on stdout.
TEST(AcceptedScene, StressReproducersRunOrAreRefused) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(VOIDWAVE_STRESS_DIR "/regressions")) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    std::vector<std::string> args{"stability", e.path().string(), "--json"};
    std::ifstream f(e.path());
    for (std::string line; std::getline(f, line);)
      if (line.starts_with("# args: ")) {
        for (const auto& a : nlohmann::json::parse(line.substr(8)))
          args.push_back(a.get<std::string>());
        break;
      }
    const CliRun r = run(args);
    ASSERT_TRUE(r.code == 0 || r.code == kExitInputError) << e.path() << ": exit " << r.code << "\n"
                                                          << r.err;
    if (r.code == kExitInputError) {
      EXPECT_NE(r.err.find("error: "), std::string::npos) << e.path();
      EXPECT_TRUE(r.out.empty()) << e.path();
      continue;
    }
    const auto j = nlohmann::json::parse(r.out);
    for (const auto& [key, value] : j.items()) {
      if (key == "scene" || key == "forcing") continue;
      if (value.is_null()) {
        EXPECT_TRUE(key == "wavenumber_at_max_growth" || key == "neutral_wavenumber")
            << e.path() << ": " << key;
      }
    }
    for (const auto& f : j["forcing"])
      for (const auto& [key, value] : f.items())
        EXPECT_FALSE(value.is_null()) << e.path() << ": forcing " << key;
  }
  EXPECT_GT(n, 0);
}

}  // namespace
}  // namespace voidwave
