#include "voidwave/dem/lammps_import.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <ostream>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/scene.hpp"
#include "voidwave/common/voidage_map.hpp"
#include "voidwave/dem/coarse_grain.hpp"
#include "voidwave/dem/output.hpp"

namespace voidwave::dem {
namespace fs = std::filesystem;
namespace {

constexpr const char* kAxes[3] = {"x", "y", "z"};
constexpr const char* kFormat = "import lammps";
// Radius and mass against the scene: LAMMPS' default dump format %g keeps 6 significant
// digits, a relative rounding of at most 5e-6.
constexpr double kPropertyTolerance = 1e-5;

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

// The run directory written into a temporary directory beside it, renamed into place.
class StagedDirectory {
 public:
  explicit StagedDirectory(const fs::path& out) : out_(out) {
    fs::path parent = out_.parent_path();
    if (parent.empty()) parent = ".";
    tmp_ = parent / ("." + out_.filename().string() + ".import-tmp." + std::to_string(::getpid()));
    fs::remove_all(tmp_);
    fs::create_directories(tmp_);
  }
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;
  ~StagedDirectory() {
    std::error_code ec;
    if (!committed_) fs::remove_all(tmp_, ec);
  }
  const fs::path& path() const { return tmp_; }
  void commit() {
    if (fs::exists(out_)) fs::remove_all(out_);  // checked beforehand: an earlier import or empty
    fs::rename(tmp_, out_);
    committed_ = true;
  }

 private:
  fs::path out_, tmp_;
  bool committed_ = false;
};

// `out` may be replaced only if it is absent, empty, or an earlier import's run directory.
void check_output_directory(const fs::path& out) {
  if (!fs::exists(out)) return;
  if (!fs::is_directory(out))
    throw InputError("--out " + out.string() + ": exists and is not a directory");
  if (fs::is_empty(out)) return;
  std::ifstream in(out / "summary.json");
  bool ours = false;
  if (in) try {
      ours = nlohmann::json::parse(in).value("command", "") == kFormat;
    } catch (const std::exception&) {
    }
  if (!ours)
    throw InputError(
        "--out " + out.string() +
        ": exists and is not the run directory of an earlier voidwave import (no summary.json with "
        "command \"import lammps\"); choose another directory or remove it");
}

struct Units {
  std::string value, source;
};

Units resolve_units(const LammpsImportRequest& r, const std::optional<LammpsRunFacts>& facts) {
  std::optional<Units> flag, file;
  if (!r.units.empty()) flag = Units{r.units, "--units"};
  if (facts && !facts->units.empty())
    file = Units{facts->units, facts->file.string() + ":" + std::to_string(facts->units_line)};
  if (flag && file && flag->value != file->value)
    throw InputError("--units " + flag->value + " contradicts " + file->source + ": units " +
                     file->value);
  if (!flag && !file)
    throw InputError(
        "the units of the dump are not stated (a dump does not hold them): give --units si, or "
        "--lammps-input "
        "with the LAMMPS input script or log.lammps holding the run's units command" +
        (facts ? " (" + facts->file.string() + " has no units command: LAMMPS' default is lj)"
               : std::string()));
  const Units u = flag ? *flag : *file;
  if (u.value != "si")
    throw InputError(
        u.source + ": units " + u.value +
        ": voidwave import lammps reads units si only (allowed: si; voidwave works in SI "
        "throughout); rerun LAMMPS with units si or convert the dump");
  return u;
}

void warn_in(LammpsImportReport& rep, std::ostream& log, const std::string& w) {
  log << "warning: " << w << "\n";
  rep.warnings.push_back(w);
}

// The request's flags, and the run directory it names (checked: absent, empty or an
// earlier import's).
fs::path checked_output(const LammpsImportRequest& r) {
  if (r.vertical != 'y' && r.vertical != 'z')
    throw InputError(std::string("--vertical ") + r.vertical + ": allowed y (2D LAMMPS runs) or z");
  if (!(r.discard >= 0.0) || !std::isfinite(r.discard))
    throw InputError("--discard " + number_text(r.discard) + ": allowed [0, inf) s");
  if (!std::isfinite(r.origin))
    throw InputError("--origin " + number_text(r.origin) + ": must be finite (m)");
  if (!std::isnan(r.time_step) && !(r.time_step > 0.0 && std::isfinite(r.time_step)))
    throw InputError("--time-step " + number_text(r.time_step) + ": allowed (0, inf) s");
  if (r.dumps.empty()) throw InputError("import lammps: no dump files given");
  if (r.out.empty()) throw InputError("import lammps: --out RUN_DIR is required");
  const fs::path out = [&] {
    fs::path p = r.out.lexically_normal();
    return p.has_filename() ? p : p.parent_path();
  }();
  check_output_directory(out);
  return out;
}

struct Settled {
  std::int64_t timestep;
  double time, kinetic_energy, solid_fraction;
};

// One import: what it reads from the scene and the LAMMPS input, then the frames of the
// dumps in order, each checked (one set of beads, inside the box, of one size) and turned
// into the rows of fields.csv and probes.csv (the last frame before --discard is the
// settled bed).
struct DumpImport {
  DumpImport(const LammpsImportRequest& request, LammpsImportReport& report, std::ostream& out_log)
      : r(request),
        rep(report),
        log(out_log),
        v(request.vertical == 'y' ? 1 : 2),
        user_scene(Scene::from_file(request.scene, request.overrides)),
        time_tolerance(1e-9 * std::max(1.0, request.discard)) {}
  void warn(const std::string& w) { warn_in(rep, log, w); }
  void read_scene();
  void read_run_facts();
  void read_frames();
  void frame(const std::string& file, const DumpFrame& f);
  double frame_time(const std::string& at, const DumpFrame& f);
  void first_frame(const std::string& at, const DumpFrame& f);
  void check_atoms(const std::string& at, const DumpFrame& f) const;
  void add_rows(const DumpFrame& f, const ParticleSet& p, double time);

