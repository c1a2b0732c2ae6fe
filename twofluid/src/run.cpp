#include "voidwave/twofluid/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "voidwave/common/bytes.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave::twofluid {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

IntegratorStats& operator+=(IntegratorStats& a, const IntegratorStats& b) {
  a.steps += b.steps;
  a.rhs_evaluations += b.rhs_evaluations;
  a.implicit_rhs_evaluations += b.implicit_rhs_evaluations;
  a.jacobian_evaluations += b.jacobian_evaluations;
  a.linear_setups += b.linear_setups;
  a.nonlinear_iterations += b.nonlinear_iterations;
  a.nonlinear_failures += b.nonlinear_failures;
  a.error_test_failures += b.error_test_failures;
  return a;
}

// --- checkpoint file -------------------------------------------------------------------
// Native byte order (checked on read): magic, uint32 version, uint32 byte-order mark, the
// fields of TwoFluidCheckpoint in the order of encode(), uint64 FNV-1a of all bytes before it.
constexpr char kMagic[8] = {'V', 'W', 'T', 'F', 'C', 'K', 'P', '1'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kByteOrder = 0x01020304u;

struct TwoFluidCheckpoint {
  std::string scene_toml;
  bool scheduled = true;    // written at a scheduled checkpoint time (integrator restarted there)
  std::int64_t output = 0;  // index k of the last output written, t = time_of(k)
  double time = 0.0;
  double volume0 = 0.0;
  IntegratorStats stats;
  std::uint64_t fields_bytes = 0, fields_hash = 0, probes_bytes = 0, probes_hash = 0;
  std::vector<double> state;
};

[[noreturn]] void corrupt(const std::string& name, const std::string& what) {
  throw InputError(name + ": corrupt twofluid checkpoint (" + what + ")");
}

// The reader of a checkpoint's fields: a shortfall is an InputError naming the file.
ByteReader checkpoint_reader(std::string_view bytes, const std::string& name) {
  return ByteReader(bytes, [name](const std::string& what) { corrupt(name, what); });
}

template <class Coder, class Stats>
void stats_fields(Stats& s, Coder&& f) {
  for (auto* v :
       {&s.steps, &s.rhs_evaluations, &s.implicit_rhs_evaluations, &s.jacobian_evaluations,
        &s.linear_setups, &s.nonlinear_iterations, &s.nonlinear_failures, &s.error_test_failures})
    f(*v);
}

std::string encode(const TwoFluidCheckpoint& c) {
  ByteWriter e;
  e.raw(kMagic, sizeof kMagic);
  e.value(kVersion);
  e.value(kByteOrder);
  e.text(c.scene_toml);
  e.value(static_cast<std::uint8_t>(c.scheduled ? 1 : 0));
  e.value(c.output);
  e.value(c.time);
  e.value(c.volume0);
  IntegratorStats st = c.stats;
  stats_fields(st, [&](long& v) { e.value(static_cast<std::int64_t>(v)); });
  for (std::uint64_t v : {c.fields_bytes, c.fields_hash, c.probes_bytes, c.probes_hash}) e.value(v);
  e.array(c.state);
  e.value(fnv1a(e.bytes()));
  return std::move(e.bytes());
}

std::string read_whole_file(const std::filesystem::path& path, bool& ok) {
  std::string text;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ok = f != nullptr;
  if (!f) return text;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  ok = !std::ferror(f);
  std::fclose(f);
  return text;
}

TwoFluidCheckpoint load_checkpoint(const std::filesystem::path& file) {
  const std::string name = "--restart " + file.string();
  bool ok = false;
  const std::string bytes = read_whole_file(file, ok);
  if (!ok) throw InputError(name + ": cannot read the checkpoint file");
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(name +
                     ": not a voidwave twofluid checkpoint (no VWTFCKP1 magic at its start)");
  ByteReader d = checkpoint_reader(bytes, name);
  char magic[sizeof kMagic];
  d.take(magic, sizeof magic);
  if (const auto v = d.value<std::uint32_t>(); v != kVersion)
    throw InputError(name + ": twofluid checkpoint format version " + std::to_string(v) +
                     ", this build reads " + std::to_string(kVersion));
  if (d.value<std::uint32_t>() != kByteOrder)
    throw InputError(name + ": written on a machine of other byte order");
  // The checksum before any field: a truncated or damaged file is named as such, not by
  // whichever field happens to look wrong.
  if (bytes.size() < sizeof kMagic + 8 + 8) corrupt(name, "truncated");
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (fnv1a(std::string_view(bytes).substr(0, bytes.size() - 8)) != stored)
    corrupt(
        name,
        "checksum mismatch: the file is truncated or damaged; restart from an intact copy or run "
        "again without --restart");
  ByteReader body = checkpoint_reader(std::string_view(bytes).substr(0, bytes.size() - 8), name);
  body.take(magic, sizeof magic);
  body.value<std::uint32_t>();
  body.value<std::uint32_t>();
  TwoFluidCheckpoint c;
  c.scene_toml = body.text();
  c.scheduled = body.value<std::uint8_t>() != 0;
  c.output = body.value<std::int64_t>();
  c.time = body.value<double>();
  c.volume0 = body.value<double>();
  stats_fields(c.stats, [&](long& v) { v = static_cast<long>(body.value<std::int64_t>()); });
  c.fields_bytes = body.value<std::uint64_t>();
  c.fields_hash = body.value<std::uint64_t>();
  c.probes_bytes = body.value<std::uint64_t>();
  c.probes_hash = body.value<std::uint64_t>();
  c.state = body.array_any<std::vector<double>>();
  if (!body.at_end()) corrupt(name, "trailing data");
  return c;
}

// The keys a restart may change: the run length and the checkpoint schedule.
bool restart_may_change(const std::string& flat_key) {
  return flat_key == "/twofluid/end_time" || flat_key == "/twofluid/checkpoint_interval";
}

void require_same_scene(const TwoFluidCheckpoint& c, const std::string& scene_toml,
                        const std::string& name) {
  if (scene_toml.empty() || c.scene_toml == scene_toml) return;
  const nlohmann::json have = Scene::from_string(c.scene_toml, name).to_json().flatten();
  const nlohmann::json want = Scene::from_string(scene_toml, "scene").to_json().flatten();
  auto text = [](const nlohmann::json& j, const std::string& key) {
    return j.contains(key) ? j.at(key).dump() : std::string("(absent)");
  };
  std::vector<std::string> keys;
  for (const auto& [k, v] : have.items()) keys.push_back(k);
  for (const auto& [k, v] : want.items())
    if (!have.contains(k)) keys.push_back(k);
  for (const std::string& k : keys) {
    if (restart_may_change(k) || text(have, k) == text(want, k)) continue;
    std::string dotted = k.substr(1);
    std::replace(dotted.begin(), dotted.end(), '/', '.');
    throw InputError(name + ": the checkpoint has " + dotted + " = " + text(have, k) +
                     ", the scene " + text(want, k) +
                     "; a restart continues the same run (only twofluid.end_time and "
                     "twofluid.checkpoint_interval may change)");
  }
}

// The CSV bytes of the run directory up to the checkpoint: the prefix it recorded.
std::string recorded_prefix(const std::filesystem::path& csv, std::uint64_t bytes,
                            std::uint64_t hash, const std::string& name) {
  bool ok = false;
  std::string text = read_whole_file(csv, ok);
  if (!ok || text.size() < bytes || fnv1a(std::string_view(text).substr(0, bytes)) != hash)
    throw InputError(name + ": " + csv.string() +
                     (ok ? " does not start with the " + std::to_string(bytes) +
                               " bytes the checkpoint recorded (another run's file?)"
                         : " is missing") +
                     "; restart in the directory of the run that wrote the checkpoint (--out DIR)");
  text.resize(bytes);
  return text;
}
}  // namespace

