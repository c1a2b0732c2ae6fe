// voidwave demo convective (demo.hpp): the impulse responses of the linearised model on
// the seed bed and on the bed with P' lowered past the absolute boundary.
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

// Least-squares slope of ln y against t over the samples with t in [t0, t1] [1/s].
double log_slope(const std::vector<double>& t, const std::vector<double>& y, double t0, double t1) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t0 || t[i] > t1 || !(y[i] > 0.0)) continue;
    const double l = std::log(y[i]);
    n += 1, st += t[i], sy += l, stt += t[i] * t[i], sty += t[i] * l;
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

// --- convective --------------------------------------------------------------------------

demo::ImpulseCase impulse_case(std::string label, const stability::UniformBed& bed) {
  const stability::LocalDispersion d(bed);
  return {std::move(label), d, d.classify(), d.absolute_mode()};
}

std::string caption(const demo::ImpulseCase& c) {
  return "P' = " + fmt(c.dispersion.bed().pressure_slope, 3) + " Pa, " +
         std::string(to_string(c.classification)) +
         ", Im omega0 = " + fmt(c.absolute.frequency.imag(), 3) + " 1/s";
}

}  // namespace

namespace demo {

ConvectiveSetup convective_setup(const std::vector<std::string>& overrides, double end_time_scale) {
  const Scene scene = Scene::builtin_seed(overrides);
  const stability::LocalInputs in = stability::local_inputs_from_scene(scene);
  const stability::UniformBed bed =
      stability::uniform_bed(in.suspension, in.closures, in.superficial_velocity);
  const stability::LocalDispersion d(bed);
  if (d.classify() != stability::Classification::convective)
    throw InputError(scene.source() +
                     ": demo convective starts from a convectively unstable bed; at U = " +
                     fmt(bed.superficial_velocity, 4) + " m/s, P' = " + fmt(bed.pressure_slope, 4) +
                     " Pa it is " + std::string(to_string(d.classify())) + " (PHYSICS.md §6)");
  const double boundary = stability::absolute_boundary_pressure_slope(bed);
  const double threshold = d.hyperbolicity_threshold();
  ConvectiveSetup s{
      impulse_case("seed bed", bed),
      impulse_case("P' lowered", stability::with_pressure_slope(bed, 0.5 * (threshold + boundary))),
      threshold,
      boundary,
      stability::ImpulseGrid{},
      0.0};
  if (s.absolute.classification != stability::Classification::absolute)
    throw NumericalError(
        "demo convective: P' = " + fmt(s.absolute.dispersion.bed().pressure_slope, 4) +
        " Pa below the absolute boundary is " + std::string(to_string(s.absolute.classification)));
  // Six e-foldings of the most unstable temporal mode (x 400): the packet is clearly grown
  // and has clearly left the source.
  s.end_time = end_time_scale * 6.0 / d.max_temporal_growth().rate;
  // The pulse excites the whole unstable band: its spectrum exp(-k^2 sigma^2/2) is e^-1/2 at k_c.
  s.grid.pulse_width = 1.0 / d.neutral_wavenumber();
  s.grid.pulse_amplitude = 1.0;  // linear: amplitudes are relative to the pulse
  double speed = 0.0;
  for (const ImpulseCase* ic : {&s.convective, &s.absolute})
    speed = std::max({speed, std::abs(ic->dispersion.dynamic_wave_speed_plus()),
                      std::abs(ic->dispersion.dynamic_wave_speed_minus()),
                      ic->dispersion.bed().kinematic_wave_speed});
  // Packets spread at most at the characteristic speeds plus viscous tails: start at 4 x the
  // distance, the source a quarter up (packets travel up), then double until |phi'| on the
  // quarter of the line opposite the source stays below 1e-6 of its maximum in both cases (no
  // wrap). Not the envelope: the analytic signal of the pulse's non-oscillating long-wave part
  // (its area, carried at c_k) has 1/z tails (Hilbert transform) that no length removes.
  s.grid.length = 4.0 * speed * s.end_time;
  for (int attempt = 0;; ++attempt) {
    s.grid.source = 0.25 * s.grid.length;
    s.grid.points = 8;
    while (s.grid.spacing() > 0.25 * s.grid.pulse_width) s.grid.points *= 2;
    bool wraps = false;
    for (const ImpulseCase* ic : {&s.convective, &s.absolute}) {
      const stability::ImpulseResponse r(ic->dispersion, s.grid);
      const stability::ImpulseSnapshot snap = r.at(s.end_time);
      const int n = s.grid.points, opposite = (r.source_index() + n / 2) % n;
      double far = 0.0, all = 0.0;
      for (int j = 0; j < n; ++j) all = std::max(all, std::abs(snap.solid_fraction[j]));
      for (int j = opposite - n / 8; j <= opposite + n / 8; ++j)
        far = std::max(far, std::abs(snap.solid_fraction[((j % n) + n) % n]));
      wraps = wraps || far > 1e-6 * all;
    }
    if (!wraps) break;
    if (attempt == 4)
      throw NumericalError("demo convective: the packet wraps even on a " + fmt(s.grid.length, 4) +
                           " m line");
    s.grid.length *= 2.0;
  }
  return s;
}

ImpulseHistory impulse_history(const stability::ImpulseResponse& r,
                               const std::vector<double>& times) {
  ImpulseHistory h;
  for (double t : times) {
    const stability::ImpulseSnapshot s = r.at(t);
    h.time.push_back(t);
    h.envelope_max.push_back(s.envelope_max());
    h.source_envelope.push_back(s.envelope_at(r.source_index()));
  }
  return h;
}

// --- forced-bed ----------------------------------------------------------------------------
}  // namespace demo

