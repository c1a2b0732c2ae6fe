#pragma once
// `voidwave dem`: a DEM run of a scene, dry or with [fluid] coupled (PHYSICS.md §2-§3). The
// run itself is voidwave::dem::run_scene (dem/include/voidwave/dem/run.hpp); this is the
// thin driver: derived constants and progress on `err`, the JSON summary on `out`.
#include <iosfwd>
#include <string>

#include "voidwave/common/scene.hpp"

namespace voidwave {

// out_dir empty: "dem-out". restart_checkpoint empty: a fresh run; else a dem.ckpt written by
// an earlier run of the same scene physics, continued bitwise identically. Returns the exit
// code (0); throws InputError (bad scene, bad restart file) and
// NumericalError (a blow-up mid-run: step, particle, likely cause, last checkpoint kept).
int dem_command(const Scene& scene, const std::string& out_dir,
                const std::string& restart_checkpoint, bool json, std::ostream& out,
                std::ostream& err);

}  // namespace voidwave
