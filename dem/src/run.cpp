#include "voidwave/dem/run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "voidwave/common/error.hpp"
#include "voidwave/common/interrupt.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/voidage_map.hpp"
#include "voidwave/dem/coarse_grain.hpp"
#include "voidwave/dem/coupling.hpp"
#include "voidwave/dem/energy_guard.hpp"
#include "voidwave/dem/output.hpp"

namespace voidwave::dem {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMetaFormat = "voidwave dem run 1";

// Steps between events of an output interval; 0: the output is off.
std::int64_t steps_of(double interval, double dt) {
  if (!(interval > 0.0)) return 0;
  return std::max<std::int64_t>(1, std::llround(interval / dt));
}

// Output events k = 0, 1, 2, ... at production steps round(k · interval / dt): the step
// closest to the time k · interval, so that e.g. 0.01 s snapshots over 0.04 s are 5 whatever
// the rounding of dt. At most one event per step.
class Schedule {
 public:
  Schedule(double interval, double dt)
      : per_step_(interval > 0.0 ? std::max(1.0, interval / dt) : 0.0) {}
  bool on() const { return per_step_ > 0.0; }
  std::int64_t at(std::int64_t k) const { return std::llround(static_cast<double>(k) * per_step_); }
  // Index of the event at production step `offset`, or -1.
  std::int64_t index_at(std::int64_t offset) const {
    if (!on()) return -1;
    const std::int64_t k0 = std::llround(static_cast<double>(offset) / per_step_);
    for (std::int64_t k = std::max<std::int64_t>(0, k0 - 1); k <= k0 + 1; ++k)
      if (at(k) == offset) return k;
    return -1;
  }
  // Number of events at steps <= offset.
  std::int64_t count_upto(std::int64_t offset) const {
    if (!on()) return 0;
    std::int64_t k = std::max<std::int64_t>(
        0, static_cast<std::int64_t>(static_cast<double>(offset) / per_step_) - 1);
    while (at(k) <= offset) ++k;
    return k;
  }
  std::int64_t next_after(std::int64_t offset) const {
    return on() ? at(count_upto(offset)) : INT64_MAX;
  }

