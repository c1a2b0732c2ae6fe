// The bed a run starts from: a fresh bed on the still base and its settle phase, or a
// checkpoint of --restart checked against the scene (run.cpp runs the phases after it).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "run_detail.hpp"
#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/dem/energy_guard.hpp"

namespace voidwave::dem {
namespace detail {
namespace {

// Steps between events of an output interval; 0: the output is off.
std::int64_t steps_of(double interval, double dt) {
  if (!(interval > 0.0)) return 0;
  return std::max<std::int64_t>(1, std::llround(interval / dt));
}

}  // namespace

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

nlohmann::json coupling_json(const CouplingParameters& c) {
  nlohmann::json j = {
      {"superficial_velocity", c.fluid.superficial_velocity},
      {"fluid_density", c.fluid.suspension.fluid_density},
      {"fluid_viscosity", c.fluid.suspension.fluid_viscosity},
      {"cells_x", c.fluid.cells_x},
      {"cells_z", c.fluid.cells_z},
      {"cell_width", c.fluid.cell_width},
      {"grid_bottom", c.grid_bottom},
      {"slab_depth", c.slab_depth},
      {"smoothing_width", c.smoothing_width},
      {"substeps", c.substeps},
      {"fluid_time_step", c.fluid.time_step},
      {"side_walls", c.fluid.side_walls == SideWallCondition::no_slip ? "no_slip" : "free_slip"}};
  // Absent in run files before 2026-12-15 (non-incremental): a restart of one is refused.
  j["projection"] = c.fluid.incremental_projection ? "incremental" : "non-incremental";
  // Absent in run files before 2026-12-17 (interior-normalised): a restart of one is refused.
  j["face_voidage"] = c.exact_face_voidage ? "exact" : "interior-normalised";
  // The optional forces and the wall model only when on: model-A run files keep their form.
  if (c.accessible_wall_kernel) j["wall_kernel"] = "accessible";
  if (c.fluid.cell_height != c.fluid.cell_width) j["cell_height"] = c.fluid.cell_height;
  if (c.mapped_voidage) j["voidage"] = "mapped";
  if (c.added_mass != 0.0) j["added_mass"] = c.added_mass;
  if (c.saffman_lift) j["saffman_lift"] = true;
  return j;
}

// Coupling messages in scene keys.
std::string coupling_in_scene_terms(std::string m) {
  const std::pair<const char*, const char*> map[] = {
      {"CouplingParameters.fluid.time_step", "fluid.time_step"},
      {"CouplingParameters.smoothing_width", "fluid.smoothing_width"},
      {"CouplingParameters.fluid.cell_width", "fluid.cell_size"},
      {"CouplingParameters.fluid.cell_height", "fluid.cell_height"},
      {"CouplingParameters.slab_depth", "channel.depth"},
      {"CouplingParameters.added_mass", "closures.added_mass"},
      {"CouplingParameters.grid top", "fluid grid top"}};
  for (const auto& [from, to] : map)
    for (std::size_t pos = m.find(from); pos != std::string::npos; pos = m.find(from, pos))
      m.replace(pos, std::string(from).size(), to);
  return m;
}

// Loads the checkpoint of --restart: the scene may change the run length, the outputs and
// dem.threads, not the physics (InputError naming the first parameter that differs).
DemSystem load_same_physics(const fs::path& restart, const DemScene& scene,
                            const DemParameters& fixed_piston, std::string* attachment) {
  std::optional<DemSystem> sys;
  try {
    sys.emplace(DemSystem::load_checkpoint(restart, scene.execution, attachment));
  } catch (const CheckpointError& e) {
    throw InputError("--restart " + restart.string() + ": " + e.what());
  } catch (const ParameterError& e) {
    throw InputError("--restart " + restart.string() + ": " + in_scene_terms(e.what()));
  }
  for (const DemParameterField& field : dem_parameter_fields()) {
    const double have = field.value(sys->parameters()), want = field.value(fixed_piston);
    if (field.fixed_on_restart && have != want)
      throw InputError("--restart " + restart.string() + ": the checkpoint has " +
                       in_scene_terms(field.name) + " = " + number_text(have) + ", the scene " +
                       number_text(want) +
                       "; a restart continues the same physics (only dem.duration, the output "
                       "intervals and dem.threads may change)");
  }
  return std::move(*sys);
}

// The companion file of a checkpoint written during the settle phase ({"phase": "settle",
// "settle": {"steps": n}}): its "settle" object; null for any other checkpoint (the run
// file's own reader reports a missing or broken one).
nlohmann::json settle_phase_meta(const fs::path& restart) {
  std::ifstream in(restart.string() + ".json");
  if (!in) return nullptr;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("format", "") == kMetaFormat && j.value("phase", "") == "settle") {
      (void)j.at("settle").at("steps").get<std::int64_t>();
      return j.at("settle");
    }
  } catch (const std::exception& e) {
    throw InputError("--restart " + restart.string() + ": " + restart.string() +
                     ".json is not a voidwave dem run file (" + e.what() + ")");
  }
  return nullptr;
}

