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

// Random sequential insertion: centres drawn uniformly in [x_min, x_max] × [z_min, z_max]
// (std::mt19937_64 seeded with `seed`, so reproducible everywhere), a candidate kept if
// it is at least diameter + gap from every kept centre. Throws ParameterError when
// `count` particles do not fit after max_attempts draws (region too small / too dense;
// random sequential insertion jams near a 2D area fraction of ≈ 0.55).
struct RandomInsertionParameters {
  std::int64_t count = 100;              // particles [-]
  double diameter = 1.0e-3;              // d [m]
  double x_min = 0.5e-3;                 // region for the centres [m]
  double x_max = 19.5e-3;                // [m]
  double z_min = 0.5e-3;                 // [m]
  double z_max = 0.1;                    // [m]
  double gap = 1.0e-5;                   // minimum surface separation [m]
  std::uint64_t seed = 1;                // [-]
  std::int64_t max_attempts = 10000000;  // [-]
};

ParticleSet random_insertion(const RandomInsertionParameters& insertion);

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
