// `voidwave demo` (issue 8): the linearised 2x2 system of stability/impulse.hpp against the
// dispersion relation (D) it is derived from (PHYSICS.md §6), the impulse response against
// the Briggs–Bers classification (convective: the source empties; absolute: it grows at
// Im omega0), the forced two-fluid bed's spatial growth against the seed's regimes (§1, §5).
#include "voidwave/pipeline/demo.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_run.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/stability/impulse.hpp"

namespace voidwave {
namespace {

// Least-squares slope of ln y over t [1/s].
double log_slope(const std::vector<double>& t, const std::vector<double>& y) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double l = std::log(y[i]);
    n += 1, st += t[i], sy += l, stt += t[i] * t[i], sty += t[i] * l;
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

// The second half of the shown time, 41 samples.
std::vector<double> late_times(const demo::ConvectiveSetup& s) {
  std::vector<double> t;
  for (int i = 0; i <= 40; ++i) t.push_back(s.end_time * (0.5 + 0.5 * i / 40.0));
  return t;
}

const demo::ConvectiveSetup& setup() {
  static const demo::ConvectiveSetup s = demo::convective_setup({});
  return s;
}

TEST(DemoConvective, LinearisedOperatorEigenvaluesAreTheDispersionRelation) {
  // Both beds of the demo, long to short waves across k_c (531 1/m at the seed), both signs.
  // The eigenvalues come from Eigen's QR iteration and frequencies(k) from the quadratic
  // formula: both backward stable, so they agree to a few ulps of the largest |omega|;
  // 1e-10 relative leaves room for the conditioning of the 2x2 problem.
  for (const demo::ImpulseCase* c : {&setup().convective, &setup().absolute}) {
    const stability::LocalDispersion& d = c->dispersion;
    for (double k : {0.0, 1.0, 30.0, 282.7, 531.0, 2000.0, 2e4, -300.0}) {
      const Eigen::ComplexEigenSolver<Eigen::Matrix2cd> eig(stability::linearised_operator(d, k));
      ASSERT_EQ(eig.info(), Eigen::Success);
      std::array<stability::complex, 2> omega{
          stability::complex(0.0, 1.0) * eig.eigenvalues()(0),
          stability::complex(0.0, 1.0) * eig.eigenvalues()(1)};  // omega = i lambda
      if (omega[1].imag() > omega[0].imag()) std::swap(omega[0], omega[1]);
      const std::array<stability::complex, 2> expected = d.frequencies(k);
      const double scale = std::max(std::abs(expected[0]), std::abs(expected[1]));
      for (int b = 0; b < 2; ++b)
        EXPECT_LT(std::abs(omega[b] - expected[b]), 1e-10 * scale)
            << c->label << ", k = " << k << ", branch " << b << ": " << omega[b] << " vs "
            << expected[b];
    }
  }
}

TEST(DemoConvective, AbsoluteBoundaryIsWhereImOmega0ChangesSign) {
  // Bisection to 1e-12 relative: 1e-6 of P' on either side is already on the right side.
  const demo::ConvectiveSetup& s = setup();
  const stability::UniformBed& bed = s.convective.dispersion.bed();
  EXPECT_GT(s.absolute_boundary, s.hyperbolicity_threshold);
  EXPECT_LT(s.absolute_boundary, bed.pressure_slope);
  EXPECT_EQ(stability::LocalDispersion(
                stability::with_pressure_slope(bed, s.absolute_boundary * (1 - 1e-6)))
                .classify(),
            stability::Classification::absolute);
  EXPECT_EQ(stability::LocalDispersion(
                stability::with_pressure_slope(bed, s.absolute_boundary * (1 + 1e-6)))
                .classify(),
            stability::Classification::convective);
  EXPECT_EQ(s.convective.classification, stability::Classification::convective);
  EXPECT_EQ(s.absolute.classification, stability::Classification::absolute);
}

TEST(DemoConvective, ConvectivePacketGrowsWhileTheSourceEmpties) {
  const demo::ConvectiveSetup& s = setup();
  const stability::ImpulseResponse r(s.convective.dispersion, s.grid);
  const std::vector<double> t = late_times(s);
  const demo::ImpulseHistory h = demo::impulse_history(r, t);
  // The maximum grows (towards the largest temporal growth 0.31 1/s, less spreading) at every
  // step of the second half. The amplitude at the source falls on average: it is modulated
  // (~5 % over ~0.7 s, the beating of the slowly decaying saddle with the waves still
  // draining off the source), so the check is the fitted rate, which must be below the
  // saddle's Im omega0 - t^-1/2 term within 10 %, and the drop between the first and last
  // 2 s (averages) of the second half.
  EXPECT_GT(log_slope(t, h.envelope_max), 0.5 * s.convective.dispersion.max_temporal_growth().rate);
  const double saddle = std::log(t.back() / t.front()) / (2.0 * (t.back() - t.front()));
  const double omega0_i = s.convective.absolute.frequency.imag();
  ASSERT_LT(omega0_i, 0.0);
  EXPECT_LT(log_slope(t, h.source_envelope), 0.0);
  EXPECT_NEAR(log_slope(t, h.source_envelope), omega0_i - saddle,
              0.1 * std::abs(omega0_i - saddle));
  for (std::size_t i = 1; i < t.size(); ++i)
    EXPECT_GT(h.envelope_max[i], h.envelope_max[i - 1]) << "t = " << t[i];
  double first = 0.0, last = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t.front() + 2.0) first += h.source_envelope[i], ++count;
    if (t[i] > t.back() - 2.0) last += h.source_envelope[i];
  }
  EXPECT_LT(last, 0.8 * first) << "count " << count;
  EXPECT_GT(h.envelope_max.back(), 100.0 * h.source_envelope.back());
}