 private:
  double per_step_;  // interval / dt [steps]; 0: off
};

std::string commented(const std::string& preamble) {
  std::ostringstream s;
  std::istringstream lines(preamble);
  for (std::string line; std::getline(lines, line);) s << "# " << line << '\n';
  return s.str();
}

std::string energies_header(const std::string& preamble) {
  return commented(preamble) +
         "# energies of the bed: one row every dem.statistics_interval after the settle phase\n"
         "# units: step -; time, piston_time s (piston_time = t - t_on, the piston phase time); "
         "energies J (gravitational: m g z, zero at z = 0); piston_position m; piston_velocity "
         "m/s\n"
         "step,time,piston_time,translational,rotational,gravitational,normal_elastic,"
         "tangential_elastic,total,piston_position,piston_velocity\n";
}

std::string contacts_header(const std::string& preamble) {
  return commented(preamble) +
         "# contact statistics: one row every dem.statistics_interval after the settle phase\n"
         "# units: step -; time, piston_time s; contacts - (pairs; wall columns count "
         "particles touching the wall); coordination - (2 pairs / N, and with wall contacts); "
         "overlaps m; base_force N (normal force of the piston on the bed); bed_top m "
         "(max z + d/2)\n"
         "step,time,piston_time,particle_contacts,left_wall_contacts,right_wall_contacts,"
         "base_contacts,coordination,coordination_with_walls,max_overlap,mean_overlap,"
         "base_force,bed_top\n";
}

void field_rows(const DemSystem& s, const DemScene& scene, std::int64_t start, std::vector<std::string>& fields,
                std::vector<std::string>& probes) {
  const ParticleSet p = s.particles();
  const DemParameters& par = s.parameters();
  const double d = par.particles.diameter, w = par.container.width, dz = scene.field_slab;
  const double t = static_cast<double>(s.step() - start) * s.constants().time_step;
  const std::vector<BandAverage> slabs = slab_profile(p, d, w, scene.slab_depth, dz, par.container.height);
  const std::vector<double> kinetic =
      slab_kinetic_stress_zz(p, d, par.particles.density, w, scene.slab_depth, dz, slabs);
  const std::vector<double> contact = s.contact_stress_zz(dz, slabs.size(), scene.slab_depth);
  // fluid.voidage = mapped: φ_3D and the stress per 3D volume (the number density a bead
  // stands for, w = φ_3D/φ_slab: common/voidage_map.hpp), the definition the drag used.
  const bool mapped = scene.fluid && scene.coupling.mapped_voidage;
  const double w_over_d = scene.slab_depth / d;
  const auto phi_out = [&](double phi) { return mapped ? bulk_solid_fraction(phi, w_over_d) : phi; };
  const auto weight = [&](double phi) { return mapped ? bulk_number_weight(phi, w_over_d) : 1.0; };
  for (std::size_t j = 0; j < slabs.size(); ++j) {
    const double phi = slabs[j].solid_fraction, wj = weight(phi);
    fields.push_back(fields_csv_row(s.step(), t, (j + 0.5) * dz, phi_out(phi), slabs[j].particle_velocity,
                                    wj * kinetic[j], wj * contact[j]));
  }
  for (double h : scene.probe_heights) {
    const BandAverage b = band_average(p, d, w, scene.slab_depth, h - 0.5 * scene.probe_thickness,
                                       h + 0.5 * scene.probe_thickness);
    probes.push_back(probes_csv_row(s.step(), t, h, phi_out(b.solid_fraction), b.particle_velocity));
  }
}

std::string fluid_header(const std::string& preamble) {
  return commented(preamble) +
         "# CFD-DEM fluid (dem/coupling.hpp): row means over the channel width of the fluid "
         "grid's cells, every dem.field_interval after the piston start\n"
         "# units: step -; time s since the piston started; height m (cell centre, lab frame); "
         "voidage -; fluid_velocity m/s (vertical, interstitial); pressure Pa (outlet = 0, "
         "hydrostatic included)\n"
         "step,time,height,voidage,fluid_velocity,pressure\n";
}

void fluid_rows(const DemSystem& s, const CfdDemCoupling& c, std::int64_t start,
                std::vector<std::string>& rows) {
  const FluidSolver& f = c.fluid();
  const FluidParameters& fp = f.parameters();
  const double t = static_cast<double>(s.step() - start) * s.constants().time_step;
  char buf[256];
  for (int j = 0; j < fp.cells_z; ++j) {
    double w = 0.0;
    for (int i = 0; i < fp.cells_x; ++i)
      w += 0.5 * (f.z_velocity()[f.z_face_index(i, j)] + f.z_velocity()[f.z_face_index(i, j + 1)]);
    std::snprintf(buf, sizeof buf, "%lld,%.9g,%.6g,%.9g,%.9g,%.9g\n", static_cast<long long>(s.step()), t,
                  c.parameters().grid_bottom + (j + 0.5) * fp.cell_height, c.row_mean(f.voidage(), j),
                  w / fp.cells_x, c.row_mean(f.pressure(), j));
    rows.push_back(buf);
  }
}

// The fluid grid as VTK ImageData (ParaView): cell data voidage, pressure and the velocity
// at the cell centres (means of the face values).
std::string fluid_vti(const DemSystem& s, const CfdDemCoupling& c) {
  const FluidSolver& f = c.fluid();
  const FluidParameters& fp = f.parameters();
  std::ostringstream o;
  o.precision(9);
  o << "<?xml version=\"1.0\"?>\n<!-- voidwave CFD-DEM fluid, t = " << s.time() << " s -->\n"
    << "<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<ImageData WholeExtent=\"0 " << fp.cells_x << " 0 " << fp.cells_z << " 0 0\" Origin=\"0 "
    << c.parameters().grid_bottom << " 0\" Spacing=\"" << fp.cell_width << " " << fp.cell_height
    << " 1\">\n<Piece Extent=\"0 " << fp.cells_x << " 0 " << fp.cells_z << " 0 0\">\n<CellData Scalars=\"voidage\" Vectors=\"velocity\">\n"
    << "<DataArray type=\"Float64\" Name=\"voidage\" format=\"ascii\">\n";
  for (Eigen::Index k = 0; k < f.voidage().size(); ++k) o << f.voidage()[k] << (k % 8 == 7 ? "\n" : " ");
  o << "\n</DataArray>\n<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n";
  for (Eigen::Index k = 0; k < f.pressure().size(); ++k) o << f.pressure()[k] << (k % 8 == 7 ? "\n" : " ");
  o << "\n</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int j = 0; j < fp.cells_z; ++j)
    for (int i = 0; i < fp.cells_x; ++i)
      o << 0.5 * (f.x_velocity()[f.x_face_index(i, j)] + f.x_velocity()[f.x_face_index(i + 1, j)]) << " "
        << 0.5 * (f.z_velocity()[f.z_face_index(i, j)] + f.z_velocity()[f.z_face_index(i, j + 1)]) << " 0\n";
  o << "</DataArray>\n</CellData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
  return o.str();
}

std::string energies_row(const DemSystem& s, std::int64_t start) {
  const Energies e = s.energies();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%lld,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n",
                static_cast<long long>(s.step()), s.time(),
                static_cast<double>(s.step() - start) * s.constants().time_step, e.translational,
                e.rotational, e.gravitational, e.normal_elastic, e.tangential_elastic, e.total(),
                s.piston_position(), s.piston_velocity());
  return buf;
}

