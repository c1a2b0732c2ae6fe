#include "voidwave/common/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave {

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
      throw InputError(path.string() + ": a row has " + std::to_string(row.size()) + " values for " +
                       std::to_string(t.columns.size()) + " columns");
    t.rows.push_back(std::move(row));
  }
  if (t.columns.empty()) throw InputError(path.string() + ": no header line");
  return t;
}

namespace {

struct Snapshot {
  double time;
  std::vector<double> x, z, vx, vz;
};

// The ASCII DataArray after `name` (Points, or a named PointData array) of a voidwave .vtp.
std::vector<double> vtp_array(const std::string& text, const std::string& marker, const std::string& file) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) throw InputError(file + ": no " + marker + " (not a voidwave particle snapshot)");
  // A named array: the marker is inside its own <DataArray ...> tag; a section (<Points>):
  // the first array after it.
  const std::size_t tag = marker[0] == '<' ? text.find("<DataArray", at) : text.rfind("<DataArray", at);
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
  for (std::size_t i = 0; i + 2 < pts.size(); i += 3) s.x.push_back(pts[i]), s.z.push_back(pts[i + 2]);
  for (std::size_t i = 0; i + 2 < vel.size(); i += 3) s.vx.push_back(vel[i]), s.vz.push_back(vel[i + 2]);
  return s;
}

}  // namespace

// Dispersion and figure frames from the snapshots of a DEM run (particles.pvd).
void analyze_particles(const std::filesystem::path& dir, const AnalysisOptions& o, nlohmann::json& summary) {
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
    const auto best = std::min_element(entries.begin(), entries.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.first - want) < std::abs(b.first - want);
    });
    const Snapshot s = read_vtp(dir / best->second, best->first);
    std::ostringstream c;
    c << "# voidwave analyze: particles at t = " << std::setprecision(9) << best->first - t0
      << " s after the first snapshot (" << best->second << ")\nid,x,z,velocity_x,velocity_z\n";
    for (std::size_t i = 0; i < s.x.size(); ++i)
      c << i << ',' << s.x[i] << ',' << s.z[i] << ',' << s.vx[i] << ',' << s.vz[i] << '\n';
    write_file_atomically(out / ("frame_" + std::to_string(k) + ".csv"), c.str());
  }
  // Dispersion over the snapshots after the discard, relative to the bed's centre of mass.
  std::vector<Snapshot> snaps;
  for (const auto& [time, file] : entries)
    if (time - t0 >= o.discard) snaps.push_back(read_vtp(dir / file, time));
  if (snaps.size() < 8) return;
  const double dt = (snaps.back().time - snaps.front().time) / (snaps.size() - 1);
  const std::size_t n = snaps.front().x.size();
  std::vector<std::vector<double>> px(n, std::vector<double>(snaps.size())), pz = px;
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    double mx = 0.0, mz = 0.0;
    for (std::size_t i = 0; i < n; ++i) mx += snaps[k].x[i], mz += snaps[k].z[i];
    mx /= n, mz /= n;
    for (std::size_t i = 0; i < n; ++i) px[i][k] = snaps[k].x[i] - mx, pz[i][k] = snaps[k].z[i] - mz;
  }
  const double record = snaps.back().time - snaps.front().time;
  const double max_lag = o.dispersion_max_lag > 0.0 ? o.dispersion_max_lag : record / 3.0;
  const double min_lag = std::min(o.dispersion_min_lag, 0.5 * max_lag);
  const Dispersion dx = dispersion(px, dt, min_lag, max_lag), dz = dispersion(pz, dt, min_lag, max_lag);
  std::ostringstream c;
  c << "# voidwave analyze: mean-square displacement relative to the bed's centre of mass, " << n
    << " particles, " << snaps.size() << " snapshots dt = " << dt << " s\nlag,msd_x,msd_z\n" << std::setprecision(9);
  for (std::size_t k = 0; k < dx.lag.size(); ++k) c << dx.lag[k] << ',' << dx.msd[k] << ',' << dz.msd[k] << '\n';
  write_file_atomically(out / "dispersion.csv", c.str());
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