namespace {

// The convective demo's pieces: the impulse responses of the two beds and the window of the
// pictures (everything above 1e-3 of either final maximum, with a margin).
struct ConvectiveDemo {
  const demo::ConvectiveSetup& s;
  const stability::ImpulseResponse& conv;
  const stability::ImpulseResponse& abs;
  fs::path dir;
  int lo = 0, hi = 0;       // grid window of the pictures
  double floor_log = -3.0;  // envelopes below 1e-3 of the pulse are drawn at the axis
  double top_log = 0.0;
};

void write_convective_history(const ConvectiveDemo& d, const std::vector<double>& times,
                              const demo::ImpulseHistory& hc, const demo::ImpulseHistory& ha) {
  const demo::ConvectiveSetup& s = d.s;
  const int samples = static_cast<int>(times.size());
  std::ostringstream csv;
  csv << "# voidwave demo convective: impulse response of the linearised model (PHYSICS.md §6), "
         "seed scene\n"
      << "# Gaussian pulse in phi (sigma = " << s.grid.pulse_width
      << " m, peak 1: amplitudes relative to it), v = 0,\n"
      << "# periodic line L = " << s.grid.length << " m, N = " << s.grid.points
      << ", source at z = " << s.grid.source << " m\n"
      << "# convective: " << caption(s.convective) << "\n# absolute: " << caption(s.absolute)
      << "\n"
      << "# envelope: modulus of the analytic signal (mean mode left out); source: at the pulse "
         "centre\n"
      << "time,convective_envelope_max,convective_source_envelope,absolute_envelope_max,absolute_"
         "source_envelope\n"
      << std::setprecision(9);
  for (int i = 0; i < samples; ++i)
    csv << times[i] << ',' << hc.envelope_max[i] << ',' << hc.source_envelope[i] << ','
        << ha.envelope_max[i] << ',' << ha.source_envelope[i] << '\n';
  write_file_atomically(d.dir / "convective.csv", csv.str());
}

// The picture's window: log10 of both envelopes (the pulse peak is 0), around the source,
// holding everything above 1e-3 of either final maximum. A log scale because the absolute
// packet's peak also runs downstream (at the fastest-growing ray, PHYSICS.md §6): what tells
// the two apart is the level at the source and the trailing edge, orders of magnitude down.
void set_picture_window(ConvectiveDemo& d, const stability::ImpulseSnapshot& last) {
  const demo::ConvectiveSetup& s = d.s;
  const stability::ImpulseResponse& abs = d.abs;
  const stability::ImpulseSnapshot last_abs = abs.at(s.end_time);
  int lo = s.grid.points, hi = 0;
  for (const stability::ImpulseSnapshot* snap : {&last, &last_abs})
    for (int j = 0; j < s.grid.points; ++j)
      if (snap->envelope[j] > 1e-3 * snap->envelope_max())
        lo = std::min(lo, j), hi = std::max(hi, j);
  const int margin = (hi - lo) / 10;
  lo = std::max(0, lo - margin), hi = std::min(s.grid.points - 1, hi + margin);
  d.top_log = std::log10(std::max(last.envelope_max(), last_abs.envelope_max())) + 0.3;
  d.lo = lo, d.hi = hi;
}

// A picture's gnuplot script with the variables both share: the window in z - z_source and
// in log10 of the envelope, the two cases' captions.
pipeline::GnuplotScript picture_script(const ConvectiveDemo& d, const std::string& name,
                                       const std::string& heading) {
  pipeline::GnuplotScript g(name, heading);
  g.number("x_low", d.conv.height(d.lo) - d.s.grid.source)
      .number("x_high", d.conv.height(d.hi) - d.s.grid.source)
      .number("floor_log", d.floor_log)
      .number("top_log", d.top_log)
      .text("caption_a", caption(d.s.convective))
      .text("caption_b", caption(d.s.absolute));
  return g;
}

// convective.gif: the frames' data (convective-frames.dat), and its gnuplot script.
pipeline::GnuplotScript write_convective_animation(const ConvectiveDemo& d, int frames) {
  const demo::ConvectiveSetup& s = d.s;
  const stability::ImpulseResponse& conv = d.conv;
  const stability::ImpulseResponse& abs = d.abs;
  const int lo = d.lo, hi = d.hi;
  const double floor_log = d.floor_log;
  const int stride = std::max(1, (hi - lo) / 1000);
  std::ostringstream data;
  data << std::setprecision(6);
  std::vector<double> time, ma, mb, sa, sb;
  auto log_level = [&](double e) { return std::max(floor_log, std::log10(e)); };
  for (int f = 0; f < frames; ++f) {
    const double t = s.end_time * f / (frames - 1);
    const stability::ImpulseSnapshot a = conv.at(t), b = abs.at(t);
    for (int j = lo; j <= hi; j += stride)
      data << conv.height(j) - s.grid.source << ' ' << log_level(a.envelope[j]) << ' '
           << log_level(b.envelope[j]) << '\n';
    data << "\n\n";
    const int js = conv.source_index();
    time.push_back(t), ma.push_back(a.envelope_max()), mb.push_back(b.envelope_max());
    sa.push_back(a.envelope[js]), sb.push_back(b.envelope[js]);
  }
  write_file_atomically(d.dir / "convective-frames.dat", data.str());
  pipeline::GnuplotScript gp = picture_script(
      d, "convective",
      "voidwave demo convective: the frames of convective.gif (data: convective-frames.dat)");
  gp.text("boundary", fmt(s.absolute_boundary, 3))
      .numbers("t", time)
      .numbers("ma", ma)
      .numbers("mb", mb)
      .numbers("sa", sa)
      .numbers("sb", sb);
  return gp;
}

// The classic picture (Huerre & Monkewitz 1990, fig. 1): log10 of the envelope over (z, t),
// with the edge rays z - z_s = v t of the linear theory (sigma(v) = 0, stability/impulse.hpp)
// bounding the packet: a wedge leaving the source (convective), or straddling it (absolute).
pipeline::GnuplotScript write_convective_xt(const ConvectiveDemo& d,
                                            const std::array<stability::RaySaddle, 2>& rays_c,
                                            const std::array<stability::RaySaddle, 2>& rays_a) {
  const demo::ConvectiveSetup& s = d.s;
  const stability::ImpulseResponse& conv = d.conv;
  const stability::ImpulseResponse& abs = d.abs;
  const int lo = d.lo, hi = d.hi;
  constexpr int xt_times = 81;
  const int xt_stride = std::max(1, (hi - lo) / 300);
  std::ostringstream xt;
  xt << "# voidwave demo convective: x-t diagram of log10 of the packet envelope (pulse = 0), "
        "seed scene; blank lines between times\n"
     << "# convective: " << caption(s.convective) << "\n# absolute: " << caption(s.absolute) << "\n"
     << std::setprecision(9) << "# edge rays (sigma = 0) [m/s]: convective " << rays_c[0].velocity
     << " " << rays_c[1].velocity << ", absolute " << rays_a[0].velocity << " "
     << rays_a[1].velocity << "\n"
     << "time,z_minus_source,convective_log10_envelope,absolute_log10_envelope\n";
  for (int f = 0; f < xt_times; ++f) {
    const double t = s.end_time * f / (xt_times - 1);
    const stability::ImpulseSnapshot a = conv.at(t), b = abs.at(t);
    for (int j = lo; j <= hi; j += xt_stride)
      xt << t << ',' << conv.height(j) - s.grid.source << ','
         << std::log10(std::max(a.envelope[j], 1e-300)) << ','
         << std::log10(std::max(b.envelope[j], 1e-300)) << '\n';
    xt << '\n';
  }
  write_file_atomically(d.dir / "convective-xt.csv", xt.str());
  pipeline::GnuplotScript g = picture_script(
      d, "convective-xt",
      "voidwave demo convective: x-t diagram (data: convective-xt.csv) with the edge rays");
  g.number("end_time", s.end_time)
      .numbers("rays_a", {rays_c[0].velocity, rays_c[1].velocity})
      .numbers("rays_b", {rays_a[0].velocity, rays_a[1].velocity});
  return g;
}

}  // namespace

