// run_scene (run.hpp): one run as its phases, set-up (a fresh bed and its settle phase, or
// a checkpoint: run_setup.cpp), fluidize (CFD-DEM) and production, with the output schedule;
// run_outputs.cpp writes the files.
#include "voidwave/dem/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>

#include "run_detail.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/voidage_map.hpp"
#include "voidwave/dem/coarse_grain.hpp"
#include "voidwave/dem/coupling.hpp"
#include "voidwave/dem/energy_guard.hpp"
#include "voidwave/dem/output.hpp"

namespace voidwave::dem {
namespace fs = std::filesystem;
using detail::contacts_row;
using detail::coupling_in_scene_terms;
using detail::coupling_json;
using detail::energies_row;
using detail::existing_rows;
using detail::field_rows;
using detail::fluid_rows;
using detail::fluid_vti;
using detail::kMetaFormat;
using detail::number_text;
using detail::Schedule;
using detail::snapshot_name;
using detail::write_csv;
using detail::write_png;

void fill_fluid_report(RunReport& rep, const CfdDemCoupling& coupling) {
  rep.fluid = true;
  rep.timers = coupling.timers();
  rep.fluid_steps = coupling.fluid_steps();
  rep.substeps = coupling.parameters().substeps;
  rep.fluid_time_step = coupling.parameters().fluid.time_step;
  rep.max_drag_stability_number = coupling.max_drag_stability_number();
  rep.momentum_balance = coupling.momentum_balance();
  rep.fluid_mass_residual = coupling.fluid().mass_residual();
  rep.fluid_cells_x = coupling.parameters().fluid.cells_x;
  rep.fluid_cells_z = coupling.parameters().fluid.cells_z;
}

// "; the last checkpoint F (step S, t = T s) is kept" or "; no checkpoint was written".
std::string kept_checkpoint(const fs::path& checkpoint, std::int64_t step, double dt) {
  return step >= 0
             ? "; the last checkpoint " + checkpoint.string() + " (step " + std::to_string(step) +
                   ", t = " + number_text(static_cast<double>(step) * dt) + " s) is kept"
             : "; no checkpoint was written";
}

namespace {

// One invocation of run_scene: the set-up (a fresh bed and its settle phase, or a
// checkpoint), the fluidize phase (CFD-DEM) and the production phase, which share the bed,
// the coupling, the run file and the report.
class SceneRun {
 public:
  SceneRun(const DemScene& scene, const fs::path& out_dir, const std::string& preamble,
           const fs::path& restart, const ProgressCallback& progress, std::ostream& log)
      : scene_(scene),
        out_dir_(out_dir),
        preamble_(preamble),
        restart_(restart),
        progress_(progress),
        log_(log) {}
  RunReport run();

 private:
  // The production phase's outputs: the schedules (steps since S) and the rows and
  // snapshots of the run so far (a restart keeps those up to its checkpoint).
  struct Outputs {
    Outputs(const DemScene& scene, double dt, std::int64_t n_total)
        : snap(scene.snapshot_interval, dt),
          stat(scene.statistics_interval, dt),
          png(scene.png_interval, dt),
          ckpt(scene.checkpoint_interval, dt),
          fld(scene.field_interval, dt),
          ticks(static_cast<double>(std::max<std::int64_t>(1, n_total / 100)), 1.0) {}  // progress
    Schedule snap, stat, png, ckpt, fld, ticks;
    std::string e_header, c_header, fl_header, f_header, p_header;
    std::vector<std::string> e_rows, c_rows, f_rows, p_rows, fl_rows;
    std::vector<std::pair<double, std::string>> pvd, fluid_pvd;
    bool png_failed = false;
  };

  void warn(const std::string& w) {
    log_ << "warning: " << w << "\n";
    rep_.warnings.push_back(w);
  }
  void emit_progress(const RunProgress& p) const {
    if (progress_) progress_(p);
  }
  double wall_seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  }
  bool set_up();
  bool start_fresh();
  void start_from_checkpoint();
  void check_restart_meta(const std::string& attachment, bool piston_may_differ);
  bool fluidize();
  void end_at_production_start();
  void production();
  Outputs open_outputs();
  void flush(const Outputs& o);
  void save(const Outputs& o);
  void events_at(Outputs& o, std::int64_t k);
  void report_end();
  void report_production(const Outputs& o, std::chrono::steady_clock::time_point run_start);