std::string contacts_row(const DemSystem& s, std::int64_t start) {
  const ContactStatistics c = s.contact_statistics();
  char buf[512];
  std::snprintf(
      buf, sizeof buf, "%lld,%.12g,%.12g,%lld,%lld,%lld,%lld,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n",
      static_cast<long long>(s.step()), s.time(),
      static_cast<double>(s.step() - start) * s.constants().time_step,
      static_cast<long long>(c.particle_contacts), static_cast<long long>(c.left_wall_contacts),
      static_cast<long long>(c.right_wall_contacts), static_cast<long long>(c.base_contacts),
      c.coordination, c.coordination_with_walls, c.max_overlap, c.mean_overlap, c.base_force,
      c.bed_top);
  return buf;
}

// The data rows of a CSV written by this module (first column: step) that the run would
// write up to `last_step`: the scheduled steps and end_step. An end-of-run row
// of a shorter run (not on the schedule) is dropped. None if the file does not exist.
std::vector<std::string> existing_rows(const fs::path& file, std::int64_t start,
                                       const Schedule& schedule, std::int64_t last_step,
                                       std::int64_t end_step) {
  std::vector<std::string> rows;
  if (!schedule.on()) return rows;
  std::ifstream in(file);
  bool header_seen = false;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      header_seen = true;
      continue;
    }
    const std::int64_t step = std::strtoll(line.c_str(), nullptr, 10);
    if (step > last_step) break;
    if (step >= start && (schedule.index_at(step - start) >= 0 || step == end_step))
      rows.push_back(line + "\n");
  }
  return rows;
}

void write_csv(const fs::path& file, const std::string& header,
               const std::vector<std::string>& rows) {
  std::string content = header;
  for (const auto& r : rows) content += r;
  write_file_atomically(file, content);
}

std::string snapshot_name(std::int64_t k, const char* ext) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "snapshot_%06lld.%s", static_cast<long long>(k), ext);
  return buf;
}

// One PNG of the bed through gnuplot (DESIGN.md: a runtime tool, not a library): particles
// as circles coloured by speed, the piston as a line. Returns false if gnuplot failed.
bool write_png(const DemSystem& s, const fs::path& file) {
  const ParticleSet p = s.particles();
  const double d = s.parameters().particles.diameter, w = s.parameters().container.width;
  const double zb = s.piston_position();
  double top = zb + d;
  for (double z : p.z) top = std::max(top, z + 0.5 * d);
  const double lo = std::min(0.0, zb) - d, hi = top + 2.0 * d;
  const int px_w = 320;
  const int px_h = std::clamp(static_cast<int>(px_w * (hi - lo) / w), 240, 2400);
  fs::create_directories(file.parent_path());
  const fs::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  std::FILE* g = ::popen("gnuplot >/dev/null 2>&1", "w");
  if (g == nullptr) return false;
  std::fprintf(g,
               "set terminal pngcairo size %d,%d\nset output '%s'\nset size ratio -1\n"
               "set xrange [0:%.9g]\nset yrange [%.9g:%.9g]\nset xlabel 'x [mm]'\n"
               "set ylabel 'z [mm]'\nset title 't = %.4f s'\nset cblabel 'speed [m/s]'\n"
               "set style fill solid 1.0 noborder\n"
               "set arrow from 0,%.9g to %.9g,%.9g nohead lw 2 lc rgb 'black'\n"
               "plot '-' using 1:2:3:4 with circles lc palette notitle\n",
               px_w, px_h, tmp.c_str(), 1e3 * w, 1e3 * lo, 1e3 * hi, s.time(), 1e3 * zb, 1e3 * w,
               1e3 * zb);
  for (std::size_t i = 0; i < p.size(); ++i)
    std::fprintf(g, "%.9g %.9g %.9g %.9g\n", 1e3 * p.x[i], 1e3 * p.z[i], 0.5e3 * d,
                 std::hypot(p.velocity_x[i], p.velocity_z[i]));
  std::fprintf(g, "e\n");
  const int status = ::pclose(g);
  std::error_code ec;
  if (status != 0 || !fs::exists(tmp, ec)) {
    fs::remove(tmp, ec);
    return false;
  }
  fs::rename(tmp, file, ec);
  return !ec;
}

