// Each fit recovers known closures from synthetic data made by voidwave's own 1D model and
// closures with stated noise (issue 7): the estimates lie within 3 reported standard errors
// of the truth (a 99.7 % interval for Gaussian noise; the noise is seeded, so each check is
// deterministic), and the digits recovered are stated, as in Ceres' NIST tests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <random>

#include "fitting_synthetic.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/fitting/fit.hpp"

namespace voidwave {
namespace {
using fitting::ClosureFamily;
using testing::digits;

void report(const fitting::FitResult& r, const std::vector<double>& truth) {
  for (std::size_t i = 0; i < truth.size(); ++i)
    std::cout << to_string(r.method) << ": " << r.keys[i] << " = " << std::setprecision(8)
              << r.values[i] << " +- " << std::setprecision(3) << r.standard_errors[i] << " (truth "
              << truth[i] << ", " << (r.values[i] - truth[i]) / r.standard_errors[i]
              << " sigma, digits " << digits(r.values[i], truth[i]) << ")\n";
  for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
  std::cout << "  residuals " << r.residuals.count << ", rms " << r.residuals.rms << " "
            << r.residuals.units << ", reduced chi^2 " << r.residuals.reduced_chi_square
            << ", iterations " << r.residuals.iterations << "\n";
}

TEST(FittingVerification, StressFitRecoversContactPressureAndDivergentViscosity) {
  const ClosureFamily family("contact", "divergent", 0.64);
  const std::vector<double> truth{0.2107, 0.3, 2.0};
  const auto dir = std::filesystem::temp_directory_path() /
                   ("voidwave_fit_stress_verification_" + std::to_string(::getpid()));
  const double noise = 0.02;  // Pa: ~3 % of the pressure at phi0
  testing::write_stress_run(
      dir, family, truth, noise,
      "[closures.particle_pressure]\nmodel = \"contact\"\ncontact_scale = 0.1\n");
  const auto run = fitting::RunDirectory::read(dir);
  const fitting::FitResult r = fitting::fit_stress({run}, family, {0.1, 1.0, 1.0}, {});
  report(r, truth);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_TRUE(r.determined[i]) << r.keys[i];
    EXPECT_LT(std::abs(r.values[i] - truth[i]), 3.0 * r.standard_errors[i]) << r.keys[i];
  }
  // The robust scale recovers the noise (MAD consistency; 7600 samples: ~1 % sampling error).
  EXPECT_NEAR(r.residuals.scale, noise, 0.05 * noise);
  // Outliers (|r| > 3 s): the spikes on interior slabs, plus ~0.27 % of Gaussian samples
  // (20 of 7600, binomial spread ~4.5; 5 spreads allowed).
  int spikes = 0;
  for (int n = 0; n < 200; ++n)
    for (int j = 1; j < 39; ++j) spikes += (n * 40 + j + 1) % 100 == 0;
  EXPECT_GE(r.residuals.outliers, spikes);
  EXPECT_LE(r.residuals.outliers, spikes + 20 + 23);
  // Digits recovered (measured, stated in fitting/README.md): contact_scale 3, value 2, exponent 2.
  EXPECT_GE(digits(r.values[0], truth[0]), 3.0);
  EXPECT_GE(digits(r.values[1], truth[1]), 2.0);
  EXPECT_GE(digits(r.values[2], truth[2]), 2.0);
  std::filesystem::remove_all(dir);
}

// Small forced bed for the solver-based fits: 1000 beads (solid height 2.6 cm, a 6 cm bed
// at phi0 = 0.428), 64 cells of 1.9 mm.
Scene small_bed(const std::string& extra) {
  return Scene::from_string(testing::synthetic_scene(extra), "<fitting test>",
                            {"particles.count=1000", "twofluid.cells=64"});
}

TEST(FittingVerification, ResponseFitRecoversPressureSlopeAndViscosity) {
  const ClosureFamily family("linear", "constant", 0.64);
  const std::vector<double> truth{6.0, 1.0};
  fitting::ResponseFitOptions o;
  o.linearisation_correction = false;  // the data are the linear model's own, not twofluid runs'
  std::vector<fitting::ResponseData> data;
  std::mt19937_64 rng(7);
  for (const auto& [U, f] : std::vector<std::pair<double, double>>{{0.03, 1.0}, {0.03, 2.0}}) {
    const Scene scene = small_bed("[closures.particle_pressure]\nmodel = \"linear\"\n[twofluid]\n");
    fitting::ResponseData d{twofluid::twofluid_run_from_scene(scene), 1e-4, f, {}, {}, {}};
    d.run.column.superficial_velocity = U;
    d.run.uniform_solid_fraction =
        uniform_solid_fraction(d.run.column.suspension, d.run.column.closures, U);
    const double bed = d.run.solid_height / d.run.uniform_solid_fraction;
    for (double z = 0.005; z < 0.7 * bed; z += 0.002) d.heights.push_back(z);
    const auto start = std::chrono::steady_clock::now();
    const std::vector<std::complex<double>> x = fitting::response_model(d, family, truth, o);
    std::cout << "response model: "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
              << " s\n";
    double scale = 0.0;
    for (const auto& v : x) scale = std::max(scale, std::abs(v));
    std::normal_distribution<double> gauss(0.0, 0.02 * scale);  // 2 % of the peak harmonic
    for (const auto& v : x)
      d.harmonic.push_back(v + std::complex<double>(gauss(rng), gauss(rng))),
          d.error.push_back(0.02 * scale);
    data.push_back(d);
  }
  const fitting::FitResult r = fitting::fit_response(data, family, {4.5, 0.75}, o);
  report(r, truth);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_TRUE(r.determined[i]) << r.keys[i];
    EXPECT_LT(std::abs(r.values[i] - truth[i]), 3.0 * r.standard_errors[i]) << r.keys[i];
  }
  // Digits recovered (measured 2.5 and 2.5). On this 6 cm bed the piston's near field, where
  // the evanescent branch is viscous, lets the response fix mu_p too (PHYSICS.md §6 speaks of
  // the travelling branch of a long bed, k << k_c).
  EXPECT_GE(digits(r.values[0], truth[0]), 2.0);
  EXPECT_GE(digits(r.values[1], truth[1]), 2.0);
  EXPECT_NEAR(r.residuals.reduced_chi_square, 1.0,
              3.0 * std::sqrt(2.0 / 74));  // 76 residuals, 2 parameters
}

