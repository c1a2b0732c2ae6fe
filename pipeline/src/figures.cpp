// The pipeline's figures: a gnuplot script (pipeline/gnuplot/*.gp) beside its data in
// figures/, then run (a PNG where gnuplot is installed; the scripts and data stay either way).
#include <algorithm>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "gnuplot.hpp"
#include "study_state.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/io.hpp"

namespace voidwave::pipeline {
namespace {

// P relative to figures/ (where the scripts run).
std::string rel(const Study& s, const fs::path& p) { return fs::relative(p, s.figures).string(); }
std::string rel_or_none(const Study& s, const fs::path& p) {
  return p.empty() ? std::string() : rel(s, p);
}

void draw(Study& s, const GnuplotScript& g, const std::string& name, bool gnuplot,
          std::ostream& err) {
  if (g.write(s.figures, gnuplot, err, "pipeline: ")) s.pngs.push_back(name + ".png");
}

// The forcing harmonic versus height at U0, DEM against the models, one row per frequency.
void harmonic_figure(Study& s, const std::vector<const Case*>& u0_cases, bool gnuplot,
                     std::ostream& err) {
  double bed_top = 0.0;  // 1.1 x the highest mean bed height of the DEM runs [m]
  for (const DemRun& r : s.runs)
    bed_top = std::max(bed_top, 1.1 * r.analysis.value("mean_bed_height", 0.0));
  std::vector<std::string> title, dem, twofluid, global;
  for (const Case* k : u0_cases) {
    title.push_back(fmt(k->frequency) + " Hz" + (k->held_out ? " (held out of the fits)" : ""));
    dem.push_back(rel(s, k->profile));
    twofluid.push_back(rel_or_none(s, k->twofluid_profile));
    global.push_back(rel_or_none(s, k->global_profile));
  }
  GnuplotScript g("harmonic",
                  "voidwave pipeline: forcing harmonic versus height, CFD-DEM against the models");
  g.number("rows", static_cast<double>(u0_cases.size()))
      .text("velocity", fmt(s.velocities.front()))
      .text("method", s.primary->method)
      .number("bed_top", bed_top)
      .texts("row_title", title)
      .texts("dem", dem)
      .texts("twofluid", twofluid)
      .texts("global", global);
  draw(s, g, "harmonic", gnuplot, err);
}

// Welch spectra at the lowest probe, the held-out case at U0.
void spectra_figure(Study& s, const std::vector<const Case*>& u0_cases, bool gnuplot,
                    std::ostream& err) {
  const Case* held_case = nullptr;
  for (const Case* k : u0_cases)
    if (k->held_out) held_case = k;
  if (!held_case) return;
  GnuplotScript g("spectra",
                  "voidwave pipeline: spectra of the solid fraction at the lowest probe, "
                  "held-out case");
  g.number("f_max", *std::max_element(s.freqs.begin(), s.freqs.end()))
      .text("probe", fmt(s.probes.front()))
      .text("velocity", fmt(held_case->velocity))
      .text("frequency", fmt(held_case->frequency))
      .text("method", s.primary->method)
      .text("dem", rel(s, held_case->dem_spectrum))
      .text("twofluid", rel_or_none(s, held_case->twofluid_spectrum));
  draw(s, g, "spectra", gnuplot, err);
}

// The fitted closures with their 1-sigma bands.
void closures_figure(Study& s, bool gnuplot, std::ostream& err) {
  std::vector<std::string> methods;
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
    methods.push_back(method);
  }
  if (methods.empty()) return;
  GnuplotScript g("closures",
                  "voidwave pipeline: the fitted closures with 1-sigma bands (delta method on "
                  "the Ceres covariance)");
  g.texts("method", methods);
  draw(s, g, "closures", gnuplot, err);
}

// The stability map with the DEM cases on it.
void map_figure(Study& s, bool gnuplot, std::ostream& err) {
  if (s.map_csv.empty()) return;
  GnuplotScript g("map",
                  "voidwave pipeline: stability map of the fitted model with the CFD-DEM cases");
  g.text("map", rel(s, s.map_csv))
      .text("method", s.primary->method)
      .text("x_key", s.xaxis.substr(0, s.xaxis.find('=')))
      .text("y_key", s.yaxis.substr(0, s.yaxis.find('=')))
      .number("cases", s.map_has_cases ? 1 : 0);
  draw(s, g, "map", gnuplot, err);
}

}  // namespace

void draw_figures(Study& s, std::ostream& err) {
  const bool gnuplot = gnuplot_found();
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
