#include "cli.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <ostream>
#include <sstream>

#include "analyze_command.hpp"
#include "dem_command.hpp"
#include "demo_command.hpp"
#include "fit_command.hpp"
#include "import_command.hpp"
#include "pipeline_command.hpp"
#include "version.hpp"
#include "voidwave/common/analysis.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/format.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/progress.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/fitting/fit.hpp"
#include "voidwave/stability/global.hpp"
#include "voidwave/stability/local.hpp"
#include "voidwave/stability/map.hpp"
#include "voidwave/stability/report.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave {
namespace {

struct SceneOptions {
  std::string scene_path;  // empty: built-in seed scene
  std::vector<std::string> overrides;
  bool json = false;
  std::string out_dir;
  std::string closures_path;  // --closures: a closures.toml from voidwave fit
};

void add_scene_options(CLI::App& app, SceneOptions& o) {
  app.add_option("scene", o.scene_path, "scene file (TOML); default: the built-in seed case");
  app.add_option("--set", o.overrides,
                 "override a scene key: --set fluid.superficial_velocity=0.018")
      ->take_all()
      ->allow_extra_args(false);
  app.add_flag("--json", o.json, "print one JSON object on stdout (logs go to stderr)");
}

void add_closures_option(CLI::App& app, SceneOptions& o) {
  app.add_option(
      "--closures", o.closures_path,
      "closures.toml from voidwave fit: replaces the scene's closures keys (--set still wins)");
}

Scene load_scene(const SceneOptions& o, std::ostream& err) {
  std::vector<std::string> overrides;
  if (!o.closures_path.empty()) overrides = fitting::closures_file_overrides(o.closures_path);
  overrides.insert(overrides.end(), o.overrides.begin(), o.overrides.end());
  Scene scene = o.scene_path.empty() ? Scene::builtin_seed(overrides)
                                     : Scene::from_file(o.scene_path, overrides);
  err << "# resolved scene: " << scene.source() << " (hash " << scene.hash() << ")\n"
      << scene.to_toml() << "\n\n";
  return scene;
}

// --- voidwave stability --------------------------------------------------------------

int stability_command(const SceneOptions& o, const std::vector<double>& frequencies_arg,
                      std::ostream& out, std::ostream& err) {
  const Scene scene = load_scene(o, err);
  const stability::LocalInputs in = stability::local_inputs_from_scene(scene);
  std::vector<double> frequencies = frequencies_arg;
  if (frequencies.empty() && std::isfinite(in.forcing_frequency))
    frequencies.push_back(in.forcing_frequency);
  const stability::LocalStability r = local_stability(in, frequencies, scene.source());
  nlohmann::json j = to_json(r);
  add_scene_keys(j, "stability", scene);
  if (!o.out_dir.empty())
    write_file_atomically(std::filesystem::path(o.out_dir) / "stability.json", j.dump(2) + "\n");
  if (o.json) {
    out << j.dump(2) << "\n";
    return 0;
  }

  out << stability::text_report(r, scene.source());
  return 0;
}

// --- voidwave stability map --------------------------------------------------------------

int stability_map(const SceneOptions& o, const std::string& xs, const std::string& ys,
                  std::ostream& out, std::ostream& err) {
  const stability::MapAxis x = stability::parse_map_axis(xs, "--x"),
                           y = stability::parse_map_axis(ys, "--y");
  const Scene scene = load_scene(o, err);
  const stability::LocalInputs in = stability::local_inputs_from_scene(scene);
  // Fail on keys that do not apply before any work (set_number throws for them).
  stability::LocalInputs probe = in;
  stability::set_number(probe, x.key, x.lo, "--x");
  set_number(probe, y.key, y.lo, "--y");
  if (!std::isfinite(probe.forcing_frequency))
    err << "warning: the scene has no [base] and no axis is base.frequency: the map has "
           "classification only, no forced response\n";
  err << "map: " << x.count << " x " << y.count << " points\n";
  const stability::MapResult r = compute_map(in, x, y);
  const double rate = static_cast<double>(r.points.size()) / r.seconds;
  err << "map: " << r.points.size() << " points in " << fmt(r.seconds, 3) << " s on " << r.threads
      << " threads: " << fmt(rate, 3) << " points/s, " << fmt(rate / r.threads, 3)
      << " points/s per core\n";
  const std::filesystem::path dir(o.out_dir);
  write_file_atomically(dir / "map.csv", stability::map_csv(r, x, y, scene));
  write_file_atomically(dir / "scene.toml", "# resolved scene: " + scene.source() + " (hash " +
                                                scene.hash() + ")\n" + scene.to_toml() + "\n");
  const nlohmann::json j = to_json(r, (dir / "map.csv").string());
  out << (o.json ? j.dump(2) + "\n" : stability::text_summary(r, (dir / "map.csv").string()));
  return 0;
}

// --- voidwave stability global ------------------------------------------------------------

int stability_global(const SceneOptions& o, const std::vector<double>& frequencies_arg,
                     int mode_count, std::ostream& out, std::ostream& err) {
  const Scene scene = load_scene(o, err);
  const twofluid::TwoFluidRun run = twofluid::twofluid_run_from_scene(scene);
  std::vector<double> frequencies = frequencies_arg;
  const double amplitude = scene.has_section("base") ? scene.number("base.amplitude") : 0.0;
  if (frequencies.empty() && scene.has_section("base"))
    frequencies.push_back(scene.number("base.frequency"));
  const stability::GlobalStability g =
      stability::global_stability(run, frequencies, amplitude, mode_count, scene.source(),
                                  "scene " + scene.source() + " (hash " + scene.hash() + ")", err);
  const std::filesystem::path dir =
      o.out_dir.empty() ? std::filesystem::path("global-out") : std::filesystem::path(o.out_dir);
  for (const stability::GlobalForcing& f : g.forcing)
    write_file_atomically(dir / stability::forced_response_file_name(f.frequency), f.csv);
  nlohmann::json j = to_json(g, dir);
  add_scene_keys(j, "stability global", scene);
  write_file_atomically(dir / "global.json", j.dump(2) + "\n");
  if (o.json) {
    out << j.dump(2) << "\n";
    return 0;
  }
  out << stability::text_report(g, scene.source(), dir);
  return 0;
}

// --- voidwave twofluid --------------------------------------------------------------------

// The command line that continues a run from `checkpoint` (printed on an interrupt).
std::string restart_command(const SceneOptions& o, const std::filesystem::path& dir,
                            const std::filesystem::path& checkpoint) {
  auto quoted = [](const std::string& a) {
    return a.find_first_of(" \"'$[]") == std::string::npos ? a : "'" + a + "'";
  };
  std::string c = "voidwave twofluid";
  if (!o.scene_path.empty()) c += " " + quoted(o.scene_path);
  for (const std::string& s : o.overrides) c += " --set " + quoted(s);
  return c + " --out " + quoted(dir.string()) + " --restart " + quoted(checkpoint.string());
}

int twofluid_command(const SceneOptions& o, const std::string& restart, std::ostream& out,
                     std::ostream& err) {
  const Scene scene = load_scene(o, err);
  const twofluid::TwoFluidRun run = twofluid::twofluid_run_from_scene(scene);
  twofluid::require_outputs_fit_in_memory(run, scene.source());
  const stability::LocalDispersion d(stability::uniform_bed(
      run.column.suspension, run.column.closures, run.column.superficial_velocity));
  stability::require_well_posed(d, scene.source());
  // A restart writes into the checkpoint's directory unless --out says otherwise.
  std::filesystem::path dir = !o.out_dir.empty() ? std::filesystem::path(o.out_dir)
                              : !restart.empty() ? std::filesystem::path(restart).parent_path()
                                                 : std::filesystem::path("twofluid-out");
  if (dir.empty()) dir = ".";
  err << "twofluid: "
      << (run.column.boundary == twofluid::Boundary::piston ? "piston bed" : "periodic column")
      << ", " << run.column.cells << " cells over " << run.column.length << " m, "
      << to_string(run.column.scheme) << ", " << to_string(run.integrator.method)
      << ", phi0 = " << fmt(run.uniform_solid_fraction)
      << (run.column.boundary == twofluid::Boundary::piston
              ? ", solid height " + fmt(run.solid_height) + " m"
              : "")
      << ", to t = " << run.end_time << " s; output in " << dir.string()
      << (restart.empty() ? "" : "; restart from " + restart) << "\n";
  ProgressLine line(err);
  auto progress = [&](double t) { line.report(t, run.end_time, t / run.end_time); };
  const std::string header =
      "# voidwave twofluid, scene " + scene.source() + " (hash " + scene.hash() + ")\n";
  install_interrupt_handlers();
  twofluid::TwoFluidResult r;
  try {
    r = twofluid::run_twofluid(run, twofluid::TwoFluidFiles{dir, header, scene.to_toml(), restart},
                               progress);
  } catch (const twofluid::IntegrationInterrupted&) {  // in the start-up, before the first output
    line.end_line();
    err << "twofluid: stopped by " << interrupt_signal_name()
        << " in the start-up (the piston bed's steady state), before anything was written; "
           "run the same command again to start over\n";
    return kExitInterrupted;
  }
  line.end_line();
  if (r.restarted && !r.restart_scheduled)
    err << "note: restarted from a checkpoint written on an interrupt (t = " << r.restart_time
        << " s, not a scheduled checkpoint time): the result equals an uninterrupted run to the "
           "integrator "
           "tolerance, not bitwise\n";
  nlohmann::json j = twofluid::run_summary_json(run, r, dir);
  add_scene_keys(j, "twofluid", scene);
  write_file_atomically(dir / "summary.json", j.dump(2) + "\n");
  write_file_atomically(dir / "scene.toml", "# resolved scene: " + scene.source() + " (hash " +
                                                scene.hash() + ")\n" + scene.to_toml() + "\n");
  if (r.interrupted) {
    err << "twofluid: stopped by " << interrupt_signal_name() << " at t = " << r.end_time
        << " s of " << run.end_time << " s; wrote " << (dir / "fields.csv").string() << ", "
        << (dir / "probes.csv").string() << " and the checkpoint " << r.checkpoint.string()
        << ". Continue with:\n  " << restart_command(o, dir, r.checkpoint) << "\n";
    if (o.json) out << j.dump(2) << "\n";
    return kExitInterrupted;
  }
  if (o.json) {
    out << j.dump(2) << "\n";
  } else {
    out << "twofluid: " << run.end_time << " s simulated in " << fmt(r.wall_seconds, 3)
        << " s wall; " << r.stats.steps << " steps, "
        << r.stats.rhs_evaluations + r.stats.implicit_rhs_evaluations << " rhs evaluations, "
        << r.stats.jacobian_evaluations << " Jacobians; particle volume drift "
        << fmt(r.particle_volume_drift, 3) << "\n  wrote " << (dir / "fields.csv").string() << ", "
        << (dir / "probes.csv").string() << ", " << (dir / "summary.json").string() << "\n";
  }
  return 0;
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "voidwave: voidage-wave instability in liquid-fluidized beds (CFD-DEM, 1D two-fluid "
      "model, linear stability)",
      "voidwave"};
  app.require_subcommand(1);
  app.set_version_flag(
      "--version",
      "voidwave " + std::string(version()) + " (git " + std::string(git_revision()) + ")",
      "print the version and the git revision it was built from, and exit");
  SceneOptions so, mo;
  std::vector<double> frequencies;
  std::string xs, ys;