namespace demo {

int convective_demo(const std::vector<std::string>& overrides, const fs::path& dir,
                    std::ostream& out, std::ostream& err) {
  const demo::ConvectiveSetup s = convective_setup(overrides);
  const stability::ImpulseResponse conv(s.convective.dispersion, s.grid),
      abs(s.absolute.dispersion, s.grid);
  constexpr int samples = 401, frames = 61;
  std::vector<double> times;
  for (int i = 0; i < samples; ++i) times.push_back(s.end_time * i / (samples - 1));
  const demo::ImpulseHistory hc = demo::impulse_history(conv, times),
                             ha = demo::impulse_history(abs, times);
  ConvectiveDemo d{s, conv, abs, dir};
  write_convective_history(d, times, hc, ha);

  // What happened: late-time rates (second half), where the convective packet went.
  const double t0 = 0.5 * s.end_time, t1 = s.end_time;
  const stability::ImpulseSnapshot last = conv.at(s.end_time);
  const int peak = static_cast<int>(std::max_element(last.envelope.begin(), last.envelope.end()) -
                                    last.envelope.begin());
  const double travelled = conv.height(peak) - s.grid.source;
  set_picture_window(d, last);
  const pipeline::GnuplotScript animation = write_convective_animation(d, frames);
  const std::array<stability::RaySaddle, 2> rays_c = edge_rays(s.convective.dispersion),
                                            rays_a = edge_rays(s.absolute.dispersion);
  const pipeline::GnuplotScript xt = write_convective_xt(d, rays_c, rays_a);
  const bool gnuplot = pipeline::gnuplot_found();
  if (!gnuplot)
    err << "warning: gnuplot is not on PATH: wrote " << (dir / "convective.csv").string()
        << ", no GIF\n";
  // gnuplot reads the data files relative to its working directory: the scripts run in DIR.
  const bool gif = animation.write(dir, gnuplot, err, "");
  const bool xt_png = xt.write(dir, gnuplot, err, "");

  const auto& bc = s.convective.dispersion.bed();
  out << "voidwave demo convective: impulse response of the linearised model (PHYSICS.md §6), seed "
         "bed U = "
      << fixed(bc.superficial_velocity, 3) << " m/s, phi0 = " << fmt(bc.solid_fraction, 4) << "\n"
      << "  (a) " << caption(s.convective) << "; max temporal growth "
      << fmt(s.convective.dispersion.max_temporal_growth().rate, 3) << " 1/s\n"
      << "  (b) " << caption(s.absolute) << ": halfway between the hyperbolicity threshold "
      << fmt(s.hyperbolicity_threshold, 4) << " Pa and the absolute boundary "
      << fmt(s.absolute_boundary, 4) << " Pa\n"
      << "  over " << fmt(s.end_time, 3) << " s, late-time rates (second half):\n"
      << "    (a) packet max " << fmt(log_slope(hc.time, hc.envelope_max, t0, t1), 3)
      << " 1/s, at the source " << fmt(log_slope(hc.time, hc.source_envelope, t0, t1), 3)
      << " 1/s; the packet's peak travelled " << fmt(travelled, 3) << " m ("
      << fmt(travelled / s.end_time, 3) << " m/s): it grows while it leaves the source\n"
      << "    (b) packet max " << fmt(log_slope(ha.time, ha.envelope_max, t0, t1), 3)
      << " 1/s, at the source " << fmt(log_slope(ha.time, ha.source_envelope, t0, t1), 3)
      << " 1/s (Im omega0 = " << fmt(s.absolute.absolute.frequency.imag(), 3)
      << " 1/s, less the t^-1/2 of the saddle): it grows in place\n";
  if (gif)
    out << "  look at " << (dir / "convective.gif").string() << " (log10 of the packet envelope):\n"
        << "    top, the packet runs up and the level at the source (dashed) sinks: convective;\n"
        << "    bottom, the peak also runs up, but the level at the source rises and the tail "
           "spreads below it:\n"
        << "    absolute, the whole bed is eventually invaded\n";
  out << "  edge rays of the linear theory (growth sigma(v) = 0 along z - z_s = v t): (a) "
      << fmt(rays_c[0].velocity, 3) << " and " << fmt(rays_c[1].velocity, 3) << " m/s, (b) "
      << fmt(rays_a[0].velocity, 3) << " and " << fmt(rays_a[1].velocity, 3) << " m/s\n";
  if (xt_png)
    out << "  look at " << (dir / "convective-xt.png").string()
        << " (log10 envelope over z and t, edge rays dashed):\n"
        << "    left, the wedge leaves the source: convective; right, it straddles the source: "
           "absolute\n";
  out << "  wrote " << (dir / "convective.csv").string()
      << " (envelope max and source amplitude vs time), " << (dir / "convective-xt.csv").string()
      << " (x-t diagram)\n";
  return 0;
}

}  // namespace demo
}  // namespace voidwave