  const LammpsImportRequest& r;
  LammpsImportReport& rep;
  std::ostream& log;
  const int v;  // the vertical axis; x is the horizontal (width) one
  // The scene.
  const Scene user_scene;
  double scene_diameter = 0.0, scene_density = 0.0, width = 0.0, depth = 0.0, dz = 0.0;
  std::vector<double> probe_heights;
  double probe_thickness = 0.0;
  bool mapped = false;
  // Units, time step, stress compute.
  std::optional<LammpsRunFacts> facts;
  Units units;
  std::optional<double> dt;
  std::string dt_source;
  // The frames so far.
  std::vector<std::string> field_rows, probe_rows;
  std::optional<std::int64_t> previous_step;
  std::string previous_file;
  std::size_t count = 0;
  double top = 0.0, diameter = 0.0, density = 0.0, mass = 0.0, last_time = 0.0, last_seen = 0.0;
  std::optional<bool> with_stress;
  bool kinetic_in_stress = false;
  std::string time_source;
  std::optional<Settled> settled;
  const double time_tolerance;
};

void DumpImport::read_scene() {
  if (!user_scene.has_section("dem"))
    throw InputError(
        user_scene.source() +
        ": no [dem] section: voidwave import lammps reads dem.field_slab, dem.probe_heights and "
        "dem.probe_thickness from it (an empty [dem] takes their defaults)");
  scene_diameter = user_scene.number("particles.diameter");
  scene_density = user_scene.number("particles.density");
  width = user_scene.number("channel.width");
  depth = user_scene.has("channel.depth") ? user_scene.number("channel.depth") : scene_diameter;
  dz = user_scene.number("dem.field_slab");
  probe_heights = user_scene.numbers("dem.probe_heights");
  probe_thickness = user_scene.number("dem.probe_thickness");
  mapped = user_scene.has_section("fluid") && user_scene.string("fluid.voidage") == "mapped";
}

void DumpImport::read_run_facts() {
  if (!r.lammps_input.empty()) facts = read_lammps_run_facts(r.lammps_input);
  units = resolve_units(r, facts);
  if (!std::isnan(r.time_step)) {
    dt = r.time_step, dt_source = "--time-step";
  } else if (facts && !facts->time_steps.empty()) {
    for (const auto& t : facts->time_steps)
      if (t.value != facts->time_steps.front().value)
        throw InputError(facts->file.string() + ":" + std::to_string(t.line) + ": timestep " +
                         number_text(t.value) + " differs from timestep " +
                         number_text(facts->time_steps.front().value) + " at line " +
                         std::to_string(facts->time_steps.front().line) +
                         ": times from timestep numbers would be wrong; write them into the dump "
                         "(dump_modify ID time yes) or give --time-step");
    dt = facts->time_steps.front().value;
    dt_source = facts->file.string() + ":" + std::to_string(facts->time_steps.front().line);
  }
}

void DumpImport::read_frames() {
  const std::vector<fs::path> files = expand_dump_arguments(r.dumps);
  DumpReadOptions options;
  options.vertical_axis = v;
  options.stress_compute = r.stress_compute;
  for (std::size_t fi = 0; fi < files.size(); ++fi) {
    const std::string file = files[fi].string();
    options.last_file = fi + 1 == files.size();
    auto on_frame = [&](const DumpFrame& f) { frame(file, f); };
    std::vector<std::string> reader_warnings;
    DumpFileInfo info = read_dump_file(files[fi], options, on_frame, reader_warnings);
    for (const std::string& w : reader_warnings) warn(w);
    if (fi == 0) options.stress_compute = info.stress_compute;  // later files: the same compute
    rep.files.push_back(std::move(info));
  }
  if (rep.frames == 0)
    throw InputError("no frame at or after --discard " + number_text(r.discard) +
                     " s: the dumps' " + std::to_string(rep.frames_discarded) +
                     " frames end at t = " + number_text(last_seen) + " s");
  rep.particles = static_cast<std::int64_t>(count);
  rep.diameter = diameter;
  rep.density = density;
  rep.end_time = last_time;
  rep.contact_stress = with_stress.value_or(false);
  if (settled) rep.settled_solid_fraction = settled->solid_fraction;
}

void DumpImport::frame(const std::string& file, const DumpFrame& f) {
  const std::string at = file + ": timestep " + std::to_string(f.timestep);
  if (previous_step && f.timestep <= *previous_step)
    throw InputError(
        at + " follows timestep " + std::to_string(*previous_step) + " of " + previous_file +
        ": timesteps out of order across the files (allowed: increasing; the same frames in "
        "two files?)");
  previous_step = f.timestep, previous_file = file;
  const double t = frame_time(at, f);
  last_seen = t;
  // One set of beads, inside the box, of one size.
  if (rep.frames + rep.frames_discarded == 0) {
    first_frame(at, f);
  } else if (f.size() != count) {
    throw InputError(
        at + ": " + std::to_string(f.size()) + " atoms, the first frame had " +
        std::to_string(count) +
        ": atoms lost or inserted (allowed: the same beads in every frame; LAMMPS loses atoms "
        "that leave a box with boundary f)");
  } else if (!f.stress.empty() != *with_stress) {
    throw InputError(at + ": the stress/atom columns " + (*with_stress ? "are missing" : "appear") +
                     " (allowed: the same columns in every frame)");
  }
  check_atoms(at, f);
  // The settled frame: the last one at or before the base starts.
  ParticleSet p;
  p.x = f.position[0];
  p.z = f.position[v];
  for (double& z : p.z) z -= r.origin;
  p.velocity_x = f.velocity[0];
  p.velocity_z = f.velocity[v];
  p.spin.assign(f.size(), 0.0);
  if (r.discard > 0.0 && t <= r.discard + time_tolerance) {
    double ke = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i)
      for (int a = 0; a < 3; ++a) ke += 0.5 * mass * f.velocity[a][i] * f.velocity[a][i];
    double phi = settled_solid_fraction(p, diameter, width, depth);
    if (mapped) phi = bulk_solid_fraction(phi, depth / diameter);
    settled = Settled{f.timestep, t, ke, phi};
  }
  if (t < r.discard - time_tolerance) {
    ++rep.frames_discarded;
    return;
  }
  const double time = t - r.discard;
  add_rows(f, p, time);
  ++rep.frames;
  last_time = time;
}

// The frame's time: ITEM: TIME, or the timestep times the time step.
double DumpImport::frame_time(const std::string& at, const DumpFrame& f) {
  double t = f.time;
  if (std::isnan(t)) {
    if (!dt)
      throw InputError(
          at +
          ": the dump has no ITEM: TIME and the time step is unknown: give --time-step DT, "
          "--lammps-input with the run's timestep command, or write times into the dump "
          "(dump_modify ID time yes)");
    t = static_cast<double>(f.timestep) * *dt;
    if (time_source.empty())
      time_source = "timestep x " + number_text(*dt) + " s (" + dt_source + ")";
  } else if (time_source.empty()) {
    time_source = "ITEM: TIME of the dump";
  }
  return t;
}

// The first frame fixes the beads (their count, diameter, density, the stress columns)
// against the scene.
void DumpImport::first_frame(const std::string& at, const DumpFrame& f) {
  count = f.size();
  if (count == 0) throw InputError(at + ": no atoms");
  diameter = f.diameter.front();
  if (std::abs(diameter - scene_diameter) > kPropertyTolerance * scene_diameter)
    throw InputError(at + ": the beads' diameter " + number_text(diameter) +
                     " m (radius or diameter column) differs from the scene's " +
                     user_scene.source() + " particles.diameter = " + number_text(scene_diameter) +
                     " m (allowed: within a relative " + number_text(kPropertyTolerance) +
                     "); set particles.diameter to the dump's value");
  const double volume_p = std::numbers::pi * diameter * diameter * diameter / 6.0;
  density = f.mass.empty() ? scene_density : f.mass.front() / volume_p;
  if (std::abs(density - scene_density) > kPropertyTolerance * scene_density)
    throw InputError(at + ": the beads' density mass/(pi d^3/6) = " + number_text(density) +
                     " kg/m^3 (column mass) differs from the scene's " + user_scene.source() +
                     " particles.density = " + number_text(scene_density) +
                     " kg/m^3 (allowed: within a relative " + number_text(kPropertyTolerance) +
                     "); set particles.density to the dump's value");
  mass = density * volume_p;
  with_stress = !f.stress.empty();
  if (!*with_stress) {
    warn(
        at +
        ": no per-atom stress columns (c_ID[1]..c_ID[6] of compute stress/atom): stress_zz_contact "
        "is NaN, and `voidwave fit --method stress` cannot use this run");
  } else if (const auto* c = facts ? facts->stress_compute(f.stress_compute) : nullptr) {
    // LAMMPS: S = −(m v v + W) with the ke term (no keywords, or ke), −W with virial only.
    kinetic_in_stress = c->includes_kinetic();
    if (kinetic_in_stress && c->temperature != "NULL")
      throw InputError(
          facts->file.string() + ":" + std::to_string(c->line) + ": compute " + c->id +
          " stress/atom " + c->temperature +
          ": its kinetic term is taken relative to a temperature compute's bias, which the "
          "dump does not hold (allowed: compute " +
          c->id +
          " all stress/atom NULL virial, "
          "or NULL with the kinetic term)");
  } else {
    warn(at + ": the terms of compute " + f.stress_compute + " are unknown (" +
         (facts ? facts->file.string() + " does not define it" : std::string("no --lammps-input")) +
         "): c_" + f.stress_compute + " is taken as the virial alone, as `compute " +
         f.stress_compute + " all stress/atom NULL virial` writes it");
  }
  top = f.box[v][1] - r.origin;
  if (std::abs(f.box[0][1] - f.box[0][0] - width) > 1e-6 * width)
    warn(at + ": the box spans " + number_text(f.box[0][1] - f.box[0][0]) +
         " m along x, the scene's " + "channel.width = " + number_text(width) +
         " m (the slab volumes use channel.width; right if "
         "walls stand inside the box)");
  if (v == 2 && std::abs(f.box[1][1] - f.box[1][0] - depth) > 1e-6 * depth)
    warn(at + ": the box spans " + number_text(f.box[1][1] - f.box[1][0]) +
         " m along y, the scene's " +
         "slab depth (channel.depth, default particles.diameter) = " + number_text(depth) +
         " m (the slab volumes use the depth; set channel.depth to the bed's depth)");
}

// Every atom of the frame: of the first frame's diameter and mass, inside the box.
void DumpImport::check_atoms(const std::string& at, const DumpFrame& f) const {
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (std::abs(f.diameter[i] - diameter) > kPropertyTolerance * diameter)
      throw InputError(at + ": atom " + std::to_string(f.id[i]) + " has diameter " +
                       number_text(f.diameter[i]) + " m, atom " + std::to_string(f.id.front()) +
                       " of the first frame " + number_text(diameter) +
                       " m: polydisperse beds are not supported (voidwave's coarse-graining, "
                       "dem/coarse_grain.hpp, takes one diameter; allowed: within a relative " +
                       number_text(kPropertyTolerance) + ")");
    if (!f.mass.empty() && std::abs(f.mass[i] - mass) > kPropertyTolerance * mass)
      throw InputError(at + ": atom " + std::to_string(f.id[i]) + " has mass " +
                       number_text(f.mass[i]) + " kg, the beads " + number_text(mass) +
                       " kg (allowed: one bead mass, within a relative " +
                       number_text(kPropertyTolerance) + ")");
    for (int a = 0; a < 3; ++a) {
      if (f.boundary[a].find('p') != std::string::npos) continue;  // periodic: wrapped by LAMMPS
      const double lo = f.box[a][0], hi = f.box[a][1], x = f.position[a][i];
      if (x < lo || x > hi)
        throw InputError(at + ": atom " + std::to_string(f.id[i]) + " has " + kAxes[a] + " = " +
                         number_text(x) + " m outside the box [" + number_text(lo) + ", " +
                         number_text(hi) + "] m (boundary " + f.boundary[a] +
                         "): an atom left the box");
    }
  }
}