  CLI::App* st = app.add_subcommand(
      "stability", "local linear stability of the uniformly fluidized bed (PHYSICS.md §6)");
  add_scene_options(*st, so);
  add_closures_option(*st, so);
  st->add_option("--frequencies", frequencies,
                 "forcing frequencies [Hz], e.g. 1,2 (default: base.frequency)")
      ->delimiter(',');
  st->add_option("--out", so.out_dir, "also write stability.json into this directory");

  SceneOptions go;
  int mode_count = 6;
  CLI::App* gl = st->add_subcommand(
      "global", "global modes and forced response of the finite piston bed (PHYSICS.md §6)");
  add_scene_options(*gl, go);
  add_closures_option(*gl, go);
  gl->add_option("--frequencies", frequencies, "forcing frequencies [Hz] (default: base.frequency)")
      ->delimiter(',');
  gl->add_option("--modes", mode_count, "number of least stable global modes to report (0: none)");
  gl->add_option("--out", go.out_dir, "output directory (default global-out)");

  CLI::App* map =
      st->add_subcommand("map", "classification and forced spatial growth over two scene keys");
  add_scene_options(*map, mo);
  add_closures_option(*map, mo);
  map->add_option("--x", xs, "KEY=LO:HI:N, e.g. fluid.superficial_velocity=0.012:0.06:100")
      ->required();
  map->add_option("--y", ys, "KEY=LO:HI:N, e.g. base.frequency=0.5:5:100")->required();
  map->add_option("--out", mo.out_dir, "output directory (map.csv, scene.toml)")->required();