// The bed of a fresh run on the still base: the scene's initial particles (InputError in
// scene terms when they cannot start a run: walls, overlaps, the container).
DemSystem still_bed(const DemScene& scene) {
  DemParameters still = scene.parameters;
  still.piston = {};
  try {
    return DemSystem(still, initial_particles(scene), scene.execution);
  } catch (const ParameterError& e) {
    throw InputError("dem.initial_condition: " + in_scene_terms(e.what()));
  }
}

// The settle phase, from rep.settle.steps (0, or where a settle checkpoint stopped): the
// anchor's procedure in chunks of dem.settle_check_interval, the kinetic-energy test at each
// chunk's end. Each chunk runs in pieces of stop_check_steps, so SIGINT/SIGTERM is acted on
// within a fraction of a second: a checkpoint of the settle phase ({"phase": "settle"} in
// its companion file), from which --restart continues it bitwise; returns false then. A dry
// bed is held to the energy guard on the still base.
bool settle_phase(const DemScene& scene, DemSystem& sys, RunReport& rep, const fs::path& checkpoint,
                  const ProgressCallback& emit_progress) {
  const std::int64_t chunk = steps_of(scene.settle_check_interval, sys.constants().time_step);
  const auto chunks = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(
             std::ceil(scene.settle_max_time / scene.settle_check_interval - 1e-9)));
  const std::int64_t piece = stop_check_steps(sys.size());
  std::optional<EnergyGuard> guard;
  if (!scene.fluid) {
    guard.emplace(scene.parameters, sys.size(), sys.constants().steps_per_collision);
    guard->reset(sys.energies(), false, sys.time());  // or the restart
  }
  while (rep.settle.steps < chunks * chunk && !rep.settle.settled) {
    const std::int64_t chunk_end = (rep.settle.steps / chunk + 1) * chunk;
    sys.run(std::min(piece, chunk_end - rep.settle.steps));
    rep.settle.steps = std::min(rep.settle.steps + piece, chunk_end);
    const Energies e = sys.energies();
    if (guard) guard->check(e, sys.time());
    if (rep.settle.steps == chunk_end) {
      rep.settle.kinetic_energy = e.kinetic();
      rep.settle.settled = rep.settle.kinetic_energy < scene.settle_kinetic_energy;
      emit_progress({true, static_cast<double>(chunk_end / chunk) / static_cast<double>(chunks),
                     sys.time(), rep.settle.kinetic_energy});
    }
    if (interrupted() && !rep.settle.settled && rep.settle.steps < chunks * chunk) {
      sys.save_checkpoint(checkpoint, std::string());
      write_file_atomically(checkpoint.string() + ".json",
                            nlohmann::json{{"format", kMetaFormat},
                                           {"phase", "settle"},
                                           {"settle", {{"steps", rep.settle.steps}}}}
                                    .dump(2) +
                                "\n");
      rep.interrupted = true;
      rep.checkpoint = checkpoint;
      rep.checkpoints = 1;
      rep.end_step = sys.step();
      rep.energies = e;
      rep.contacts = sys.contact_statistics();
      rep.particles = static_cast<std::int64_t>(sys.size());
      return false;
    }
  }
  return true;
}

}  // namespace detail

void check_fresh_run(const DemScene& scene) {
  DemSystem bed = detail::still_bed(scene);  // the coupling attaches to a mutable bed
  if (!scene.fluid) return;
  try {
    const CfdDemCoupling coupling(
        bed, coupling_parameters(scene.parameters, bed.constants().time_step, scene.coupling));
  } catch (const InputError& e) {
    throw InputError(detail::coupling_in_scene_terms(e.what()));
  }
}

}  // namespace voidwave::dem