// Every parameter the dynamics reads, for checking a restart against the scene.
std::vector<std::pair<const char*, double>> parameter_list(const DemParameters& p) {
  return {{"particles.diameter", p.particles.diameter},
          {"particles.density", p.particles.density},
          {"contact.collision_time", p.contact.collision_time},
          {"contact.normal_stiffness", p.contact.normal_stiffness},
          {"contact.restitution", p.contact.restitution},
          {"contact.friction_coefficient", p.contact.friction_coefficient},
          {"contact.cohesion", p.contact.cohesion},
          {"contact.tangential_stiffness_ratio", p.contact.tangential_stiffness_ratio},
          {"contact.tangential_damping_ratio", p.contact.tangential_damping_ratio},
          {"container.width", p.container.width},
          {"container.height", p.container.height},
          {"integration.time_step", p.integration.time_step},
          {"integration.steps_per_collision", p.integration.steps_per_collision},
          {"integration.gravity", p.integration.gravity},
          {"integration.neighbour_skin", p.integration.neighbour_skin}};
}

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

nlohmann::json coupling_json(const CouplingParameters& c) {
  nlohmann::json j = {{"superficial_velocity", c.fluid.superficial_velocity},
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
                            const DemParameters& fixed_base, std::string* attachment) {
  std::optional<DemSystem> sys;
  try {
    sys.emplace(DemSystem::load_checkpoint(restart, scene.execution, attachment));
  } catch (const CheckpointError& e) {
    throw InputError("--restart " + restart.string() + ": " + e.what());
  } catch (const ParameterError& e) {
    throw InputError("--restart " + restart.string() + ": " + in_scene_terms(e.what()));
  }
  const auto have = parameter_list(sys->parameters()), want = parameter_list(fixed_base);
  for (std::size_t i = 0; i < have.size(); ++i)
    if (have[i].second != want[i].second)
      throw InputError("--restart " + restart.string() + ": the checkpoint has " +
                       in_scene_terms(have[i].first) + " = " + number_text(have[i].second) +
                       ", the scene " + number_text(want[i].second) +
                       "; a restart continues the same physics (only dem.duration, the output "
                       "intervals and dem.threads may change)");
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
      1, static_cast<std::int64_t>(std::ceil(scene.settle_max_time / scene.settle_check_interval - 1e-9)));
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
      emit_progress({true, static_cast<double>(chunk_end / chunk) / static_cast<double>(chunks), sys.time(),
                     rep.settle.kinetic_energy});
    }
    if (interrupted() && !rep.settle.settled && rep.settle.steps < chunks * chunk) {
      sys.save_checkpoint(checkpoint, std::string());
      write_file_atomically(checkpoint.string() + ".json",
                            nlohmann::json{{"format", kMetaFormat},
                                           {"phase", "settle"},
                                           {"settle", {{"steps", rep.settle.steps}}}}
                                    .dump(2) + "\n");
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

}  // namespace

void check_fresh_run(const DemScene& scene) {
  DemSystem bed = still_bed(scene);  // the coupling attaches to a mutable bed
  if (!scene.fluid) return;
  try {
    const CfdDemCoupling coupling(bed, coupling_parameters(scene.parameters, bed.constants().time_step,
                                                          scene.coupling));
  } catch (const InputError& e) {
    throw InputError(coupling_in_scene_terms(e.what()));
  }
}

std::int64_t stop_check_steps(std::size_t particles) {
  return std::max<std::int64_t>(
      1, static_cast<std::int64_t>(3e6 / std::max(1.0, static_cast<double>(particles))));
}

bool on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::istringstream dirs(path);
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return true;
  }
  return false;
}

void fill_fluid_report(RunReport& rep, const CfdDemCoupling& coupling) {
  rep.fluid = true;
  rep.timers = coupling.timers();
  rep.fluid_steps = coupling.fluid_steps();
  rep.substeps = coupling.parameters().substeps;
  rep.fluid_time_step = coupling.parameters().fluid.time_step;
  rep.max_drag_stability_number = coupling.max_drag_stability_number();
  rep.momentum_balance = coupling.momentum_balance();
  rep.fluid_mass_residual = coupling.fluid().mass_residual();
  rep.fluid_cells_x = coupling.parameters().fluid.cells_x;
  rep.fluid_cells_z = coupling.parameters().fluid.cells_z;
}

// "; the last checkpoint F (step S, t = T s) is kept" or "; no checkpoint was written".
std::string kept_checkpoint(const fs::path& checkpoint, std::int64_t step, double dt) {
  return step >= 0 ? "; the last checkpoint " + checkpoint.string() + " (step " +
                         std::to_string(step) + ", t = " +
                         number_text(static_cast<double>(step) * dt) + " s) is kept"
                   : "; no checkpoint was written";
}

