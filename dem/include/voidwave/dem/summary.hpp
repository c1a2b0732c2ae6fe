#pragma once
// summary.json of `voidwave dem`: the derived contact constants and the run's report, in SI
// units (the caller adds the command and the scene). summary.cpp.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/run.hpp"
#include "voidwave/dem/scene.hpp"

namespace voidwave::dem {

// nlohmann::json(k): the derived contact constants by their member names, in SI units.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ContactConstants, normal_stiffness, tangential_stiffness,
                                   damping_ratio, normal_damping_particle, normal_damping_wall,
                                   tangential_damping_particle, tangential_damping_wall,
                                   collision_time_particle, collision_time_wall, time_step,
                                   steps_per_collision, warnings)

// status "done" (the caller marks an interrupted run), the derived constants, the settle, the
// steps and times, the final energies and contacts, the output files in `dir`, and for
// CFD-DEM the fluid grid, timers and momentum balance.
nlohmann::json run_summary_json(const DemScene& ds, const ContactConstants& k, const RunReport& r,
                                const std::filesystem::path& dir);

}  // namespace voidwave::dem
