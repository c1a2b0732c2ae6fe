#include "voidwave/dem/scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "voidwave/common/drag.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/dem/errors.hpp"

namespace voidwave::dem {
namespace {

[[noreturn]] void fail(const Scene& scene, const std::string& message) {
  throw InputError(scene.source() + ": " + message);
}

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

// Peak memory of a run [B], an upper bound from the max RSS of `voidwave dem` (settle off,
// 1 ms run) on this code: 12-16 MB of program and buffers; 386 B a bead (20.2 MB at 20 000
// beads, 43.4 MB at 80 000: arrays, contact histories, neighbour lists), taken as 450 B;
// 9 B a cell of the neighbour grid (a 100 m container), taken as 16 B a d x d cell; 546 B a
// fluid cell (15.6 MB at 6 400 cells, 47.0 MB at 64 000), taken as 600 B. The CSV rows are
// held until the run ends (run.cpp): an energies and a contacts row of 175 and 118 B each
// statistics_interval, a fields row of ~47 B per slab and a fluid.csv row of ~41 B per
// fluid row each field_interval (measured), taken with the strings' overhead as 400 B a
// statistics output and 100 B a row.
constexpr double kBaseBytes = 16e6, kBytesPerParticle = 450.0, kBytesPerNeighbourCell = 16.0,
                 kBytesPerFluidCell = 600.0, kBytesPerStatistics = 400.0, kBytesPerFieldRow = 100.0;

struct MemoryEstimate {
  double beads = 0.0, neighbour_cells = 0.0, fluid_cells = 0.0, statistics = 0.0, field_rows = 0.0;
  double bytes() const {
    return kBaseBytes + kBytesPerParticle * beads + kBytesPerNeighbourCell * neighbour_cells +
           kBytesPerFluidCell * fluid_cells + kBytesPerStatistics * statistics +
           kBytesPerFieldRow * field_rows;
  }
};

MemoryEstimate memory_estimate(const DemScene& s) {
  const DemParameters& p = s.parameters;
  const double d = p.particles.diameter;
  MemoryEstimate m;
  m.beads = static_cast<double>(s.count);
  m.neighbour_cells = std::ceil(p.container.width / d) * std::ceil(p.container.height / d);
  double fluid_rows = 0.0;
  if (s.fluid) {
    const double h = s.coupling.cell_height > 0.0 ? s.coupling.cell_height : s.coupling.cell_size;
    fluid_rows = std::ceil(p.container.height / h);
    m.fluid_cells = std::ceil(p.container.width / s.coupling.cell_size) * fluid_rows;
  }
  if (s.statistics_interval > 0.0)
    m.statistics = std::floor(s.duration / s.statistics_interval) + 2.0;
  if (s.field_interval > 0.0)
    m.field_rows = (std::floor(s.duration / s.field_interval) + 2.0) *
                   (std::ceil(p.container.height / s.field_slab) + fluid_rows);
  return m;
}

// Refuses, before any work, a bed whose memory estimate exceeds half the physical memory.
void require_fits_in_memory(const Scene& scene, const DemScene& s) {
  const double limit = 0.5 * physical_memory_bytes();
  const MemoryEstimate m = memory_estimate(s);
  if (limit <= 0.0 || m.bytes() <= limit) return;
  constexpr double GiB = 1024.0 * 1024.0 * 1024.0;
  std::ostringstream o;
  o.precision(3);
  o << "particles.count = " << s.count << " in a " << number_text(s.parameters.container.width)
    << " x " << number_text(s.parameters.container.height) << " m container";
  if (s.fluid) o << " with " << m.fluid_cells << " fluid cells";
  o << ", " << m.statistics << " statistics rows and " << m.field_rows
    << " field rows (dem.duration / dem.statistics_interval, dem.field_interval)";
  o << " would need ~" << m.bytes() / GiB << " GiB of memory (" << kBytesPerParticle
    << " B a bead, " << kBytesPerFluidCell << " B a fluid cell, " << kBytesPerNeighbourCell
    << " B a d x d neighbour cell, " << kBytesPerStatistics << " B a statistics output, "
    << kBytesPerFieldRow << " B a field row: measured upper bounds); the limit is " << limit / GiB
    << " GiB (half the physical memory); use fewer beads (at most ~"
    << std::floor(std::max(0.0, limit - (m.bytes() - kBytesPerParticle * m.beads)) /
                  kBytesPerParticle)
    << " here), a lower dem.container_height, larger fluid cells or longer output intervals";
  fail(scene, o.str());
}

// Contact law: k_n or t_c (PHYSICS.md §2), not both.
void read_contact_law(const Scene& scene, DemParameters& p) {
  const bool has_tc = scene.has("dem.collision_time"), has_kn = scene.has("dem.normal_stiffness");
  if (has_tc && has_kn)
    fail(scene,
         "dem.collision_time = " + number_text(scene.number("dem.collision_time")) +
             " s and dem.normal_stiffness = " + number_text(scene.number("dem.normal_stiffness")) +
             " N/m are both given, but each fixes the other (t_c = sqrt(pi^2 + ln^2 e) "
             "sqrt(m_eff/k_n)); give one of them");
  p.contact.collision_time = has_tc ? scene.number("dem.collision_time") : 0.0;
  p.contact.normal_stiffness =
      has_kn ? scene.number("dem.normal_stiffness") : (has_tc ? 0.0 : 1000.0);
  p.contact.restitution = scene.number("dem.restitution");
  p.contact.friction_coefficient = scene.number("dem.friction_coefficient");
  p.contact.cohesion = scene.number("dem.cohesion");
  p.contact.tangential_stiffness_ratio = scene.number("dem.tangential_stiffness_ratio");
  p.contact.tangential_damping_ratio = scene.number("dem.tangential_damping_ratio");
}

// The DEM time step: dt or t_c/dt, not both.
void read_integration(const Scene& scene, DemParameters& p) {
  const bool has_dt = scene.has("dem.time_step"), has_n = scene.has("dem.steps_per_collision");
  if (has_dt && has_n)
    fail(scene, "dem.time_step = " + number_text(scene.number("dem.time_step")) +
                    " s and dem.steps_per_collision = " +
                    number_text(scene.number("dem.steps_per_collision")) +
                    " are both given, but each fixes the other (dt = t_c / N); give one of them");
  if (has_n && scene.number("dem.steps_per_collision") < 8.0)
    fail(scene,
         "dem.steps_per_collision = " + number_text(scene.number("dem.steps_per_collision")) +
             ": t_c / dt below 8 does not resolve the contact; use >= 20 (PHYSICS.md §2)");
  p.integration.time_step = has_dt ? scene.number("dem.time_step") : 0.0;
  p.integration.steps_per_collision =
      has_n ? scene.number("dem.steps_per_collision") : IntegrationParameters{}.steps_per_collision;
  p.integration.neighbour_skin = scene.number("dem.neighbour_skin");
  p.integration.initial_overlap_tolerance = scene.number("dem.initial_overlap_tolerance");
}

// The initial particles: a loose lattice, a random insertion or a LAMMPS data file.
void read_initial_condition(const Scene& scene, DemScene& s) {
  const DemParameters& p = s.parameters;
  const double d = p.particles.diameter;
  s.count = scene.integer("particles.count");
  const std::string ic = scene.string("dem.initial_condition");
  const double r = 0.5 * d;
  if (ic == "lattice") {
    s.initial_condition = InitialCondition::lattice;
    s.lattice.count = s.count;
    s.lattice.pitch = scene.number("dem.lattice_spacing") * d;
    s.lattice.first_x = 0.5 * s.lattice.pitch;
    s.lattice.first_z = 0.5 * s.lattice.pitch;
    s.lattice.jitter = scene.number("dem.lattice_jitter") * d;
    // floor(width / pitch), robust to the quotient landing a rounding error below an integer.
    s.lattice.columns = scene.has("dem.lattice_columns")
                            ? scene.integer("dem.lattice_columns")
                            : static_cast<std::int64_t>(
                                  std::floor(p.container.width / s.lattice.pitch * (1.0 + 1e-12)));
    if (s.lattice.columns < 1)
      fail(scene, "the lattice pitch dem.lattice_spacing * d = " + number_text(s.lattice.pitch) +
                      " m is wider than channel.width = " + number_text(p.container.width) + " m");
    s.lattice.seed = static_cast<std::uint32_t>(scene.integer("dem.seed"));
  } else if (ic == "random") {
    s.initial_condition = InitialCondition::random;
    s.insertion.count = s.count;
    s.insertion.diameter = d;
    s.insertion.x_min = r;
    s.insertion.x_max = p.container.width - r;
    s.insertion.z_min = r;
    s.insertion.z_max = scene.has("dem.insertion_height") ? scene.number("dem.insertion_height")
                                                          : p.container.height - r;
    if (s.insertion.z_max > p.container.height || s.insertion.z_max < r)
      fail(scene, "dem.insertion_height = " + number_text(s.insertion.z_max) +
                      " m must lie between d/2 and dem.container_height = " +
                      number_text(p.container.height) + " m");
    s.insertion.gap = scene.number("dem.insertion_gap") * d;
    s.insertion.seed = static_cast<std::uint64_t>(scene.integer("dem.seed"));
  } else {
    s.initial_condition = InitialCondition::file;
    s.initial_file = scene.string("dem.initial_file");
  }
}

// The settle phase, the run length and the outputs' intervals.
void read_run_and_outputs(const Scene& scene, DemScene& s) {
  // The scene keys that are one DemScene number each (their ranges: the schema's,
  // common/schema/dem.toml).
  static constexpr std::pair<const char*, double DemScene::*> kNumbers[] = {
      {"dem.settle_kinetic_energy", &DemScene::settle_kinetic_energy},
      {"dem.settle_check_interval", &DemScene::settle_check_interval},
      {"dem.settle_max_time", &DemScene::settle_max_time},
      {"dem.duration", &DemScene::duration},
      {"dem.snapshot_interval", &DemScene::snapshot_interval},
      {"dem.statistics_interval", &DemScene::statistics_interval},
      {"dem.png_interval", &DemScene::png_interval},
      {"dem.checkpoint_interval", &DemScene::checkpoint_interval},
      {"dem.field_interval", &DemScene::field_interval},
      {"dem.field_slab", &DemScene::field_slab},
      {"dem.probe_thickness", &DemScene::probe_thickness}};
  for (const auto& [key, member] : kNumbers) s.*member = scene.number(key);
  s.settle = scene.boolean("dem.settle");
  s.probe_heights = scene.numbers("dem.probe_heights");
  s.slab_depth = scene.has("channel.depth") ? scene.number("channel.depth")
                                            : scene.number("particles.diameter");
}

// CFD-DEM ([fluid]): the fluid, its grid and kernel, the optional forces, checked against
// the bed.
void read_fluid(const Scene& scene, DemScene& s) {
  const DemParameters& p = s.parameters;
  const double d = p.particles.diameter;
  CouplingRequest& c = s.coupling;
  c.fluid = suspension_from_scene(scene);  // the beads sink; the drag law is representable
  c.superficial_velocity = scene.number("fluid.superficial_velocity");
  c.cell_size = scene.has("fluid.cell_size") ? scene.number("fluid.cell_size") : 2.5 * d;
  c.cell_height = scene.has("fluid.cell_height") ? scene.number("fluid.cell_height") : 0.0;
  c.exact_face_voidage = scene.string("fluid.face_voidage") == "exact";
  c.mapped_voidage = scene.string("fluid.voidage") == "mapped";
  c.smoothing_width =
      scene.has("fluid.smoothing_width") ? scene.number("fluid.smoothing_width") : 2.0 * d;
  c.fluid_time_step = scene.number("fluid.time_step");
  c.side_walls = scene.string("fluid.side_walls") == "free_slip" ? SideWallCondition::free_slip
                                                                 : SideWallCondition::no_slip;
  c.slab_depth = s.slab_depth;
  c.added_mass = scene.number("closures.added_mass");  // the C the 1D models use too
  c.saffman_lift = scene.boolean("fluid.saffman_lift");
  c.incremental_projection = scene.string("fluid.projection") == "incremental";
  c.accessible_wall_kernel = scene.string("fluid.wall_kernel") == "accessible";
  s.fluidize_time = scene.number("dem.fluidize_time");
  if (c.cell_size < d)
    fail(scene, "fluid.cell_size = " + number_text(c.cell_size) +
                    " m is smaller than a bead (particles.diameter = " + number_text(d) +
                    " m): an unresolved CFD-DEM cell must hold particles; use >= 2-3 d "
                    "(PHYSICS.md §4; absent: 2.5 d)");
  if (c.cell_size > 0.5 * p.container.width)
    fail(scene, "fluid.cell_size = " + number_text(c.cell_size) +
                    " m leaves fewer than 2 cells "
                    "across channel.width = " +
                    number_text(p.container.width) +
                    " m; the allowed range is [particles.diameter, channel.width / 2]");
  if (scene.has("fluid.cell_height") &&
      (c.cell_height < d || c.cell_height > 0.5 * p.container.height))
    fail(scene, "fluid.cell_height = " + number_text(c.cell_height) +
                    " m: the allowed range is [particles.diameter, dem.container_height / 2] = [" +
                    number_text(d) + ", " + number_text(0.5 * p.container.height) +
                    "] m (a cell holds beads; at least two rows of cells)");
  if (3.0 * c.smoothing_width > p.container.width)
    fail(scene, "fluid.smoothing_width = " + number_text(c.smoothing_width) +
                    " m: its kernel support 3 sigma exceeds channel.width = " +
                    number_text(p.container.width) +
                    " m; the allowed range is (0, channel.width / 3]");
  {
    const double bound =
        coupling_time_step_bound(particle_suspension(c.fluid, p.particles), c.superficial_velocity);
    if (c.fluid_time_step > bound)
      fail(scene, "fluid.time_step = " + number_text(c.fluid_time_step) +
                      " s exceeds the coupling stability bound of the explicit particle drag, "
                      "m_p/beta_p = " +
                      number_text(bound) +
                      " s (a packed bed, eps = 0.4, at the inflow slip, and a bead at its terminal "
                      "slip); the allowed range is (0, " +
                      number_text(bound) + "] s");
  }
}

// Step counters are int64 and times step * dt: at most 2^53 steps in a run.
void require_exact_step_numbers(const Scene& scene, const DemScene& s, double dt) {
  const double steps =
      ((s.settle ? s.settle_max_time : 0.0) + (s.fluid ? s.fluidize_time : 0.0) + s.duration) / dt;
  if (!(steps <= 9.007199254740992e15))
    fail(scene,
         "dem.settle_max_time + dem.fluidize_time + dem.duration = " + number_text(steps * dt) +
             " s at dt = " + number_text(dt) + " s is " + number_text(steps) +
             " steps, beyond 2^53 (step numbers and times stay exact below); "
             "use a larger dem.time_step or a shorter run");
}

}  // namespace

std::string in_scene_terms(const std::string& library_message) {
  std::string m = library_message;
  // Library name -> scene key: the parameters' table (parameters.hpp) and the one execution
  // option a library message names.
  std::vector<std::pair<std::string, std::string>> names{{"execution.threads", "dem.threads"}};
  for (const DemParameterField& field : dem_parameter_fields())
    if (*field.scene_key && std::string_view(field.name) != field.scene_key)
      names.emplace_back(field.name, field.scene_key);
  for (const auto& [f, t] : names) {
    for (std::size_t pos = m.find(f); pos != std::string::npos; pos = m.find(f, pos + t.size()))
      m.replace(pos, f.size(), t);
  }
  return m;
}

void require_dem_scene(const Scene& scene) {
  if (!scene.has_section("dem"))
    fail(scene,
         "the scene has no [dem] section, so it is not a DEM scene; add [dem] (every key has a "
         "default, see scenes/dry-bed.toml)");
}

DemScene dem_scene_from_scene(const Scene& scene) {
  if (!scene.has_section("dem")) fail(scene, "no [dem] section: not a DEM scene");
  DemScene s;
  DemParameters& p = s.parameters;
  p.particles = {scene.number("particles.diameter"), scene.number("particles.density")};
  read_contact_law(scene, p);
  p.container = {scene.number("channel.width"), scene.number("dem.container_height")};
  p.piston = piston_from_scene(scene);
  read_integration(scene, p);
  s.execution.threads = static_cast<int>(scene.integer("dem.threads"));
  double dt = 0.0;  // [s], from the contact law
  try {
    dt = derive_contact_constants(p).time_step;  // the library's checks, with the piston on
  } catch (const ParameterError& e) {
    fail(scene, in_scene_terms(e.what()));
  }
  read_initial_condition(scene, s);
  read_run_and_outputs(scene, s);
  s.fluid = scene.has_section("fluid");
  if (s.fluid) read_fluid(scene, s);
  require_fits_in_memory(scene, s);
  require_exact_step_numbers(scene, s, dt);
  return s;
}

DemParameters dem_parameters_from_scene(const Scene& scene) {
  return dem_scene_from_scene(scene).parameters;
}

ParticleSet initial_particles(const DemScene& s) {
  try {
    switch (s.initial_condition) {
      case InitialCondition::lattice:
        return loose_lattice(s.lattice);
      case InitialCondition::random:
        return random_insertion(s.insertion);
      case InitialCondition::file: {
        ParticleSet p = read_lammps_data(s.initial_file, s.parameters.particles);
        if (static_cast<std::int64_t>(p.size()) != s.count)
          throw InputError("dem.initial_file = \"" + s.initial_file.string() + "\" holds " +
                           std::to_string(p.size()) +
                           " particles but particles.count = " + std::to_string(s.count) +
                           "; set particles.count = " + std::to_string(p.size()));
        return p;
      }
    }
  } catch (const ParameterError& e) {
    throw InputError("dem.initial_condition: " + in_scene_terms(e.what()));
  }
  return {};
}

}  // namespace voidwave::dem
