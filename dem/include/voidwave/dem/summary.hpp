#pragma once
// summary.json of `voidwave dem`: the derived contact constants and the run's report, in SI
// units (the caller adds the command and the scene). summary.cpp.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "voidwave/dem/parameters.hpp"
#include "voidwave/dem/run.hpp"
#include "voidwave/dem/scene.hpp"

namespace voidwave::dem {

nlohmann::json contact_constants_json(const ContactConstants& k);
// status "done" (the caller marks an interrupted run), the derived constants, the settle, the
// steps and times, the final energies and contacts, the output files in `dir`, and for
// CFD-DEM the fluid grid, timers and momentum balance.
nlohmann::json run_summary_json(const DemScene& ds, const ContactConstants& k, const RunReport& r,
                                const std::filesystem::path& dir);

}  // namespace voidwave::dem
