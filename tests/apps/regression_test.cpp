// Small runs against committed references (tests/regression/, regenerate with
// tests/regression/regenerate.sh when a change of results is intended).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"
#include "voidwave/common/analysis.hpp"

namespace voidwave {
namespace {
const std::filesystem::path kRef = VOIDWAVE_REGRESSION_DIR;

TEST(Regression, SeedStabilityAnalysis) {
  // Closed forms, root solves and the k+ continuation: reproducible to round-off; 1e-9
  // relative leaves room for another libm.
  std::ostringstream out, err;
  ASSERT_EQ(run_cli({"stability", "--frequencies", "1,2,3", "--json"}, out, err), 0) << err.str();
  const auto now = nlohmann::json::parse(out.str());
  std::ifstream f(kRef / "seed_stability.json");
  const auto ref = nlohmann::json::parse(f);
  for (const char* key : {"phi0", "kinematic_wave_speed", "slip_exponent",
                          "dynamic_wave_speed_plus", "wallis_threshold", "max_temporal_growth_rate",
                          "neutral_wavenumber", "absolute_frequency_re", "absolute_frequency_im"})
    EXPECT_NEAR(now[key].get<double>(), ref[key].get<double>(),
                1e-9 * std::abs(ref[key].get<double>()))
        << key;
  EXPECT_EQ(now["classification"], ref["classification"]);
  for (std::size_t i = 0; i < 3; ++i)
    for (const char* key : {"wavenumber", "spatial_growth_rate", "phase_speed"})
      EXPECT_NEAR(now["forcing"][i][key].get<double>(), ref["forcing"][i][key].get<double>(),
                  1e-9 * std::abs(ref["forcing"][i][key].get<double>()))
          << key << " at " << ref["forcing"][i]["frequency"];
}

TEST(Regression, PeriodicTwofluidProbes) {
  // A 3 s nonlinear periodic run (rtol 1e-6): bitwise on one machine; across machines the
  // adaptive steps may differ at the tolerance level, hence 1e-6 on phi and 1e-7 m/s on v.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("voidwave_regression_" + std::to_string(::getpid()));
  std::ostringstream out, err;
  ASSERT_EQ(run_cli({"twofluid", "--set", "twofluid.boundary=periodic", "--set",
                     "twofluid.cells=64", "--set", "twofluid.initial_amplitude=0.02", "--set",
                     "twofluid.end_time=3", "--set", "twofluid.output_interval=0.5", "--set",
                     "twofluid.probe_heights=[0.01, 0.03]", "--out", dir.string()},
                    out, err),
            0)
      << err.str();
  const CsvTable now = read_csv(dir / "probes.csv"), ref = read_csv(kRef / "periodic_probes.csv");
  ASSERT_EQ(now.rows.size(), ref.rows.size());
  for (std::size_t i = 0; i < ref.rows.size(); ++i) {
    EXPECT_NEAR(now.rows[i][2], ref.rows[i][2], 1e-6) << "row " << i;
    EXPECT_NEAR(now.rows[i][3], ref.rows[i][3], 1e-7) << "row " << i;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace voidwave
