#include "voidwave/common/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave {

namespace {

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

std::string number_text(double x) {
  std::ostringstream s;
  s << std::setprecision(6) << x;
  return s.str();
}

// fields.csv as phi(z, t) from `discard` on: the heights with `min_samples` finite values.
SpaceTimeField space_time_field(const CsvTable& t, const std::string& file, double discard,
                                std::size_t min_samples) {
  const int c_t = t.column("time", file), c_h = t.column("height", file),
            c_phi = t.column("solid_fraction", file);
  std::map<double, std::size_t> times, heights;
  for (const auto& r : t.rows)
    if (r[c_t] >= discard) times.emplace(r[c_t], 0), heights.emplace(r[c_h], 0);
  SpaceTimeField f;
  for (auto& [time, index] : times) index = f.time.size(), f.time.push_back(time);
  std::vector<std::vector<double>> value(heights.size(),
                                         std::vector<double>(times.size(), std::nan("")));
  std::size_t k = 0;
  for (auto& [height, index] : heights) index = k++;
  for (const auto& r : t.rows)
    if (r[c_t] >= discard) value[heights[r[c_h]]][times[r[c_t]]] = r[c_phi];
  for (const auto& [height, index] : heights) {
    const auto finite = std::count_if(value[index].begin(), value[index].end(),
                                      [](double v) { return std::isfinite(v); });
    if (static_cast<std::size_t>(finite) < min_samples) continue;
    f.height.push_back(height);
    f.value.push_back(std::move(value[index]));
  }
  return f;
}

}  // namespace

int CsvTable::column(const std::string& name, const std::string& file) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  throw InputError(file + ": no column '" + name + "'");
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path.string() + ": cannot open (is this a voidwave run directory?)");
  CsvTable t;
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    if (t.columns.empty()) {
      while (std::getline(ss, cell, ',')) t.columns.push_back(cell);
      continue;
    }
    std::vector<double> row;
    while (std::getline(ss, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    if (row.size() != t.columns.size())
      throw InputError(path.string() + ": a row has " + std::to_string(row.size()) +
                       " values for " + std::to_string(t.columns.size()) + " columns");
    t.rows.push_back(std::move(row));
  }
  if (t.columns.empty()) throw InputError(path.string() + ": no header line");
  return t;
}

SpaceTimeField read_space_time_field(const std::filesystem::path& fields_csv, double discard,
                                     std::size_t min_samples) {
  return space_time_field(read_csv(fields_csv), fields_csv.string(), discard, min_samples);
}

namespace {

struct Snapshot {
  double time;
  std::vector<double> x, z, vx, vz;
};

// The ASCII DataArray after `name` (Points, or a named PointData array) of a voidwave .vtp.
std::vector<double> vtp_array(const std::string& text, const std::string& marker,
                              const std::string& file) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos)
    throw InputError(file + ": no " + marker + " (not a voidwave particle snapshot)");
  // A named array: the marker is inside its own <DataArray ...> tag; a section (<Points>):
  // the first array after it.
  const std::size_t tag =
      marker[0] == '<' ? text.find("<DataArray", at) : text.rfind("<DataArray", at);
  const std::size_t begin = text.find('>', tag) + 1;
  const std::size_t end = text.find("</DataArray>", begin);
  std::istringstream in(text.substr(begin, end - begin));
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

Snapshot read_vtp(const std::filesystem::path& file, double time) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open the snapshot listed in particles.pvd");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::vector<double> pts = vtp_array(text, "<Points>", file.string());
  const std::vector<double> vel = vtp_array(text, "Name=\"velocity\"", file.string());
  Snapshot s{time, {}, {}, {}, {}};
  for (std::size_t i = 0; i + 2 < pts.size(); i += 3)
    s.x.push_back(pts[i]), s.z.push_back(pts[i + 2]);
  for (std::size_t i = 0; i + 2 < vel.size(); i += 3)
    s.vx.push_back(vel[i]), s.vz.push_back(vel[i + 2]);
  return s;
}

}  // namespace

