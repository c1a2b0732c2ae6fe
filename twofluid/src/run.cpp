#include "voidwave/twofluid/run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A CSV written to NAME.tmp and renamed over NAME on commit().
class PendingFile {
 public:
  PendingFile(const std::filesystem::path& path, const std::string& header) : path_(path) {
    if (path.empty()) return;
    std::filesystem::create_directories(path.parent_path());
    tmp_ = path.string() + ".tmp";
    f_ = std::fopen(tmp_.c_str(), "w");
    if (!f_) throw std::runtime_error(tmp_.string() + ": cannot create");
    std::fputs(header.c_str(), f_);
  }
  ~PendingFile() {
    if (f_) std::fclose(f_);
  }
  std::FILE* get() const { return f_; }
  void commit() {
    if (!f_) return;
    const bool ok = std::fflush(f_) == 0;
    std::fclose(f_);
    f_ = nullptr;
    if (!ok || std::rename(tmp_.c_str(), path_.c_str()) != 0)
      throw std::runtime_error(path_.string() + ": cannot write");
  }

 private:
  std::filesystem::path path_, tmp_;
  std::FILE* f_ = nullptr;
};
}  // namespace

TwoFluidRun twofluid_run_from_scene(const Scene& scene) {
  TwoFluidRun r;
  ColumnParameters& p = r.column;
  p.suspension = suspension_from_scene(scene);
  p.closures = closures_from_scene(scene, p.suspension);
  p.superficial_velocity = scene.number("fluid.superficial_velocity");
  p.boundary = scene.string("twofluid.boundary") == "periodic" ? Boundary::periodic : Boundary::piston;
  p.scheme = scheme_from_name(scene.string("twofluid.scheme"));
  p.cells = static_cast<int>(scene.integer("twofluid.cells"));
  p.dilute_floor = scene.number("twofluid.dilute_floor");
  if (p.boundary == Boundary::piston && scene.has_section("base"))
    p.piston = {scene.number("base.amplitude"), scene.number("base.frequency")};
  r.uniform_solid_fraction = uniform_solid_fraction(p.suspension, p.closures, p.superficial_velocity);
  const double depth = scene.has("channel.depth") ? scene.number("channel.depth") : p.suspension.particle_diameter;
  r.solid_height = static_cast<double>(scene.integer("particles.count")) * p.suspension.particle_volume() /
                   (scene.number("channel.width") * depth);
  const double bed_height = r.solid_height / r.uniform_solid_fraction;
  if (scene.has("twofluid.length"))
    p.length = scene.number("twofluid.length");
  else
    p.length = p.boundary == Boundary::piston ? 2.0 * bed_height : 0.05;
  if (p.boundary == Boundary::piston && p.length < 1.2 * bed_height) {
    std::ostringstream m;
    m << scene.source() << ": twofluid.length = " << p.length
      << " m is too short: the bed would leave the domain. particles.count = "
      << scene.integer("particles.count") << " beads in the channel hold a solid height of "
      << r.solid_height << " m, a uniform bed of height " << bed_height << " m at phi0 = "
      << r.uniform_solid_fraction << "; allowed twofluid.length >= " << 1.2 * bed_height
      << " m (1.2 bed heights: room for the surface and the waves)";
    throw InputError(m.str());
  }
  IntegratorOptions& o = r.integrator;
  o.method = time_method_from_name(scene.string("twofluid.method"));
  o.relative_tolerance = scene.number("twofluid.relative_tolerance");
  o.absolute_tolerance = scene.number("twofluid.absolute_tolerance");
  r.end_time = scene.number("twofluid.end_time");
  r.output_interval = scene.number("twofluid.output_interval");
  r.probe_heights = scene.numbers("twofluid.probe_heights");
  r.initial_amplitude = scene.number("twofluid.initial_amplitude");
  r.initial_mode = static_cast<int>(scene.integer("twofluid.initial_mode"));
  if (r.uniform_solid_fraction + r.initial_amplitude >= p.closures.packing_fraction ||
      r.uniform_solid_fraction - r.initial_amplitude < 0.0) {
    std::ostringstream m;
    m << scene.source() << ": twofluid.initial_amplitude = " << r.initial_amplitude
      << " takes phi outside [0, closures.packing_fraction) around phi0 = " << r.uniform_solid_fraction
      << "; allowed [0, " << std::min(r.uniform_solid_fraction, p.closures.packing_fraction - r.uniform_solid_fraction) << ")";
    throw InputError(m.str());
  }
  return r;
}