double check_particle_volume(double t, double volume, double volume0) {
  const double drift = std::abs(volume - volume0) / volume0;
  if (!(drift <= kParticleVolumeDriftBound)) {
    std::ostringstream m;
    m << "twofluid: at t = " << t << " s the total particle volume has drifted by "
      << std::setprecision(3) << drift << " relative (" << volume << " m against " << volume0
      << " m at the start, per unit cross-section); the bound is " << kParticleVolumeDriftBound
      << ": the scheme conserves it to round-off whatever the tolerance (PHYSICS.md §5), so "
         "conservation broke (a state changed outside the integrator, or a non-conservative "
         "change to the mass flux): tightening twofluid.relative_tolerance will not help; rerun "
         "from the last checkpoint with a shorter twofluid.checkpoint_interval to locate it, and "
         "report the scene";
    throw NumericalError(m.str());
  }
  return drift;
}

std::vector<double> steady_bed(const TwoFluidColumn& unforced, double phi0, double solid_height,
                               const IntegratorOptions& options, const StateCheck& check) {
  ColumnIntegrator in(unforced, unforced.bed_state(phi0, solid_height), 0.0, options);
  std::vector<double> last = in.state_copy();  // at the last whole second reached
  double beads = std::numeric_limits<double>::infinity();
  for (double t = 1.0; t <= 200.0; t += 1.0) {
    try {
      in.advance_to(t);
    } catch (const NumericalError&) {
      // A stiff P_p can fail the error test at the bed surface while the freeboard's v,
      // which no bead follows (φ at the dilute floor), still drifts (a fitted P' ≈ 100 Pa:
      // at t = 70.35 s, repeatably, the freeboard at 4e-5 m/s, the beads' velocity weighted
      // by φ/φ0 at 1.8e-8 m/s). A bed within 10 times the criterion is steady for any run
      // (2e-8 m/s moves it 0.2 um in 10 s): keep the last whole second's state.
      if (beads < 1e-7) break;
      // A bed whose start-up fails at the lid (a stiff P_p throws the surface up in the first
      // milliseconds, phi reaches packing against the lid: found by tests/stress) is the
      // refusal below, not a numerical failure: the check sees the last accepted state.
      if (check) check(in.state_copy());
      throw;
    }
    last = in.state_copy();
    if (check) check(last);
    double vmax = 0.0;
    beads = 0.0;
    for (int i = 0; i < unforced.cells(); ++i) {
      vmax = std::max(vmax, std::abs(last[2 * i + 1]));
      beads = std::max(beads, std::min(1.0, last[2 * i] / phi0) * std::abs(last[2 * i + 1]));
    }
    if (vmax < 1e-8) break;
  }
  return last;
}

