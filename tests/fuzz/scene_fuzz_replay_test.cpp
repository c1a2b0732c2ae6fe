// Replays every input in tests/fuzz/regressions/ (crashes the fuzzer found, kept after the
// fix), tests/fuzz/corpus/ (its minimised corpus) and tests/fuzz/seeds/ through the fuzzer's
// entry point: none may escape with anything but a refusal (InputError, caught inside) or
// crash. Runs without clang.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "scene_fuzz_entry.hpp"

namespace {

std::vector<std::filesystem::path> inputs(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

int replay(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return voidwave::fuzz_scene_input(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                    bytes.size());
}

TEST(SceneFuzzReplay, RegressionInputsAreRefusedOrReadCleanly) {
  const auto files = inputs(VOIDWAVE_FUZZ_DIR "/regressions");
  for (const auto& f : files) EXPECT_NO_THROW(replay(f)) << f;
  std::cout << files.size() << " regression inputs replayed\n";
}

TEST(SceneFuzzReplay, MinimisedCorpusReadsOrIsRefused) {
  // tests/fuzz/corpus/: the fuzzer's corpus after the runs of tests/fuzz/README.md, minimised
  // (libFuzzer -merge=1: the smallest set with the same coverage). Replayed here with g++,
  // and under ASan + UBSan by scripts/sanitize.sh.
  int valid = 0, refused = 0;
  for (const auto& f : inputs(VOIDWAVE_FUZZ_DIR "/corpus")) {
    int r = -1;
    EXPECT_NO_THROW(r = replay(f)) << f;
    (r == 1 ? valid : refused) += 1;
  }
  EXPECT_GE(valid + refused, 300);
  EXPECT_GT(valid, 10);
  EXPECT_GT(refused, 100);
  std::cout << valid + refused << " corpus inputs: " << valid << " valid scenes, " << refused
            << " refused\n";
}

TEST(SceneFuzzReplay, SeedCorpusReadsOrIsRefused) {
  // The seed corpus: the committed scenes read (1); the bad inputs of bad_input_test.cpp
  // (tests/fuzz/seeds/bad-*, exported by VOIDWAVE_EXPORT_BAD_SCENES) do not escape the entry
  // point: all but two are refused by the reader, those two by a model.
  int scenes = 0, refused = 0, seeds = 0;
  for (const auto& f : inputs(VOIDWAVE_SCENES_DIR)) {
    int r = -1;
    EXPECT_NO_THROW(r = replay(f)) << f;
    EXPECT_EQ(r, 1) << f;
    ++scenes;
  }
  for (const auto& f : inputs(VOIDWAVE_FUZZ_DIR "/seeds")) {
    int r = -1;
    EXPECT_NO_THROW(r = replay(f)) << f;
    if (!f.filename().string().starts_with("bad-")) continue;  // set-*: valid scenes with --set
    refused += r == 0;
    ++seeds;
  }
  EXPECT_GE(scenes, 3);
  EXPECT_GE(seeds, 30);
  EXPECT_EQ(refused, seeds - 2);  // the dry scene and the DEM t_c/k_n conflict: refused by a model
}

}  // namespace
