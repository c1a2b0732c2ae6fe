// Text formats of DEM outputs (DESIGN.md "Outputs"). Functions return the file content;
// the caller writes it atomically (voidwave::write_file_atomically in common/).
//   particles_vtp     VTK XML PolyData of one snapshot for ParaView: points (x, 0, z) [m],
//                     point data id, diameter [m], velocity (v_x, 0, v_z) [m/s],
//                     spin (0, ω, 0) [rad/s].
//   pvd_collection    the .pvd series file listing (time, snapshot file) pairs.
//   energies_csv_*    one row per call of time, energies and contact statistics, with a
//                     commented header naming units.
//   fields_csv_*      fields.csv, the coarse-grained slab fields (coarse_grain.hpp) that
//   probes_csv_*      `voidwave analyze` and `voidwave fit` read, and probes.csv: one format
//                     for every writer (voidwave dem, voidwave import lammps).
//   lammps_data       the positions as a LAMMPS data file (atom_style sphere, LAMMPS' x-y
//                     plane is our x-z), read back by read_lammps_data: e.g. a settled bed
//                     to start other runs from.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "voidwave/dem/system.hpp"

namespace voidwave::dem {

std::string particles_vtp(const DemSystem& system);

// entries: (time [s], file name relative to the .pvd)
std::string pvd_collection(const std::vector<std::pair<double, std::string>>& entries);

// Each line of `preamble` as a "# " comment line (the CSV headers' preambles).
std::string commented(const std::string& preamble);
// A CSV file's header: the preamble commented, "# WHAT" (none when empty), "# units: UNITS"
// and the column names.
struct CsvHeaderText {
  std::string_view what, units, columns;
};
std::string csv_header(const std::string& preamble, const CsvHeaderText& text);

// `preamble` is written as comment lines first (e.g. scene hash, resolved parameters).
std::string energies_csv_header(const std::string& preamble = "");
std::string energies_csv_row(const DemSystem& system);

// `preamble`: comment lines first; `sampling`: when the rows were taken.
std::string fields_csv_header(
    const std::string& preamble,
    std::string_view sampling = "every dem.field_interval after the settle phase");
// time [s] since the piston started; height [m] (slab centre above the mean piston position);
// stresses [Pa], negative in compression.
std::string fields_csv_row(std::int64_t step, double time, double height, double solid_fraction,
                           double particle_velocity, double stress_zz_kinetic,
                           double stress_zz_contact);
std::string probes_csv_header(const std::string& preamble,
                              std::string_view sampling = "every dem.field_interval");
std::string probes_csv_row(std::int64_t step, double time, double probe_height,
                           double solid_fraction, double particle_velocity);

// `title`: the first line (one line, without "atoms"). Positions to 17 digits (exact).
std::string lammps_data(const DemSystem& system, const std::string& title);

}  // namespace voidwave::dem
