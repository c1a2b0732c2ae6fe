#include "voidwave/stability/map.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/scene.hpp"

namespace voidwave::stability {
namespace {

[[noreturn]] void not_applicable(std::string_view origin, std::string_view key,
                                 std::string_view why) {
  throw InputError(std::string(origin) + ": " + std::string(key) +
                   " cannot be swept here: " + std::string(why));
}

void refresh_derived(LocalInputs& in) {
  if (auto* rz = std::get_if<RichardsonZakiDrag>(&in.closures.drag)) {
    const Suspension& s = in.suspension;
    require_representable(s);  // before the terminal velocity's Newton iteration
    rz->terminal_velocity = difelice_terminal_velocity(s);
    if (in.derived_richardson_zaki_exponent)
      rz->exponent = richardson_zaki_exponent(s.fluid_density * s.particle_diameter *
                                              rz->terminal_velocity / s.fluid_viscosity);
  }
}

}  // namespace

LocalInputs local_inputs_from_scene(const Scene& scene) {
  LocalInputs in;
  in.suspension = suspension_from_scene(scene);
  in.closures = twofluid::closures_from_scene(scene, in.suspension);
  in.superficial_velocity = scene.number("fluid.superficial_velocity");
  in.forcing_frequency = scene.has_section("base") ? scene.number("base.frequency")
                                                   : std::numeric_limits<double>::quiet_NaN();
  in.derived_richardson_zaki_exponent = !scene.has("closures.richardson_zaki_exponent");
  return in;
}

void set_number(LocalInputs& in, std::string_view key, double value, std::string_view origin) {
  check_number(key, value, origin);
  twofluid::Closures& c = in.closures;
  if (key == "particles.diameter") {
    in.suspension.particle_diameter = value;
  } else if (key == "particles.density") {
    in.suspension.particle_density = value;
  } else if (key == "fluid.density") {
    in.suspension.fluid_density = value;
  } else if (key == "fluid.viscosity") {
    in.suspension.fluid_viscosity = value;
  } else if (key == "fluid.superficial_velocity") {
    in.superficial_velocity = value;
  } else if (key == "base.frequency") {
    in.forcing_frequency = value;
  } else if (key == "closures.added_mass") {
    c.added_mass = value;
  } else if (key == "closures.packing_fraction") {
    c.packing_fraction = value;
    std::visit(
        [&](auto& p) {
          if constexpr (requires { p.packing; }) p.packing = value;
          if constexpr (requires { p.kinetic.packing; })
            p.kinetic.packing = p.contact.packing = value;
        },
        c.particle_pressure);
    std::visit(
        [&](auto& mu) {
          if constexpr (requires { mu.packing; }) mu.packing = value;
        },
        c.particle_viscosity);
  } else if (key == "closures.richardson_zaki_exponent") {
    auto* rz = std::get_if<RichardsonZakiDrag>(&c.drag);
    if (!rz) not_applicable(origin, key, "closures.drag is not \"richardson-zaki\"");
    rz->exponent = value;
    in.derived_richardson_zaki_exponent = false;
  } else if (key == "closures.particle_pressure.slope") {
    auto* p = std::get_if<twofluid::LinearPressure>(&c.particle_pressure);
    if (!p) not_applicable(origin, key, "closures.particle_pressure.model is not \"linear\"");
    p->slope = value;
  } else if (key == "closures.particle_pressure.scale" ||
             key == "closures.particle_pressure.exponent") {
    twofluid::KineticPressure* k = nullptr;
    if (auto* p = std::get_if<twofluid::KineticPressure>(&c.particle_pressure)) k = p;
    if (auto* p = std::get_if<twofluid::KineticContactPressure>(&c.particle_pressure))
      k = &p->kinetic;
    if (!k) not_applicable(origin, key, "closures.particle_pressure.model has no kinetic part");
    (key.ends_with("scale") ? k->scale : k->exponent) = value;
  } else if (key == "closures.particle_pressure.contact_scale") {
    twofluid::ContactPressure* k = nullptr;
    if (auto* p = std::get_if<twofluid::ContactPressure>(&c.particle_pressure)) k = p;
    if (auto* p = std::get_if<twofluid::KineticContactPressure>(&c.particle_pressure))
      k = &p->contact;
    if (!k) not_applicable(origin, key, "closures.particle_pressure.model has no contact part");
    k->contact_scale = value;
  } else if (key == "closures.particle_viscosity.value") {
    std::visit([&](auto& mu) { mu.value = value; }, c.particle_viscosity);
  } else if (key == "closures.particle_viscosity.exponent") {
    auto* mu = std::get_if<twofluid::DivergentViscosity>(&c.particle_viscosity);
    if (!mu) not_applicable(origin, key, "closures.particle_viscosity.model is not \"divergent\"");
    mu->exponent = value;
  } else {
    not_applicable(origin, key,
                   "the local analysis does not read it (sweepable: particles.diameter, "
                   "particles.density, fluid.*, base.frequency, numeric closures.* keys)");
  }
  if (key.starts_with("particles.") || key.starts_with("fluid.")) refresh_derived(in);
}

MapAxis parse_map_axis(std::string_view spec, std::string_view flag) {
  const std::string origin = std::string(flag) + " " + std::string(spec);
  const std::size_t eq = spec.find('=');
  const std::size_t c1 = spec.find(':', eq == spec.npos ? 0 : eq);
  const std::size_t c2 = c1 == spec.npos ? spec.npos : spec.find(':', c1 + 1);
  if (eq == spec.npos || c1 == spec.npos || c2 == spec.npos)
    throw InputError(origin +
                     ": expected KEY=LO:HI:N, e.g. fluid.superficial_velocity=0.012:0.06:50");
  MapAxis axis;
  axis.key = std::string(spec.substr(0, eq));
  try {
    std::size_t used = 0;
    const std::string lo(spec.substr(eq + 1, c1 - eq - 1)), hi(spec.substr(c1 + 1, c2 - c1 - 1)),
        n(spec.substr(c2 + 1));
    axis.lo = std::stod(lo, &used);
    if (used != lo.size()) throw std::invalid_argument(lo);
    axis.hi = std::stod(hi, &used);
    if (used != hi.size()) throw std::invalid_argument(hi);
    axis.count = std::stoi(n, &used);
    if (used != n.size()) throw std::invalid_argument(n);
  } catch (const std::logic_error&) {
    throw InputError(origin + ": LO and HI must be numbers and N an integer (KEY=LO:HI:N)");
  }
  if (axis.count < 1 || axis.count > 100000)
    throw InputError(origin + ": N = " + std::to_string(axis.count) +
                     " is out of range: allowed [1, 100000]");
  check_number(axis.key, axis.lo, origin);  // ranges are intervals: endpoints suffice
  check_number(axis.key, axis.hi, origin);
  return axis;
}

MapPoint evaluate_map_point(LocalInputs in, const MapAxis& x, int i, const MapAxis& y, int j) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  MapPoint p{x.value(i), y.value(j), kNoUniformState, nan, nan, nan, nan, nan, nan};
  UniformBed bed;
  try {
    set_number(in, x.key, p.x, "--x");  // the keys apply (stability_map checked them first)
    set_number(in, y.key, p.y, "--y");
    bed = uniform_bed(in.suspension, in.closures, in.superficial_velocity);
  } catch (const InputError&) {
    // U outside (U_mf, V_t): no uniformly fluidized state at this point (or beads and flow
    // outside what the drag law can evaluate, require_representable / require_computable)
    return p;
  }
  p.solid_fraction = bed.solid_fraction;
  const LocalDispersion d(bed);
  const Classification cls = d.classify();
  p.classification = static_cast<int>(cls);
  const double wallis = d.wallis_threshold();
  p.wallis_margin = (wallis - bed.pressure_slope) / wallis;
  if (cls == Classification::ill_posed) return p;
  if (cls != Classification::stable) p.absolute_growth_rate = d.absolute_mode().frequency.imag();
  if (std::isfinite(in.forcing_frequency)) {
    const double omega = 2.0 * std::numbers::pi * in.forcing_frequency;
    const SpatialMode m = d.downstream_wavenumber(omega);
    p.wavenumber = m.wavenumber.real();
    p.spatial_growth_rate = m.spatial_growth_rate();
    p.phase_speed = omega / m.wavenumber.real();
  }
  return p;
}