// Dispersion and figure frames from the snapshots of a DEM run (particles.pvd).
void analyze_particles(const std::filesystem::path& dir, const AnalysisOptions& o,
                       nlohmann::json& summary, AnalysisFiles& files) {
  std::ifstream pvd(dir / "particles.pvd");
  std::vector<std::pair<double, std::string>> entries;
  for (std::string line; std::getline(pvd, line);) {
    const std::size_t t = line.find("timestep=\""), f = line.find("file=\"");
    if (t == std::string::npos || f == std::string::npos) continue;
    const double time = std::strtod(line.c_str() + t + 10, nullptr);
    const std::size_t fe = line.find('"', f + 6);
    entries.emplace_back(time, line.substr(f + 6, fe - f - 6));
  }
  if (entries.size() < 2) return;
  // The run's clock: the fields' time is since the piston start; the pvd's is the system's.
  // Both advance together, so lags and frame offsets are taken from the first snapshot.
  const double t0 = entries.front().first;
  const std::filesystem::path out = dir / "analysis";
  for (int k = 0; k < o.frames_count; ++k) {
    const double want = t0 + o.frames_start + k * o.frames_step;
    const auto best =
        std::min_element(entries.begin(), entries.end(), [&](const auto& a, const auto& b) {
          return std::abs(a.first - want) < std::abs(b.first - want);
        });
    const Snapshot s = read_vtp(dir / best->second, best->first);
    std::ostringstream c;
    c << "# voidwave analyze: particles at t = " << std::setprecision(9) << best->first - t0
      << " s after the first snapshot (" << best->second << ")\nid,x,z,velocity_x,velocity_z\n";
    for (std::size_t i = 0; i < s.x.size(); ++i)
      c << i << ',' << s.x[i] << ',' << s.z[i] << ',' << s.vx[i] << ',' << s.vz[i] << '\n';
    files.emplace_back(out / ("frame_" + std::to_string(k) + ".csv"), c.str());
  }
  // Dispersion over the snapshots after the discard, relative to the bed's centre of mass.
  // Its fit needs 3 lags or more in [min_lag, max_lag] (dispersion() takes lags k dt,
  // 1 <= k < snapshots / 2): too few snapshots skip it with the reason, not the analysis.
  std::vector<std::pair<double, std::string>> kept;
  for (const auto& entry : entries)
    if (entry.first - t0 >= o.discard) kept.push_back(entry);
  const std::size_t count = kept.size();
  const double record = count > 1 ? kept.back().first - kept.front().first : 0.0;
  const double dt = count > 1 ? record / static_cast<double>(count - 1) : 0.0;
  const double max_lag = o.dispersion_max_lag > 0.0 ? o.dispersion_max_lag : record / 3.0;
  const double min_lag = std::min(o.dispersion_min_lag, 0.5 * max_lag);
  int fit_lags = 0;
  for (std::size_t lag = 1; lag < count / 2; ++lag)
    if (lag * dt >= min_lag && lag * dt <= max_lag) ++fit_lags;
  if (count < 8 || fit_lags < 3) {
    std::ostringstream why;
    why << "only " << count << " snapshots " << number_text(dt) << " s apart after the "
        << number_text(o.discard) << " s discard: " << fit_lags << " lag(s) in the fit range ["
        << number_text(min_lag) << ", " << number_text(max_lag)
        << "] s, need at least 3 lags (and 8 snapshots); write snapshots more often "
        << "(dem.snapshot_interval) or run longer";
    summary["dispersion"] = {{"skipped", why.str()}, {"snapshots", count}};
    return;
  }
  std::vector<Snapshot> snaps;
  for (const auto& [time, file] : kept) snaps.push_back(read_vtp(dir / file, time));
  const std::size_t n = snaps.front().x.size();
  std::vector<std::vector<double>> px(n, std::vector<double>(snaps.size())), pz = px;
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    double mx = 0.0, mz = 0.0;
    for (std::size_t i = 0; i < n; ++i) mx += snaps[k].x[i], mz += snaps[k].z[i];
    mx /= n, mz /= n;
    for (std::size_t i = 0; i < n; ++i)
      px[i][k] = snaps[k].x[i] - mx, pz[i][k] = snaps[k].z[i] - mz;
  }
  const Dispersion dx = dispersion(px, dt, min_lag, max_lag),
                   dz = dispersion(pz, dt, min_lag, max_lag);
  std::ostringstream c;
  c << "# voidwave analyze: mean-square displacement relative to the bed's centre of mass, " << n
    << " particles, " << snaps.size() << " snapshots dt = " << dt << " s\nlag,msd_x,msd_z\n"
    << std::setprecision(9);
  for (std::size_t k = 0; k < dx.lag.size(); ++k)
    c << dx.lag[k] << ',' << dx.msd[k] << ',' << dz.msd[k] << '\n';
  files.emplace_back(out / "dispersion.csv", c.str());
  summary["dispersion"] = {{"particles", n},
                           {"snapshots", snaps.size()},
                           {"fit_lags", {min_lag, max_lag}},
                           {"coefficient_x", dx.coefficient},
                           {"coefficient_z", dz.coefficient}};
}

