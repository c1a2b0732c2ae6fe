#include "voidwave/dem/output.hpp"

#include <cstdio>
#include <sstream>

namespace voidwave::dem {

std::string particles_vtp(const DemSystem& system) {
  const auto p = system.particles();
  const std::size_t n = p.size();
  std::ostringstream s;
  s.precision(17);
  s << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData>\n<Piece NumberOfPoints=\"" << n
    << "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    << "<FieldData><DataArray type=\"Float64\" Name=\"TIME\" NumberOfTuples=\"1\" "
       "format=\"ascii\">"
    << system.time() << "</DataArray></FieldData>\n"
    << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << p.x[i] << " 0 " << p.z[i] << '\n';
  s << "</DataArray></Points>\n<PointData Scalars=\"diameter\" Vectors=\"velocity\">\n"
    << "<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << i << '\n';
  s << "</DataArray>\n<DataArray type=\"Float64\" Name=\"diameter\" format=\"ascii\">\n";
  const double d = system.parameters().particles.diameter;
  for (std::size_t i = 0; i < n; ++i) s << d << '\n';
  s << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" "
       "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << p.velocity_x[i] << " 0 " << p.velocity_z[i] << '\n';
  s << "</DataArray>\n<DataArray type=\"Float64\" Name=\"spin\" NumberOfComponents=\"3\" "
       "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << "0 " << p.spin[i] << " 0\n";
  s << "</DataArray>\n</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  return s.str();
}

std::string pvd_collection(const std::vector<std::pair<double, std::string>>& entries) {
  std::ostringstream s;
  s.precision(17);
  s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, file] : entries) {
    s << "<DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << file << "\"/>\n";
  }
  s << "</Collection>\n</VTKFile>\n";
  return s.str();
}

std::string commented(const std::string& preamble) {
  std::ostringstream s;
  std::istringstream lines(preamble);
  for (std::string line; std::getline(lines, line);) s << "# " << line << '\n';
  return s.str();
}

std::string csv_header(const std::string& preamble, const CsvHeaderText& text) {
  std::string h = commented(preamble);
  if (!text.what.empty()) h.append("# ").append(text.what).append("\n");
  h.append("# units: ").append(text.units).append("\n").append(text.columns).append("\n");
  return h;
}

std::string energies_csv_header(const std::string& preamble) {
  return csv_header(
      preamble, {"", "time s; energies J; overlaps m; bed_top, piston_position m; base_force N",
                 "time,translational,rotational,gravitational,normal_elastic,tangential_elastic,"
                 "particle_contacts,wall_contacts,base_contacts,coordination,max_overlap,"
                 "mean_overlap,base_force,bed_top,piston_position"});
}

std::string energies_csv_row(const DemSystem& system) {
  const auto e = system.energies();
  const auto c = system.contact_statistics();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%lld,%lld,%lld,%.6g,%.6g,%.6g,%.9g,%.9g,%.9g\n",
                system.time(), e.translational, e.rotational, e.gravitational, e.normal_elastic,
                e.tangential_elastic, static_cast<long long>(c.particle_contacts),
                static_cast<long long>(c.left_wall_contacts + c.right_wall_contacts),
                static_cast<long long>(c.base_contacts), c.coordination, c.max_overlap,
                c.mean_overlap, c.base_force, c.bed_top, system.piston_position());
  return buf;
}

std::string fields_csv_header(const std::string& preamble, std::string_view sampling) {
  const std::string what =
      "coarse-grained fields (dem/coarse_grain.hpp): slabs of dem.field_slab over the channel "
      "width x depth W, " +
      std::string(sampling);
  return csv_header(
      preamble,
      {what,
       "step -; time s since the piston started (its phase time); height m (slab "
       "centre above the mean piston position); solid_fraction -; particle_velocity m/s "
       "(volume-weighted vertical); stress_zz_kinetic, stress_zz_contact Pa (particle stress "
       "sigma_zz of PHYSICS.md §8, negative in compression: -sigma_zz is the particle "
       "pressure)",
       "step,time,height,solid_fraction,particle_velocity,stress_zz_kinetic,stress_zz_contact"});
}

std::string fields_csv_row(std::int64_t step, double time, double height, double solid_fraction,
                           double particle_velocity, double stress_zz_kinetic,
                           double stress_zz_contact) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%lld,%.9g,%.6g,%.9g,%.9g,%.9g,%.9g\n",
                static_cast<long long>(step), time, height, solid_fraction, particle_velocity,
                stress_zz_kinetic, stress_zz_contact);
  return buf;
}

std::string probes_csv_header(const std::string& preamble, std::string_view sampling) {
  const std::string what =
      "probe bands of dem.probe_thickness centred at dem.probe_heights, " + std::string(sampling);
  return csv_header(preamble,
                    {what,
                     "step -; time s since the piston started; probe_height m; solid_fraction -; "
                     "particle_velocity m/s",
                     "step,time,probe_height,solid_fraction,particle_velocity"});
}

std::string probes_csv_row(std::int64_t step, double time, double probe_height,
                           double solid_fraction, double particle_velocity) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%lld,%.9g,%.6g,%.9g,%.9g\n", static_cast<long long>(step), time,
                probe_height, solid_fraction, particle_velocity);
  return buf;
}

std::string lammps_data(const DemSystem& system, const std::string& title) {
  const auto p = system.particles();
  const auto& params = system.parameters();
  const double d = params.particles.diameter;
  std::ostringstream s;
  s.precision(17);
  s << title << "\n\n"
    << p.size() << " atoms\n1 atom types\n\n"
    << "0.0 " << params.container.width << " xlo xhi\n0.0 " << params.container.height
    << " ylo yhi\n"
    << -0.5 * d << " " << 0.5 * d << " zlo zhi\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    s << i + 1 << " 1 " << d << " " << params.particles.density << " " << p.x[i] << " " << p.z[i]
      << " 0.0\n";
  }
  return s.str();
}

}  // namespace voidwave::dem