  const DemScene& scene_;
  const fs::path& out_dir_;
  const std::string& preamble_;
  const fs::path& restart_;
  const ProgressCallback& progress_;
  std::ostream& log_;

  RunReport rep_;
  std::chrono::steady_clock::time_point wall_start_;
  fs::path checkpoint_, meta_file_;
  DemParameters fixed_piston_;
  bool piston_on_ = false;
  std::optional<DemSystem> sys_;
  std::optional<CfdDemCoupling> coupling_;
  nlohmann::json meta_;
  std::int64_t start_ = 0;  // S, the piston start
  std::int64_t first_step_ = 0;
  std::int64_t last_checkpoint_step_ = -1;
  nlohmann::json settle_meta_;
  bool resume_settle_ = false;
  bool restarted_past_settle_ = false;  // from a checkpoint of the fluidize or production phase
  double dt_ = 0.0;
  std::int64_t n_total_ = 0, end_ = 0;
  bool production_here_ = false;
};

RunReport SceneRun::run() {
  wall_start_ = std::chrono::steady_clock::now();
  fs::create_directories(out_dir_);
  checkpoint_ = out_dir_ / "dem.ckpt";
  meta_file_ = checkpoint_.string() + ".json";

  fixed_piston_ = scene_.parameters;
  fixed_piston_.piston = {};
  piston_on_ = scene_.parameters.piston.amplitude > 0.0 && scene_.parameters.piston.frequency > 0.0;

  // A restart from a checkpoint written during the settle phase (a signal stopped it there)
  // continues the settle; its companion file says so.
  settle_meta_ = restart_.empty() ? nlohmann::json() : detail::settle_phase_meta(restart_);
  resume_settle_ = !settle_meta_.is_null();
  if (!set_up()) {  // a signal stopped the settle phase
    rep_.wall_seconds = wall_seconds();
    return rep_;
  }
  DemSystem& s = *sys_;
  dt_ = s.constants().time_step;
  n_total_ = std::llround(scene_.duration / dt_);
  end_ = start_ + n_total_;
  if (s.step() > end_)
    throw InputError("--restart " + restart_.string() + ": the checkpoint (step " +
                     std::to_string(s.step()) + ") lies beyond the end of the run (step " +
                     std::to_string(end_) + "); raise dem.duration");
  write_file_atomically(meta_file_, meta_.dump(2) + "\n");

  production_here_ = s.step() <= start_ && !(restarted_past_settle_ && s.step() == start_);
  if (coupling_ && s.step() < start_ && !fluidize()) return rep_;  // a signal stopped it
  if (n_total_ == 0 && production_here_)
    end_at_production_start();
  else
    production();
  return rep_;
}

// The bed at the end of the settle phase (fresh) or at the checkpoint (restart); false when
// a signal stopped the settle phase.
bool SceneRun::set_up() {
  try {
    if (restart_.empty() || resume_settle_) return start_fresh();
    start_from_checkpoint();
    return true;
  } catch (const SimulationError& e) {
    throw SimulationError(
        std::string(e.what()) + " (during the settle phase; no checkpoint written yet)", e.step(),
        e.particle_id());
  }
}

// A fresh run (or one resumed in its settle phase): settle, the coupling for the fluidize
// phase, settled.data and the run file's content.
bool SceneRun::start_fresh() {
  if (resume_settle_) {
    sys_.emplace(detail::load_same_physics(restart_, scene_, fixed_piston_, nullptr));
    rep_.settle.steps = settle_meta_.at("steps").get<std::int64_t>();
    rep_.restarted = true;
    rep_.restart_step = sys_->step();
    last_checkpoint_step_ = sys_->step();
  } else {
    sys_.emplace(detail::still_bed(scene_));
  }
  first_step_ = 0;
  if (scene_.settle) {
    if (!detail::settle_phase(scene_, *sys_, rep_, checkpoint_,
                              [this](const RunProgress& p) { emit_progress(p); }))
      return false;
    if (!rep_.settle.settled)
      warn("the bed did not settle within dem.settle_max_time = " +
           number_text(scene_.settle_max_time) + " s: kinetic energy " +
           number_text(rep_.settle.kinetic_energy) + " J > dem.settle_kinetic_energy = " +
           number_text(scene_.settle_kinetic_energy) + " J; the piston starts anyway");
  }
  if (scene_.settle)
    rep_.settled_solid_fraction =
        settled_solid_fraction(sys_->particles(), scene_.parameters.particles.diameter,
                               scene_.parameters.container.width, scene_.slab_depth);
  if (scene_.fluid && scene_.coupling.mapped_voidage)  // in the definition the drag uses
    rep_.settled_solid_fraction = bulk_solid_fraction(
        rep_.settled_solid_fraction, scene_.slab_depth / scene_.parameters.particles.diameter);
  if (scene_.fluid) {
    // Fluidize: the inflow U on the still base for dem.fluidize_time (run and
    // checkpointed below, like the production phase).
    try {
      coupling_.emplace(*sys_, coupling_parameters(scene_.parameters, sys_->constants().time_step,
                                                   scene_.coupling));
    } catch (const InputError& e) {
      throw InputError(coupling_in_scene_terms(e.what()));
    }
    rep_.fluidize_steps = std::llround(scene_.fluidize_time / sys_->constants().time_step);
  }
  start_ = sys_->step() + rep_.fluidize_steps;
  if (scene_.settle) {
    write_file_atomically(
        out_dir_ / "settled.data",
        lammps_data(*sys_, "voidwave dem: bed after the settle phase, step " +
                               std::to_string(sys_->step()) + ", t = " + number_text(sys_->time()) +
                               " s; " + preamble_.substr(0, preamble_.find('\n'))));
  }
  meta_ = {{"format", kMetaFormat},
           {"production_start_step", start_},
           {"fluid", scene_.fluid ? coupling_json(coupling_->parameters()) : nlohmann::json()},
           {"fluidize_steps", rep_.fluidize_steps},
           {"time_step", sys_->constants().time_step},
           {"piston_amplitude", scene_.parameters.piston.amplitude},
           {"piston_frequency", scene_.parameters.piston.frequency},
           {"settle",
            {{"settled", rep_.settle.settled},
             {"steps", rep_.settle.steps},
             {"kinetic_energy", rep_.settle.kinetic_energy},
             {"solid_fraction", std::isfinite(rep_.settled_solid_fraction)
                                    ? nlohmann::json(rep_.settled_solid_fraction)
                                    : nlohmann::json()}}}};
  return true;
}

// A restart from a checkpoint of the fluidize or production phase: its companion file, the
// bed and the fluid, each checked against the scene.
void SceneRun::start_from_checkpoint() {
  const fs::path restart_meta = restart_.string() + ".json";
  std::ifstream in(restart_meta);
  if (!in)
    throw InputError("--restart " + restart_.string() + ": its companion file " +
                     restart_meta.string() + " (piston start, settle report) is missing");
  try {
    meta_ = nlohmann::json::parse(in);
    if (meta_.at("format") != kMetaFormat) throw std::runtime_error("unknown format");
    start_ = meta_.at("production_start_step").get<std::int64_t>();
    rep_.settle.settled = meta_.at("settle").at("settled").get<bool>();
    rep_.settle.steps = meta_.at("settle").at("steps").get<std::int64_t>();
    rep_.settle.kinetic_energy = meta_.at("settle").at("kinetic_energy").get<double>();
    const nlohmann::json& phi = meta_.at("settle").value("solid_fraction", nlohmann::json());
    if (phi.is_number()) rep_.settled_solid_fraction = phi.get<double>();
  } catch (const std::exception& e) {
    throw InputError("--restart " + restart_.string() + ": " + restart_meta.string() +
                     " is not a voidwave dem run file (" + e.what() + ")");
  }
  std::string attachment;
  sys_.emplace(detail::load_same_physics(restart_, scene_, fixed_piston_, &attachment));
  // A checkpoint at the production start of a dem.duration = 0 run: the piston has not
  // started, so the scene's [base] may differ; the production begins here as a fresh one.
  const bool at_start = meta_.value("phase", "") == "production_start" && sys_->step() == start_;
  check_restart_meta(attachment, at_start);
  if (at_start) {
    meta_.erase("phase");
    meta_["piston_amplitude"] = scene_.parameters.piston.amplitude;
    meta_["piston_frequency"] = scene_.parameters.piston.frequency;
  }
  if (scene_.fluid) {
    const CouplingParameters cp =
        coupling_parameters(scene_.parameters, sys_->constants().time_step, scene_.coupling);
    if (meta_.value("fluid", nlohmann::json()) != coupling_json(cp))
      throw InputError("--restart " + restart_.string() + ": the checkpoint's fluid (" +
                       meta_.value("fluid", nlohmann::json()).dump() +
                       ") differs from the scene's (" + coupling_json(cp).dump() +
                       "); a restart continues the same physics");
    try {
      coupling_.emplace(*sys_, cp, attachment);
    } catch (const InputError& e) {
      throw InputError("--restart " + restart_.string() + ": " + coupling_in_scene_terms(e.what()));
    }
    rep_.fluidize_steps = meta_.value("fluidize_steps", std::int64_t{0});
  }
  if (sys_->step() < start_ - rep_.fluidize_steps)
    throw InputError("--restart " + restart_.string() + ": checkpoint step " +
                     std::to_string(sys_->step()) + " precedes the fluidize phase (steps " +
                     std::to_string(start_ - rep_.fluidize_steps) + " to " +
                     std::to_string(start_) + ")");
  first_step_ = sys_->step();
  last_checkpoint_step_ = first_step_;
  rep_.restarted = true;
  rep_.restart_step = first_step_;
  restarted_past_settle_ = !at_start;
}

// The checkpoint's piston and kind (dry DEM or CFD-DEM) against the scene's.
void SceneRun::check_restart_meta(const std::string& attachment, bool piston_may_differ) {
  if (!piston_may_differ &&
      (meta_.at("piston_amplitude").get<double>() != scene_.parameters.piston.amplitude ||
       meta_.at("piston_frequency").get<double>() != scene_.parameters.piston.frequency))
    throw InputError(
        "--restart " + restart_.string() + ": the checkpoint's piston (base.amplitude = " +
        number_text(meta_.at("piston_amplitude").get<double>()) + " m, base.frequency = " +
        number_text(meta_.at("piston_frequency").get<double>()) + " Hz) differs from the scene's");
  if (scene_.fluid != !attachment.empty())
    throw InputError("--restart " + restart_.string() + ": the checkpoint is of a " +
                     (attachment.empty() ? "dry DEM" : "CFD-DEM") + " run, the scene " +
                     (scene_.fluid ? "has" : "has no") + " [fluid] section");
}

// The fluidize phase (CFD-DEM), steps start − fluidize_steps to start: checkpointed every
// dem.checkpoint_interval (counted from its first step) and on SIGINT/SIGTERM, as the
// production phase is, so a kill during it loses at most one interval and a restart
// continues it bitwise (the fluid steps fall at fixed DEM step numbers). False when a
// signal stopped it (the report is then complete).
bool SceneRun::fluidize() {
  DemSystem& s = *sys_;
  const std::int64_t begin = start_ - rep_.fluidize_steps;
  const Schedule fckpt(scene_.checkpoint_interval, dt_);
  const std::int64_t chunk = std::max<std::int64_t>(1, rep_.fluidize_steps / 50);
  const std::string phase = " (during the fluidize phase";
  try {
    for (std::int64_t k = s.step() - begin; k < rep_.fluidize_steps;) {
      const std::int64_t next = std::min({(k / chunk + 1) * chunk, fckpt.next_after(k),
                                          k + stop_check_steps(s.size()), rep_.fluidize_steps});
      coupling_->advance(s, next - k);
      k = next;
      const bool stop = interrupted() && k < rep_.fluidize_steps;
      if ((fckpt.index_at(k) >= 0 && k < rep_.fluidize_steps) || stop) {
        s.save_checkpoint(checkpoint_, coupling_->serialize());
        last_checkpoint_step_ = s.step();
        ++rep_.checkpoints;
      }
      if (stop) {
        rep_.interrupted = true;
        break;
      }
      RunProgress p;
      p.fluidizing = true;
      p.fraction = static_cast<double>(k) / static_cast<double>(rep_.fluidize_steps);
      p.time = s.time();
      p.end_time = static_cast<double>(start_) * dt_;
      emit_progress(p);
    }
  } catch (const NumericalError& e) {
    throw NumericalError(std::string(e.what()) + phase +
                         kept_checkpoint(checkpoint_, last_checkpoint_step_, dt_) + ")");
  } catch (const SimulationError& e) {
    throw SimulationError(std::string(e.what()) + phase +
                              kept_checkpoint(checkpoint_, last_checkpoint_step_, dt_) + ")",
                          e.step(), e.particle_id());
  }
  if (rep_.interrupted) report_end();
  return !rep_.interrupted;
}

// dem.duration = 0: the run ends at the production start S with a checkpoint there, the
// piston not started (the run file's "phase": "production_start", written first, so that a
// kill between the two leaves an older checkpoint, which the phase does not apply to). A
// --restart from it begins the production with the scene's [base], which may differ: the
// pipeline's members at several frequencies share their settle and fluidize phases so.
void SceneRun::end_at_production_start() {
  DemSystem& s = *sys_;
  meta_["phase"] = "production_start";
  write_file_atomically(meta_file_, meta_.dump(2) + "\n");
  s.save_checkpoint(checkpoint_, coupling_ ? coupling_->serialize() : std::string());
  ++rep_.checkpoints;
  report_end();
}

// The report's wall time and the bed, the fluid and the checkpoint where the run ends.
void SceneRun::report_end() {
  const DemSystem& s = *sys_;
  rep_.wall_seconds = wall_seconds();
  rep_.production_start_step = start_;
  rep_.end_step = s.step();
  rep_.checkpoint = checkpoint_;
  rep_.energies = s.energies();
  rep_.contacts = s.contact_statistics();
  rep_.particles = static_cast<std::int64_t>(s.size());
  if (coupling_) fill_fluid_report(rep_, *coupling_);
}

// The production phase's schedules and outputs; on a restart, the rows and snapshots the
// output directory holds up to the checkpoint.
SceneRun::Outputs SceneRun::open_outputs() {
  const DemSystem& s = *sys_;
  Outputs o(scene_, dt_, n_total_);
  rep_.gnuplot_found = o.png.on() && on_path("gnuplot");
  if (o.png.on() && !rep_.gnuplot_found)
    warn("gnuplot is not on PATH: no PNG snapshots (the run is not affected)");

  // Outputs of the run so far (a restart keeps those up to its checkpoint).
  const std::int64_t done = s.step() - start_;  // production steps already run
  o.e_header = csv_header(preamble_, detail::kEnergiesHeader);
  o.c_header = csv_header(preamble_, detail::kContactsHeader);
  o.fl_header = csv_header(preamble_, detail::kFluidHeader);
  o.f_header = fields_csv_header(preamble_);
  o.p_header = probes_csv_header(preamble_);
  if (!production_here_) {
    o.e_rows = existing_rows(out_dir_ / "energies.csv", start_, o.stat, s.step(), end_);
    o.c_rows = existing_rows(out_dir_ / "contacts.csv", start_, o.stat, s.step(), end_);
    o.f_rows = existing_rows(out_dir_ / "fields.csv", start_, o.fld, s.step(), end_);
    o.p_rows = existing_rows(out_dir_ / "probes.csv", start_, o.fld, s.step(), end_);
    if (coupling_) o.fl_rows = existing_rows(out_dir_ / "fluid.csv", start_, o.fld, s.step(), end_);
    for (std::int64_t k = 0; k < o.snap.count_upto(done); ++k) {
      const std::string name = "snapshots/" + snapshot_name(k, "vtp");
      if (fs::exists(out_dir_ / name))
        o.pvd.emplace_back(static_cast<double>(start_ + o.snap.at(k)) * dt_, name);
      const std::string fname = "fluid/" + snapshot_name(k, "vti");
      if (coupling_ && fs::exists(out_dir_ / fname))
        o.fluid_pvd.emplace_back(static_cast<double>(start_ + o.snap.at(k)) * dt_, fname);
    }
    rep_.pngs = o.png.count_upto(done);
    const auto expected_rows = static_cast<std::size_t>(o.stat.count_upto(done));
    if (o.e_rows.size() < expected_rows || o.c_rows.size() < expected_rows)
      warn(out_dir_.string() + " holds " + std::to_string(o.e_rows.size()) + " of the " +
           std::to_string(expected_rows) +
           " energies/contacts rows before the checkpoint (a restart into another directory?): "
           "the CSV files start with what it has");
    if (static_cast<std::int64_t>(o.pvd.size()) < o.snap.count_upto(done))
      warn(out_dir_.string() + " holds " + std::to_string(o.pvd.size()) + " of the " +
           std::to_string(o.snap.count_upto(done)) +
           " snapshots before the checkpoint: particles.pvd lists those present");
  }
  return o;
}

void SceneRun::flush(const Outputs& o) {
  if (o.stat.on()) {
    write_csv(out_dir_ / "energies.csv", o.e_header, o.e_rows);
    write_csv(out_dir_ / "contacts.csv", o.c_header, o.c_rows);
  }
  if (o.snap.on()) write_file_atomically(out_dir_ / "particles.pvd", pvd_collection(o.pvd));
  if (o.fld.on()) {
    write_csv(out_dir_ / "fields.csv", o.f_header, o.f_rows);
    write_csv(out_dir_ / "probes.csv", o.p_header, o.p_rows);
    if (coupling_) write_csv(out_dir_ / "fluid.csv", o.fl_header, o.fl_rows);
  }
  if (o.snap.on() && coupling_)
    write_file_atomically(out_dir_ / "fluid.pvd", pvd_collection(o.fluid_pvd));
}

void SceneRun::save(const Outputs& o) {
  flush(o);
  sys_->save_checkpoint(checkpoint_, coupling_ ? coupling_->serialize() : std::string());
  last_checkpoint_step_ = sys_->step();
  ++rep_.checkpoints;
}

// Events at production offset `k` (steps since S).
void SceneRun::events_at(Outputs& o, std::int64_t k) {
  const DemSystem& s = *sys_;
  if (o.stat.on() && (o.stat.index_at(k) >= 0 || k == n_total_)) {  // and the final state
    o.e_rows.push_back(energies_row(s, start_));
    o.c_rows.push_back(contacts_row(s, start_));
  }
  if (o.fld.on() && (o.fld.index_at(k) >= 0 || k == n_total_)) {
    field_rows(s, scene_, start_, o.f_rows, o.p_rows);
    if (coupling_) fluid_rows(s, *coupling_, start_, o.fl_rows);
  }
  if (const std::int64_t i = o.snap.index_at(k); i >= 0) {
    const std::string name = "snapshots/" + snapshot_name(i, "vtp");
    write_file_atomically(out_dir_ / name, particles_vtp(s));
    o.pvd.emplace_back(s.time(), name);
    if (coupling_) {
      const std::string fname = "fluid/" + snapshot_name(i, "vti");
      write_file_atomically(out_dir_ / fname, fluid_vti(s, *coupling_));
      o.fluid_pvd.emplace_back(s.time(), fname);
    }
    ++rep_.snapshots;
  }
  if (const std::int64_t i = o.png.index_at(k); i >= 0) {
    if (rep_.gnuplot_found && !o.png_failed) {
      if (write_png(s, out_dir_ / "png" / snapshot_name(i, "png")))
        ++rep_.pngs;
      else {
        o.png_failed = true;
        warn("gnuplot failed to draw " + (out_dir_ / "png" / snapshot_name(i, "png")).string() +
             " (no pngcairo terminal?): no further PNG snapshots");
      }
    }
  }
  if (o.ckpt.index_at(k) >= 0 || k == n_total_) save(o);
}

// The piston on (phase 0 at S) for dem.duration, the outputs on their schedules, a
// checkpoint at the end and on SIGINT/SIGTERM.
void SceneRun::production() {
  DemSystem& s = *sys_;
  if (piston_on_ && production_here_) s.start_piston(scene_.parameters.piston);
  std::optional<EnergyGuard> guard;  // dry runs: from here (or the restart)
  if (!coupling_) {
    guard.emplace(scene_.parameters, s.size(), s.constants().steps_per_collision);
    guard->reset(s.energies(), piston_on_, s.time());
  }
  Outputs o = open_outputs();
  const std::int64_t done = s.step() - start_;  // production steps already run

  const auto run_start = std::chrono::steady_clock::now();
  try {
    if (production_here_) events_at(o, 0);
    for (std::int64_t k = done; k < n_total_;) {
      const std::int64_t next = std::min(
          {o.stat.next_after(k), o.snap.next_after(k), o.png.next_after(k), o.ckpt.next_after(k),
           o.fld.next_after(k), o.ticks.next_after(k), k + stop_check_steps(s.size()), n_total_});
      if (coupling_)
        coupling_->advance(s, next - k);
      else
        s.run(next - k);
      k = next;
      if (guard) guard->check(s.energies(), s.time());
      events_at(o, k);
      if (interrupted() && k < n_total_) {  // SIGINT/SIGTERM: checkpoint here and stop
        if (last_checkpoint_step_ != s.step()) save(o);
        rep_.interrupted = true;
        break;
      }
      emit_progress(
          {false, static_cast<double>(k) / static_cast<double>(std::max<std::int64_t>(n_total_, 1)),
           s.time(), 0.0, static_cast<double>(end_) * dt_});
    }
    if (last_checkpoint_step_ != s.step()) save(o);  // e.g. a restart at the very end
  } catch (const NumericalError& e) {
    flush(o);
    throw NumericalError(std::string(e.what()) +
                         kept_checkpoint(checkpoint_, last_checkpoint_step_, dt_) +
                         "; outputs so far are in " + out_dir_.string());
  } catch (const SimulationError& e) {
    flush(o);
    throw SimulationError(std::string(e.what()) +
                              kept_checkpoint(checkpoint_, last_checkpoint_step_, dt_) +
                              "; outputs up to the blow-up are in " + out_dir_.string(),
                          e.step(), e.particle_id());
  }
  flush(o);
  report_production(o, run_start);
}

void SceneRun::report_production(const Outputs& o,
                                 std::chrono::steady_clock::time_point run_start) {
  const DemSystem& s = *sys_;
  report_end();
  const double run_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
  const std::int64_t run_steps = s.step() - (production_here_ ? start_ : first_step_);
  rep_.particle_steps_per_second =
      run_seconds > 0 ? static_cast<double>(s.size()) * static_cast<double>(run_steps) / run_seconds
                      : 0.0;
  rep_.statistics_rows = static_cast<std::int64_t>(o.e_rows.size());
  rep_.snapshots = static_cast<std::int64_t>(o.pvd.size());
  rep_.simulated_seconds_per_wall_second =
      run_seconds > 0 ? static_cast<double>(run_steps) * dt_ / run_seconds : 0.0;
}

}  // namespace

RunReport run_scene(const DemScene& scene, const fs::path& out_dir, const std::string& preamble,
                    const fs::path& restart, const ProgressCallback& progress, std::ostream& log) {
  return SceneRun(scene, out_dir, preamble, restart, progress, log).run();
}

}  // namespace voidwave::dem
