// `voidwave import lammps`: LAMMPS/LIGGGHTS particle dumps (dem/lammps_dump.hpp) into a run
// directory that `voidwave analyze`, `voidwave fit` and the pipeline read exactly as they read
// a `voidwave dem` run (dem/run.hpp):
//   fields.csv    the slab fields of dem/coarse_grain.hpp, one block of slabs per dump frame
//                 at or after `discard` (φ by exact sphere–slab volumes over width × depth ×
//                 dz, the volume-weighted vertical velocity, σ_zz kinetic from the velocity
//                 fluctuations and, with a stress/atom compute in the dump, σ_zz contact from
//                 the per-atom virials; PHYSICS.md §4, §8), in output.hpp's format
//   probes.csv    the probe bands of dem.probe_heights
//   scene.toml    the resolved scene (particles.count from the dump), with the import's
//                 provenance as comments: files, their hashes and timesteps, units, time step
//   summary.json  as voidwave dem's where analyze/fit read it (settle.solid_fraction: the
//                 settled frame's interior packing, φ_max of `fit --packing measured`), and
//                 the provenance under "import"
// Heights are above the mean base position `origin` along the vertical axis; time is the
// LAMMPS time (ITEM: TIME, else timestep × dt) minus `discard`, so that with `discard` the
// time the base starts to move the fields' clock is the piston's phase time, as voidwave
// dem's. The scene supplies what a dump does not hold: the channel width and slab depth,
// dem.field_slab and the probes, the base motion (for analyze), the fluid and closures (for
// fit); its particles.diameter and particles.density must match the dump's radius and mass.
//
// Everything is read and checked before anything is written; the outputs go to a temporary
// directory beside `out`, renamed into place at the end (a failed import leaves nothing).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "voidwave/dem/lammps_dump.hpp"

namespace voidwave::dem {

struct LammpsImportRequest {
  std::vector<std::string> dumps;      // files or '*' patterns (lammps_dump.hpp)
  std::filesystem::path scene;         // the scene file (TOML)
  std::vector<std::string> overrides;  // --set key=value
  std::filesystem::path out;           // the run directory to create
  char vertical = 'z';                 // LAMMPS axis that points up: 'y' (2D runs) or 'z'
  double discard = 0.0;  // LAMMPS time the base starts to move [s]; frames before are left out
  double origin = 0.0;   // LAMMPS coordinate of the mean base position [m]
  std::string units;     // --units; empty: the units command of lammps_input
  std::filesystem::path lammps_input;  // input script or log.lammps; empty: none
  double time_step =
      std::numeric_limits<double>::quiet_NaN();  // [s]; NaN: ITEM: TIME or lammps_input
  std::string stress_compute;  // compute stress/atom ID; empty: the only one in the dump
};

struct LammpsImportReport {
  std::filesystem::path out;
  std::vector<DumpFileInfo> files;
  std::int64_t frames = 0;            // written to fields.csv
  std::int64_t frames_discarded = 0;  // before `discard`
  std::int64_t particles = 0;
  double diameter = 0.0, density = 0.0;  // [m], [kg/m^3]
  double settled_solid_fraction =
      std::numeric_limits<double>::quiet_NaN();  // NaN: no settled frame
  double end_time = 0.0;                         // of the last frame, fields' clock [s]
  bool contact_stress = false;  // stress_zz_contact from a stress/atom compute (else NaN)
  std::vector<std::string> warnings;
  std::string summary_json;  // the summary.json written
};

// Throws InputError (bad request, scene, units, dump: naming file, timestep, column or atom,
// value and the allowed range). Warnings also go to `log`.
LammpsImportReport import_lammps(const LammpsImportRequest& request, std::ostream& log);

}  // namespace voidwave::dem