// The fields of this frame (as dem/src/run_outputs.cpp field_rows: the same kernels and
// format).
void DumpImport::add_rows(const DumpFrame& f, const ParticleSet& p, double time) {
  const std::vector<BandAverage> slabs = slab_profile(p, diameter, width, depth, dz, top);
  const std::vector<double> kinetic =
      slab_kinetic_stress_zz(p, diameter, density, width, depth, dz, slabs);
  std::vector<double> contact(slabs.size(), std::numeric_limits<double>::quiet_NaN());
  if (!f.stress.empty()) {
    std::vector<double> virial = f.stress;  // S_vv = −(m v_v² + W_vv) [Pa m^3]
    if (kinetic_in_stress)
      for (std::size_t i = 0; i < f.size(); ++i)
        virial[i] += mass * p.velocity_z[i] * p.velocity_z[i];
    contact = slab_atom_stress_zz(p, diameter, width, depth, dz, slabs.size(), virial);
  }
  const double w_over_d = depth / diameter;
  for (std::size_t j = 0; j < slabs.size(); ++j) {
    const double phi = slabs[j].solid_fraction;
    const double wj = mapped ? bulk_number_weight(phi, w_over_d) : 1.0;
    field_rows.push_back(fields_csv_row(f.timestep, time, (static_cast<double>(j) + 0.5) * dz,
                                        mapped ? bulk_solid_fraction(phi, w_over_d) : phi,
                                        slabs[j].particle_velocity, wj * kinetic[j],
                                        wj * contact[j]));
  }
  for (double h : probe_heights) {
    const BandAverage b = band_average(p, diameter, width, depth, h - 0.5 * probe_thickness,
                                       h + 0.5 * probe_thickness);
    probe_rows.push_back(
        probes_csv_row(f.timestep, time, h,
                       mapped ? bulk_solid_fraction(b.solid_fraction, w_over_d) : b.solid_fraction,
                       b.particle_velocity));
  }
}

