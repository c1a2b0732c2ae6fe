// Scene keys of the CFD-DEM solver (PHYSICS.md §2): sections and keys that `voidwave dem`
// reads. Kept apart from the continuum keys (scene_schema.cpp); the same rules apply: SI
// units, every default justified in its help text.
#include "voidwave/common/scene.hpp"

namespace voidwave {

std::vector<SectionSpec> dem_scene_sections() { return {}; }

std::vector<KeySpec> dem_scene_keys() { return {}; }

}  // namespace voidwave
