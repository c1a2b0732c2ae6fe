// The installed voidwave libraries from another project: the local linear stability of the
// installed seed scene (PHYSICS.md §6). Prints the maximum temporal growth rate [1/s] and
// the classification; install_test.sh compares them with `voidwave stability --json`.
#include <cstdio>
#include <exception>
#include <string>

#include "voidwave/common/scene.hpp"
#include "voidwave/stability/local.hpp"
#include "voidwave/stability/map.hpp"

int main() {
  try {
    const voidwave::Scene scene =
        voidwave::Scene::from_file(std::string(VOIDWAVE_SCENES_DIR) + "/seed.toml");
    const voidwave::stability::LocalInputs in = voidwave::stability::local_inputs_from_scene(scene);
    const voidwave::stability::LocalDispersion d(
        voidwave::stability::uniform_bed(in.suspension, in.closures, in.superficial_velocity));
    std::printf("%.17g %s\n", d.max_temporal_growth().rate,
                std::string(voidwave::stability::to_string(d.classify())).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
