// Text formats of DEM outputs (DESIGN.md "Outputs"). Functions return the file content;
// the caller writes it atomically (voidwave::write_file_atomically in common/).
//   particles_vtp     VTK XML PolyData of one snapshot for ParaView: points (x, 0, z) [m],
//                     point data id, diameter [m], velocity (v_x, 0, v_z) [m/s],
//                     spin (0, ω, 0) [rad/s].
//   pvd_collection    the .pvd series file listing (time, snapshot file) pairs.
//   energies_csv_*    one row per call of time, energies and contact statistics, with a
//                     commented header naming units.
//   lammps_data       the positions as a LAMMPS data file (atom_style sphere, LAMMPS' x-y
//                     plane is our x-z), read back by read_lammps_data: e.g. a settled bed
//                     to start other runs from.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "voidwave/dem/system.hpp"

namespace voidwave::dem {

std::string particles_vtp(const DemSystem& system);

// entries: (time [s], file name relative to the .pvd)
std::string pvd_collection(const std::vector<std::pair<double, std::string>>& entries);

// `preamble` is written as comment lines first (e.g. scene hash, resolved parameters).
std::string energies_csv_header(const std::string& preamble = "");
std::string energies_csv_row(const DemSystem& system);

// `title`: the first line (one line, without "atoms"). Positions to 17 digits (exact).
std::string lammps_data(const DemSystem& system, const std::string& title);

}  // namespace voidwave::dem