// summary.json of the import.
std::string summary_json(const DumpImport& im, const Scene& scene, const fs::path& out) {
  const LammpsImportRequest& r = im.r;
  const LammpsImportReport& rep = im.rep;
  const double diameter = im.diameter, density = im.density;
  const std::optional<Settled>& settled = im.settled;
  const Units& units = im.units;
  const int v = im.v;
  nlohmann::json dumps = nlohmann::json::array();
  for (const DumpFileInfo& f : rep.files)
    dumps.push_back({{"file", fs::absolute(f.path).lexically_normal().string()},
                     {"hash", f.hash},
                     {"first_timestep", f.first_timestep},
                     {"last_timestep", f.last_timestep},
                     {"frames", f.frames},
                     {"columns", f.columns},
                     {"stress_compute", f.stress_compute}});
  nlohmann::json j{
      {"command", kFormat},
      {"status", "done"},
      {"scene_source", scene.source()},
      {"scene_hash", scene.hash()},
      {"scene", scene.to_json()},
      {"particles", rep.particles},
      {"diameter", diameter},
      {"density", density},
      {"settle",
       {{"enabled", settled.has_value()},
        {"settled", settled.has_value()},
        {"timestep", settled ? nlohmann::json(settled->timestep) : nlohmann::json()},
        {"time", settled ? nlohmann::json(settled->time) : nlohmann::json()},
        {"kinetic_energy", settled ? nlohmann::json(settled->kinetic_energy) : nlohmann::json()},
        {"solid_fraction", number_or_null(rep.settled_solid_fraction)}}},
      {"frames", rep.frames},
      {"frames_discarded", rep.frames_discarded},
      {"end_time", rep.end_time},
      {"import",
       {{"format", "LAMMPS dump custom"},
        {"dumps", dumps},
        {"units", units.value},
        {"units_source", units.source},
        {"time", im.time_source},
        {"vertical", kAxes[v]},
        {"origin", r.origin},
        {"discard", r.discard},
        {"contact_stress", rep.contact_stress
                               ? "compute stress/atom " + rep.files.front().stress_compute +
                                     (im.kinetic_in_stress ? " (kinetic term m v v removed)" : "")
                               : std::string("none (stress_zz_contact is NaN)")},
        {"lammps_input",
         r.lammps_input.empty() ? nlohmann::json() : nlohmann::json(r.lammps_input.string())}}},
      {"outputs",
       {{"directory", out.string()},
        {"fields", (out / "fields.csv").string()},
        {"probes", (out / "probes.csv").string()}}},
      {"warnings", rep.warnings}};
  return j.dump(2) + "\n";
}

