#pragma once
// The scene reader's fuzzing entry point, shared by the libFuzzer target (scene_fuzzer.cpp,
// clang only) and the ctest replay of the regression inputs (scene_fuzz_replay_test.cpp).
//
// Input: the TOML text up to the first NUL byte; every further NUL-separated chunk is a
// --set override ("key=value"). Contract checked: Scene::from_string either throws
// InputError or returns a scene whose to_toml() reads back to the same hash, whose
// to_json() is valid JSON, and whose every present key reads with the accessor of its kind
// and holds a value in its range. Anything else (another exception, a crash, a sanitizer report)
// is a bug: the exception escapes to the caller.
#include <cstddef>
#include <cstdint>

namespace voidwave {
// Returns 1 when the input was a valid scene, 0 when it was refused with an InputError.
int fuzz_scene_input(const std::uint8_t* data, std::size_t size);
}  // namespace voidwave
