// Particle creation (lattice, file) and the settle phase.
#pragma once

#include <cstdint>
#include <filesystem>

#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/system.hpp"

namespace voidwave::dem {

// Loose square lattice with a random x-jitter, filled row by row from the bottom left:
// particle k sits in column k % columns, row k / columns at
//   x = first_x + column·pitch + U(−jitter, jitter),  z = first_z + row·pitch.
// The jitter comes from Python's random.uniform after random.seed(seed) (MT19937 with
// Python's init_by_array seeding and 53-bit doubles), so the defaults reproduce the
// LAMMPS anchor's make_lattice.py exactly (to the 10 digits it prints).
struct LatticeParameters {
  std::int64_t count = 2500;   // particles [-]
  std::int64_t columns = 16;   // particles per row [-]
  double pitch = 1.25e-3;      // centre spacing [m]
  double first_x = 0.625e-3;   // x of column 0 [m]
  double first_z = 0.625e-3;   // z of row 0 [m]
  double jitter = 5.0e-5;      // half-width of the uniform x-jitter [m]
  std::uint32_t seed = 12345;  // Python random.seed value
};

ParticleSet loose_lattice(const LatticeParameters& lattice);

// Reads the Atoms section of a LAMMPS data file (atom_style sphere: id type diameter
// density x y z; LAMMPS' 2D plane x–y is our x–z). Particles are returned in id order;
// velocities are zero. Throws ParameterError if a diameter or density differs from
// `particles` (the library is monodisperse), naming file, line and value.
ParticleSet read_lammps_data(const std::filesystem::path& file,
                             const ParticleProperties& particles);

// Settle phase as in the LAMMPS anchor's in.settle: run chunks of chunk_steps steps
// until the total kinetic energy (translational + rotational) is below
// kinetic_energy_threshold, at most max_chunks chunks.
struct SettleParameters {
  double kinetic_energy_threshold = 1.0e-10;  // [J]
  std::int64_t chunk_steps = 20000;           // [steps]
  std::int64_t max_chunks = 30;               // [-]
};

struct SettleReport {
  bool settled = false;
  std::int64_t steps = 0;       // steps run by settle()
  double kinetic_energy = 0.0;  // at the end [J]
};

SettleReport settle(DemSystem& system, const SettleParameters& settle_parameters = {});

}  // namespace voidwave::dem