nlohmann::json analyze_run(const std::filesystem::path& dir, const AnalysisOptions& o) {
  const Scene scene = Scene::from_file(dir / "scene.toml");
  if (!scene.has_section("base") && !(o.frequency > 0.0))
    throw InputError((dir / "scene.toml").string() +
                     ": no [base]: nothing is forced; give a reference frequency (--frequency F) to "
                     "measure the still bed's content at F");
  const double f = o.frequency > 0.0 ? o.frequency : scene.number("base.frequency");
  const std::filesystem::path out = dir / "analysis";
  nlohmann::json summary{{"run", dir.string()}, {"scene_hash", scene.hash()}, {"forcing_frequency", f}};

  // Probes: spectra and phase-locked averages.
  const CsvTable probes = read_csv(dir / "probes.csv");
  const std::string pf = (dir / "probes.csv").string();
  const int c_t = probes.column("time", pf), c_h = probes.column("probe_height", pf),
            c_phi = probes.column("solid_fraction", pf), c_v = probes.column("particle_velocity", pf);
  std::map<double, std::vector<const std::vector<double>*>> by_height;
  for (const auto& r : probes.rows)
    if (r[c_t] >= o.discard) by_height[r[c_h]].push_back(&r);
  nlohmann::json probe_json = nlohmann::json::array();
  for (const auto& [height, rows] : by_height) {
    std::vector<double> t, phi, v;
    for (const auto* r : rows) t.push_back((*r)[c_t]), phi.push_back((*r)[c_phi]), v.push_back((*r)[c_v]);
    if (t.size() < 64) throw InputError(pf + ": fewer than 64 samples after " + std::to_string(o.discard) + " s");
    const double fs = (t.size() - 1) / (t.back() - t.front());
    std::size_t seg = 1;
    while (seg * 2 <= t.size() / 2) seg *= 2;  // ~4 half-overlapping segments or more
    const PowerSpectrum sp = welch_psd(phi, fs, seg), sv = welch_psd(v, fs, seg);
    const PhaseAverage ap = phase_average(t, phi, f, o.phase_bins), av = phase_average(t, v, f, o.phase_bins);
    std::ostringstream s1, s2;
    s1 << "# voidwave analyze: Welch PSD (Hann, " << sp.segments << " segments) at probe height " << height
       << " m\nfrequency,solid_fraction_psd,particle_velocity_psd\n" << std::setprecision(9);
    for (std::size_t k = 0; k < sp.frequency.size(); ++k) s1 << sp.frequency[k] << ',' << sp.density[k] << ',' << sv.density[k] << '\n';
    s2 << "# voidwave analyze: phase-locked average over " << ap.cycles << " cycles of " << f << " Hz at " << height
       << " m\nphase,solid_fraction_mean,solid_fraction_spread,particle_velocity_mean,particle_velocity_spread\n"
       << std::setprecision(9);
    for (std::size_t b = 0; b < ap.phase.size(); ++b)
      s2 << ap.phase[b] << ',' << ap.mean[b] << ',' << ap.spread[b] << ',' << av.mean[b] << ',' << av.spread[b] << '\n';
    write_file_atomically(out / ("spectrum_" + probe_tag(height) + "m.csv"), s1.str());
    write_file_atomically(out / ("phase_average_" + probe_tag(height) + "m.csv"), s2.str());
    double mean = 0.0, var = 0.0;
    for (double x : phi) mean += x;
    mean /= phi.size();
    for (double x : phi) var += (x - mean) * (x - mean);
    const Harmonic hp = fit_harmonic(t, phi, f);
    probe_json.push_back({{"height", height}, {"peak_frequency_solid_fraction", sp.peak_frequency(0.1)},
                          {"peak_frequency_particle_velocity", sv.peak_frequency(0.1)},
                          {"cycles_averaged", ap.cycles}, {"spectral_resolution", sp.resolution()},
                          {"mean_solid_fraction", mean},
                          {"solid_fraction_rms", std::sqrt(var / phi.size())},
                          {"harmonic_amplitude", std::abs(hp.amplitude)},
                          {"harmonic_amplitude_error", hp.amplitude_error}});
  }
  summary["probes"] = probe_json;

  // Fields: forcing harmonic versus height, spatial growth and phase speed.
  const CsvTable fields = read_csv(dir / "fields.csv");
  const std::string ff = (dir / "fields.csv").string();
  const int f_t = fields.column("time", ff), f_h = fields.column("height", ff), f_phi = fields.column("solid_fraction", ff);
  std::map<double, std::pair<std::vector<double>, std::vector<double>>> series;
  for (const auto& r : fields.rows)
    if (r[f_t] >= o.discard && std::isfinite(r[f_phi])) series[r[f_h]].first.push_back(r[f_t]), series[r[f_h]].second.push_back(r[f_phi]);
  double mean_volume = 0.0;
  std::vector<double> zs, mean_phi;
  std::vector<std::complex<double>> xs;
  std::vector<double> errs;
  for (const auto& [h, s] : series) {
    if (s.first.size() < 16) continue;
    double m = 0.0;
    for (double p : s.second) m += p;
    m /= s.second.size();
    const Harmonic hm = fit_harmonic(s.first, s.second, f);
    zs.push_back(h), mean_phi.push_back(m), xs.push_back(hm.amplitude), errs.push_back(hm.amplitude_error);
  }
  if (zs.size() < 4) throw InputError(ff + ": too few heights with data after " + std::to_string(o.discard) + " s");
  // Mean bed height: solid height / the solid fraction deep in the bed.
  for (std::size_t i = 0; i + 1 < zs.size(); ++i) mean_volume += mean_phi[i] * (zs[i + 1] - zs[i]);
  const double phi_bed = mean_phi[std::min<std::size_t>(mean_phi.size() - 1, mean_phi.size() / 10)];
  const double bed_height = mean_volume / phi_bed;
  std::ostringstream hv;
  hv << "# voidwave analyze: forcing harmonic (" << f << " Hz) of the solid fraction versus height; phi = mean + "
        "Re[X exp(-i 2 pi f t)]\nheight,mean_solid_fraction,amplitude,phase,amplitude_error\n" << std::setprecision(9);
  std::vector<double> fz;
  std::vector<std::complex<double>> fx;
  for (std::size_t i = 0; i < zs.size(); ++i) {
    hv << zs[i] << ',' << mean_phi[i] << ',' << std::abs(xs[i]) << ',' << std::arg(xs[i]) << ',' << errs[i] << '\n';
    if (zs[i] >= o.fit_bottom && zs[i] <= o.fit_top_fraction * bed_height) fz.push_back(zs[i]), fx.push_back(xs[i]);
  }
  write_file_atomically(out / "harmonic_vs_height.csv", hv.str());
  summary["mean_bed_height"] = bed_height;
  if (fz.size() >= 3) {
    const SpatialWave w = fit_spatial_wave(fz, fx, f);
    summary["spatial_wave"] = {{"fit_range", {fz.front(), fz.back()}},
                               {"spatial_growth_rate", w.spatial_growth_rate},
                               {"spatial_growth_rate_error", w.spatial_growth_rate_error},
                               {"wavenumber", w.wavenumber}, {"wavenumber_error", w.wavenumber_error},
                               {"phase_speed", w.phase_speed}, {"phase_speed_error", w.phase_speed_error}};
  }
  // Space-time field for gnuplot pm3d: a blank line between times.
  {
    std::ostringstream st;
    st << "# voidwave analyze: solid fraction versus time and height (pm3d order)\ntime,height,solid_fraction\n"
       << std::setprecision(9);
    double last = std::numeric_limits<double>::quiet_NaN();
    for (const auto& r : fields.rows) {
      if (r[f_t] != last && std::isfinite(last)) st << '\n';
      last = r[f_t];
      st << r[f_t] << ',' << r[f_h] << ',' << (std::isfinite(r[f_phi]) ? r[f_phi] : 0.0) << '\n';
    }
    write_file_atomically(out / "spacetime.csv", st.str());
  }
  if (std::filesystem::exists(dir / "particles.pvd")) analyze_particles(dir, o, summary);
  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace voidwave
