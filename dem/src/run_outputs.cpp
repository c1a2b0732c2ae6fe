// The files of a run directory (run.hpp lists them): CSV headers and rows, the fluid grid
// as VTK, PNG snapshots through gnuplot (and its lookup on PATH), the rows a restart keeps.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "run_detail.hpp"
#include "voidwave/common/gnuplot.hpp"
#include "voidwave/common/io.hpp"
#include "voidwave/common/voidage_map.hpp"
#include "voidwave/dem/coarse_grain.hpp"
#include "voidwave/dem/output.hpp"

namespace voidwave::dem::detail {

void field_rows(const DemSystem& s, const DemScene& scene, std::int64_t start,
                std::vector<std::string>& fields, std::vector<std::string>& probes) {
  const ParticleSet p = s.particles();
  const DemParameters& par = s.parameters();
  const double d = par.particles.diameter, w = par.container.width, dz = scene.field_slab;
  const double t = static_cast<double>(s.step() - start) * s.constants().time_step;
  const std::vector<BandAverage> slabs =
      slab_profile(p, d, w, scene.slab_depth, dz, par.container.height);
  const std::vector<double> kinetic =
      slab_kinetic_stress_zz(p, d, par.particles.density, w, scene.slab_depth, dz, slabs);
  const std::vector<double> contact = s.contact_stress_zz(dz, slabs.size(), scene.slab_depth);
  // fluid.voidage = mapped: φ_3D and the stress per 3D volume (the number density a bead
  // stands for, w = φ_3D/φ_slab: common/voidage_map.hpp), the definition the drag used.
  const bool mapped = scene.fluid && scene.coupling.mapped_voidage;
  const double w_over_d = scene.slab_depth / d;
  const auto phi_out = [&](double phi) {
    return mapped ? bulk_solid_fraction(phi, w_over_d) : phi;
  };
  const auto weight = [&](double phi) { return mapped ? bulk_number_weight(phi, w_over_d) : 1.0; };
  for (std::size_t j = 0; j < slabs.size(); ++j) {
    const double phi = slabs[j].solid_fraction, wj = weight(phi);
    fields.push_back(fields_csv_row(s.step(), t, (j + 0.5) * dz, phi_out(phi),
                                    slabs[j].particle_velocity, wj * kinetic[j], wj * contact[j]));
  }
  for (double h : scene.probe_heights) {
    const BandAverage b = band_average(p, d, w, scene.slab_depth, h - 0.5 * scene.probe_thickness,
                                       h + 0.5 * scene.probe_thickness);
    probes.push_back(
        probes_csv_row(s.step(), t, h, phi_out(b.solid_fraction), b.particle_velocity));
  }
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
    std::snprintf(buf, sizeof buf, "%lld,%.9g,%.6g,%.9g,%.9g,%.9g\n",
                  static_cast<long long>(s.step()), t,
                  c.parameters().grid_bottom + (j + 0.5) * fp.cell_height,
                  c.row_mean(f.voidage(), j), w / fp.cells_x, c.row_mean(f.pressure(), j));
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
    << " 1\">\n<Piece Extent=\"0 " << fp.cells_x << " 0 " << fp.cells_z
    << " 0 0\">\n<CellData Scalars=\"voidage\" Vectors=\"velocity\">\n"
    << "<DataArray type=\"Float64\" Name=\"voidage\" format=\"ascii\">\n";
  for (Eigen::Index k = 0; k < f.voidage().size(); ++k)
    o << f.voidage()[k] << (k % 8 == 7 ? "\n" : " ");
  o << "\n</DataArray>\n<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n";
  for (Eigen::Index k = 0; k < f.pressure().size(); ++k)
    o << f.pressure()[k] << (k % 8 == 7 ? "\n" : " ");
  o << "\n</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" "
       "format=\"ascii\">\n";
  for (int j = 0; j < fp.cells_z; ++j)
    for (int i = 0; i < fp.cells_x; ++i)
      o << 0.5 * (f.x_velocity()[f.x_face_index(i, j)] + f.x_velocity()[f.x_face_index(i + 1, j)])
        << " "
        << 0.5 * (f.z_velocity()[f.z_face_index(i, j)] + f.z_velocity()[f.z_face_index(i, j + 1)])
        << " 0\n";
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

// One PNG of the bed through gnuplot (DESIGN.md: a runtime tool, not a library): the script
// dem/gnuplot/snapshot.gp, then the particles inline. Returns false if gnuplot failed.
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
  GnuplotScript script("snapshot", gnuplot_body("snapshot"), "dem/gnuplot",
                       "voidwave dem: a PNG snapshot of the bed");
  script
      .number("width", px_w)  // the positions to 9 digits, as the particles'
      .number("height", px_h)
      .text("output", tmp.string())
      .number("x_max", 1e3 * w, 9)
      .number("z_min", 1e3 * lo, 9)
      .number("z_max", 1e3 * hi, 9)
      .number("piston", 1e3 * zb, 9)
      .number("time", s.time(), 17);
  std::FILE* g = ::popen("gnuplot >/dev/null 2>&1", "w");
  if (g == nullptr) return false;
  std::fputs(script.script().c_str(), g);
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

}  // namespace voidwave::dem::detail

namespace voidwave::dem {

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
    const std::filesystem::path candidate = std::filesystem::path(dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate))
      return true;
  }
  return false;
}

}  // namespace voidwave::dem