void require_map_fits(const MapAxis& x, const MapAxis& y, double memory_limit_bytes) {
  const double points = static_cast<double>(x.count) * static_cast<double>(y.count);
  const double bytes = points * kMapBytesPerPoint;
  const bool too_many = points > kMapMaxPoints;
  const bool too_big = memory_limit_bytes > 0.0 && bytes > memory_limit_bytes;
  if (!too_many && !too_big) return;
  constexpr double GiB = 1024.0 * 1024.0 * 1024.0;
  std::ostringstream m;
  m << std::setprecision(3) << "stability map: --x " << x.key << " (" << x.count
    << " values) x --y " << y.key << " (" << y.count << " values) = " << points
    << " points would need ~" << bytes / GiB << " GiB of memory (" << kMapBytesPerPoint
    << " B a point: the results and map.csv, " << points * kMapCsvBytesPerPoint / GiB
    << " GiB on disk) and ~";
  const double core_seconds = points / kMapPointsPerCoreSecond;
  if (core_seconds < 3600.0)
    m << core_seconds << " core-seconds";
  else
    m << core_seconds / 3600.0 << " core-hours";
  m << "; the limit is " << kMapMaxPoints << " points";
  if (memory_limit_bytes > 0.0)
    m << " and " << memory_limit_bytes / GiB << " GiB of memory (half the physical memory)";
  m << "; use fewer points (a smaller N in KEY=LO:HI:N, e.g. " << std::min(x.count, 3000) << " x "
    << std::min(y.count, 3000) << ")";
  throw InputError(m.str());
}

