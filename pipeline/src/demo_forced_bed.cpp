// voidwave demo forced-bed (demo.hpp): the piston-forced two-fluid bed at a growing and a
// decaying superficial velocity, with their space-time diagrams.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <sstream>

#include "gnuplot.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/dem/run.hpp"
#include "voidwave/pipeline/demo.hpp"
#include "voidwave/stability/impulse.hpp"
#include "voidwave/stability/map.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave {
namespace {

namespace fs = std::filesystem;

// The seed's second superficial velocity, at which waves born at the piston die within a
// short distance (PHYSICS.md §1; scenes/seed.toml).
constexpr double kDecayingSuperficialVelocity = 0.018;  // [m/s]

}  // namespace

namespace demo {

std::vector<ForcedBedRun> forced_bed_runs(const std::vector<std::string>& overrides,
                                          const std::vector<double>& superficial_velocities,
                                          const ForcedBedSize& size, const fs::path& dir,
                                          std::ostream& err) {
  for (const std::string& o : overrides)
    if (o.rfind("fluid.superficial_velocity", 0) == 0)
      throw InputError(
          "--set " + o +
          ": demo forced-bed sets fluid.superficial_velocity itself (0.030 and 0.018 m/s)");
  // A fifth of the seed's piston amplitude: at 1.5 mm the flux swings by +-63 % (PHYSICS.md
  // §4) and the harmonic saturates; the demo measures linear spatial growth.
  const double amplitude = Scene::builtin_seed().number("base.amplitude") / 5.0;
  std::vector<ForcedBedRun> runs;
  for (double u : superficial_velocities) {
    std::vector<std::string> o{"twofluid.cells=" + std::to_string(size.cells),
                               "twofluid.end_time=" + fmt(size.end_time, 17),
                               "twofluid.checkpoint_interval=0",
                               "base.amplitude=" + fmt(amplitude, 17)};
    o.insert(o.end(), overrides.begin(), overrides.end());
    o.push_back("fluid.superficial_velocity=" + fmt(u, 17));
    const Scene scene = Scene::builtin_seed(o);
    const twofluid::TwoFluidRun run = twofluid::twofluid_run_from_scene(scene);
    fs::path run_dir = dir / "u";
    run_dir += fixed(u, 3);  // (not "u" + fixed(): GCC 12's -Wrestrict false positive)
    err << "demo forced-bed: U = " << u << " m/s, " << run.column.cells << " cells, "
        << run.end_time << " s into " << run_dir.string() << "\n";
    const std::string header =
        "# voidwave demo forced-bed, scene " + scene.source() + " (hash " + scene.hash() + ")\n";
    const twofluid::TwoFluidResult r = run_twofluid(run, run_dir, header);
    write_file_atomically(run_dir / "scene.toml", "# resolved scene: " + scene.source() +
                                                      " (hash " + scene.hash() + ")\n" +
                                                      scene.to_toml() + "\n");
    AnalysisOptions ao;
    ao.discard = size.discard;
    const nlohmann::json a = analyze_run(run_dir, ao);
    if (!a.contains("spatial_wave"))
      throw NumericalError("demo forced-bed: too few heights in the fit range at U = " + fmt(u, 4) +
                           " m/s");
    const stability::LocalDispersion local(
        stability::uniform_bed(run.column.suspension, run.column.closures, u));
    const double omega = 2.0 * std::numbers::pi * scene.number("base.frequency");
    runs.push_back({u, a["spatial_wave"]["spatial_growth_rate"].get<double>(),
                    a["spatial_wave"]["spatial_growth_rate_error"].get<double>(),
                    a["spatial_wave"]["phase_speed"].get<double>(),
                    local.downstream_wavenumber(omega).spatial_growth_rate(),
                    a["mean_bed_height"].get<double>(),
                    a["probes"][0]["mean_solid_fraction"].get<double>(),
                    a["probes"][0]["solid_fraction_rms"].get<double>(), r.wall_seconds, run_dir});
  }
  return runs;
}

int forced_bed_demo(const std::vector<std::string>& overrides, const fs::path& dir,
                    std::ostream& out, std::ostream& err) {
  const double u_seed = Scene::builtin_seed().number("fluid.superficial_velocity");
  const std::vector<demo::ForcedBedRun> runs =
      forced_bed_runs(overrides, {u_seed, kDecayingSuperficialVelocity}, demo::ForcedBedSize{},
                      dir / "forced-bed", err);
  bool png = false;
  if (!pipeline::gnuplot_found()) {
    err << "warning: gnuplot is not on PATH: no forced-bed.png (the runs are in "
        << (dir / "forced-bed").string() << ")\n";
  } else {
    // One colour half-width for both panels, from the larger probe rms: the forcing is the
    // same, so saturation marks where the harmonic is larger than at the probe (5 cm).
    double spread = 0.0;
    for (const demo::ForcedBedRun& r : runs) spread = std::max(spread, 2.5 * r.probe_rms);
    std::vector<std::string> spacetime, title;
    std::vector<double> y_max, cb_low, cb_high;
    for (const demo::ForcedBedRun& r : runs) {
      spacetime.push_back(fs::relative(r.dir / "analysis" / "spacetime.csv", dir).string());
      title.push_back("U = " + fixed(r.superficial_velocity, 3) +
                      " m/s: -Im k = " + fmt(r.spatial_growth_rate, 3) + " 1/m (" +
                      (r.spatial_growth_rate > 0 ? "grows" : "decays") + " up the bed)");
      y_max.push_back(0.95 * r.bed_height);
      cb_low.push_back(r.probe_solid_fraction - spread);
      cb_high.push_back(r.probe_solid_fraction + spread);
    }
    pipeline::GnuplotScript gp("forced-bed",
                               "voidwave demo forced-bed: space-time diagrams of phi(z,t)");
    gp.texts("spacetime", spacetime)
        .texts("panel_title", title)
        .numbers("y_max", y_max)
        .numbers("cb_low", cb_low)
        .numbers("cb_high", cb_high);
    png = gp.write(dir, true, err, "");
  }
  out << "voidwave demo forced-bed: the piston-forced two-fluid bed (PHYSICS.md §4–§5), seed "
         "scene, A = "
      << fmt(Scene::builtin_seed().number("base.amplitude") / 5.0 * 1e3, 3) << " mm (linear), "
      << demo::ForcedBedSize{}.cells << " cells, " << demo::ForcedBedSize{}.end_time << " s\n"
      << "  spatial growth of the forcing harmonic, fitted over the bed after "
      << demo::ForcedBedSize{}.discard << " s (voidwave analyze):\n";
  for (const demo::ForcedBedRun& r : runs)
    out << "    U = " << fixed(r.superficial_velocity, 3)
        << " m/s: -Im k = " << fmt(r.spatial_growth_rate, 3) << " +- "
        << fmt(r.spatial_growth_rate_error, 2)
        << " 1/m (local theory -Im k+ = " << fmt(r.local_growth_rate, 3) << " 1/m), phase speed "
        << fmt(r.phase_speed, 3) << " m/s, " << fmt(r.wall_seconds, 2) << " s wall\n";
  if (png) {
    out << "  look at " << (dir / "forced-bed.png").string()
        << " (phi(z,t), one colour scale half-width):\n";
    for (std::size_t i = 0; i < runs.size(); ++i)
      out << "    " << (i == 0 ? "left" : "right")
          << ", U = " << fixed(runs[i].superficial_velocity, 3)
          << " m/s: the bands born at the piston "
          << (runs[i].spatial_growth_rate > 0 ? "strengthen" : "weaken")
          << " as they climb, by e every " << fmt(100.0 / std::abs(runs[i].spatial_growth_rate), 2)
          << " cm\n";
  }
  out << "  runs (fields.csv, analysis/) in " << (dir / "forced-bed").string() << "\n";
  return 0;
}

}  // namespace demo
}  // namespace voidwave
