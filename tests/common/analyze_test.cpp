// `voidwave analyze`'s library side (issue 16) on synthetic run directories: the summary's
// keys and CSV columns, --noise, ensembles, dispersion skipped instead of failing with few
// snapshots, refusals that write nothing. (The statistics themselves: wave_statistics_test.cpp.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>

#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/wave_statistics.hpp"

namespace voidwave {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
using C = std::complex<double>;
// The synthetic wave's growth [1/m] and phase speed [m/s] (those of wave_statistics_test.cpp).
constexpr double kGrowth = 10.0, kSpeed = 0.1;

// --- `voidwave analyze` on synthetic run directories -----------------------------------------

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

void write(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A run directory as the DEM writes it: scene.toml, fields.csv (heights 1 mm .. 12 cm), probes.csv
// (at 5 cm); `forced`: the wave of (b) with its near field; the noise sigma; snapshots every
// `snapshot_interval` s (0: none) of 20 random walkers.
void write_run(const std::filesystem::path& dir, bool forced, double sigma, std::uint64_t seed,
               double duration, double snapshot_interval) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  write(dir / "scene.toml",
        std::string("[particles]\ndiameter = 1.0e-3\ndensity = 2500.0\n[fluid]\ndensity = 1000.0\n"
                    "viscosity = 1.0e-3\nsuperficial_velocity = 0.03\n") +
            (forced ? "[base]\namplitude = 1.5e-3\nfrequency = 2.0\n" : ""));
  const double w = kTwoPi * 2.0, k = w / kSpeed;
  std::ostringstream fields, probes;
  fields << "# synthetic\ntime,height,solid_fraction,particle_velocity\n" << std::setprecision(12);
  probes << "# synthetic\ntime,probe_height,solid_fraction,particle_velocity\n"
         << std::setprecision(12);
  for (int n = 0; n * 0.01 < duration - 1e-9; ++n) {
    const double t = n * 0.01;
    for (int i = 1; i <= 60; ++i) {
      const double z = 0.002 * i - 0.001;
      const C x = forced ? 0.005 * std::exp(C(kGrowth, k) * z) +
                               std::polar(0.005 * std::exp(0.9 - 80.0 * z), 0.3)
                         : C(0.0);
      const double phi = 0.55 + std::real(x * std::exp(C(0.0, -w * t))) + sigma * g(rng);
      fields << t << ',' << z << ',' << phi << ",0\n";
      if (i == 25) probes << t << ",0.049," << phi << ",0\n";
    }
  }
  write(dir / "fields.csv", fields.str());
  write(dir / "probes.csv", probes.str());
  if (snapshot_interval <= 0.0) return;
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  std::vector<double> xs(20, 0.01), zs(20, 0.05);
  for (int s = 0; s * snapshot_interval <= duration + 1e-9; ++s) {
    const std::string name = "snapshots/p" + std::to_string(s) + ".vtp";
    std::ostringstream v;
    v << "<VTKFile><PolyData><Piece><Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
    for (std::size_t i = 0; i < xs.size(); ++i) v << xs[i] << " 0 " << zs[i] << '\n';
    v << "</DataArray></Points><PointData><DataArray type=\"Float64\" Name=\"velocity\" "
         "NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < xs.size(); ++i) v << "0 0 0\n";
    v << "</DataArray></PointData></Piece></PolyData></VTKFile>\n";
    write(dir / name, v.str());
    pvd << "<DataSet timestep=\"" << 3.5 + s * snapshot_interval << "\" part=\"0\" file=\"" << name
        << "\"/>\n";
    for (std::size_t i = 0; i < xs.size(); ++i)
      xs[i] += 1e-4 * std::sqrt(snapshot_interval) * g(rng),
          zs[i] += 1e-4 * std::sqrt(snapshot_interval) * g(rng);
  }
  pvd << "</Collection>\n</VTKFile>\n";
  write(dir / "particles.pvd", pvd.str());
}

std::string header_of(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') return line;
  return "";
}

// The summary keeps the keys the pipeline (pipeline/src/ensemble.cpp) reads, the errors are the
// bootstrap's (and the formal ones beside them), the near field is found above fit_bottom, the CSV
// keeps its first five columns and appends the new ones; with --noise of a still bed the verdict is
// "above noise" (the wave is 100 times the noise's harmonic).
TEST(WaveStatisticsAnalyze, SummaryKeysColumnsAndNoiseVerdict) {
  const auto root = temp_dir("voidwave_wave_statistics");
  write_run(root / "forced", true, 0.01, 11, 12.0, 0.0);
  write_run(root / "still", false, 0.01, 12, 12.0, 0.0);
  AnalysisOptions o;
  o.fit_bottom = 0.004;
  nlohmann::json s = analyze_run(root / "forced", o);
  EXPECT_EQ(s["noise"]["verdict"], "no noise reference");
  o.noise_run = root / "still";
  s = analyze_run(root / "forced", o);
  ASSERT_TRUE(s.contains("spatial_wave"));
  const auto& w = s["spatial_wave"];
  for (const char* key :
       {"spatial_growth_rate", "spatial_growth_rate_error", "phase_speed", "phase_speed_error",
        "wavenumber", "formal_spatial_growth_rate_error", "formal_phase_speed_error", "band_speed",
        "band_speed_error", "near_field_top"})
    EXPECT_TRUE(w[key].is_number()) << key;
  EXPECT_EQ(w["error_method"], "block-bootstrap");
  EXPECT_EQ(w["bootstrap"]["blocks"], 10);  // 10 s after the 2 s discard
  EXPECT_GT(w["fit_range"][0].get<double>(), w["near_field_top"].get<double>());
  EXPECT_GT(w["near_field_top"].get<double>(), 0.004);
  // -Im k = 10 1/m, c = 0.1 m/s: within 4 bootstrap errors plus the 3 % of (b).
  EXPECT_NEAR(w["spatial_growth_rate"].get<double>(), kGrowth,
              4.0 * w["spatial_growth_rate_error"].get<double>() + 0.3);
  EXPECT_NEAR(w["phase_speed"].get<double>(), kSpeed,
              4.0 * w["phase_speed_error"].get<double>() + 0.003);
  EXPECT_NEAR(w["band_speed"].get<double>(), kSpeed, 0.05 * kSpeed);
  EXPECT_EQ(s["noise"]["verdict"], "above noise");
  EXPECT_EQ(
      header_of(root / "forced" / "analysis" / "harmonic_vs_height.csv"),
      "height,mean_solid_fraction,amplitude,phase,amplitude_error,block_amplitude_error,coherence,"
      "noise_amplitude,above_noise,in_fit_window,valid_blocks");
  // Analysed with the forcing frequency (the still bed has no [base]), the still bed is not
  // above its own noise.
  AnalysisOptions still = o;
  still.frequency = 2.0;
  still.noise_run = root / "still";
  const nlohmann::json n = analyze_run(root / "still", still);
  EXPECT_EQ(n["noise"]["verdict"], "not above noise");
  std::filesystem::remove_all(root);
}

// Two members: the ensemble's growth is their mean and its error their scatter / sqrt(2)
// ("member-scatter"); the profile CSV has a row per common height.
TEST(WaveStatisticsAnalyze, EnsembleOfTwoMembers) {
  const auto root = temp_dir("voidwave_wave_ensemble");
  AnalysisOptions o;
  o.fit_bottom = 0.004;
  std::vector<std::filesystem::path> runs{root / "m1", root / "m2"};
  std::vector<nlohmann::json> summaries;
  for (std::size_t m = 0; m < runs.size(); ++m) {
    write_run(runs[m], true, 0.01, 20 + m, 12.0, 0.0);
    summaries.push_back(analyze_run(runs[m], o));
  }
  const nlohmann::json e = analyze_ensemble(runs, summaries, root / "ensemble");
  EXPECT_EQ(e["error_method"], "member-scatter");
  EXPECT_EQ(e["member_count"], 2);
  const double g1 = summaries[0]["spatial_wave"]["spatial_growth_rate"],
               g2 = summaries[1]["spatial_wave"]["spatial_growth_rate"];
  EXPECT_NEAR(e["spatial_growth_rate"].get<double>(), 0.5 * (g1 + g2), 1e-12);
  EXPECT_NEAR(e["spatial_growth_rate_error"].get<double>(), std::abs(g1 - g2) / 2.0, 1e-12);
  EXPECT_TRUE(std::filesystem::exists(root / "ensemble" / "ensemble_summary.json"));
  const CsvTable t = read_csv(root / "ensemble" / "ensemble_harmonic_vs_height.csv");
  EXPECT_EQ(t.rows.size(), 60u);
  EXPECT_EQ(t.columns.back(), "members");
  std::filesystem::remove_all(root);
}

// The bug of issue 16: snapshots 0.5 s apart over 6 s leave, after the 2 s discard, 9
// snapshots and one lag in the fit range [0.667, 1.33] s: the analysis used to stop with
// "fit: need at least 3 points"; now the dispersion is skipped with the reason and the rest
// is there. Snapshots every 0.1 s (41) still give a coefficient.
TEST(WaveStatisticsAnalyze, FewSnapshotsSkipTheDispersionInsteadOfTheAnalysis) {
  const auto root = temp_dir("voidwave_wave_dispersion");
  write_run(root / "sparse", true, 0.01, 31, 6.0, 0.5);
  AnalysisOptions o;
  o.frequency = 2.0;
  nlohmann::json s;
  ASSERT_NO_THROW(s = analyze_run(root / "sparse", o));
  ASSERT_TRUE(s["dispersion"].contains("skipped"));
  const std::string why = s["dispersion"]["skipped"];
  EXPECT_NE(why.find("only 9 snapshots 0.5 s apart"), std::string::npos) << why;
  EXPECT_NE(why.find("dem.snapshot_interval"), std::string::npos) << why;
  EXPECT_TRUE(s.contains("spatial_wave"));
  EXPECT_TRUE(std::filesystem::exists(root / "sparse" / "analysis" / "summary.json"));
  write_run(root / "dense", true, 0.01, 32, 6.0, 0.1);
  s = analyze_run(root / "dense", o);
  EXPECT_FALSE(s["dispersion"].contains("skipped"));
  EXPECT_TRUE(s["dispersion"]["coefficient_x"].is_number());
  std::filesystem::remove_all(root);
}

// Found by tests/stress/stress_commands.py: a --noise run too short for its blocks was
// refused (exit 2) after the forced run's spectra and phase averages were written; now the
// files wait for the whole analysis, and analysis/ is left as it was.
TEST(WaveStatisticsAnalyze, ARefusalPartWayWritesNothing) {
  const auto root = temp_dir("voidwave_wave_refusal");
  write_run(root / "forced", true, 0.01, 41, 6.0, 0.0);
  write_run(root / "still", false, 0.01, 42, 2.5, 0.0);  // under two blocks after the discard
  AnalysisOptions o;
  o.noise_run = root / "still";
  EXPECT_THROW(analyze_run(root / "forced", o), InputError);
  EXPECT_FALSE(std::filesystem::exists(root / "forced" / "analysis"));
  o.noise_run.clear();
  ASSERT_NO_THROW(analyze_run(root / "forced", o));
  EXPECT_TRUE(std::filesystem::exists(root / "forced" / "analysis" / "harmonic_vs_height.csv"));
  std::filesystem::remove_all(root);
}

// Found by tests/stress/stress_commands.py (46 analyze draws): values that are not defined
// were written as nan with nothing saying so. Now (a) a frequency without a whole cycle in
// the record or at or above the Nyquist frequency is refused, naming the allowed range;
// (b) a refusal of one run of several leaves every analysis/ as it was; (c) the phase bins
// carry their sample counts and are nan exactly where a bin has no samples (mean) or fewer
// than 2 (spread); harmonic_vs_height carries valid_blocks, and block_amplitude_error is nan
// exactly with fewer than 2 of them.
TEST(WaveStatisticsAnalyze, UndefinedValuesAreRefusedOrMarkedWithTheirCounts) {
  const auto root = temp_dir("voidwave_wave_undefined");
  write_run(root / "a", true, 0.01, 51, 6.0, 0.0);  // samples 0.01 s apart over 6 s
  write_run(root / "b", true, 0.01, 52, 6.0, 0.0);
  AnalysisOptions o;
  o.discard = 1.0;
  for (const double f : {0.1, 50.0, 1e6, 5e-324}) {
    o.frequency = f;
    try {
      analyze_run(root / "a", o);
      ADD_FAILURE() << f << " Hz was analysed";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("the harmonic at f is not defined"), std::string::npos) << m;
      EXPECT_NE(m.find("allowed [1/record, Nyquist) = [0.20"), std::string::npos) << m;
      EXPECT_NE(m.find(", 50) Hz"), std::string::npos) << m;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(root / "a" / "analysis"));
  // (b): run b analyses alone; with a run that is refused after it, neither is written.
  o.frequency = 2.0;
  write(root / "short" / "scene.toml", "[particles]\ndiameter = 1.0e-3\n");
  EXPECT_THROW(analyze_runs({root / "b", root / "short"}, o), InputError);
  EXPECT_FALSE(std::filesystem::exists(root / "b" / "analysis"));
  // (c): 2 Hz sampled at 100 Hz puts the samples near 50 phases only: of 200 bins, most are
  // empty; one block of 8 cycles in the 10 cycles after the discard leaves no block error.
  o.phase_bins = 200;
  o.statistics.cycles_per_block = 8;
  ASSERT_NO_THROW(analyze_runs({root / "a", root / "b"}, o));
  const CsvTable pa = read_csv(root / "a" / "analysis" / "phase_average_0.049m.csv");
  const int n = pa.column("samples", "pa"), nv = pa.column("velocity_samples", "pa"),
            mean = pa.column("solid_fraction_mean", "pa"),
            spread = pa.column("solid_fraction_spread", "pa");
  int empty = 0;
  for (const auto& r : pa.rows) {
    EXPECT_EQ(r[n], r[nv]);  // the synthetic velocity is defined everywhere
    EXPECT_EQ(std::isnan(r[mean]), r[n] == 0);
    EXPECT_EQ(std::isnan(r[spread]), r[n] < 2);
    empty += r[n] == 0;
  }
  EXPECT_GT(empty, 100);
  EXPECT_LT(empty, 200);
  const CsvTable hv = read_csv(root / "a" / "analysis" / "harmonic_vs_height.csv");
  const int vb = hv.column("valid_blocks", "hv"), be = hv.column("block_amplitude_error", "hv");
  for (const auto& r : hv.rows) {
    EXPECT_EQ(r[vb], 1.0);
    EXPECT_TRUE(std::isnan(r[be]));
  }
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace voidwave