RunReport run_scene(const DemScene& scene, const fs::path& out_dir, const std::string& preamble,
                    const fs::path& restart, const ProgressCallback& progress, std::ostream& log) {
  RunReport rep;
  const auto wall_start = std::chrono::steady_clock::now();
  fs::create_directories(out_dir);
  const fs::path checkpoint = out_dir / "dem.ckpt";
  const fs::path meta_file = checkpoint.string() + ".json";
  auto warn = [&](const std::string& w) {
    log << "warning: " << w << "\n";
    rep.warnings.push_back(w);
  };

  DemParameters fixed_base = scene.parameters;
  fixed_base.piston = {};
  const bool piston_on =
      scene.parameters.piston.amplitude > 0.0 && scene.parameters.piston.frequency > 0.0;
  std::optional<DemSystem> sys;
  std::optional<CfdDemCoupling> coupling;
  nlohmann::json meta;
  std::int64_t start = 0;  // S, the piston start
  std::int64_t first_step = 0;
  std::int64_t last_checkpoint_step = -1;
  auto emit_progress = [&](const RunProgress& p) {
    if (progress) progress(p);
  };

  // A restart from a checkpoint written during the settle phase (a signal stopped it there)
  // continues the settle; its companion file says so.
  const nlohmann::json settle_meta = restart.empty() ? nlohmann::json() : settle_phase_meta(restart);
  const bool resume_settle = !settle_meta.is_null();
  bool restarted_past_settle = false;  // from a checkpoint of the fluidize or production phase
  try {
    if (restart.empty() || resume_settle) {
      if (resume_settle) {
        sys.emplace(load_same_physics(restart, scene, fixed_base, nullptr));
        rep.settle.steps = settle_meta.at("steps").get<std::int64_t>();
        rep.restarted = true;
        rep.restart_step = sys->step();
        last_checkpoint_step = sys->step();
      } else {
        sys.emplace(still_bed(scene));
      }
      first_step = 0;
      if (scene.settle) {
        if (!settle_phase(scene, *sys, rep, checkpoint, emit_progress)) {  // a signal stopped it
          rep.wall_seconds =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
          return rep;
        }
        if (!rep.settle.settled)
          warn("the bed did not settle within dem.settle_max_time = " +
               number_text(scene.settle_max_time) + " s: kinetic energy " +
               number_text(rep.settle.kinetic_energy) + " J > dem.settle_kinetic_energy = " +
               number_text(scene.settle_kinetic_energy) + " J; the piston starts anyway");
      }
      if (scene.settle)
        rep.settled_solid_fraction =
            settled_solid_fraction(sys->particles(), scene.parameters.particles.diameter,
                                   scene.parameters.container.width, scene.slab_depth);
      if (scene.fluid && scene.coupling.mapped_voidage)  // in the definition the drag uses
        rep.settled_solid_fraction = bulk_solid_fraction(
            rep.settled_solid_fraction, scene.slab_depth / scene.parameters.particles.diameter);
      if (scene.fluid) {
        // Fluidize: the inflow U on the still base for dem.fluidize_time (run and
        // checkpointed below, like the production phase).
        try {
          coupling.emplace(*sys, coupling_parameters(scene.parameters, sys->constants().time_step,
                                                     scene.coupling));
        } catch (const InputError& e) {
          throw InputError(coupling_in_scene_terms(e.what()));
        }
        rep.fluidize_steps = std::llround(scene.fluidize_time / sys->constants().time_step);
      }
      start = sys->step() + rep.fluidize_steps;
      if (scene.settle) {
        write_file_atomically(
            out_dir / "settled.data",
            lammps_data(*sys, "voidwave dem: bed after the settle phase, step " +
                                  std::to_string(sys->step()) + ", t = " + number_text(sys->time()) +
                                  " s; " + preamble.substr(0, preamble.find('\n'))));
      }
      meta = {{"format", kMetaFormat},
              {"production_start_step", start},
              {"fluid", scene.fluid ? coupling_json(coupling->parameters()) : nlohmann::json()},
              {"fluidize_steps", rep.fluidize_steps},
              {"time_step", sys->constants().time_step},
              {"piston_amplitude", scene.parameters.piston.amplitude},
              {"piston_frequency", scene.parameters.piston.frequency},
              {"settle",
               {{"settled", rep.settle.settled},
                {"steps", rep.settle.steps},
                {"kinetic_energy", rep.settle.kinetic_energy},
                {"solid_fraction", std::isfinite(rep.settled_solid_fraction)
                                       ? nlohmann::json(rep.settled_solid_fraction)
                                       : nlohmann::json()}}}};
    } else {
      const fs::path restart_meta = restart.string() + ".json";
      std::ifstream in(restart_meta);
      if (!in)
        throw InputError("--restart " + restart.string() + ": its companion file " +
                         restart_meta.string() + " (piston start, settle report) is missing");
      try {
        meta = nlohmann::json::parse(in);
        if (meta.at("format") != kMetaFormat) throw std::runtime_error("unknown format");
        start = meta.at("production_start_step").get<std::int64_t>();
        rep.settle.settled = meta.at("settle").at("settled").get<bool>();
        rep.settle.steps = meta.at("settle").at("steps").get<std::int64_t>();
        rep.settle.kinetic_energy = meta.at("settle").at("kinetic_energy").get<double>();
        const nlohmann::json& phi = meta.at("settle").value("solid_fraction", nlohmann::json());
        if (phi.is_number()) rep.settled_solid_fraction = phi.get<double>();
      } catch (const std::exception& e) {
        throw InputError("--restart " + restart.string() + ": " + restart_meta.string() +
                         " is not a voidwave dem run file (" + e.what() + ")");
      }
      std::string attachment;
      sys.emplace(load_same_physics(restart, scene, fixed_base, &attachment));
      if (meta.at("piston_amplitude").get<double>() != scene.parameters.piston.amplitude ||
          meta.at("piston_frequency").get<double>() != scene.parameters.piston.frequency)
        throw InputError(
            "--restart " + restart.string() + ": the checkpoint's piston (base.amplitude = " +
            number_text(meta.at("piston_amplitude").get<double>()) +
            " m, base.frequency = " + number_text(meta.at("piston_frequency").get<double>()) +
            " Hz) differs from the scene's");
      if (scene.fluid != !attachment.empty())
        throw InputError("--restart " + restart.string() + ": the checkpoint is of a " +
                         (attachment.empty() ? "dry DEM" : "CFD-DEM") + " run, the scene " +
                         (scene.fluid ? "has" : "has no") + " [fluid] section");
      if (scene.fluid) {
        const CouplingParameters cp =
            coupling_parameters(scene.parameters, sys->constants().time_step, scene.coupling);
        if (meta.value("fluid", nlohmann::json()) != coupling_json(cp))
          throw InputError("--restart " + restart.string() + ": the checkpoint's fluid (" +
                           meta.value("fluid", nlohmann::json()).dump() + ") differs from the scene's (" +
                           coupling_json(cp).dump() + "); a restart continues the same physics");
        try {
          coupling.emplace(*sys, cp, attachment);
        } catch (const InputError& e) {
          throw InputError("--restart " + restart.string() + ": " + coupling_in_scene_terms(e.what()));
        }
        rep.fluidize_steps = meta.value("fluidize_steps", std::int64_t{0});
      }
      if (sys->step() < start - rep.fluidize_steps)
        throw InputError("--restart " + restart.string() + ": checkpoint step " +
                         std::to_string(sys->step()) + " precedes the fluidize phase (steps " +
                         std::to_string(start - rep.fluidize_steps) + " to " +
                         std::to_string(start) + ")");
      first_step = sys->step();
      last_checkpoint_step = first_step;
      rep.restarted = true;
      rep.restart_step = first_step;
      restarted_past_settle = true;
    }
  } catch (const SimulationError& e) {
    throw SimulationError(
        std::string(e.what()) + " (during the settle phase; no checkpoint written yet)", e.step(),
        e.particle_id());
  }
  DemSystem& s = *sys;
  const double dt = s.constants().time_step;
  const std::int64_t n_total = std::llround(scene.duration / dt);
  const std::int64_t end = start + n_total;
  if (s.step() > end)
    throw InputError("--restart " + restart.string() + ": the checkpoint (step " +
                     std::to_string(s.step()) + ") lies beyond the end of the run (step " +
                     std::to_string(end) + "); raise dem.duration");
  write_file_atomically(meta_file, meta.dump(2) + "\n");

  // The fluidize phase (CFD-DEM), steps start − fluidize_steps to start: checkpointed every
  // dem.checkpoint_interval (counted from its first step) and on SIGINT/SIGTERM, as the
  // production phase is, so a kill during it loses at most one interval and a restart
  // continues it bitwise (the fluid steps fall at fixed DEM step numbers).
  const bool production_here = s.step() <= start && !(restarted_past_settle && s.step() == start);
  if (coupling && s.step() < start) {
    const std::int64_t begin = start - rep.fluidize_steps;
    const Schedule fckpt(scene.checkpoint_interval, dt);
    const std::int64_t chunk = std::max<std::int64_t>(1, rep.fluidize_steps / 50);
    const std::string phase = " (during the fluidize phase";
    try {
      for (std::int64_t k = s.step() - begin; k < rep.fluidize_steps;) {
        const std::int64_t next = std::min({(k / chunk + 1) * chunk, fckpt.next_after(k),
                                            k + stop_check_steps(s.size()), rep.fluidize_steps});
        coupling->advance(s, next - k);
        k = next;
        const bool stop = interrupted() && k < rep.fluidize_steps;
        if ((fckpt.index_at(k) >= 0 && k < rep.fluidize_steps) || stop) {
          s.save_checkpoint(checkpoint, coupling->serialize());
          last_checkpoint_step = s.step();
          ++rep.checkpoints;
        }
        if (stop) {
          rep.interrupted = true;
          break;
        }
        RunProgress p;
        p.fluidizing = true;
        p.fraction = static_cast<double>(k) / static_cast<double>(rep.fluidize_steps);
        p.time = s.time();
        p.end_time = static_cast<double>(start) * dt;
        emit_progress(p);
      }
    } catch (const NumericalError& e) {
      throw NumericalError(std::string(e.what()) + phase + kept_checkpoint(checkpoint, last_checkpoint_step, dt) + ")");
    } catch (const SimulationError& e) {
      throw SimulationError(std::string(e.what()) + phase + kept_checkpoint(checkpoint, last_checkpoint_step, dt) + ")",
                            e.step(), e.particle_id());
    }
    if (rep.interrupted) {
      rep.wall_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      rep.production_start_step = start;
      rep.end_step = s.step();
      rep.checkpoint = checkpoint;
      rep.energies = s.energies();
      rep.contacts = s.contact_statistics();
      rep.particles = static_cast<std::int64_t>(s.size());
      fill_fluid_report(rep, *coupling);
      return rep;
    }
  }
  if (piston_on && production_here) s.start_piston(scene.parameters.piston);
  std::optional<EnergyGuard> guard;  // dry runs: from here (or the restart)
  if (!coupling) {
    guard.emplace(scene.parameters, s.size(), s.constants().steps_per_collision);
    guard->reset(s.energies(), piston_on, s.time());
  }

  const Schedule snap(scene.snapshot_interval, dt), stat(scene.statistics_interval, dt),
      png(scene.png_interval, dt), ckpt(scene.checkpoint_interval, dt), fld(scene.field_interval, dt);
  const Schedule ticks(static_cast<double>(std::max<std::int64_t>(1, n_total / 100)),
                       1.0);  // progress
  rep.gnuplot_found = png.on() && on_path("gnuplot");
  if (png.on() && !rep.gnuplot_found)
    warn("gnuplot is not on PATH: no PNG snapshots (the run is not affected)");
  bool png_failed = false;

  // Outputs of the run so far (a restart keeps those up to its checkpoint).
  const std::int64_t done = s.step() - start;  // production steps already run
  const std::string e_header = energies_header(preamble), c_header = contacts_header(preamble);
  std::vector<std::string> e_rows, c_rows, f_rows, p_rows, fl_rows;
  const std::string fl_header = fluid_header(preamble);
  const std::string f_header = fields_csv_header(preamble), p_header = probes_csv_header(preamble);
  std::vector<std::pair<double, std::string>> pvd, fluid_pvd;
  if (!production_here) {
    e_rows = existing_rows(out_dir / "energies.csv", start, stat, s.step(), end);
    c_rows = existing_rows(out_dir / "contacts.csv", start, stat, s.step(), end);
    f_rows = existing_rows(out_dir / "fields.csv", start, fld, s.step(), end);
    p_rows = existing_rows(out_dir / "probes.csv", start, fld, s.step(), end);
    if (coupling) fl_rows = existing_rows(out_dir / "fluid.csv", start, fld, s.step(), end);
    for (std::int64_t k = 0; k < snap.count_upto(done); ++k) {
      const std::string name = "snapshots/" + snapshot_name(k, "vtp");
      if (fs::exists(out_dir / name))
        pvd.emplace_back(static_cast<double>(start + snap.at(k)) * dt, name);
      const std::string fname = "fluid/" + snapshot_name(k, "vti");
      if (coupling && fs::exists(out_dir / fname))
        fluid_pvd.emplace_back(static_cast<double>(start + snap.at(k)) * dt, fname);
    }
    rep.pngs = png.count_upto(done);
    const auto expected_rows = static_cast<std::size_t>(stat.count_upto(done));
    if (e_rows.size() < expected_rows || c_rows.size() < expected_rows)
      warn(out_dir.string() + " holds " + std::to_string(e_rows.size()) + " of the " +
           std::to_string(expected_rows) +
           " energies/contacts rows before the checkpoint (a restart into another directory?): "
           "the CSV files start with what it has");
    if (static_cast<std::int64_t>(pvd.size()) < snap.count_upto(done))
      warn(out_dir.string() + " holds " + std::to_string(pvd.size()) + " of the " +
           std::to_string(snap.count_upto(done)) +
           " snapshots before the checkpoint: particles.pvd lists those present");
  }
  auto flush = [&]() {
    if (stat.on()) {
      write_csv(out_dir / "energies.csv", e_header, e_rows);
      write_csv(out_dir / "contacts.csv", c_header, c_rows);
    }
    if (snap.on()) write_file_atomically(out_dir / "particles.pvd", pvd_collection(pvd));
    if (fld.on()) {
      write_csv(out_dir / "fields.csv", f_header, f_rows);
      write_csv(out_dir / "probes.csv", p_header, p_rows);
      if (coupling) write_csv(out_dir / "fluid.csv", fl_header, fl_rows);
    }
    if (snap.on() && coupling) write_file_atomically(out_dir / "fluid.pvd", pvd_collection(fluid_pvd));
  };
  auto save = [&]() {
    flush();
    s.save_checkpoint(checkpoint, coupling ? coupling->serialize() : std::string());
    last_checkpoint_step = s.step();
    ++rep.checkpoints;
  };
  // Events at production offset `k` (steps since S).
  auto events_at = [&](std::int64_t k) {
    if (stat.on() && (stat.index_at(k) >= 0 || k == n_total)) {  // and the final state
      e_rows.push_back(energies_row(s, start));
      c_rows.push_back(contacts_row(s, start));
    }
    if (fld.on() && (fld.index_at(k) >= 0 || k == n_total)) {
      field_rows(s, scene, start, f_rows, p_rows);
      if (coupling) fluid_rows(s, *coupling, start, fl_rows);
    }
    if (const std::int64_t i = snap.index_at(k); i >= 0) {
      const std::string name = "snapshots/" + snapshot_name(i, "vtp");
      write_file_atomically(out_dir / name, particles_vtp(s));
      pvd.emplace_back(s.time(), name);
      if (coupling) {
        const std::string fname = "fluid/" + snapshot_name(i, "vti");
        write_file_atomically(out_dir / fname, fluid_vti(s, *coupling));
        fluid_pvd.emplace_back(s.time(), fname);
      }
      ++rep.snapshots;
    }
    if (const std::int64_t i = png.index_at(k); i >= 0) {
      if (rep.gnuplot_found && !png_failed) {
        if (write_png(s, out_dir / "png" / snapshot_name(i, "png")))
          ++rep.pngs;
        else {
          png_failed = true;
          warn("gnuplot failed to draw " + (out_dir / "png" / snapshot_name(i, "png")).string() +
               " (no pngcairo terminal?): no further PNG snapshots");
        }
      }
    }
    if (ckpt.index_at(k) >= 0 || k == n_total) save();
  };

  const auto run_start = std::chrono::steady_clock::now();
  try {
    if (production_here) events_at(0);
    for (std::int64_t k = done; k < n_total;) {
      const std::int64_t next = std::min({stat.next_after(k), snap.next_after(k), png.next_after(k),
                                          ckpt.next_after(k), fld.next_after(k), ticks.next_after(k),
                                          k + stop_check_steps(s.size()), n_total});
      if (coupling)
        coupling->advance(s, next - k);
      else
        s.run(next - k);
      k = next;
      if (guard) guard->check(s.energies(), s.time());
      events_at(k);
      if (interrupted() && k < n_total) {  // SIGINT/SIGTERM: checkpoint here and stop
        if (last_checkpoint_step != s.step()) save();
        rep.interrupted = true;
        break;
      }
      emit_progress(
          {false, static_cast<double>(k) / static_cast<double>(std::max<std::int64_t>(n_total, 1)),
           s.time(), 0.0, static_cast<double>(end) * dt});
    }
    if (last_checkpoint_step != s.step()) save();  // e.g. a restart at the very end
  } catch (const NumericalError& e) {
    flush();
    throw NumericalError(std::string(e.what()) + kept_checkpoint(checkpoint, last_checkpoint_step, dt) +
                         "; outputs so far are in " + out_dir.string());
  } catch (const SimulationError& e) {
    flush();
    throw SimulationError(std::string(e.what()) + kept_checkpoint(checkpoint, last_checkpoint_step, dt) +
                              "; outputs up to the blow-up are in " + out_dir.string(),
                          e.step(), e.particle_id());
  }
  flush();
  const auto now = std::chrono::steady_clock::now();
  rep.wall_seconds = std::chrono::duration<double>(now - wall_start).count();
  const double run_seconds = std::chrono::duration<double>(now - run_start).count();
  rep.particle_steps_per_second =
      run_seconds > 0
          ? static_cast<double>(s.size()) *
                static_cast<double>(s.step() - (production_here ? start : first_step)) / run_seconds
          : 0.0;
  rep.production_start_step = start;
  rep.end_step = s.step();
  rep.statistics_rows = static_cast<std::int64_t>(e_rows.size());
  rep.snapshots = static_cast<std::int64_t>(pvd.size());
  rep.checkpoint = checkpoint;
  rep.energies = s.energies();
  rep.contacts = s.contact_statistics();
  rep.particles = static_cast<std::int64_t>(s.size());
  if (coupling) fill_fluid_report(rep, *coupling);
  rep.simulated_seconds_per_wall_second =
      run_seconds > 0 ? static_cast<double>(s.step() - (production_here ? start : first_step)) * dt / run_seconds : 0.0;
  return rep;
}

}  // namespace voidwave::dem