  SceneOptions to;
  CLI::App* tf =
      app.add_subcommand("twofluid", "run the 1D two-fluid model (PHYSICS.md §5) on a scene");
  add_scene_options(*tf, to);
  add_closures_option(*tf, to);
  tf->add_option("--out", to.out_dir,
                 "output directory (default twofluid-out; with --restart: the checkpoint's)");
  std::string tf_restart;
  tf->add_option("--restart", tf_restart,
                 "continue from this checkpoint (twofluid.ckpt of an earlier run)");

  SceneOptions dmo;
  std::string restart;
  CLI::App* dm = app.add_subcommand("dem",
                                    "run a DEM or CFD-DEM scene (PHYSICS.md §2-§4): settle, "
                                    "fluidize (with [fluid]), vibrate, outputs, checkpoints");
  add_scene_options(*dm, dmo);
  dm->add_option("--out", dmo.out_dir, "output directory (default dem-out)");
  dm->add_option("--restart", restart,
                 "continue from this checkpoint (dem.ckpt of an earlier run)");

  AnalyzeCommand analyze;
  add_analyze_command(app, analyze);
  FitCommand fit;
  add_fit_command(app, fit);
  PipelineCommand pipe;
  add_pipeline_command(app, pipe);
  DemoCommand demo;
  add_demo_command(app, demo);
  ImportCommand import;
  add_import_command(app, import);

  // Bad arguments read like every other refusal (exit 2): "error: " and the reason.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("error: ") + e.what() + "\nRun with --help for more information.\n";
  });
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? 0 : kExitInputError;
  }
  try {
    if (map->parsed()) return stability_map(mo, xs, ys, out, err);
    if (gl->parsed()) return stability_global(go, frequencies, mode_count, out, err);
    if (st->parsed()) return stability_command(so, frequencies, out, err);
    if (tf->parsed()) return twofluid_command(to, tf_restart, out, err);
    if (analyze.app->parsed()) return run_analyze_command(analyze, out);
    if (fit.app->parsed()) return run_fit_command(fit, out, err);
    if (pipe.app->parsed()) return run_pipeline_command(pipe, out, err);
    if (demo.app->parsed()) return run_demo_command(demo, out, err);
    if (import.lammps->parsed()) return run_import_command(import, out, err);
    if (dm->parsed())
      return dem_command(load_scene(dmo, err), dmo.out_dir, restart, dmo.json, out, err);
  } catch (const InputError& e) {
    err << "error: " << e.what() << "\n";
    return kExitInputError;
  } catch (const NumericalError& e) {
    err << "numerical error: " << e.what() << "\n";
    return kExitNumericalError;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace voidwave