std::vector<double> steady_bed(const TwoFluidColumn& unforced, double phi0, double solid_height,
                               const IntegratorOptions& options) {
  ColumnIntegrator in(unforced, unforced.bed_state(phi0, solid_height), 0.0, options);
  for (double t = 1.0; t <= 200.0; t += 1.0) {
    in.advance_to(t);
    double vmax = 0.0;
    for (int i = 0; i < unforced.cells(); ++i) vmax = std::max(vmax, std::abs(in.state()[2 * i + 1]));
    if (vmax < 1e-8) break;
  }
  return in.state_copy();
}

std::vector<double> initial_state(const TwoFluidColumn& column, const TwoFluidRun& run) {
  if (column.parameters().boundary == Boundary::periodic)
    return column.cosine_state(run.uniform_solid_fraction, run.initial_amplitude, run.initial_mode);
  ColumnParameters still = column.parameters();
  still.piston = {};
  IntegratorOptions o = run.integrator;
  o.method = TimeMethod::cvode_bdf;
  return steady_bed(TwoFluidColumn(still), run.uniform_solid_fraction, run.solid_height, o);
}

std::pair<double, double> sample_column(const TwoFluidColumn& c, const double* y, double z) {
  const int n = c.cells();
  const double h = c.cell_width(), L = c.parameters().length;
  if (!(z >= 0.0 && z <= L)) return {kNaN, kNaN};
  const bool periodic = c.parameters().boundary == Boundary::periodic;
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

TwoFluidResult run_twofluid(const TwoFluidRun& run, const std::filesystem::path& out_dir,
                            const std::string& csv_header, const std::function<void(double)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  const TwoFluidColumn column(run.column);
  const std::vector<double> y0 = initial_state(column, run);
  const double volume0 = column.particle_volume(y0.data());
  ColumnIntegrator in(column, y0, 0.0, run.integrator);
  const PistonMotion& piston = run.column.piston;
  PendingFile fields(out_dir.empty() ? out_dir : out_dir / "fields.csv",
                     csv_header + "# time [s], height [m] above the mean piston position (lab frame), "
                                  "solid_fraction [-], particle_velocity [m/s] (lab frame)\n"
                                  "time,height,solid_fraction,particle_velocity\n");
  PendingFile probes(out_dir.empty() ? out_dir : out_dir / "probes.csv",
                     csv_header + "# time [s], probe_height [m] (lab frame), solid_fraction [-], "
                                  "particle_velocity [m/s] (lab frame)\n"
                                  "time,probe_height,solid_fraction,particle_velocity\n");
  TwoFluidResult result;
  auto write = [&](double t, const double* y) {
    const double zb = piston.position(t), vb = piston.velocity(t);
    if (fields.get()) {
      for (int i = 0; i < column.cells(); ++i) {
        const double height = column.cell_centre(i);
        const auto [phi, v] = sample_column(column, y, height - zb);
        std::fprintf(fields.get(), "%.6f,%.6e,%.9e,%.9e\n", t, height, phi, v + vb);
      }
      std::fputc('\n', fields.get());
    }
    if (probes.get())
      for (double hgt : run.probe_heights) {
        const auto [phi, v] = sample_column(column, y, hgt - zb);
        std::fprintf(probes.get(), "%.6f,%.6e,%.9e,%.9e\n", t, hgt, phi, v + vb);
      }
    ++result.outputs;
  };
  write(0.0, y0.data());
  const long n_out = std::lround(run.end_time / run.output_interval);
  for (long k = 1; k <= n_out; ++k) {
    const double t = std::min(k * run.output_interval, run.end_time);
    in.advance_to(t);
    if (run.column.boundary == Boundary::piston) {  // guard: the bed must not reach the lid
      const int top = column.cells() - std::max(1, column.cells() / 20);
      for (int i = top; i < column.cells(); ++i)
        if (in.state()[2 * i] > 1e-3) {
          std::ostringstream m;
          m << "twofluid: at t = " << t << " s the bed reaches the top 5 % of the domain (phi = "
            << in.state()[2 * i] << " at z = " << column.cell_centre(i)
            << " m): the bed would leave the domain; raise twofluid.length";
          throw NumericalError(m.str());
        }
    }
    write(t, in.state());
    if (progress) progress(t);
  }
  fields.commit();
  probes.commit();
  result.stats = in.stats();
  result.final_state = in.state_copy();
  result.particle_volume_drift = std::abs(column.particle_volume(in.state()) - volume0) / volume0;
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace voidwave