// The run directory: fields.csv, probes.csv (headers with the provenance), scene.toml (the
// scene with particles.count), summary.json, staged and renamed into place.
void write_run_directory(DumpImport& im, const fs::path& out) {
  const LammpsImportRequest& r = im.r;
  LammpsImportReport& rep = im.rep;
  const Units& units = im.units;
  const int v = im.v;
  const std::size_t count = im.count;
  const Scene scene = [&] {
    std::vector<std::string> o = r.overrides;
    o.push_back("particles.count=" + std::to_string(count));
    return Scene::from_file(r.scene, o);
  }();
  std::ostringstream provenance;
  provenance << "voidwave import lammps, scene " << scene.source() << " (hash " << scene.hash()
             << ")\n"
             << "from " << rep.files.size() << " LAMMPS dump file(s), units " << units.value << " ("
             << units.source << "), time " << im.time_source << ", vertical " << kAxes[v]
             << ", base at " << kAxes[v] << " = " << number_text(r.origin)
             << " m, frames from t = " << number_text(r.discard) << " s (--discard)\n";
  for (const DumpFileInfo& f : rep.files)
    provenance << "dump " << f.path.string() << " (FNV-1a " << f.hash << ", timesteps "
               << f.first_timestep << ".." << f.last_timestep << ", " << f.frames << " frames)\n";
  const std::string preamble = provenance.str();
  rep.summary_json = summary_json(im, scene, out);

  StagedDirectory stage(out);
  std::string fields =
      fields_csv_header(preamble, "one row block per LAMMPS dump frame from --discard on");
  for (const std::string& row : im.field_rows) fields += row;
  std::string probes =
      probes_csv_header(preamble, "one row per LAMMPS dump frame from --discard on");
  for (const std::string& row : im.probe_rows) probes += row;
  std::string commented;
  std::istringstream lines(preamble);
  for (std::string line; std::getline(lines, line);) commented += "# " + line + "\n";
  write_file_atomically(stage.path() / "fields.csv", fields);
  write_file_atomically(stage.path() / "probes.csv", probes);
  write_file_atomically(stage.path() / "scene.toml", "# resolved scene: " + scene.source() +
                                                         " (hash " + scene.hash() + ")\n" +
                                                         commented + scene.to_toml() + "\n");
  write_file_atomically(stage.path() / "summary.json", rep.summary_json);
  stage.commit();
}

}  // namespace

LammpsImportReport import_lammps(const LammpsImportRequest& r, std::ostream& log) {
  LammpsImportReport rep;
  // --- the request --------------------------------------------------------------------------
  const fs::path out = checked_output(r);
  // --- the scene ----------------------------------------------------------------------------
  DumpImport im(r, rep, log);
  im.read_scene();
  // --- units, time step, stress compute -----------------------------------------------------
  im.read_run_facts();
  // --- the frames ---------------------------------------------------------------------------
  im.read_frames();
  // --- the run directory --------------------------------------------------------------------
  write_run_directory(im, out);
  rep.out = out;
  return rep;
}

}  // namespace voidwave::dem