std::vector<double> initial_state(const TwoFluidColumn& column, const TwoFluidRun& run,
                                  const StateCheck& check) {
  if (column.parameters().boundary == Boundary::periodic)
    return column.cosine_state(run.uniform_solid_fraction, run.initial_amplitude, run.initial_mode);
  ColumnParameters still = column.parameters();
  still.piston = {};
  IntegratorOptions o = run.integrator;
  o.method = TimeMethod::cvode_bdf;
  // The start-up's criterion, max |v| < 1e-8 m/s, needs tolerances that resolve it: the
  // run's own may be looser (up to atol 1e-3, rtol 1e-2), and at atol 1e-3 the start-up of
  // a stiff bed blew up to |v| ~ 1e10 m/s at its surface (found by tests/stress). It runs at
  // most at the defaults, 1e-6 and 1e-9 (IntegratorOptions); tighter run tolerances hold.
  const IntegratorOptions defaults;
  o.relative_tolerance = std::min(o.relative_tolerance, defaults.relative_tolerance);
  o.absolute_tolerance = std::min(o.absolute_tolerance, defaults.absolute_tolerance);
  return steady_bed(TwoFluidColumn(still), run.uniform_solid_fraction, run.solid_height, o, check);
}

void require_steady_bed_fits(const TwoFluidColumn& column, const std::vector<double>& y,
                             const std::string& source) {
  if (column.parameters().boundary != Boundary::piston) return;
  // The run's guard stops when phi > 1e-3 reaches the top 5 % of the cells; a start-up bed
  // already in the top 10 % leaves the waves no room (found by tests/stress: a stiff P_p
  // spreads the steady bed's surface over many bed heights).
  const int n = column.cells(), margin = 2 * std::max(1, n / 20);
  int top = -1;
  for (int i = 0; i < n; ++i)
    if (y[2 * i] > 1e-3) top = i;
  if (top < n - margin) return;
  const double height = column.cell_centre(top) + 0.5 * column.cell_width();
  std::ostringstream m;
  m << std::setprecision(3) << source
    << ": the steady bed of the start-up (PHYSICS.md §5) reaches z = " << height
    << " m (phi > 1e-3), within the top 10 % of twofluid.length = " << column.parameters().length
    << " m: the bed would leave the domain; raise twofluid.length above " << 1.2 * height
    << " m at least (a particle pressure this stiff spreads the bed's surface over many bed "
       "heights, and may spread it further with more room), or stiffen less: "
       "closures.particle_pressure";
  throw InputError(m.str());
}