MapResult compute_map(const LocalInputs& base, const MapAxis& x, const MapAxis& y) {
  require_map_fits(x, y, 0.5 * physical_memory_bytes());
  MapResult r;
  r.points.resize(static_cast<std::size_t>(x.count) * y.count);
  const auto t0 = std::chrono::steady_clock::now();
  int threads = 1;
  std::exception_ptr error;
#pragma omp parallel
  {
#pragma omp single
    threads = omp_get_num_threads();
#pragma omp for schedule(dynamic, 64)
    for (long n = 0; n < static_cast<long>(r.points.size()); ++n) {
      const int i = static_cast<int>(n / y.count), j = static_cast<int>(n % y.count);
      // An exception must not leave the parallel region (std::terminate): keep the first,
      // rethrow it after the loop.
      try {
        r.points[n] = evaluate_map_point(base, x, i, y, j);
      } catch (...) {
#pragma omp critical(voidwave_map_error)
        if (!error) error = std::current_exception();
      }
    }
  }
  if (error) std::rethrow_exception(error);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.threads = threads;
  return r;
}

std::string map_csv(const MapResult& r, const MapAxis& x, const MapAxis& y, const Scene& scene) {
  std::ostringstream s;
  auto unit = [](const std::string& key) { return std::string(find_key(key)->unit); };
  s << "# voidwave stability map (PHYSICS.md §6)\n"
    << "# scene: " << scene.source() << " (hash " << scene.hash() << ")\n"
    << "# x: " << x.key << " [" << unit(x.key) << "], " << x.count << " values in [" << x.lo << ", "
    << x.hi << "]\n"
    << "# y: " << y.key << " [" << unit(y.key) << "], " << y.count << " values in [" << y.lo << ", "
    << y.hi << "]\n"
    << "# classification: 0 stable, 1 convective, 2 absolute, 3 ill-posed (not hyperbolic), "
       "4 no uniform state (U outside (U_mf, V_t))\n"
    << "# units: solid_fraction [-], wavenumber [1/m], spatial_growth_rate [1/m] (-Im k+ at "
       "base.frequency), phase_speed [m/s], absolute_growth_rate [1/s], wallis_margin [-]\n"
    << "# a blank line separates x rows (gnuplot grid order); NaN: not defined there\n"
    << "x,y,classification,solid_fraction,wavenumber,spatial_growth_rate,phase_speed,"
       "absolute_growth_rate,wallis_margin\n";
  s << std::setprecision(9);
  for (int i = 0; i < x.count; ++i) {
    for (int j = 0; j < y.count; ++j) {
      const MapPoint& p = r.points[static_cast<std::size_t>(i) * y.count + j];
      s << p.x << ',' << p.y << ',' << p.classification << ',' << p.solid_fraction << ','
        << p.wavenumber << ',' << p.spatial_growth_rate << ',' << p.phase_speed << ','
        << p.absolute_growth_rate << ',' << p.wallis_margin << '\n';
    }
    s << '\n';
  }
  return s.str();
}

namespace {
std::array<int, 5> classification_counts(const MapResult& r) {
  std::array<int, 5> counts{};
  for (const MapPoint& p : r.points) ++counts[static_cast<std::size_t>(p.classification)];
  return counts;
}
}  // namespace

nlohmann::json to_json(const MapResult& r, const std::string& csv) {
  const std::array<int, 5> counts = classification_counts(r);
  const double rate = static_cast<double>(r.points.size()) / r.seconds;
  return {{"command", "stability map"},
          {"csv", csv},
          {"points", r.points.size()},
          {"seconds", r.seconds},
          {"threads", r.threads},
          {"points_per_second", rate},
          {"points_per_second_per_core", rate / r.threads},
          {"counts",
           {{"stable", counts[0]},
            {"convective", counts[1]},
            {"absolute", counts[2]},
            {"ill-posed", counts[3]},
            {"no uniform state", counts[4]}}}};
}

std::string text_summary(const MapResult& r, const std::string& csv) {
  const std::array<int, 5> c = classification_counts(r);
  std::ostringstream s;
  s << "wrote " << csv << ": " << c[0] << " stable, " << c[1] << " convective, " << c[2]
    << " absolute, " << c[3] << " ill-posed, " << c[4] << " without a uniform state\n";
  return s.str();
}

}  // namespace voidwave::stability
