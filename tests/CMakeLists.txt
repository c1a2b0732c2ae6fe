include(GoogleTest)
# tests/ mirrors the modules: tests/<module>/ holds the tests of <module> (common, dem,
# twofluid, stability, fitting, apps: the command; pipeline, import, stress, install); the
# executables below group them by label. tests/support/: the helpers several use.
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/support)
# One executable per label group; labels: unit (seconds), verification (analytic limits,
# one method against another), regression (small scenes against committed references).
add_executable(voidwave_unit_tests
  common/scene_test.cpp
  common/properties_test.cpp
  common/fluid_forces_test.cpp
  common/bytes_test.cpp
  common/spectra_test.cpp
  dem/coarse_grain_test.cpp
  twofluid/closures_test.cpp
  apps/cli_test.cpp
  apps/bad_input_test.cpp
  apps/checkpoint_test.cpp
  apps/accepted_scene_test.cpp
  fuzz/scene_fuzz_entry.cpp
  fuzz/scene_fuzz_replay_test.cpp)
target_link_libraries(voidwave_unit_tests PRIVATE voidwave_cli GTest::gtest_main)
target_compile_definitions(voidwave_unit_tests PRIVATE VOIDWAVE_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  VOIDWAVE_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz" VOIDWAVE_STRESS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/stress")
gtest_discover_tests(voidwave_unit_tests PROPERTIES LABELS unit)

# Wave statistics (issue 16): block bootstrap, near field, weighting, coherence, noise verdict,
# band speed, ensembles on synthetic fields with known answers; `voidwave analyze`'s library
# side on synthetic run directories. Needs only voidwave_common.
add_executable(voidwave_statistics_tests common/wave_statistics_test.cpp common/analyze_test.cpp)
target_link_libraries(voidwave_statistics_tests PRIVATE voidwave_common GTest::gtest_main)
gtest_discover_tests(voidwave_statistics_tests PROPERTIES LABELS unit)

add_executable(voidwave_verification_tests
  common/drag_verification_test.cpp
  stability/stability_verification_test.cpp)
target_link_libraries(voidwave_verification_tests PRIVATE voidwave_stability GTest::gtest_main)
gtest_discover_tests(voidwave_verification_tests PROPERTIES LABELS verification)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dem/CMakeLists.txt)
  add_subdirectory(dem)
endif()

# `voidwave import lammps` (issue 21): tests/import/.
add_subdirectory(import)

# Schema-driven stress test of `voidwave stability` (issue 19): tests/stress/README.md.
add_subdirectory(stress)

add_executable(voidwave_twofluid_tests twofluid/twofluid_verification_test.cpp stability/global_verification_test.cpp
  twofluid/twofluid_convergence_test.cpp)
target_link_libraries(voidwave_twofluid_tests PRIVATE voidwave_stability GTest::gtest_main)
gtest_discover_tests(voidwave_twofluid_tests PROPERTIES LABELS verification)