// The response fit on its own model's noise-free data (issue 16): twofluid runs (muscl, the
// time-integrated nonlinear model, A = 0.1 mm at 1 and 2 Hz, 12 s on the small bed above, on
// 160 cells: on 64, 96 and 128 CVODE fails at 0.3 s in the nearly empty freeboard, phi ~
// -1e-19 to -1e-61, a robustness defect of the model (on 64 cells also at an absolute
// tolerance of 1e-12; see integrated_response in response_fit.cpp)),
// read as `voidwave fit --method response` reads a run directory. The linear response of a
// limited scheme is not the limited scheme's small-amplitude response: before the fit
// removed that bias it landed 1.9 % from P' while reporting +-0.07 % (issue 16). Now the
// reported error must bound the error, and the correction must be what moved the estimate.
TEST(FittingVerification, ResponseFitErrorBoundsItsOwnModelsLinearisationBias) {
  const ClosureFamily family("linear", "constant", 0.64);
  const std::vector<double> truth{6.0, 1.0};
  fitting::ResponseFitOptions o;
  std::vector<fitting::ResponseData> data;
  const auto root = std::filesystem::temp_directory_path() /
                    ("voidwave_fit_response_bias_" + std::to_string(::getpid()));
  for (double f : {1.0, 2.0}) {
    const std::string toml = testing::synthetic_scene(
        "[closures.particle_pressure]\nmodel = \"linear\"\nslope = 6.0\n"
        "[closures.particle_viscosity]\nmodel = \"constant\"\nvalue = 1.0\n"
        "[twofluid]\nscheme = \"muscl\"\nend_time = 12.0\noutput_interval = 0.02\n"
        "checkpoint_interval = 0.0\n");
    const Scene scene =
        Scene::from_string(toml, "<response bias test>",
                           {"particles.count=1000", "twofluid.cells=160", "base.amplitude=1e-4",
                            f == 1.0 ? "base.frequency=1" : "base.frequency=2"});
    const auto dir = root / (f == 1.0 ? "f1" : "f2");
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "scene.toml") << "# resolved scene\n" << scene.to_toml();
    twofluid::run_twofluid(twofluid::twofluid_run_from_scene(scene), dir, "# response bias test\n");
    fitting::ResponseData d = fitting::read_response_data(fitting::RunDirectory::read(dir), o);
    double peak = 0.0;
    for (const auto& v : d.harmonic) peak = std::max(peak, std::abs(v));
    for (double& e : d.error) e = 1e-3 * peak;  // a stated error: the data are noise-free
    data.push_back(d);
  }
  const fitting::FitResult r = fitting::fit_response(data, family, {4.5, 0.75}, o);
  report(r, truth);
  for (std::size_t i = 0; i < r.uncorrected_values.size(); ++i)
    std::cout << "  uncorrected " << r.keys[i] << " = " << r.uncorrected_values[i] << " +- "
              << r.statistical_errors[i] << " (statistical), correction "
              << r.linearisation_correction[i] << "\n";
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_TRUE(r.determined[i]) << r.keys[i];
    EXPECT_LT(std::abs(r.values[i] - truth[i]), r.standard_errors[i]) << r.keys[i];
    // The bound is not bought with a useless bar: within 5 % (the bias was 1.9 %).
    EXPECT_LT(r.standard_errors[i], 0.05 * truth[i]) << r.keys[i];
  }
  // The test has teeth: the uncorrected P' is outside 3 of its statistical errors.
  ASSERT_EQ(r.uncorrected_values.size(), truth.size());
  ASSERT_EQ(r.statistical_errors.size(), truth.size());
  EXPECT_GT(std::abs(r.uncorrected_values[0] - truth[0]), 3.0 * r.statistical_errors[0]);
  std::filesystem::remove_all(root);
}

