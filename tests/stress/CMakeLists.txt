# Property-based stress test of `voidwave stability` (issue 19, tests/stress/README.md):
# random scenes drawn from the schema, each run as a child process and classified.
add_executable(voidwave_scene_schema_dump scene_schema_dump.cpp)
target_link_libraries(voidwave_scene_schema_dump PRIVATE voidwave_common)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  # CI size: 300 draws, fixed seed, ~15 s; failures are written to the build tree (the
  # hand-run long size, 5000 draws, writes them to tests/stress/regressions/). Label
  # verification: it needs the voidwave executable, which scripts/sanitize.sh (unit and
  # regression labels) does not build.
  add_test(NAME stress_stability
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stress_stability.py
      --voidwave $<TARGET_FILE:voidwave> --schema-dump $<TARGET_FILE:voidwave_scene_schema_dump>
      --draws 300 --seed 19 --replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions
      --failures ${CMAKE_CURRENT_BINARY_DIR}/failures)
  set_tests_properties(stress_stability PROPERTIES LABELS verification TIMEOUT 120)
endif()
