// libFuzzer target for the scene reader (built by scripts/fuzz.sh: clang, VOIDWAVE_FUZZ=ON).
// The entry point and its contract: scene_fuzz_entry.hpp.
#include <cstddef>
#include <cstdint>

#include "scene_fuzz_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  voidwave::fuzz_scene_input(data, size);
  return 0;
}