std::pair<double, double> sample_column(const TwoFluidColumn& c, const double* y, double z) {
  const int n = c.cells();
  const double h = c.cell_width(), L = c.parameters().length;
  const bool periodic = c.parameters().boundary == Boundary::periodic;
  if (periodic && std::isfinite(z)) z -= L * std::floor(z / L);  // the same point, in [0, L)
  if (!(z >= 0.0 && z <= L)) return {kNaN, kNaN};
  auto phi_at = [&](int i) {
    if (periodic) return y[2 * detail::wrap(i, n)];
    return y[2 * std::clamp(i, 0, n - 1)];
  };
  auto v_at = [&](int i) {  // faces; piston: v = 0 at z = 0 (face -1)
    if (periodic) return y[2 * detail::wrap(i, n) + 1];
    return i < 0 ? 0.0 : y[2 * std::min(i, n - 1) + 1];
  };
  const double sc = z / h - 0.5;  // cell-centre coordinate
  const int ic = static_cast<int>(std::floor(sc));
  const double wc = sc - ic;
  const double sf = z / h - 1.0;  // face coordinate
  const int jf = static_cast<int>(std::floor(sf));
  const double wf = sf - jf;
  return {(1.0 - wc) * phi_at(ic) + wc * phi_at(ic + 1), (1.0 - wf) * v_at(jf) + wf * v_at(jf + 1)};
}

// The run's guards after each output: a finite state (an unstable fixed step, a bug) and,
// for a piston bed, no bed in the top 5 % of the domain (the lid).
void check_state(const TwoFluidColumn& column, const TwoFluidRun& run, double t,
                 const double* state) {
  for (int i = 0; i < column.size(); ++i)  // guard: NaN/Inf (an unstable fixed step, a bug)
    if (!std::isfinite(state[i])) {
      std::ostringstream m;
      m << "twofluid: at t = " << t << " s the solution is not finite: "
        << (i % 2 == 0 ? "solid_fraction" : "particle_velocity") << " = " << state[i] << " in cell "
        << i / 2 << " (" << (i % 2 == 0 ? column.cell_centre(i / 2) : column.face(i / 2))
        << " m above the piston); ";
      if (run.integrator.fixed_step > 0.0)
        m << "the fixed step twofluid.fixed_step = " << run.integrator.fixed_step
          << " s is above the stability limit of the explicit method (a wave must not cross a "
             "cell of "
          << column.cell_width() << " m in one step): lower twofluid.fixed_step (try "
          << run.integrator.fixed_step / 10.0 << " s) or set it to 0 for adaptive steps";
      else
        m << "tighten twofluid.relative_tolerance or refine twofluid.cells";
      throw NumericalError(m.str());
    }
  if (run.column.boundary == Boundary::piston) {  // guard: the bed must not reach the lid
    const int top = column.cells() - std::max(1, column.cells() / 20);
    for (int i = top; i < column.cells(); ++i)
      if (state[2 * i] > 1e-3) {
        std::ostringstream m;
        m << "twofluid: at t = " << t
          << " s the bed reaches the top 5 % of the domain (phi = " << state[2 * i]
          << " at z = " << column.cell_centre(i)
          << " m): the bed would leave the domain; raise twofluid.length";
        throw NumericalError(m.str());
      }
  }
}

