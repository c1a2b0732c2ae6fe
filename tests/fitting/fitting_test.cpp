// fitting/ bad input, closures files and the `voidwave fit` command (issue 7): every failure
// is a clear message, and a fit never writes a closures file that claims more than it found.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"
#include "fitting_synthetic.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/fitting/fit.hpp"
#include "voidwave/stability/local.hpp"

namespace voidwave {
namespace {
using fitting::ClosureFamily;
namespace fs = std::filesystem;

const ClosureFamily kContact("contact", "divergent", 0.64);
const std::vector<double> kTruth{0.2107, 0.3, 2.0};
const char* kSceneClosures =
    "[closures.particle_pressure]\nmodel = \"contact\"\ncontact_scale = 0.1\n"
    "[closures.particle_viscosity]\nmodel = \"divergent\"\nvalue = 1.0\nexponent = 1.0\n";

fs::path temp(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("voidwave_fit_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

template <class E>
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Fitting, RunWithoutStressColumnsIsAnInputErrorNamingFileAndColumn) {
  const fs::path dir = temp("no_stress");
  testing::write_stress_run(dir, kContact, kTruth, 0.02, kSceneClosures, /*with_stress=*/false);
  const std::string m = message_of<InputError>([&] {
    fitting::fit_stress({fitting::RunDirectory::read(dir)}, kContact, {0.1, 1.0, 1.0}, {});
  });
  EXPECT_NE(m.find((dir / "fields.csv").string()), std::string::npos) << m;
  EXPECT_NE(m.find("no column 'stress_zz_kinetic'"), std::string::npos) << m;
  EXPECT_NE(m.find("PHYSICS.md §8"), std::string::npos) << m;
  const std::string missing =
      message_of<InputError>([&] { fitting::RunDirectory::read(temp("absent")); });
  EXPECT_NE(missing.find("not a directory"), std::string::npos) << missing;
  fs::remove_all(dir);
}

TEST(Fitting, RunsOfDifferentBeadsAreNotMixedInOneFit) {
  const fs::path a = temp("beads_a"), b = temp("beads_b");
  testing::write_stress_run(a, kContact, kTruth, 0.02, kSceneClosures);
  testing::write_stress_run(b, kContact, kTruth, 0.02, kSceneClosures, true, 2.0e-3);
  const std::string m = message_of<InputError>([&] {
    fitting::fit_stress({fitting::RunDirectory::read(a), fitting::RunDirectory::read(b)}, kContact,
                        {0.1, 1.0, 1.0}, {});
  });
  EXPECT_NE(m.find("particles.diameter = 0.002 differs from 0.001"), std::string::npos) << m;
  EXPECT_NE(m.find((b / "scene.toml").string()), std::string::npos) << m;
  fs::remove_all(a), fs::remove_all(b);
}

// One φ definition (PHYSICS.md §4): a DEM fit's φ_max is its runs' own settled packing
// (summary.json settle.solid_fraction), the mean over the runs that measured one; runs
// without one (twofluid) and --packing scene take the scene's closures.packing_fraction.
TEST(Fitting, PackingFractionIsTheDemRunsOwnSettledPacking) {
  const fs::path a = temp("packing_a"), b = temp("packing_b"), c = temp("packing_c");
  for (const fs::path& d : {a, b, c})
    testing::write_stress_run(d, kContact, kTruth, 0.02, kSceneClosures);
  std::ofstream(a / "summary.json") << R"({"settle": {"solid_fraction": 0.544}})";
  std::ofstream(b / "summary.json") << R"({"settle": {"solid_fraction": 0.548}})";
  std::ofstream(c / "summary.json") << R"({"settle": {"solid_fraction": null}})";
  using fitting::RunDirectory;
  const std::vector<RunDirectory> runs{RunDirectory::read(a), RunDirectory::read(b),
                                       RunDirectory::read(c)};
  const double scene = runs.front().scene.number("closures.packing_fraction");
  const auto [measured, why] =
      fitting::choose_packing_fraction(runs, fitting::PackingChoice::measured);
  EXPECT_DOUBLE_EQ(measured, 0.5 * (0.544 + 0.548));
  EXPECT_NE(why.find("mean of 2 of 3 run(s)"), std::string::npos) << why;
  EXPECT_DOUBLE_EQ(fitting::choose_packing_fraction(runs, fitting::PackingChoice::scene).first,
                   scene);
  EXPECT_DOUBLE_EQ(
      fitting::choose_packing_fraction({RunDirectory::read(c)}, fitting::PackingChoice::measured)
          .first,
      scene);
  const std::string m =
      message_of<InputError>([&] { fitting::packing_choice_from_name("densest"); });
  EXPECT_NE(m.find("--packing densest: allowed measured, scene"), std::string::npos) << m;
  EXPECT_EQ(fitting::packing_choice_from_name("scene"), fitting::PackingChoice::scene);
  for (const fitting::FitMethod fm : fitting::kFitMethods)
    EXPECT_EQ(fitting::fit_method_from_name(to_string(fm)), fm);
  const std::string b2 =
      message_of<InputError>([&] { fitting::fit_method_from_name("guess", "--closures-from"); });
  EXPECT_NE(b2.find("--closures-from guess: allowed stress, response, waveform"), std::string::npos)
      << b2;
  for (const fs::path& d : {a, b, c}) fs::remove_all(d);
}

// `fit --max-solid-fraction`: the interior fit leaves out the slabs above the cap (the
// synthetic phi spans 0.27-0.57), says so, and a cap at or below the floor is refused.
TEST(Fitting, StressFitBelowACapLeavesOutTheDenserSlabsAndSaysSo) {
  const fs::path dir = temp("cap");
  testing::write_stress_run(dir, kContact, kTruth, 0.02, kSceneClosures);
  const auto run = fitting::RunDirectory::read(dir);
  fitting::StressFitOptions capped;
  capped.max_solid_fraction = 0.45;
  const fitting::StressData all = fitting::read_stress_data(run, {}),
                            below = fitting::read_stress_data(run, capped);
  std::size_t expected = 0;
  for (double phi : all.solid_fraction) expected += phi <= 0.45;
  EXPECT_EQ(below.size(), expected);
  EXPECT_GT(expected, 100u);
  EXPECT_LT(expected, all.size() - 100);
  for (double phi : below.solid_fraction) EXPECT_LE(phi, 0.45);
  const fitting::FitResult r = fitting::fit_stress({run}, kContact, {0.1, 1.0, 1.0}, capped);
  bool said = false;
  for (const auto& w : r.warnings)
    said = said || w.find("max_solid_fraction = 0.45") != std::string::npos;
  EXPECT_TRUE(said);
  // The data are exact closures plus noise: the capped fit still recovers the contact scale.
  EXPECT_LT(std::abs(r.values[0] - kTruth[0]), 3.0 * r.standard_errors[0]);
  fitting::StressFitOptions bad;
  bad.max_solid_fraction = 0.05;  // = min_solid_fraction
  std::string why;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("max_solid_fraction"), std::string::npos) << why;
  fs::remove_all(dir);
}

// A fit that does not converge within its limit fails (NumericalError, no closures file);
// stopped by the user's --max-iterations cap (found by tests/stress: exit 3 under a cap of 2),
// it is written, marked converged = false, with a warning, and exits 0.
TEST(Fitting, AFitThatDoesNotConvergeFailsUnlessTheUsersCapStoppedIt) {
  const fs::path dir = temp("no_convergence"), out = temp("no_convergence.toml");
  testing::write_stress_run(dir, kContact, kTruth, 0.02, kSceneClosures);
  fitting::StressFitOptions one;
  one.solver.max_iterations = 1;
  try {
    fitting::fit_stress({fitting::RunDirectory::read(dir)}, kContact, {0.1, 1.0, 1.0}, one);
    ADD_FAILURE() << "one iteration converged";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no closures file written"), std::string::npos);
  }
  std::ostringstream o, e;
  const int code =
      run_cli({"fit", dir.string(), "--out", out.string(), "--max-iterations", "1"}, o, e);
  EXPECT_EQ(code, 0) << e.str();
  EXPECT_NE(o.str().find("warning: not converged: stopped at the iteration limit of 1"),
            std::string::npos)
      << o.str();
  const fitting::ClosuresFileSummary f = fitting::read_closures_file(out);
  EXPECT_FALSE(f.converged);
  fs::remove(out);
  ASSERT_EQ(run_cli({"fit", dir.string(), "--out", out.string()}, o, e), 0) << e.str();
  EXPECT_TRUE(fitting::read_closures_file(out).converged);
  fs::remove(out);
  fs::remove_all(dir);
}

TEST(Fitting, AnUndeterminedParameterIsWarnedAboutAndLeftOutOfTheClosures) {
  // dv/dz = 0 everywhere: the data say nothing about mu_p (a null direction of the Jacobian).
  fitting::StressData d;
  for (int i = 0; i < 200; ++i) {
    const double phi = 0.3 + 0.25 * i / 199.0;
    d.solid_fraction.push_back(phi), d.velocity_gradient.push_back(0.0);
    d.kinetic_pressure.push_back(0.0),
        d.contact_pressure.push_back(0.2107 * phi / (0.64 - phi) + 1e-3 * std::sin(i));
  }
  const ClosureFamily family("contact", "constant", 0.64);
  const fitting::FitResult r = fitting::fit_stress(d, family, {0.1, 1.0}, {});
  ASSERT_EQ(r.determined.size(), 2u);
  EXPECT_TRUE(r.determined[0]);
  EXPECT_FALSE(r.determined[1]);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("closures.particle_viscosity.value is not determined"),
            std::string::npos);
  EXPECT_NEAR(r.values[0], 0.2107, 3.0 * r.standard_errors[0]);
  const fs::path file = temp("undetermined.toml");
  fitting::write_closures_file(file, r);
  const std::vector<std::string> o = fitting::closures_file_overrides(file);
  bool has_scale = false;
  for (const std::string& s : o) {
    EXPECT_EQ(s.find("particle_viscosity"), std::string::npos) << s;  // nothing claimed about mu_p
    has_scale = has_scale || s.starts_with("closures.particle_pressure.contact_scale=");
  }
  EXPECT_TRUE(has_scale);
  fs::remove(file);
}

TEST(Fitting, ClosuresFileFromFitDrivesStabilityAndItsSanityMatchesTheLocalAnalysis) {
  const fs::path dir = temp("cli_run"), out = temp("cli_closures.toml");
  testing::write_stress_run(dir, kContact, kTruth, 0.02, kSceneClosures);
  std::ostringstream o, e;
  ASSERT_EQ(run_cli({"fit", dir.string(), "--out", out.string()}, o, e), 0) << e.str();
  const toml::table t = toml::parse_file(out.string());
  const double scale = *t.at_path("closures.particle_pressure.contact_scale").value<double>();
  EXPECT_NEAR(scale, 0.2107, 3e-4);  // 3 sigma of the verification fit of the same data
  EXPECT_EQ(t.at_path("provenance.scene_hashes").as_array()->size(), 1u);
  // Hyperbolicity scanned over the data's solid fractions (0.27-0.57 by construction).
  const toml::array& range = *t.at_path("fit.hyperbolicity.solid_fraction_range").as_array();
  EXPECT_GE(*range[0].value<double>(), 0.27);
  EXPECT_LE(*range[1].value<double>(), 0.57);
  EXPECT_EQ(*t.at_path("fit.hyperbolicity.hyperbolic").value<bool>(),
            *t.at_path("fit.hyperbolicity.min_margin").value<double>() >= 0.0);
  // The fitted closures replace the scene's: P'(phi0) of `stability --closures` is the fit's.
  std::ostringstream so, se;
  ASSERT_EQ(run_cli({"stability", "--closures", out.string(), "--json"}, so, se), 0) << se.str();
  const nlohmann::json j = nlohmann::json::parse(so.str());
  const toml::table& sanity = *t["sanity"].as_array()->front().as_table();
  EXPECT_NEAR(j["pressure_slope"].get<double>(), *sanity["pressure_slope"].value<double>(), 1e-9);
  EXPECT_NEAR(j["wallis_threshold"].get<double>(), *sanity["wallis_threshold"].value<double>(),
              1e-9);
  EXPECT_EQ(j["scene"]["closures"]["particle_viscosity"]["model"], "divergent");
  // The absolute boundary is where the local analysis' absolute growth rate changes sign.
  twofluid::Closures c;
  c.particle_pressure = twofluid::ContactPressure{scale, 0.64};
  c.particle_viscosity = twofluid::DivergentViscosity{
      *t.at_path("closures.particle_viscosity.value").value<double>(),
      *t.at_path("closures.particle_viscosity.exponent").value<double>(), 0.64};
  stability::UniformBed bed = stability::uniform_bed(Suspension{}, c, 0.03);
  const double p_abs = *sanity["absolute_boundary"].value<double>();
  bed.pressure_slope = p_abs * (1.0 - 1e-6);
  EXPECT_GT(stability::LocalDispersion(bed).absolute_mode().frequency.imag(), 0.0);
  bed.pressure_slope = p_abs * (1.0 + 1e-6);
  EXPECT_LT(stability::LocalDispersion(bed).absolute_mode().frequency.imag(), 0.0);
  // read_closures_file (what the pipeline reports) gives back the file's own entries.
  const fitting::ClosuresFileSummary back = fitting::read_closures_file(out);
  EXPECT_EQ(back.pressure_model, "contact");
  EXPECT_EQ(back.viscosity_model, "divergent");
  EXPECT_EQ(back.pressure_slope, *sanity["pressure_slope"].value<double>());
  EXPECT_EQ(back.absolute_boundary, p_abs);
  EXPECT_EQ(back.classification, *sanity["classification"].value<std::string>());
  EXPECT_EQ(back.reduced_chi_square,
            *t.at_path("fit.residuals.reduced_chi_square").value<double>());
  const std::size_t n = t.at_path("fit.curves.solid_fraction").as_array()->size();
  ASSERT_GT(n, 2u);
  EXPECT_EQ(back.solid_fraction.size(), n);
  EXPECT_EQ(back.particle_viscosity_error.size(), n);
  EXPECT_EQ(back.viscosity, back.particle_viscosity[n / 2]);
  std::cout << o.str();
  fs::remove_all(dir), fs::remove(out);
}

TEST(Fitting, ClosuresFileWithAnUnknownKeyIsRefused) {
  const fs::path file = temp("bad_closures.toml");
  std::ofstream(file) << "[closures.particle_pressure]\nmodel = \"linear\"\nslop = 3.0\n";
  const std::string m = message_of<InputError>([&] { fitting::closures_file_overrides(file); });
  EXPECT_NE(m.find("unknown closures key 'closures.particle_pressure.slop'"), std::string::npos)
      << m;
  fs::remove(file);
}

}  // namespace
}  // namespace voidwave