// The waveform tests' bed: nonlinear forcing (A = 1 mm at 2 Hz: phi swings 0.36-0.54 at the
// probes), 3 s on 32 cells, the contact pressure at scale 0.2107.
Scene forced_bed_scene() {
  return Scene::from_string(
      testing::synthetic_scene(
          "[twofluid]\ncells = 32\nend_time = 3.0\noutput_interval = 0.02\n"
          "probe_heights = [0.01, 0.02, 0.03]\n"
          "[closures.particle_pressure]\nmodel = \"contact\"\ncontact_scale = 0.2107\n"),
      "<waveform test>");
}

// The waveform fit's Jacobian (issue 18): the forward sensitivities of one model run against
// central differences of two model runs per parameter, on the nonlinear forced bed below.
TEST(FittingVerification, WaveformSensitivitiesAgreeWithCentralDifferences) {
  const ClosureFamily family("contact", "constant", 0.64);
  const Scene scene = forced_bed_scene();
  fitting::WaveformFitOptions o;
  o.discard = 1.0;
  o.jacobian = fitting::ModelJacobian::sensitivities;
  o.model_tolerance = 1e-8;  // the central differences' noise floor below (fit.hpp)
  const twofluid::TwoFluidRun run = twofluid::twofluid_run_from_scene(scene);
  const std::vector<double> p{0.3, 0.7}, times = fitting::output_times(run, o.discard);
  std::vector<fitting::WaveformData> tangent;
  const auto t0 = std::chrono::steady_clock::now();
  fitting::waveform_model(run, family, p, times, o);
  const auto t1 = std::chrono::steady_clock::now();
  fitting::waveform_model(run, family, p, times, o, &tangent);
  const auto t2 = std::chrono::steady_clock::now();
  std::cout << "model run " << std::chrono::duration<double>(t1 - t0).count()
            << " s, with its sensitivities " << std::chrono::duration<double>(t2 - t1).count()
            << " s\n";
  ASSERT_EQ(tangent.size(), p.size());
  // Central differences at h = 1e-2 relative: truncation ~h^2 = 1e-4 of the derivative, and
  // the model's noise floor (~1e-6 relative, fit.hpp) over h, 1e-4. (At h = 1e-3, 1e-4 and
  // 1e-5 they differ from the sensitivities by 1e-3, 1e-2 and 5e-2: that is their noise, not
  // the sensitivities' error.) Agreement to 1e-3 of each derivative's largest value; measured
  // 1.5e-4 to 3.7e-4.
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double h = 1e-2 * p[i];
    std::vector<double> up = p, down = p;
    up[i] += h, down[i] -= h;
    const fitting::WaveformData a = fitting::waveform_model(run, family, up, times, o),
                                b = fitting::waveform_model(run, family, down, times, o);
    for (const bool velocity : {false, true}) {
      double largest = 0.0, worst = 0.0;
      for (std::size_t j = 0; j < a.probe_heights.size(); ++j)
        for (int k = 0; k < o.phase_bins; ++k) {
          const auto& [hi, lo, s] =
              velocity
                  ? std::tie(a.particle_velocity, b.particle_velocity, tangent[i].particle_velocity)
                  : std::tie(a.solid_fraction, b.solid_fraction, tangent[i].solid_fraction);
          const double cd = (hi[j][k] - lo[j][k]) / (2.0 * h);
          largest = std::max(largest, std::abs(cd)),
          worst = std::max(worst, std::abs(s[j][k] - cd));
        }
      std::cout << "d " << (velocity ? "v" : "phi") << " / d p" << i << ": largest " << largest
                << ", sensitivities - central differences " << worst << "\n";
      EXPECT_GT(largest, 0.0);
      EXPECT_LT(worst, 1e-3 * largest) << "parameter " << i << (velocity ? " v" : " phi");
    }
  }
}

