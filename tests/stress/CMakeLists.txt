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
  # The other commands (stress_commands.py: twofluid, stability map and global, dem, CFD-DEM,
  # analyze and fit on small generated runs). CI replays one reproducer of every defect
  # fixed so far (regressions-commands/, ~6 s) and runs the random CI size (--size ci,
  # seed 19, ~35 s); the long size (~12 min, zero failures: results/stress/README.md) is a
  # benchmark, run by hand.
  add_test(NAME stress_commands_replay
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stress_commands.py
      --voidwave $<TARGET_FILE:voidwave> --schema-dump $<TARGET_FILE:voidwave_scene_schema_dump>
      --size ci --draws-twofluid 0 --draws-map 0 --draws-global 0 --draws-dem 0 --draws-cfd-dem 0
      --draws-fit 0 --draws-analyze 0 --replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions-commands
      --failures ${CMAKE_CURRENT_BINARY_DIR}/failures-commands)
  set_tests_properties(stress_commands_replay PROPERTIES LABELS verification TIMEOUT 120)
  add_test(NAME stress_commands_ci
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stress_commands.py
      --voidwave $<TARGET_FILE:voidwave> --schema-dump $<TARGET_FILE:voidwave_scene_schema_dump>
      --size ci --failures ${CMAKE_CURRENT_BINARY_DIR}/failures-commands-ci)
  set_tests_properties(stress_commands_ci PROPERTIES LABELS verification TIMEOUT 240)
endif()
