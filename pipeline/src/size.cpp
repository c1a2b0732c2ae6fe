// The study sizes of `voidwave pipeline --size` (smoke, quick, full).
#include "study_state.hpp"
#include "voidwave/common/error.hpp"

namespace voidwave::pipeline {

StudySize study_size(const std::string& size) {
  const std::vector<std::string> lean{"dem.png_interval=0", "dem.snapshot_interval=0",
                                      "dem.statistics_interval=0.01"};
  if (size == "smoke") {
    std::vector<std::string> s{
        "particles.count=300",        "dem.container_height=0.06",
        "dem.settle_max_time=0.5",    "dem.fluidize_time=0.5",
        "dem.duration=2.0",           "dem.probe_heights=[0.004, 0.008, 0.012]",
        "dem.checkpoint_interval=0.5"};
    s.insert(s.end(), lean.begin(), lean.end());
    return {
        s,
        {2.0, 3.0, 4.0},
        1,
        false,
        0.5,
        0.003,
        16,
        2,
        "smoke (CI): 300 beads (a 2 cm bed), 0.5 s fluidize, 2 s forced, one member per "
        "frequency, the solver fits capped at 2 iterations; checks the plumbing, not the physics"};
  }
  if (size == "quick") {
    std::vector<std::string> s{"particles.count=1000", "dem.container_height=0.12",
                               "dem.fluidize_time=2.0", "dem.duration=6.0",
                               "dem.probe_heights=[0.01, 0.02, 0.03, 0.04]"};
    s.insert(s.end(), lean.begin(), lean.end());
    return {s,
            {1.0, 2.0, 3.0},
            1,
            false,
            1.0,
            0.01,
            60,
            25,
            "quick: 1000 beads (a 6 cm bed), 2 s fluidize, 6 s forced, one member per "
            "frequency (4-14 whole cycles at 1-3 Hz after the 1 s discard)"};
  }
  if (size == "full")
    return {lean,
            {1.0, 2.0, 3.0},
            6,
            true,
            1.0,
            0.02,
            100,
            100,
            "full: the scene's bed (the seed: 2500 beads, 10 s forced), six members per (U, f) "
            "(120 cycles at 2 Hz, the experiment's ensemble), at U0 and 0.6 U0"};
  throw InputError("--size " + size + ": allowed smoke, quick, full");
}

}  // namespace voidwave::pipeline
