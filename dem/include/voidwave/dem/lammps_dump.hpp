// Reading LAMMPS and LIGGGHTS particle dumps (`dump custom`, text, optionally gzipped) and the
// facts of a LAMMPS input script or log a dump does not hold (units, time step, the
// stress/atom compute), for `voidwave import lammps` (dem/lammps_import.hpp).
//
// A frame is
//   [ITEM: TIME / t]  ITEM: TIMESTEP / n  ITEM: NUMBER OF ATOMS / N
//   ITEM: BOX BOUNDS xx yy zz / 3 lines lo hi   ITEM: ATOMS name... / N lines
// Columns are found by their header names: id; x, y, z (or the unwrapped xu, yu, zu);
// vx, vy, vz; radius or diameter [m]; optional mass [kg]; optional per-atom stress of
// `compute ID all stress/atom`, written as c_ID[1] ... c_ID[6] (xx, yy, zz, xy, xz, yz), in
// LAMMPS' sign and units: S_ab = −(m v_a v_b + W_ab), pressure × volume [Pa m^3], so that the
// pressure tensor is −Σ S / V and the stress σ (negative in compression, PHYSICS.md §8) is
// +Σ S / V.
//
// Bad input is an InputError naming the file, the line or timestep, the column or atom and
// the allowed values. A truncated frame at the end of the last file of a series (a run still
// writing, or killed) is left out with a warning instead.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace voidwave::dem {

struct DumpFrame {
  std::int64_t timestep = 0;
  double time = std::numeric_limits<double>::quiet_NaN();  // ITEM: TIME [s]; NaN if absent
  std::array<std::array<double, 2>, 3> box{};              // lo, hi per axis [m]
  std::array<std::string, 3> boundary;                     // "pp", "ff", "fm", ...
  std::vector<std::int64_t> id;
  std::array<std::vector<double>, 3> position;  // [m]
  std::array<std::vector<double>, 3> velocity;  // [m/s]
  std::vector<double> diameter;                 // [m]
  std::vector<double> mass;                     // [kg]; empty without a mass column
  // S_vv of the stress compute for the vertical axis v [Pa m^3]; empty without one.
  std::vector<double> stress;
  std::string stress_compute;  // the ID of that compute; empty without one
  std::size_t size() const { return id.size(); }
};

struct DumpReadOptions {
  int vertical_axis = 2;       // 0 x, 1 y, 2 z: which component of the stress compute to keep
  std::string stress_compute;  // ID of the stress/atom compute; empty: the only c_ID with [1]..[6]
  bool last_file = false;      // a truncated final frame is left out with a warning (else an error)
};

struct DumpFileInfo {
  std::filesystem::path path;
  std::string hash;  // 16 hex digits, FNV-1a of the file's bytes (as stored)
  std::int64_t first_timestep = 0, last_timestep = 0;
  std::int64_t frames = 0;           // complete frames read
  std::string stress_compute;        // the compute whose column was read; empty: none
  std::vector<std::string> columns;  // of the first frame
};

// The first TIMESTEP of a dump file (to order a series); throws InputError if it has none.
std::int64_t first_dump_timestep(const std::filesystem::path& file);

// Reads every complete frame of `file` in order and passes it to `on_frame`. Warnings (a
// truncated last frame) are appended to `warnings`.
DumpFileInfo read_dump_file(const std::filesystem::path& file, const DumpReadOptions& options,
                            const std::function<void(const DumpFrame&)>& on_frame,
                            std::vector<std::string>& warnings);

// Dump arguments to files: an argument with '*' is a pattern as LAMMPS writes a series
// (dump.*.txt, '*' the timestep), matched in its directory; each must match a file. The files
// are ordered by their first timestep (not by name: dump.1000 sorts before dump.200 by name).
// Throws InputError for a missing file or a pattern without a match, and for two files that
// start at the same timestep.
std::vector<std::filesystem::path> expand_dump_arguments(const std::vector<std::string>& arguments);

// What a LAMMPS input script or log.lammps says about a run. Lines holding unexpanded
// variables ($) are skipped: LAMMPS echoes each such line expanded in the log.
struct LammpsRunFacts {
  std::filesystem::path file;
  std::string units;  // empty: no units command (LAMMPS' default is lj)
  int units_line = 0;
  struct TimeStep {
    double value;  // [s] in units si
    int line;
  };
  std::vector<TimeStep> time_steps;
  struct StressCompute {
    std::string id, temperature;        // temperature compute ID or NULL
    std::vector<std::string> keywords;  // ke pair bond ... virial; empty: all terms
    int line;
    // The per-atom stress includes the kinetic term −m v v: no keywords, or ke among them.
    bool includes_kinetic() const;
  };
  std::vector<StressCompute> stress_computes;
  const StressCompute* stress_compute(const std::string& id) const;  // nullptr if not defined
};
LammpsRunFacts read_lammps_run_facts(const std::filesystem::path& file);

}  // namespace voidwave::dem
