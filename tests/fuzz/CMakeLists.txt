# libFuzzer target for the scene reader (VOIDWAVE_FUZZ=ON; scripts/fuzz.sh configures
# build-fuzz with clang and -fsanitize=fuzzer-no-link,address,undefined on everything, and
# this target links with -fsanitize=fuzzer). Not clang: no target, a warning.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(scene_fuzzer scene_fuzzer.cpp scene_fuzz_entry.cpp)
  target_link_libraries(scene_fuzzer PRIVATE voidwave_common)
  target_link_options(scene_fuzzer PRIVATE -fsanitize=fuzzer)
else()
  message(WARNING "VOIDWAVE_FUZZ=ON needs clang (libFuzzer): no scene_fuzzer target with ${CMAKE_CXX_COMPILER_ID}")
endif()