TEST(FittingVerification, WaveformFitRecoversContactPressureAndViscosity) {
  // Nonlinear forcing (A = 1 mm at 2 Hz: phi swings 0.36-0.54 at the probes), 3 s on 32
  // cells, phase averages over the last 2 s at three probes; noise 0.005 in phi and 0.5 mm/s in v
  // per sample, i.e. errors of the bin means 0.005/sqrt(5) (5 samples per bin).
  const ClosureFamily family("contact", "constant", 0.64);
  const std::vector<double> truth{0.2107, 1.0};
  const Scene scene = forced_bed_scene();
  fitting::WaveformFitOptions o;
  o.discard = 1.0;
  const auto start = std::chrono::steady_clock::now();
  const twofluid::TwoFluidRun run = twofluid::twofluid_run_from_scene(scene);
  fitting::WaveformData d =
      fitting::waveform_model(run, family, truth, fitting::output_times(run, o.discard), o);
  std::cout << "waveform model: "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
            << " s\n";
  std::mt19937_64 rng(11);
  const double per_bin = std::sqrt(100.0 / o.phase_bins);
  std::normal_distribution<double> gp(0.0, 0.005 / per_bin), gv(0.0, 5e-4 / per_bin);
  for (std::size_t j = 0; j < d.probe_heights.size(); ++j)
    for (int b = 0; b < o.phase_bins; ++b) {
      d.solid_fraction[j][b] += gp(rng), d.solid_fraction_error[j][b] = 0.005 / per_bin;
      d.particle_velocity[j][b] += gv(rng), d.particle_velocity_error[j][b] = 5e-4 / per_bin;
    }
  const fitting::FitResult r = fitting::fit_waveform({d}, family, {0.3, 0.7}, o);
  report(r, truth);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_TRUE(r.determined[i]) << r.keys[i];
    EXPECT_LT(std::abs(r.values[i] - truth[i]), 3.0 * r.standard_errors[i]) << r.keys[i];
  }
  // Digits recovered (measured 1.5 and 2.8): mu_p is fixed better than P_p by the wave shape.
  EXPECT_GE(digits(r.values[0], truth[0]), 1.0);
  EXPECT_GE(digits(r.values[1], truth[1]), 2.0);
  EXPECT_NEAR(r.residuals.reduced_chi_square, 1.0,
              3.0 * std::sqrt(2.0 / 118));  // 120 residuals, 2 parameters
}

// Data sets with one model_key (an ensemble's members) share one model run: the fit is the
// fit with a run for each, bit for bit (the model is deterministic), at half the runs here.
TEST(FittingVerification, WaveformFitSharesTheModelRunOfAnEnsemble) {
  const ClosureFamily family("contact", "constant", 0.64);
  const Scene scene = forced_bed_scene();
  fitting::WaveformFitOptions o;
  o.discard = 1.0;
  o.solver.max_iterations = 3;
  o.solver.keep_at_iteration_limit = true;
  const twofluid::TwoFluidRun run = twofluid::twofluid_run_from_scene(scene);
  const fitting::WaveformData clean =
      fitting::waveform_model(run, family, {0.2107, 1.0}, fitting::output_times(run, o.discard), o);
  std::vector<fitting::WaveformData> members(2, clean);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gp(0.0, 0.002), gv(0.0, 2e-4);
  for (fitting::WaveformData& d : members)
    for (std::size_t j = 0; j < d.probe_heights.size(); ++j)
      for (int b = 0; b < o.phase_bins; ++b) {
        d.solid_fraction[j][b] += gp(rng), d.solid_fraction_error[j][b] = 0.002;
        d.particle_velocity[j][b] += gv(rng), d.particle_velocity_error[j][b] = 2e-4;
      }
  const fitting::FitResult apart = fitting::fit_waveform(members, family, {0.3, 0.7}, o);
  for (fitting::WaveformData& d : members) d.model_key = "one ensemble";
  const fitting::FitResult shared = fitting::fit_waveform(members, family, {0.3, 0.7}, o);
  EXPECT_EQ(shared.values, apart.values);
  EXPECT_EQ(shared.standard_errors, apart.standard_errors);
  EXPECT_EQ(shared.residuals.final_cost, apart.residuals.final_cost);
  EXPECT_EQ(shared.residuals.iterations, apart.residuals.iterations);
}

}  // namespace
}  // namespace voidwave
