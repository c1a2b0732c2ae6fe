#pragma once
// The pieces of run_scene (run.cpp: the phases of one run) that its other files hold: the
// output schedule, the writers of the run directory's files (run_outputs.cpp), and the bed a
// run starts from, fresh and settled or from a checkpoint checked against the scene
// (run_setup.cpp). Private to the dem library.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "voidwave/dem/coupling.hpp"
#include "voidwave/dem/output.hpp"
#include "voidwave/dem/run.hpp"
#include "voidwave/dem/scene.hpp"
#include "voidwave/dem/system.hpp"

namespace voidwave::dem::detail {

namespace fs = std::filesystem;

inline constexpr const char* kMetaFormat = "voidwave dem run 1";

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

// --- the run directory's files (run_outputs.cpp) -------------------------------------------

// The body of dem/gnuplot/NAME.gp (generated, cmake/voidwave_gnuplot.cmake).
std::string_view gnuplot_body(std::string_view name);

// The headers of energies.csv, contacts.csv and fluid.csv (csv_header, output.hpp: the
// preamble as comment lines, then what the rows hold, units, columns).
inline constexpr CsvHeaderText kEnergiesHeader{
    "energies of the bed: one row every dem.statistics_interval after the settle phase",
    "step -; time, piston_time s (piston_time = t - t_on, the piston phase time); energies J "
    "(gravitational: m g z, zero at z = 0); piston_position m; piston_velocity m/s",
    "step,time,piston_time,translational,rotational,gravitational,normal_elastic,"
    "tangential_elastic,total,piston_position,piston_velocity"};
inline constexpr CsvHeaderText kContactsHeader{
    "contact statistics: one row every dem.statistics_interval after the settle phase",
    "step -; time, piston_time s; contacts - (pairs; wall columns count particles touching the "
    "wall); coordination - (2 pairs / N, and with wall contacts); overlaps m; base_force N "
    "(normal force of the piston on the bed); bed_top m (max z + d/2)",
    "step,time,piston_time,particle_contacts,left_wall_contacts,right_wall_contacts,"
    "base_contacts,coordination,coordination_with_walls,max_overlap,mean_overlap,base_force,"
    "bed_top"};
inline constexpr CsvHeaderText kFluidHeader{
    "CFD-DEM fluid (dem/coupling.hpp): row means over the channel width of the fluid grid's "
    "cells, every dem.field_interval after the piston start",
    "step -; time s since the piston started; height m (cell centre, lab frame); voidage -; "
    "fluid_velocity m/s (vertical, interstitial); pressure Pa (outlet = 0, hydrostatic "
    "included)",
    "step,time,height,voidage,fluid_velocity,pressure"};
// One row of energies.csv / contacts.csv at the bed's step (`start`: the piston start S).
std::string energies_row(const DemSystem& s, std::int64_t start);
std::string contacts_row(const DemSystem& s, std::int64_t start);
// The rows of fields.csv and probes.csv (slab profile, probes) at the bed's step.
void field_rows(const DemSystem& s, const DemScene& scene, std::int64_t start,
                std::vector<std::string>& fields, std::vector<std::string>& probes);
// The rows of fluid.csv (CFD-DEM: row means of the fluid grid) at the bed's step.
void fluid_rows(const DemSystem& s, const CfdDemCoupling& c, std::int64_t start,
                std::vector<std::string>& rows);
// The fluid grid as VTK ImageData (ParaView).
std::string fluid_vti(const DemSystem& s, const CfdDemCoupling& c);
// The data rows of a CSV written by this module (first column: step) that the run would
// write up to `last_step`: the scheduled steps and end_step. An end-of-run row
// of a shorter run (not on the schedule) is dropped. None if the file does not exist.
std::vector<std::string> existing_rows(const fs::path& file, std::int64_t start,
                                       const Schedule& schedule, std::int64_t last_step,
                                       std::int64_t end_step);
void write_csv(const fs::path& file, const std::string& header,
               const std::vector<std::string>& rows);
// "snapshot_NNNNNN.EXT".
std::string snapshot_name(std::int64_t k, const char* ext);
// One PNG of the bed through gnuplot. Returns false if gnuplot failed.
bool write_png(const DemSystem& s, const fs::path& file);

// --- the bed a run starts from (run_setup.cpp) ----------------------------------------------

// A number with the 17 digits that read back to it.
std::string number_text(double v);
// The coupling parameters as the run file (dem.ckpt.json) records them.
nlohmann::json coupling_json(const CouplingParameters& c);
// Coupling messages in scene keys.
std::string coupling_in_scene_terms(std::string m);
// Loads the checkpoint of --restart: the scene may change the run length, the outputs and
// dem.threads, not the physics (InputError naming the first parameter that differs).
DemSystem load_same_physics(const fs::path& restart, const DemScene& scene,
                            const DemParameters& fixed_piston, std::string* attachment);
// The "settle" object of a settle-phase checkpoint's companion file; null for any other.
nlohmann::json settle_phase_meta(const fs::path& restart);
// The bed of a fresh run on the still base (InputError in scene terms).
DemSystem still_bed(const DemScene& scene);
// The settle phase, from rep.settle.steps; false when a signal stopped it (after a settle
// checkpoint, reported in `rep`).
bool settle_phase(const DemScene& scene, DemSystem& sys, RunReport& rep, const fs::path& checkpoint,
                  const ProgressCallback& emit_progress);

}  // namespace voidwave::dem::detail
