// TwoFluidRun from a scene and the checks before any work (run.hpp).
#include "voidwave/common/scene.hpp"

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

#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/twofluid/run.hpp"

namespace voidwave::twofluid {

namespace {

// The domain a continuum model can resolve, refused up front otherwise (each found by
// tests/stress): enough beads across the bed or the period, a dilute floor above a piston
// bed, room above it.
void require_resolvable_domain(const Scene& scene, const TwoFluidRun& r, double bed_height) {
  const ColumnParameters& p = r.column;
  // A continuum model of the bed needs many beads across it (the seed's is 150 d tall);
  // below 10 d the 1D model is outside its validity, and its start-up fails (found by the
  // stress tester: a 4.6 d bed on 12 cells, CVODE flag -3 at its surface).
  if (p.boundary == Boundary::piston && bed_height < 10.0 * p.suspension.particle_diameter) {
    std::ostringstream m;
    m << scene.source() << ": the uniform bed would be " << bed_height << " m tall, "
      << bed_height / p.suspension.particle_diameter
      << " bead diameters (particles.count = " << scene.integer("particles.count")
      << " beads of particles.diameter = " << p.suspension.particle_diameter
      << " m in channel.width x channel.depth, at phi0 = " << r.uniform_solid_fraction
      << "): a continuum model needs at least 10; raise particles.count or narrow the channel";
    throw InputError(m.str());
  }
  // The same for a periodic column's length, its longest wave (found by the stress tester:
  // twofluid.length = 5e-324 m gave cells of zero width and a NaN state at t = 0).
  if (p.boundary == Boundary::periodic && p.length < 10.0 * p.suspension.particle_diameter) {
    std::ostringstream m;
    m << scene.source() << ": twofluid.length = " << p.length << " m is "
      << p.length / p.suspension.particle_diameter
      << " bead diameters (particles.diameter = " << p.suspension.particle_diameter
      << " m): a periodic column's length is its longest wave, and "
      << "a continuum model needs at least 10 beads across it; allowed twofluid.length >= "
      << 10.0 * p.suspension.particle_diameter << " m";
    throw InputError(m.str());
  }
  // Above a piston bed phi = 0: the forces per particle divide by phi + dilute_floor, and
  // with no floor the empty cells' particle velocity is 0/0 (found by the stress tester:
  // CVODE flag -9 at t = 0).
  if (p.boundary == Boundary::piston && !(p.dilute_floor > 0.0))
    throw InputError(
        scene.source() +
        ": twofluid.dilute_floor = 0 on a piston bed: the particle "
        "velocity of the empty cells above the bed is undefined (the forces per particle "
        "divide by phi + dilute_floor); allowed (0, 0.01], default 1e-6 (0 only with "
        "twofluid.boundary = \"periodic\")");
  if (p.boundary == Boundary::piston && p.length < 1.2 * bed_height) {
    std::ostringstream m;
    m << scene.source() << ": twofluid.length = " << p.length
      << " m is too short: the bed would leave the domain. particles.count = "
      << scene.integer("particles.count") << " beads in the channel hold a solid height of "
      << r.solid_height << " m, a uniform bed of height " << bed_height
      << " m at phi0 = " << r.uniform_solid_fraction
      << "; allowed twofluid.length >= " << 1.2 * bed_height
      << " m (1.2 bed heights: room for the surface and the waves)";
    throw InputError(m.str());
  }
}

}  // namespace

TwoFluidRun twofluid_run_from_scene(const Scene& scene) {
  TwoFluidRun r;
  ColumnParameters& p = r.column;
  p.suspension = suspension_from_scene(scene);
  p.closures = closures_from_scene(scene, p.suspension);
  p.superficial_velocity = scene.number("fluid.superficial_velocity");
  p.boundary =
      scene.string("twofluid.boundary") == "periodic" ? Boundary::periodic : Boundary::piston;
  p.scheme = scheme_from_name(scene.string("twofluid.scheme"));
  // Central point values of phi at the faces are not bounded: at the free surface of a
  // piston bed (phi0 ~ 0.43 below, phi ~ 0 above) the mass flux pulls phi below zero in
  // the first microseconds (measured on the seed bed, central2 and central4 on 64 to 1024
  // cells: CVODE stops at t = 3e-6 to 1e-5 s with phi at -1e-8 in the first cell above the
  // bed, in the steady-bed start-up). Refused before any work.
  if (p.boundary == Boundary::piston && p.scheme != Scheme::muscl)
    throw InputError(
        scene.source() + ": twofluid.scheme = \"" + std::string(to_string(p.scheme)) +
        "\": central schemes are not bounded at the free surface of a piston bed (phi -> 0 "
        "above it); use twofluid.scheme = \"muscl\", or twofluid.boundary = \"periodic\"");
  p.cells = static_cast<int>(scene.integer("twofluid.cells"));
  p.dilute_floor = scene.number("twofluid.dilute_floor");
  if (p.boundary == Boundary::piston) p.piston = piston_from_scene(scene);
  r.uniform_solid_fraction =
      uniform_solid_fraction(p.suspension, p.closures, p.superficial_velocity);
  const double depth =
      scene.has("channel.depth") ? scene.number("channel.depth") : p.suspension.particle_diameter;
  r.solid_height = static_cast<double>(scene.integer("particles.count")) *
                   p.suspension.particle_volume() / (scene.number("channel.width") * depth);
  const double bed_height = r.solid_height / r.uniform_solid_fraction;
  if (!std::isfinite(bed_height) || !(r.solid_height > 0.0)) {  // found by tests/stress
    std::ostringstream m;
    m << scene.source() << ": particles.count = " << scene.integer("particles.count")
      << " beads in channel.width x depth = " << scene.number("channel.width") << " x " << depth
      << " m give a solid height of " << r.solid_height
      << " m, beyond double precision; use a physical channel";
    throw InputError(m.str());
  }
  if (scene.has("twofluid.length"))
    p.length = scene.number("twofluid.length");
  else
    p.length = p.boundary == Boundary::piston ? 2.0 * bed_height : 0.05;
  require_resolvable_domain(scene, r, bed_height);
  IntegratorOptions& o = r.integrator;
  o.method = time_method_from_name(scene.string("twofluid.method"));
  o.relative_tolerance = scene.number("twofluid.relative_tolerance");
  o.absolute_tolerance = scene.number("twofluid.absolute_tolerance");
  if (scene.has("twofluid.fixed_step")) o.fixed_step = scene.number("twofluid.fixed_step");
  r.end_time = scene.number("twofluid.end_time");
  r.output_interval = scene.number("twofluid.output_interval");
  r.checkpoint_interval = scene.number("twofluid.checkpoint_interval");
  // Outputs at k output_interval up to end_time, checkpoints at output times: both must
  // be whole multiples (to 1e-9 relative, decimal inputs such as 0.1 / 0.01 are inexact).
  // InputError unless twofluid.KEY = x is n twofluid.output_interval, n >= 1.
  const auto require_whole_multiple = [&](const char* key, double x, const char* why,
                                          const char* allowed) {
    const double ratio = x / r.output_interval;
    if (std::round(ratio) >= 1.0 && std::abs(ratio - std::round(ratio)) <= 1e-9 * ratio) return;
    std::ostringstream m;
    m << scene.source() << ": twofluid." << key << " = " << x
      << " s is not a whole number of twofluid.output_interval = " << r.output_interval << " s ("
      << why << "); allowed: " << allowed;
    throw InputError(m.str());
  };
  require_whole_multiple("end_time", r.end_time,
                         "outputs are at multiples of the interval up to the end",
                         "end_time = n output_interval, n >= 1");
  if (r.checkpoint_interval > 0.0)
    require_whole_multiple("checkpoint_interval", r.checkpoint_interval,
                           "checkpoints are taken at output times",
                           "0 (none) or n output_interval, n >= 1");
  r.probe_heights = scene.numbers("twofluid.probe_heights");
  // A probe samples the column (lab frame) at every output. On a piston bed it must lie in
  // the column whatever the piston's position, [A, L - A] (outside, its rows would be NaN);
  // a periodic column has no outside (sample_column reads z modulo L).
  if (p.boundary == Boundary::piston) {
    const double a = p.piston.amplitude;
    // The default [0.05] on a column too short for it (a small bed): half the bed height.
    if (r.probe_heights == std::vector<double>{0.05} && !(0.05 >= a && 0.05 <= p.length - a))
      r.probe_heights = {std::max(a, 0.5 * bed_height)};
    for (double z : r.probe_heights)
      if (!(z >= a && z <= p.length - a)) {
        std::ostringstream m;
        m << scene.source() << ": twofluid.probe_heights holds " << z
          << " m, outside the column: the allowed range is [" << a << ", " << p.length - a
          << "] m (base.amplitude to twofluid.length - base.amplitude: the probe stays in the "
             "column as the piston moves)";
        throw InputError(m.str());
      }
  }
  r.initial_amplitude = scene.number("twofluid.initial_amplitude");
  r.initial_mode = static_cast<int>(scene.integer("twofluid.initial_mode"));
  if (r.uniform_solid_fraction + r.initial_amplitude >= p.closures.packing_fraction ||
      r.uniform_solid_fraction - r.initial_amplitude < 0.0) {
    std::ostringstream m;
    m << scene.source() << ": twofluid.initial_amplitude = " << r.initial_amplitude
      << " takes phi outside [0, closures.packing_fraction) around phi0 = "
      << r.uniform_solid_fraction << "; allowed [0, "
      << std::min(r.uniform_solid_fraction, p.closures.packing_fraction - r.uniform_solid_fraction)
      << ")";
    throw InputError(m.str());
  }
  r.source = scene.source();
  require_stable_fixed_step(r, scene.source());
  require_resolvable_rates(r, scene.source());
  return r;
}

void require_outputs_fit_in_memory(const TwoFluidRun& run, const std::string& source) {
  constexpr double kRowBytes = 2.0 * 56.0, GiB = 1024.0 * 1024.0 * 1024.0;
  const double outputs = std::floor(run.end_time / run.output_interval + 0.5) + 1.0;
  const double rows =
      outputs * (run.column.cells + 1.0 + static_cast<double>(run.probe_heights.size()));
  const double bytes = 16e6 + kRowBytes * rows, limit = 0.5 * physical_memory_bytes();
  if (limit <= 0.0 || bytes <= limit) return;
  std::ostringstream m;
  m << std::setprecision(3) << source
    << ": twofluid.end_time / twofluid.output_interval = " << outputs - 1.0
    << " outputs of twofluid.cells = " << run.column.cells << " rows each (" << rows
    << " rows of fields.csv and probes.csv, held in memory until the run ends) would need ~"
    << bytes / GiB << " GiB (" << kRowBytes << " B a row, measured upper bound); the limit is "
    << limit / GiB
    << " GiB (half the physical memory); use a longer twofluid.output_interval, a shorter "
       "twofluid.end_time or fewer cells";
  throw InputError(m.str());
}

}  // namespace voidwave::twofluid
