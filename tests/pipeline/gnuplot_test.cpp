// The figures' gnuplot scripts (pipeline/src/gnuplot.hpp, common/gnuplot.hpp): the bodies
// built in from pipeline/gnuplot/*.gp (and dem/gnuplot/*.gp), the variables written above
// them, and one body run by gnuplot.
#include "gnuplot.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace voidwave::dem::detail {
std::string_view gnuplot_body(std::string_view name);  // dem/src/run_detail.hpp
}

namespace voidwave::pipeline {
namespace {

namespace fs = std::filesystem;

TEST(Gnuplot, EveryFigureHasItsBody) {
  for (const char* name :
       {"harmonic", "spectra", "closures", "map", "forced-bed", "convective", "convective-xt"})
    EXPECT_NE(gnuplot_body(name).find("set output"), std::string_view::npos) << name;
  EXPECT_THROW(gnuplot_body("nope"), std::logic_error);
  EXPECT_THROW(GnuplotScript("nope", "a figure without a body"), std::logic_error);
}

// The DEM's PNG snapshot (dem/gnuplot/snapshot.gp, built into the DEM library).
TEST(Gnuplot, TheDemSnapshotHasItsBody) {
  EXPECT_NE(dem::detail::gnuplot_body("snapshot").find("set output output"),
            std::string_view::npos);
}

TEST(Gnuplot, VariablesAreWrittenAboveTheBody) {
  GnuplotScript g("spectra", "a test");
  g.number("f_max", 2.5)
      .number("z_top", 12.3456789012, 9)
      .number("z_low", 12.3456789012)  // back to 6 digits
      .text("method", "it's")
      .numbers("y", {1.0, 0.123456789})
      .texts("files", {"a.csv", ""});
  const std::string s = g.script();
  EXPECT_EQ(s.rfind("# a test\n", 0), 0u) << s;
  EXPECT_NE(s.find("\nf_max = 2.5\n"), std::string::npos) << s;
  EXPECT_NE(s.find("\nz_top = 12.3456789\nz_low = 12.3457\n"), std::string::npos) << s;
  EXPECT_NE(s.find("the body below them is pipeline/gnuplot/spectra.gp."), std::string::npos) << s;
  EXPECT_NE(s.find("\nmethod = 'it''s'\n"), std::string::npos) << s;  // gnuplot's quote
  EXPECT_NE(s.find("\narray y[2] = [1, 0.123457]\n"), std::string::npos) << s;
  EXPECT_NE(s.find("\narray files[2] = ['a.csv', '']\n"), std::string::npos) << s;
  EXPECT_EQ(s.substr(s.size() - gnuplot_body("spectra").size()), gnuplot_body("spectra"));
}

// forced-bed.gp on a synthetic space-time field of two panels: the script is written beside
// the data and, where gnuplot is installed, draws forced-bed.png there.
TEST(Gnuplot, ForcedBedBodyDrawsTwoPanels) {
  const fs::path dir =
      fs::temp_directory_path() / ("voidwave-gnuplot-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "a");
  {
    std::ofstream csv(dir / "a" / "spacetime.csv");
    csv << "time,height,solid_fraction\n";
    for (int i = 0; i < 10; ++i) {
      for (int j = 0; j < 10; ++j)
        csv << 0.1 * i << ',' << 0.01 * j << ',' << 0.4 + 0.01 * j << '\n';
      csv << '\n';
    }
  }
  GnuplotScript g("forced-bed", "a test");
  g.texts("spacetime", {"a/spacetime.csv", "a/spacetime.csv"})
      .texts("panel_title", {"first", "second"})
      .numbers("y_max", {0.09, 0.09})
      .numbers("cb_low", {0.4, 0.4})
      .numbers("cb_high", {0.5, 0.5});
  const bool gnuplot = gnuplot_found();
  std::ostringstream err;
  EXPECT_EQ(g.write(dir, gnuplot, err, "test: "), gnuplot) << err.str();
  EXPECT_TRUE(fs::exists(dir / "forced-bed.gp"));
  if (gnuplot) {
    EXPECT_GT(fs::file_size(dir / "forced-bed.png"), 1000u);
    EXPECT_EQ(err.str(), "");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace voidwave::pipeline
