// The pipeline's figures: a gnuplot script beside its data in figures/, then run (a PNG
// where gnuplot is installed; the scripts and data stay either way).
#include <algorithm>
#include <cstdlib>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "study_state.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/dem/run.hpp"

namespace voidwave::pipeline {
namespace {

bool run_gnuplot(const fs::path& script, std::ostream& err) {
  if (!dem::on_path("gnuplot")) return false;
  const std::string cmd = "cd '" + script.parent_path().string() + "' && gnuplot '" +
                          script.filename().string() + "' 2>gnuplot.log";
  if (std::system(cmd.c_str()) != 0) {
    err << "pipeline: warning: gnuplot failed on " << script.string()
        << " (see gnuplot.log beside it)\n";
    return false;
  }
  return true;
}

// P relative to figures/ (where the scripts run).
std::string rel(const Study& s, const fs::path& p) { return fs::relative(p, s.figures).string(); }

// The forcing harmonic versus height at U0, DEM against the models, one row per frequency.
void harmonic_figure(Study& s, const std::vector<const Case*>& u0_cases, bool gnuplot,
                     std::ostream& err) {
  double bed_top = 0.0;  // 1.1 x the highest mean bed height of the DEM runs [m]
  for (const DemRun& r : s.runs)
    bed_top = std::max(bed_top, 1.1 * r.analysis.value("mean_bed_height", 0.0));
  std::ostringstream g;
  g << "# voidwave pipeline: forcing harmonic versus height, CFD-DEM against the models\n"
       "set terminal pngcairo size 1300,"
    << 330 * u0_cases.size() + 80
    << " font 'DejaVu Sans,10'\n"
       "set output 'harmonic.png'\nset datafile separator ','\nset datafile columnheaders\n"
       "set multiplot layout "
    << u0_cases.size()
    << ",2 title 'forcing harmonic of the solid fraction, U = " << fmt(s.velocities.front())
    << " m/s (DEM: ensemble mean +- error; models: " << s.primary->method << " closures)'\n"
    << "set key top right\nset xlabel 'height above the mean piston [m]'\n"
    // The bed only (above it the models' dilute layer has amplitudes of 1e-100), and
    // the amplitude down to 1e-5 (the DEM's noise floor is ~1e-3).
    << "set xrange [0:" << bed_top << "]\nset yrange [*:*]\n";
  for (const Case* k : u0_cases) {
    const std::string t =
        fmt(k->frequency) + " Hz" + (k->held_out ? " (held out of the fits)" : "");
    g << "set logscale y\nset format y '10^{%T}'\nset yrange [1e-5:1]\nset ylabel 'amplitude "
         "|X|'\nset title '"
      << t << "'\nplot '" << rel(s, k->profile)
      << "' using 1:2:4 with yerrorbars pt 7 ps 0.5 lc rgb '#303030' title 'CFD-DEM'";
    if (!k->twofluid_profile.empty())
      g << ", '" << rel(s, k->twofluid_profile)
        << "' using 1:2 with lines lw 2 lc rgb '#d95f02' title 'twofluid'";
    if (!k->global_profile.empty())
      g << ", '" << rel(s, k->global_profile)
        << "' using 1:2 with lines lw 2 dt 2 lc rgb '#1b9e77' title 'global linear'";
    g << "\nunset logscale y\nset format y '%g'\nset yrange [*:*]\nset ylabel 'phase [rad]'\nplot '"
      << rel(s, k->profile)
      << "' using 1:3 with points pt 7 ps 0.5 lc rgb '#303030' title 'CFD-DEM'";
    if (!k->twofluid_profile.empty())
      g << ", '" << rel(s, k->twofluid_profile)
        << "' using 1:3 with lines lw 2 lc rgb '#d95f02' title 'twofluid'";
    if (!k->global_profile.empty())
      g << ", '" << rel(s, k->global_profile)
        << "' using 1:3 with lines lw 2 dt 2 lc rgb '#1b9e77' title 'global linear'";
    g << "\n";
  }
  g << "unset multiplot\n";
  write_file_atomically(s.figures / "harmonic.gp", g.str());
  if (gnuplot && run_gnuplot(s.figures / "harmonic.gp", err)) s.pngs.push_back("harmonic.png");
}

// Welch spectra at the lowest probe, the held-out case at U0.
void spectra_figure(Study& s, const std::vector<const Case*>& u0_cases, bool gnuplot,
                    std::ostream& err) {
  const double fmax = *std::max_element(s.freqs.begin(), s.freqs.end());
  const Case* held_case = nullptr;
  for (const Case* k : u0_cases)
    if (k->held_out) held_case = k;
  if (held_case) {
    std::ostringstream g;
    g << "# voidwave pipeline: spectra of the solid fraction at the lowest probe, held-out case\n"
         "set terminal pngcairo size 900,500 font 'DejaVu Sans,10'\nset output 'spectra.png'\n"
         "set datafile separator ','\nset datafile columnheaders\nset logscale y\nset xrange [0:"
      << 3.0 * fmax
      << "]\nset xlabel 'frequency [Hz]'\nset ylabel 'PSD of the solid fraction [1/Hz]'\n"
      << "set title 'Welch spectra at " << fmt(s.probes.front())
      << " m, U = " << fmt(held_case->velocity) << " m/s, forced at " << fmt(held_case->frequency)
      << " Hz'\nplot '" << rel(s, held_case->dem_spectrum)
      << "' using 1:2 with linespoints pt 7 ps 0.4 lc rgb '#303030' title 'CFD-DEM (member 0)'";
    if (!held_case->twofluid_spectrum.empty())
      g << ", '" << rel(s, held_case->twofluid_spectrum)
        << "' using 1:2 with lines lw 2 lc rgb '#d95f02' title 'twofluid (" << s.primary->method
        << ")'";
    g << "\n";
    write_file_atomically(s.figures / "spectra.gp", g.str());
    if (gnuplot && run_gnuplot(s.figures / "spectra.gp", err)) s.pngs.push_back("spectra.png");
  }
}

// The fitted closures with their 1-sigma bands.
void closures_figure(Study& s, bool gnuplot, std::ostream& err) {
  std::ostringstream g;
  g << "# voidwave pipeline: the fitted closures with 1-sigma bands (delta method on the Ceres "
       "covariance)\n"
       "set terminal pngcairo size 1200,480 font 'DejaVu Sans,10'\nset output 'closures.png'\n"
       "set datafile separator ','\nset datafile columnheaders\nset multiplot layout 1,2 title "
       "'fitted closures "
       "on the CFD-DEM runs (held-out frequency excluded)'\nset xlabel 'solid fraction {/Symbol "
       "f}'\nset key top left\n";
  const char* colour[] = {"#1b9e77", "#d95f02", "#7570b3"};
  std::string pp, mu;
  int i = 0;
  for (const auto& [method, fit] : s.fits) {
    if (!fit.ok || fit.closures.solid_fraction.empty()) continue;
    std::ostringstream csv;
    csv << "# voidwave pipeline: " << method
        << " fit, P_p [Pa] and mu_p [Pa s] with standard errors\n"
        << "solid_fraction,particle_pressure,particle_pressure_error,particle_viscosity,particle_"
           "viscosity_error\n"
        << std::setprecision(9);
    for (std::size_t j = 0; j < fit.closures.solid_fraction.size(); ++j)
      csv << fit.closures.solid_fraction[j] << ',' << fit.closures.particle_pressure[j] << ','
          << fit.closures.particle_pressure_error[j] << ',' << fit.closures.particle_viscosity[j]
          << ',' << fit.closures.particle_viscosity_error[j] << '\n';
    write_file_atomically(s.figures / ("closures-" + method + ".csv"), csv.str());
    const std::string f = "'closures-" + method + ".csv'",
                      col = std::string("'") + colour[i++ % 3] + "'";
    pp += (pp.empty() ? "" : ", ") + f +
          " using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.25 lc rgb " + col +
          " notitle, " + f + " using 1:2 with lines lw 2 lc rgb " + col + " title '" + method + "'";
    mu += (mu.empty() ? "" : ", ") + f +
          " using 1:($4-$5):($4+$5) with filledcurves fs transparent solid 0.25 lc rgb " + col +
          " notitle, " + f + " using 1:4 with lines lw 2 lc rgb " + col + " title '" + method + "'";
  }
  if (!pp.empty()) {
    g << "set ylabel 'P_p [Pa]'\nset title 'particle pressure'\nplot " << pp
      << "\nset ylabel '{/Symbol m}_p [Pa s]'\n"
      << "set title 'particle viscosity'\nplot " << mu << "\nunset multiplot\n";
    write_file_atomically(s.figures / "closures.gp", g.str());
    if (gnuplot && run_gnuplot(s.figures / "closures.gp", err)) s.pngs.push_back("closures.png");
  }
}

// The stability map with the DEM cases on it.
void map_figure(Study& s, bool gnuplot, std::ostream& err) {
  if (s.map_csv.empty()) return;
  std::ostringstream g;
  g << "# voidwave pipeline: stability map of the fitted model with the CFD-DEM cases\n"
       "set terminal pngcairo size 1400,560 font 'DejaVu Sans,10'\nset output 'map.png'\n"
       "set datafile separator ','\nset datafile missing 'nan'\nset datafile columnheaders\n"
       "set multiplot layout 1,2 title 'stability of the uniform bed, "
    << s.primary->method
    << " closures; "
       "DEM cases: circle = agree, cross = disagree (linear -Im k+ against DEM)'\n"
       "set xlabel '"
    << s.xaxis.substr(0, s.xaxis.find('=')) << "' noenhanced\nset ylabel '"
    << s.yaxis.substr(0, s.yaxis.find('='))
    << "' noenhanced\nset view map\n"
       // No growth rate anywhere (an ill-posed model's map): the growth panel is empty, with
       // the colour range of a unit growth rate instead of none.
       "undefine STATS_*\nstats '"
    << rel(s, s.map_csv)
    << "' using 6 nooutput\nlim = !exists(\"STATS_max\") ? 1 : STATS_max > 0 ? 1.5 * STATS_max : "
       "abs(STATS_min)\n"
       "if (!(lim > 0)) lim = 1\n"
       "stats '"
    << rel(s, s.map_csv)
    << "' using 1:2 nooutput\nset xrange [STATS_min_x:STATS_max_x]\nset yrange "
       "[STATS_min_y:STATS_max_y]\n"
       "set title 'classification'\nset palette maxcolors 5\n"
       "set palette defined (0 '#9ecae1', 1 '#9ecae1', 1 '#fdae6b', 2 '#fdae6b', 2 '#de2d26', 3 "
       "'#de2d26', 3 '#969696', 4 '#969696', 4 '#ffffff', 5 '#ffffff')\n"
       "set cbrange [-0.5:4.5]\nset cbtics ('stable' 0, 'convective' 1, 'absolute' 2, 'ill-posed' "
       "3, 'no uniform state' 4)\n"
       "plot '"
    << rel(s, s.map_csv) << "' using 1:2:3 with image notitle"
    << (s.map_has_cases ? ", 'map-points.csv' using 1:($5 > 0 ? $2 : 1/0) with points pt 6 ps 2 lw "
                          "2 lc rgb 'black' title 'agree', "
                          "'map-points.csv' using 1:($5 > 0 ? 1/0 : $2) with points pt 2 ps 2 lw 2 "
                          "lc rgb 'black' title 'disagree'"
                        : "")
    << "\n"
       "set title 'spatial growth rate -Im k_+ [1/m] of the forced wave'\nset palette maxcolors 0\n"
       "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\nunset cbtics\nset cbtics "
       "auto\n"
       "set cbrange [-lim:lim]\n"
       "plot '"
    << rel(s, s.map_csv) << "' using 1:2:($6 < -lim ? -lim : $6) with image notitle"
    << (s.map_has_cases
            ? ", 'map-points.csv' using 1:2:(sprintf('%.3g', $3)) with labels offset 0,1 notitle, "
              "'map-points.csv' using 1:2 with points pt 7 ps 1 lc rgb 'black' title 'DEM case "
              "(label: DEM -Im k [1/m])'"
            : "")
    << "\nunset multiplot\n";
  write_file_atomically(s.figures / "map.gp", g.str());
  if (gnuplot && run_gnuplot(s.figures / "map.gp", err)) s.pngs.push_back("map.png");
}

}  // namespace

void draw_figures(Study& s, std::ostream& err) {
  const bool gnuplot = dem::on_path("gnuplot");
  if (!gnuplot)
    err << "pipeline: warning: gnuplot not found: the figures' data are in " << s.figures.string()
        << ", no PNG drawn\n";
  std::vector<const Case*> u0_cases;
  for (const Case& k : s.cases)
    if (k.velocity == s.velocities.front()) u0_cases.push_back(&k);
  harmonic_figure(s, u0_cases, gnuplot, err);
  spectra_figure(s, u0_cases, gnuplot, err);
  closures_figure(s, gnuplot, err);
  map_figure(s, gnuplot, err);
}

}  // namespace voidwave::pipeline