std::string probe_tag(double height) {
  std::ostringstream tag;
  tag << std::fixed << std::setprecision(3) << height;
  return tag.str();
}

namespace {

// Probes: spectra and phase-locked averages at each probe height (analysis/spectrum_*.csv,
// phase_average_*.csv into `files`); the summary's "probes".
nlohmann::json analyze_probes(const std::filesystem::path& dir, double f, const AnalysisOptions& o,
                              AnalysisFiles& files) {
  const std::filesystem::path out = dir / "analysis";
  const CsvTable probes = read_csv(dir / "probes.csv");
  const std::string pf = (dir / "probes.csv").string();
  const int c_t = probes.column("time", pf), c_h = probes.column("probe_height", pf),
            c_phi = probes.column("solid_fraction", pf),
            c_v = probes.column("particle_velocity", pf);
  std::map<double, std::vector<const std::vector<double>*>> by_height;
  for (const auto& r : probes.rows)
    if (r[c_t] >= o.discard) by_height[r[c_h]].push_back(&r);
  nlohmann::json probe_json = nlohmann::json::array();
  for (const auto& [height, rows] : by_height) {
    std::vector<double> t, phi, v;
    for (const auto* r : rows)
      t.push_back((*r)[c_t]), phi.push_back((*r)[c_phi]), v.push_back((*r)[c_v]);
    if (t.size() < 64)
      throw InputError(pf + ": fewer than 64 samples after " + std::to_string(o.discard) + " s");
    const double fs = (t.size() - 1) / (t.back() - t.front());
    // The harmonic at f needs a whole cycle in the record and two samples a cycle (found by
    // tests/stress: NaN harmonics and empty phase bins at f = 5e-324 Hz and 1e6 Hz).
    const double record = t.back() - t.front();
    if (!(f * record >= 1.0 && f < 0.5 * fs)) {
      std::ostringstream m;
      m << std::setprecision(6) << (o.frequency > 0.0 ? "--frequency " : "base.frequency = ") << f
        << " Hz: the harmonic at f is not defined by " << pf << " after " << o.discard
        << " s (a record of " << record << " s, samples " << 1.0 / fs
        << " s apart); allowed [1/record, Nyquist) = [" << 1.0 / record << ", " << 0.5 * fs
        << ") Hz, or a longer run or a shorter output interval";
      throw InputError(m.str());
    }
    std::size_t seg = 1;
    while (seg * 2 <= t.size() / 2) seg *= 2;  // ~4 half-overlapping segments or more
    const PowerSpectrum sp = welch_psd(phi, fs, seg), sv = welch_psd(v, fs, seg);
    const PhaseAverage ap = phase_average(t, phi, f, o.phase_bins),
                       av = phase_average(t, v, f, o.phase_bins);
    std::ostringstream s1, s2;
    s1 << "# voidwave analyze: Welch PSD (Hann, " << sp.segments << " segments) at probe height "
       << height
       << " m; not defined (nan): particle_velocity_psd throughout when the probe's velocity is "
          "undefined in some sample (an empty slab, DEM)\n"
          "frequency,solid_fraction_psd,particle_velocity_psd\n"
       << std::setprecision(9);
    for (std::size_t k = 0; k < sp.frequency.size(); ++k)
      s1 << sp.frequency[k] << ',' << sp.density[k] << ',' << sv.density[k] << '\n';
    s2 << "# voidwave analyze: phase-locked average over " << ap.cycles << " cycles of " << f
       << " Hz at " << height
       << " m; samples and velocity_samples per bin (undefined velocities, in an empty slab, left "
          "out); not defined (nan): a bin's mean with 0 samples, its spread with fewer than 2 (too "
          "few cycles for the bins: lower --bins or --discard, or run longer)\n"
          "phase,solid_fraction_mean,solid_fraction_spread,particle_velocity_mean,particle_"
          "velocity_spread,"
          "samples,velocity_samples\n"
       << std::setprecision(9);
    for (std::size_t b = 0; b < ap.phase.size(); ++b)
      s2 << ap.phase[b] << ',' << ap.mean[b] << ',' << ap.spread[b] << ',' << av.mean[b] << ','
         << av.spread[b] << ',' << ap.samples[b] << ',' << av.samples[b] << '\n';
    files.emplace_back(out / ("spectrum_" + probe_tag(height) + "m.csv"), s1.str());
    files.emplace_back(out / ("phase_average_" + probe_tag(height) + "m.csv"), s2.str());
    double mean = 0.0, var = 0.0;
    for (double x : phi) mean += x;
    mean /= phi.size();
    for (double x : phi) var += (x - mean) * (x - mean);
    const Harmonic hp = fit_harmonic(t, phi, f);
    probe_json.push_back({{"height", height},
                          {"peak_frequency_solid_fraction", sp.peak_frequency(0.1)},
                          {"peak_frequency_particle_velocity", sv.peak_frequency(0.1)},
                          {"cycles_averaged", ap.cycles},
                          {"spectral_resolution", sp.resolution()},
                          {"mean_solid_fraction", mean},
                          {"solid_fraction_rms", std::sqrt(var / phi.size())},
                          {"harmonic_amplitude", std::abs(hp.amplitude)},
                          {"harmonic_amplitude_error", hp.amplitude_error}});
  }
  return probe_json;
}

// The summary's "spatial_wave" of a fitted wave: the fit range and its near-field
// criterion, the growth rate, wavenumber and phase speed with their errors, the band speed.
nlohmann::json spatial_wave_json(const WaveAnalysis& wave, const HarmonicProfile& hp,
                                 const AnalysisOptions& o) {
  const std::vector<double>& zs = hp.height;
  const WaveStatisticsOptions& so = o.statistics;
  const NearField& nf = wave.near_field;
  std::ostringstream criterion;
  criterion << "local weighted fits over " << so.near_field_window
            << " m windows in the lower half of the candidate range; near field where the local "
               "decay rate of ln|X| or wavenumber differs from the window fit's by more than "
            << so.near_field_sigmas << " bootstrap errors and by more than "
            << so.near_field_tolerance << " |Re k| (a near field above ~"
            << 100 * so.near_field_tolerance
            << " % of the wave), or the local phase speed is above " << so.near_field_speed_factor
            << " x the window's by more than " << so.near_field_sigmas
            << " errors, in a chain of such windows from fit_bottom up (gaps shorter than a "
               "window); the fit starts at the first height above the chain";
  std::string near_field_note;
  if (!nf.found) near_field_note = "none found: the fit starts at fit_bottom";
  if (!wave.bootstrapped)
    near_field_note =
        "not searched for without a block bootstrap (its test needs honest "
        "errors): the fit starts at fit_bottom";
  if (nf.fills_window)
    near_field_note = "the near field fills the window: the fit keeps the top " +
                      std::to_string(so.min_fit_heights) + " heights";
  const double speed_interval[2] = {wave.phase_speed_low, wave.phase_speed_high};
  nlohmann::json w = {
      {"fit_range", {zs[wave.first], zs[wave.last]}},
      {"fit_heights", wave.last - wave.first + 1},
      {"candidate_range", {zs[wave.candidate_first], zs[wave.candidate_last]}},
      {"fit_bottom", o.fit_bottom},
      {"near_field_top", nf.found ? nlohmann::json(nf.top) : nlohmann::json()},
      {"near_field_criterion", criterion.str()},
      {"fit_method",
       "weighted least squares on ln|X| and the unwrapped arg X, weights |X|^2/sigma^2 with "
       "sigma the harmonic's white-noise error at each height (first-order equivalent of the "
       "complex fit weighted by 1/sigma^2)"},
      {"spatial_growth_rate", wave.fit.spatial_growth_rate},
      {"spatial_growth_rate_error", finite_or_null(wave.spatial_growth_rate_error)},
      {"formal_spatial_growth_rate_error", finite_or_null(wave.fit.spatial_growth_rate_error)},
      {"wavenumber", wave.fit.wavenumber},
      {"wavenumber_error", finite_or_null(wave.wavenumber_error)},
      {"formal_wavenumber_error", finite_or_null(wave.fit.wavenumber_error)},
      {"phase_speed", wave.fit.phase_speed},
      {"phase_speed_error", finite_or_null(wave.phase_speed_error)},
      {"formal_phase_speed_error", finite_or_null(wave.fit.phase_speed_error)},
      {"phase_speed_interval",
       {finite_or_null(speed_interval[0]), finite_or_null(speed_interval[1])}},
      {"error_method", wave.error_method},
      {"bootstrap",
       {{"blocks", hp.blocks.count},
        {"cycles_per_block", hp.blocks.cycles_per_block},
        {"resamples", wave.bootstrapped ? so.resamples : 0},
        {"seed", so.seed}}},
      {"unweighted",
       {{"spatial_growth_rate", wave.unweighted.spatial_growth_rate},
        {"formal_spatial_growth_rate_error",
         finite_or_null(wave.unweighted.spatial_growth_rate_error)},
        {"phase_speed", wave.unweighted.phase_speed},
        {"formal_phase_speed_error", finite_or_null(wave.unweighted.phase_speed_error)}}},
      {"band_speed", finite_or_null(wave.band.speed)},
      {"band_speed_error", finite_or_null(wave.band.speed_error)},
      {"band_pairs", wave.band.pairs},
      {"band_method",
       "cross-correlation of phi - mean between z and the height nearest z + " +
           number_text(so.band_separation) +
           " m over lags within half a period, maximum refined by a parabola; speed = 1 / median "
           "over the window of lag / separation; error: block bootstrap"}};
  if (!near_field_note.empty()) w["near_field_note"] = near_field_note;
  return w;
}

void analyze_fields(const std::filesystem::path& dir, double f, const AnalysisOptions& o,
                    nlohmann::json& summary, AnalysisFiles& files) {
  const std::filesystem::path out = dir / "analysis";
  // Fields: forcing harmonic versus height, spatial growth and phase speed with their
  // block-bootstrap errors, band speed, noise verdict (wave_statistics.hpp).
  const CsvTable fields = read_csv(dir / "fields.csv");
  const std::string ff = (dir / "fields.csv").string();
  const int f_t = fields.column("time", ff), f_h = fields.column("height", ff),
            f_phi = fields.column("solid_fraction", ff);
  const SpaceTimeField field = space_time_field(fields, ff, o.discard, 16);
  if (field.height.size() < 4)
    throw InputError(ff + ": too few heights with data after " + std::to_string(o.discard) + " s");
  const HarmonicProfile hp = harmonic_profile(field, f, o.statistics.cycles_per_block);
  const std::vector<double>& zs = hp.height;
  const std::vector<double>& mean_phi = hp.mean;
  // Mean bed height: solid height / the solid fraction deep in the bed, read at a tenth of
  // the heights. A bed lower than that (a few slabs: phi there below half its densest slab's;
  // found by tests/stress, a 6 mm bed in 30 slabs gave phi 0 there and an infinite height,
  // a vibrated one 1.9 m) takes its densest slab instead.
  double mean_volume = 0.0;
  for (std::size_t i = 0; i + 1 < zs.size(); ++i) mean_volume += mean_phi[i] * (zs[i + 1] - zs[i]);
  const double densest = *std::max_element(mean_phi.begin(), mean_phi.end());
  double phi_bed = mean_phi[std::min<std::size_t>(mean_phi.size() - 1, mean_phi.size() / 10)];
  if (!(phi_bed >= 0.5 * densest)) phi_bed = densest;
  const double bed_height = mean_volume / phi_bed;
  summary["mean_bed_height"] = bed_height;
  const WaveAnalysis wave =
      analyze_wave(field, hp, o.fit_bottom, o.fit_top_fraction * bed_height, o.statistics);
  std::vector<double> noise_amplitude(zs.size(), std::nan(""));
  std::vector<int> above_noise(zs.size(), -1);
  if (!o.noise_run.empty()) {
    const std::filesystem::path still = o.noise_run / "fields.csv";
    const SpaceTimeField sf = read_space_time_field(still, o.discard);
    const HarmonicProfile sp = harmonic_profile(sf, f, o.statistics.cycles_per_block);
    if (sp.blocks.count < 2)
      throw InputError("--noise " + o.noise_run.string() + ": " + still.string() + " holds " +
                       std::to_string(sp.blocks.count) + " block(s) of " +
                       std::to_string(o.statistics.cycles_per_block) + " cycles of " +
                       std::to_string(f) + " Hz after the " + std::to_string(o.discard) +
                       " s discard: need at least 2 for the noise's rms over blocks");
    const NoiseReference nr = noise_reference(sp, hp.record_duration);
    const std::size_t first = wave.fitted ? wave.first : 0,
                      last = wave.fitted ? wave.last : zs.size() - 1;
    const NoiseVerdict v = noise_verdict(hp, nr, first, last, o.statistics);
    noise_amplitude = v.noise_amplitude, above_noise = v.above_noise;
    summary["noise"] = {{"reference", o.noise_run.string()},
                        {"verdict", v.verdict},
                        {"heights_above_noise", v.heights_above},
                        {"heights_in_fit_window", v.heights_in_window},
                        {"still_blocks", nr.blocks},
                        {"still_record", sf.duration()},
                        {"criterion", v.criterion}};
  } else {
    summary["noise"] = {{"verdict", "no noise reference"},
                        {"criterion", "give the still bed's run directory (--noise RUN_DIR)"}};
  }
  std::ostringstream hv;
  hv << "# voidwave analyze: forcing harmonic (" << f
     << " Hz) of the solid fraction versus height; phi = mean + "
        "Re[X exp(-i 2 pi f t)]; amplitude_error formal, block_amplitude_error from "
     << hp.blocks.count << " blocks of " << hp.blocks.cycles_per_block
     << " cycles; coherence with the piston "
        "over the blocks; above_noise 1/0, -1 unknown; not defined (nan): block_amplitude_error "
        "with fewer than 2 valid_blocks, coherence with none or where phi never changes "
        "(amplitude 0), noise_amplitude without a noise reference\n"
        "height,mean_solid_fraction,amplitude,phase,amplitude_error,block_amplitude_error,"
        "coherence,"
        "noise_amplitude,above_noise,in_fit_window,valid_blocks\n"
     << std::setprecision(9);
  for (std::size_t i = 0; i < zs.size(); ++i) {
    const bool in_window = wave.fitted && i >= wave.first && i <= wave.last;
    hv << zs[i] << ',' << mean_phi[i] << ',' << std::abs(hp.amplitude[i]) << ','
       << std::arg(hp.amplitude[i]) << ',' << hp.formal_error[i] << ',' << hp.block_error[i] << ','
       << hp.coherence[i] << ',' << noise_amplitude[i] << ',' << above_noise[i] << ','
       << (in_window ? 1 : 0) << ',' << hp.valid_blocks[i] << '\n';
  }
  files.emplace_back(out / "harmonic_vs_height.csv", hv.str());
  if (wave.fitted) summary["spatial_wave"] = spatial_wave_json(wave, hp, o);
  // Space-time field for gnuplot pm3d: a blank line between times.
  {
    std::ostringstream st;
    st << "# voidwave analyze: solid fraction versus time and height (pm3d "
          "order)\ntime,height,solid_fraction\n"
       << std::setprecision(9);
    double last = std::numeric_limits<double>::quiet_NaN();
    for (const auto& r : fields.rows) {
      if (r[f_t] != last && std::isfinite(last)) st << '\n';
      last = r[f_t];
      st << r[f_t] << ',' << r[f_h] << ',' << (std::isfinite(r[f_phi]) ? r[f_phi] : 0.0) << '\n';
    }
    files.emplace_back(out / "spacetime.csv", st.str());
  }
}

// analyze_run without writing: the summary, and the files with analysis/summary.json last.
std::pair<nlohmann::json, AnalysisFiles> prepare_run_analysis(const std::filesystem::path& dir,
                                                              const AnalysisOptions& o) {
  const Scene scene = Scene::from_file(dir / "scene.toml");
  if (!scene.has_section("base") && !(o.frequency > 0.0))
    throw InputError(
        (dir / "scene.toml").string() +
        ": no [base]: nothing is forced; give a reference frequency (--frequency F) to "
        "measure the still bed's content at F");
  const double f = o.frequency > 0.0 ? o.frequency : scene.number("base.frequency");
  const std::filesystem::path out = dir / "analysis";
  nlohmann::json summary{
      {"run", dir.string()}, {"scene_hash", scene.hash()}, {"forcing_frequency", f}};
  // The files are written once the whole analysis has succeeded: a refusal part-way (a
  // --noise run too short, too few heights) leaves analysis/ as it was.
  AnalysisFiles files;

  summary["probes"] = analyze_probes(dir, f, o, files);
  analyze_fields(dir, f, o, summary, files);
  if (std::filesystem::exists(dir / "particles.pvd")) analyze_particles(dir, o, summary, files);
  files.emplace_back(out / "summary.json", summary.dump(2) + "\n");
  return {summary, files};
}

}  // namespace