TEST(DemoConvective, AbsolutePacketGrowsAtTheSourceAtImOmega0) {
  // At a fixed point the impulse response is the Briggs–Bers saddle: A(t) ~ C exp(Im omega0 t)
  // t^-1/2 (1 + c/t + ...). Over [t0, t1] the log slope is Im omega0 - ln(t1/t0)/(2(t1-t0))
  // + O(1/(t0 t1)); the t^-1/2 term is corrected for, the remaining O(1/(t0 t1)) ~ 1/(10 s x
  // 20 s) times an O(1) c is a few 1e-3 1/s: 5 % of Im omega0 (0.14 1/s) bounds it.
  const demo::ConvectiveSetup& s = setup();
  const stability::ImpulseResponse r(s.absolute.dispersion, s.grid);
  const std::vector<double> t = late_times(s);
  const demo::ImpulseHistory h = demo::impulse_history(r, t);
  const double rate = log_slope(t, h.source_envelope);
  const double saddle = std::log(t.back() / t.front()) / (2.0 * (t.back() - t.front()));
  const double expected = s.absolute.absolute.frequency.imag();
  ASSERT_GT(expected, 0.0);
  EXPECT_NEAR(rate + saddle, expected, 0.05 * expected) << "raw rate " << rate;
  EXPECT_GT(h.source_envelope.back(), h.source_envelope.front());
}

TEST(DemoConvective, EdgeRaysBracketThePacket) {
  // Huerre & Monkewitz 1990: the packet lives between the rays where sigma(v) = 0. Convective:
  // both edges travel up (v > 0); absolute: the slow edge runs down. The saddle continued to
  // v = 0 is the Briggs-Bers double root omega0 (a different computation: the cubic of
  // local.cpp), to Newton's round-off.
  const demo::ConvectiveSetup& s = setup();
  const std::array<stability::RaySaddle, 2> c = edge_rays(s.convective.dispersion),
                                            a = edge_rays(s.absolute.dispersion);
  EXPECT_GT(c[0].velocity, 0.0);
  EXPECT_GT(c[1].velocity, c[0].velocity);
  EXPECT_LT(a[0].velocity, 0.0);
  EXPECT_GT(a[1].velocity, 0.0);
  for (const stability::RaySaddle& r : {c[0], c[1], a[0], a[1]})
    EXPECT_NEAR(r.growth_rate(), 0.0, 1e-9);
  for (const auto& [ic, edges] : {std::pair{&s.convective, c}, std::pair{&s.absolute, a}}) {
    const stability::RaySaddle at0 = ray_saddle(ic->dispersion, 0.0, edges[0]);
    EXPECT_NEAR(std::abs(at0.frequency - ic->absolute.frequency), 0.0,
                1e-9 * std::abs(ic->absolute.frequency));
    EXPECT_NEAR(std::abs(at0.wavenumber - ic->absolute.wavenumber), 0.0,
                1e-9 * std::abs(ic->absolute.wavenumber));
    // The computed packet: its peak at the shown end time travelled at a speed between the edges.
    const stability::ImpulseResponse r(ic->dispersion, s.grid);
    const stability::ImpulseSnapshot last = r.at(s.end_time);
    const int peak = static_cast<int>(std::max_element(last.envelope.begin(), last.envelope.end()) -
                                      last.envelope.begin());
    const double speed = (r.height(peak) - s.grid.source) / s.end_time;
    EXPECT_GT(speed, edges[0].velocity);
    EXPECT_LT(speed, edges[1].velocity);
  }
}