namespace {

// fields.csv and probes.csv: their column lines (after the caller's header) and the rows of
// one output, sampled in the lab frame (the column moves with the piston).
constexpr const char* kFieldsColumns =
    "# time [s], height [m] above the mean piston position (lab frame), "
    "solid_fraction [-], particle_velocity [m/s] (lab frame)\n"
    "time,height,solid_fraction,particle_velocity\n";
constexpr const char* kProbesColumns =
    "# time [s], probe_height [m] (lab frame), solid_fraction [-], "
    "particle_velocity [m/s] (lab frame)\n"
    "time,probe_height,solid_fraction,particle_velocity\n";

void append_output_rows(const TwoFluidColumn& column, const TwoFluidRun& run, double t,
                        const double* y, std::string& fields, std::string& probes) {
  const PistonMotion& piston = run.column.piston;
  const double zb = piston.position(t), vb = piston.velocity(t);
  char line[128];
  for (int i = 0; i < column.cells(); ++i) {
    const double height = column.cell_centre(i);
    const auto [phi, v] = sample_column(column, y, height - zb);
    std::snprintf(line, sizeof line, "%.6f,%.6e,%.9e,%.9e\n", t, height, phi, v + vb);
    fields += line;
  }
  fields += '\n';
  for (double hgt : run.probe_heights) {
    const auto [phi, v] = sample_column(column, y, hgt - zb);
    std::snprintf(line, sizeof line, "%.6f,%.6e,%.9e,%.9e\n", t, hgt, phi, v + vb);
    probes += line;
  }
}

// Temporary files of a killed write_file_atomically (NAME.tmp.PID) in a restarted run's
// directory: never complete.
void remove_partial_writes(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    for (const char* stem : {"fields.csv.tmp.", "probes.csv.tmp.", "twofluid.ckpt.tmp."})
      if (f.starts_with(stem)) std::filesystem::remove(e.path(), ec);
  }
}

}  // namespace

TwoFluidResult run_twofluid(const TwoFluidRun& run, const std::filesystem::path& out_dir,
                            const std::string& csv_header,
                            const std::function<void(double)>& progress) {
  TwoFluidRun once = run;
  once.checkpoint_interval = 0.0;
  return run_twofluid(once, TwoFluidFiles{out_dir, csv_header, {}, {}}, progress);
}

namespace {
// The checkpoint a run continues from (files.restart), checked against the scene, the grid
// and the run's n_out outputs at time_of(k); with files, the CSV records up to it.
TwoFluidCheckpoint resume(const TwoFluidRun& run, const TwoFluidFiles& files,
                          const TwoFluidColumn& column, long n_out,
                          const std::function<double(long)>& time_of, std::string& fields,
                          std::string& probes) {
  const std::string name = "--restart " + files.restart.string();
  TwoFluidCheckpoint c = load_checkpoint(files.restart);
  require_same_scene(c, files.scene_toml, name);
  if (static_cast<int>(c.state.size()) != column.size())
    throw InputError(name + ": state size differs from the grid");
  if (c.output > n_out || time_of(c.output) != c.time)
    throw InputError(name + ": the checkpoint (t = " + std::to_string(c.time) +
                     " s) lies beyond the end of the run (twofluid.end_time = " +
                     std::to_string(run.end_time) + " s); raise twofluid.end_time");
  if (!files.dir.empty()) {
    fields = recorded_prefix(files.dir / "fields.csv", c.fields_bytes, c.fields_hash, name);
    probes = recorded_prefix(files.dir / "probes.csv", c.probes_bytes, c.probes_hash, name);
    remove_partial_writes(files.dir);
  }
  return c;
}
// Where a run starts: a checkpoint's state and output (--restart, the CSV files' recorded
// contents in fields and probes), or the start-up's steady bed (twofluid/initial.hpp),
// written as output 0.
struct RunStart {
  std::vector<double> state;
  double volume0 = 0.0;  // the particle volume at the start of the first run [m]
  long output = 0;
  IntegratorStats finished;  // of the integrators of the runs before
};
RunStart start_run(const TwoFluidRun& run, const TwoFluidFiles& files, const TwoFluidColumn& column,
                   const IntegratorOptions& options, long n_out,
                   const std::function<double(long)>& time_of,
                   const std::function<void(double, const double*)>& write, TwoFluidResult& result,
                   std::string& fields, std::string& probes) {
  RunStart s;
  if (!files.restart.empty()) {
    const TwoFluidCheckpoint c = resume(run, files, column, n_out, time_of, fields, probes);
    s.state = c.state;
    s.volume0 = c.volume0;
    s.output = c.output;
    s.finished = c.stats;
    result.outputs = static_cast<int>(c.output + 1);
    result.restarted = true;
    result.restart_time = c.time;
    result.restart_scheduled = c.scheduled;
    return s;
  }
  const StateCheck fits = [&](const std::vector<double>& state) {
    require_steady_bed_fits(column, state, run.source);
  };
  TwoFluidRun stoppable = run;
  stoppable.integrator = options;
  s.state = initial_state(column, stoppable, fits);  // steady_bed checked every state it returns
  s.volume0 = column.particle_volume(s.state.data());
  fields = files.csv_header + kFieldsColumns;
  probes = files.csv_header + kProbesColumns;
  write(0.0, s.state.data());
  return s;
}
}  // namespace