nlohmann::json analyze_run(const std::filesystem::path& dir, const AnalysisOptions& o) {
  return analyze_runs({dir}, o).front();
}

std::vector<nlohmann::json> analyze_runs(const std::vector<std::filesystem::path>& dirs,
                                         const AnalysisOptions& o) {
  std::vector<std::pair<nlohmann::json, AnalysisFiles>> runs;
  for (const std::filesystem::path& dir : dirs) runs.push_back(prepare_run_analysis(dir, o));
  std::vector<nlohmann::json> summaries;
  for (auto& [summary, files] : runs) {
    for (const auto& [path, text] : files) write_file_atomically(path, text);
    summaries.push_back(std::move(summary));
  }
  return summaries;
}

nlohmann::json analyze_ensemble(const std::vector<std::filesystem::path>& runs,
                                const std::vector<nlohmann::json>& summaries,
                                const std::filesystem::path& out_dir) {
  if (runs.empty() || runs.size() != summaries.size())
    throw InputError("ensemble: " + std::to_string(runs.size()) + " run directories for " +
                     std::to_string(summaries.size()) +
                     " summaries: need one summary per run, at least one");
  auto value = [](const nlohmann::json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
  };
  nlohmann::json members = nlohmann::json::array();
  std::vector<MemberProfile> profiles;
  const char* keys[] = {"spatial_growth_rate", "phase_speed", "band_speed"};
  std::vector<std::vector<MemberEstimate>> estimates(3);
  for (std::size_t m = 0; m < runs.size(); ++m) {
    const nlohmann::json w = summaries[m].contains("spatial_wave") ? summaries[m]["spatial_wave"]
                                                                   : nlohmann::json::object();
    nlohmann::json member{{"run", runs[m].string()}};
    for (int q = 0; q < 3; ++q) {
      const std::string error_key = std::string(keys[q]) + "_error";
      const MemberEstimate e{value(w, keys[q]), value(w, error_key.c_str())};
      estimates[q].push_back(e);
      member[keys[q]] = finite_or_null(e.value), member[error_key] = finite_or_null(e.error);
    }
    if (summaries[m].contains("noise"))
      member["noise_verdict"] = summaries[m]["noise"].value("verdict", "");
    members.push_back(member);
    const std::filesystem::path csv = runs[m] / "analysis" / "harmonic_vs_height.csv";
    const CsvTable t = read_csv(csv);
    const int ch = t.column("height", csv.string()),
              cm = t.column("mean_solid_fraction", csv.string()),
              ca = t.column("amplitude", csv.string()), cp = t.column("phase", csv.string()),
              ce = t.column("block_amplitude_error", csv.string());
    MemberProfile p;
    for (const auto& r : t.rows) {
      p.height.push_back(r[ch]), p.mean.push_back(r[cm]),
          p.amplitude.push_back(std::polar(r[ca], r[cp]));
      p.error.push_back(r[ce]);
    }
    profiles.push_back(std::move(p));
  }
  const EnsembleProfile ep = combine_profiles(profiles);
  nlohmann::json e{
      {"members", members}, {"member_count", runs.size()}, {"error_method", ep.error_method}};
  for (int q = 0; q < 3; ++q) {
    const EnsembleEstimate c = combine_members(estimates[q]);
    const std::string k = keys[q];
    e[k] = finite_or_null(c.mean), e[k + "_error"] = finite_or_null(c.error);
    e[k + "_scatter"] = finite_or_null(c.scatter), e[k + "_members"] = c.members;
  }
  e["error_definition"] = runs.size() > 1
                              ? "member scatter: the members' sample standard deviation / sqrt(n)"
                              : "block bootstrap: the one member's own error";
  e["profile"] = "ensemble_harmonic_vs_height.csv";
  std::ostringstream c;
  c << "# voidwave analyze: ensemble of " << runs.size()
    << " member(s), complex mean of the forcing harmonic X versus height; amplitude_error per "
       "component, "
    << ep.error_method
    << "; not defined (nan): amplitude_error of one member whose block_amplitude_error is not "
       "(fewer than 2 valid blocks)\nheight,mean_solid_fraction,amplitude,phase,amplitude_error,"
       "members\n"
    << std::setprecision(9);
  for (std::size_t i = 0; i < ep.height.size(); ++i)
    c << ep.height[i] << ',' << ep.mean[i] << ',' << std::abs(ep.amplitude[i]) << ','
      << std::arg(ep.amplitude[i]) << ',' << ep.error[i] << ',' << ep.members << '\n';
  write_file_atomically(out_dir / "ensemble_harmonic_vs_height.csv", c.str());
  write_file_atomically(out_dir / "ensemble_summary.json", e.dump(2) + "\n");
  return e;
}

}  // namespace voidwave