TEST(DemoCli, ConvectiveWritesTheXtDiagramWithTheEdgeRays) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("voidwave-demo-xt-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const test_support::CliRun r = test_support::run({"demo", "convective", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir / "convective-xt.csv");
  ASSERT_TRUE(in) << "no " << (dir / "convective-xt.csv").string();
  std::string line, rays;
  int rows = 0;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.rfind("# edge rays", 0) == 0) rays = line;
    if (line == "time,z_minus_source,convective_log10_envelope,absolute_log10_envelope")
      header = true;
    if (!line.empty() && line[0] != '#' && !line.starts_with("time")) ++rows;
  }
  ASSERT_TRUE(header);
  EXPECT_GT(rows, 1000);
  // "# edge rays (sigma = 0) [m/s]: convective V1 V2, absolute V3 V4"
  double c1 = 0, c2 = 0, a1 = 0, a2 = 0;
  ASSERT_EQ(std::sscanf(rays.c_str(),
                        "# edge rays (sigma = 0) [m/s]: convective %lf %lf, absolute %lf %lf", &c1,
                        &c2, &a1, &a2),
            4)
      << rays;
  EXPECT_GT(c1, 0.0);
  EXPECT_GT(c2, 0.0);
  EXPECT_LT(a1, 0.0);
  EXPECT_GT(a2, 0.0);
  const std::array<stability::RaySaddle, 2> c = edge_rays(setup().convective.dispersion);
  EXPECT_NEAR(c1, c[0].velocity, 1e-8 * std::abs(c[0].velocity));  // 9 digits in the CSV
  // The pictures, where gnuplot is installed (pipeline/gnuplot/convective*.gp).
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0)
    for (const char* picture : {"convective.gif", "convective-xt.png"}) {
      std::error_code ec;
      const auto size = std::filesystem::file_size(dir / picture, ec);
      EXPECT_FALSE(ec) << picture << " missing: " << r.err;
      EXPECT_GT(size, 1000u) << picture << ": " << r.err;
    }
  std::filesystem::remove_all(dir);
}

TEST(DemoCli, UnknownDemoIsAnInputErrorListingTheNames) {
  const test_support::CliRun r = test_support::run({"demo", "nope"});
  EXPECT_EQ(r.code, kExitInputError);
  EXPECT_NE(r.err.find("convective"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("forced-bed"), std::string::npos) << r.err;
}

TEST(DemoForcedBed, SeedVelocityGrowsMoreThanTheLowOne) {
  // The demo's grid (coarser grids damp the 2.7 cm forced wavelength numerically: at 96
  // cells both rates are negative), 6 s instead of 8 (3 s after the transit transient).
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("voidwave-demo-test-" + std::to_string(::getpid()));
  std::ostringstream log;
  const double u_seed = Scene::builtin_seed().number("fluid.superficial_velocity");
  const std::vector<demo::ForcedBedRun> runs =
      demo::forced_bed_runs({}, {u_seed, 0.018}, demo::ForcedBedSize{256, 6.0, 3.0}, dir, log);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(runs.size(), 2u);
  const double error =
      std::hypot(runs[0].spatial_growth_rate_error, runs[1].spatial_growth_rate_error);
  // Three standard errors of the harmonic fits apart, and the signs of the local theory:
  // waves grow up the bed at 0.030 m/s and decay at 0.018 m/s (PHYSICS.md §1, §6).
  EXPECT_GT(runs[0].spatial_growth_rate, runs[1].spatial_growth_rate + 3.0 * error);
  EXPECT_GT(runs[0].spatial_growth_rate, 0.0);
  EXPECT_LT(runs[1].spatial_growth_rate, 0.0);
  EXPECT_GT(runs[0].local_growth_rate, 0.0);
  EXPECT_LT(runs[1].local_growth_rate, 0.0);
}

}  // namespace
}  // namespace voidwave