add_executable(voidwave_regression_tests apps/regression_test.cpp)
target_link_libraries(voidwave_regression_tests PRIVATE voidwave_cli GTest::gtest_main)
target_compile_definitions(voidwave_regression_tests PRIVATE
  VOIDWAVE_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regression")
gtest_discover_tests(voidwave_regression_tests PROPERTIES LABELS regression)

# The seed study end to end in its --smoke size (issue 6: the whole pipeline in CI in under
# 3 minutes): four CFD-DEM runs of 300 beads, `voidwave analyze`, the gnuplot figures.
add_test(NAME seed_study_smoke COMMAND ${PROJECT_SOURCE_DIR}/results/seed/run.sh --smoke)
set_tests_properties(seed_study_smoke PROPERTIES LABELS verification TIMEOUT 600
  ENVIRONMENT "VOIDWAVE_BIN=$<TARGET_FILE:voidwave>")

# The pipeline (issue 8) at its smoke size: report and numbers, a rerun that recomputes
# nothing, and mpirun -np 2 giving the one-process result (tests/pipeline/).
add_test(NAME pipeline_smoke COMMAND ${PROJECT_SOURCE_DIR}/tests/pipeline/pipeline_test.sh
  $<TARGET_FILE:voidwave> ${CMAKE_CURRENT_BINARY_DIR}/pipeline-smoke)
set_tests_properties(pipeline_smoke PROPERTIES LABELS verification TIMEOUT 900)

# `cmake --install` into a temporary prefix and a project outside the tree built against
# find_package(voidwave) (issue 21): tests/install/.
add_test(NAME install_package COMMAND ${PROJECT_SOURCE_DIR}/tests/install/install_test.sh
  ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install-package)
set_tests_properties(install_package PROPERTIES LABELS install TIMEOUT 300)

# `voidwave --version`: the project version and the git revision (or "unknown" outside git).
add_test(NAME cli_version COMMAND ${PROJECT_SOURCE_DIR}/tests/install/version_test.sh
  $<TARGET_FILE:voidwave> ${PROJECT_VERSION} ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_version PROPERTIES LABELS unit)

# fitting/ (issue 7): bad input and closures files (unit), recovery of known closures
# from synthetic data (verification).
add_executable(voidwave_fitting_unit_tests fitting/fitting_test.cpp)
target_link_libraries(voidwave_fitting_unit_tests PRIVATE voidwave_cli GTest::gtest_main)
gtest_discover_tests(voidwave_fitting_unit_tests PROPERTIES LABELS unit)
add_executable(voidwave_fitting_cost_tests fitting/numeric_cost_test.cpp)
target_link_libraries(voidwave_fitting_cost_tests PRIVATE voidwave_fitting OpenMP::OpenMP_CXX
  GTest::gtest_main)
target_include_directories(voidwave_fitting_cost_tests PRIVATE ${PROJECT_SOURCE_DIR}/fitting/src)
gtest_discover_tests(voidwave_fitting_cost_tests PROPERTIES LABELS unit)
add_executable(voidwave_fitting_tests fitting/fitting_verification_test.cpp)
target_link_libraries(voidwave_fitting_tests PRIVATE voidwave_fitting GTest::gtest_main)
gtest_discover_tests(voidwave_fitting_tests PROPERTIES LABELS verification)

# Restart after kill -9 and SIGTERM/SIGINT, determinism: the built `voidwave` in child
# processes (one run against another, hence verification).
add_executable(voidwave_robustness_tests apps/robustness_test.cpp)
target_link_libraries(voidwave_robustness_tests PRIVATE GTest::gtest_main)
target_compile_definitions(voidwave_robustness_tests PRIVATE VOIDWAVE_BIN="$<TARGET_FILE:voidwave>"
  VOIDWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(voidwave_robustness_tests voidwave)
gtest_discover_tests(voidwave_robustness_tests PROPERTIES LABELS verification)

# `voidwave demo` (issue 8): the linearised 2x2 system against (D), the impulse response
# against the Briggs–Bers classification, the forced bed's growth against the seed's regimes.
add_executable(voidwave_demo_tests pipeline/demo_test.cpp)
target_link_libraries(voidwave_demo_tests PRIVATE voidwave_cli GTest::gtest_main)
gtest_discover_tests(voidwave_demo_tests PROPERTIES LABELS verification)
# The gnuplot scripts (common/gnuplot.hpp, pipeline/src/gnuplot.hpp, pipeline/gnuplot/*.gp,
# dem/gnuplot/snapshot.gp).
add_executable(voidwave_gnuplot_tests pipeline/gnuplot_test.cpp)
target_include_directories(voidwave_gnuplot_tests PRIVATE ${PROJECT_SOURCE_DIR}/pipeline/src)
target_link_libraries(voidwave_gnuplot_tests PRIVATE voidwave_pipeline GTest::gtest_main)
gtest_discover_tests(voidwave_gnuplot_tests PROPERTIES LABELS unit)

# The tree is clang-format clean (issue 20; scripts/check_format.sh says how to fix it).
add_test(NAME clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
set_tests_properties(clang_format PROPERTIES LABELS unit)