TwoFluidResult run_twofluid(const TwoFluidRun& run, const TwoFluidFiles& files,
                            const std::function<void(double)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  const TwoFluidColumn column(run.column);
  const bool to_files = !files.dir.empty();
  const std::filesystem::path fields_path = files.dir / "fields.csv",
                              probes_path = files.dir / "probes.csv",
                              checkpoint_path = files.dir / kTwoFluidCheckpointName;
  const long n_out = std::lround(run.end_time / run.output_interval);
  // Checkpoints every `every` outputs (twofluid_run_from_scene checked the whole multiple).
  const long every = run.checkpoint_interval > 0.0
                         ? std::lround(run.checkpoint_interval / run.output_interval)
                         : 0;
  auto time_of = [&](long k) {
    return std::min(static_cast<double>(k) * run.output_interval, run.end_time);
  };
  // A signal stops the start-up or an output interval at the next right-hand side.
  IntegratorOptions options = run.integrator;
  options.stop_on_interrupt = true;

  TwoFluidResult result;
  std::string fields, probes;  // the CSV files' full contents so far
  auto write = [&](double t, const double* y) {
    if (to_files) append_output_rows(column, run, t, y, fields, probes);
    ++result.outputs;
  };

  RunStart begin =
      start_run(run, files, column, options, n_out, time_of, write, result, fields, probes);
  std::vector<double>& y = begin.state;
  const double volume0 = begin.volume0;
  const long k0 = begin.output;
  IntegratorStats& finished = begin.finished;  // of the integrators before the current one

  auto save = [&](long k, bool scheduled, const IntegratorStats& stats,
                  const std::vector<double>& state) {
    if (!to_files) return;
    write_file_atomically(fields_path, fields);
    write_file_atomically(probes_path, probes);
    TwoFluidCheckpoint c{files.scene_toml, scheduled,     k,
                         time_of(k),       volume0,       stats,
                         fields.size(),    fnv1a(fields), probes.size(),
                         fnv1a(probes),    state};
    write_file_atomically(checkpoint_path, encode(c));
    ++result.checkpoints;
    result.checkpoint = checkpoint_path;
  };
  if (every > 0 && files.restart.empty()) save(0, true, finished, y);

  auto in = std::make_unique<ColumnIntegrator>(column, y, time_of(k0), options);
  std::vector<double> last_output = y;  // the state written at time_of(k)
  long k = k0;
  // SIGINT/SIGTERM: a checkpoint at output k (unless a scheduled one is already there).
  auto stop_at_last_output = [&] {
    IntegratorStats so_far = finished;
    so_far += in->stats();
    if (!(every > 0 && k % every == 0)) save(k, false, so_far, last_output);
    result.interrupted = true;
  };
  while (k < n_out) {
    ++k;
    const double t = time_of(k);
    try {
      in->advance_to(t);
    } catch (const IntegrationInterrupted&) {
      // A signal within the interval (which may take minutes at tight tolerances): stop at
      // the last output, as if the signal had come right after it.
      --k;
      stop_at_last_output();
      break;
    }
    const double* state = in->state();
    check_state(column, run, t, state);
    check_particle_volume(t, column.particle_volume(state), volume0);
    write(t, state);
    last_output.assign(state, state + column.size());
    if (progress) progress(t);
    if (k == n_out) break;
    if (every > 0 && k % every == 0) {
      // Scheduled checkpoint: save, then restart the integrator from the saved state, as a
      // restarted run does (run.hpp: bitwise restart).
      finished += in->stats();
      y = in->state_copy();
      save(k, true, finished, y);
      in = std::make_unique<ColumnIntegrator>(column, y, t, options);
    }
    if (interrupted()) {
      stop_at_last_output();
      break;
    }
  }
  result.stats = finished;
  result.stats += in->stats();
  result.final_state = last_output;
  result.end_time = time_of(k);
  if (!result.interrupted) {
    if (every > 0)
      save(k, k % every == 0, result.stats, result.final_state);
    else if (to_files) {
      write_file_atomically(fields_path, fields);
      write_file_atomically(probes_path, probes);
    }
  }
  result.particle_volume_drift =
      std::abs(column.particle_volume(result.final_state.data()) - volume0) / volume0;
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace voidwave::twofluid
