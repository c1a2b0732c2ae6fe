# DEM tests (PHYSICS.md §2). unit: seconds; verification: analytic limits.
include(GoogleTest)

add_executable(dem_unit_tests dem_unit_test.cpp)
target_link_libraries(dem_unit_tests PRIVATE voidwave_dem GTest::gtest_main)
gtest_discover_tests(dem_unit_tests TEST_PREFIX "dem." PROPERTIES LABELS "unit")

add_executable(dem_verification_tests dem_verification_test.cpp)
target_link_libraries(dem_verification_tests PRIVATE voidwave_dem GTest::gtest_main)
gtest_discover_tests(dem_verification_tests TEST_PREFIX "dem." PROPERTIES LABELS "verification")

# Scenes -> DEM parameters and bad inputs (unit), `voidwave dem` end to end (verification:
# restart against the uninterrupted run). Both call dem_command in voidwave_cli.
add_executable(dem_scene_tests dem_scene_test.cpp)
target_link_libraries(dem_scene_tests PRIVATE voidwave_cli GTest::gtest_main)
target_compile_definitions(dem_scene_tests PRIVATE VOIDWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(dem_scene_tests TEST_PREFIX "dem." PROPERTIES LABELS "unit")

add_executable(dem_command_tests dem_command_test.cpp)
target_link_libraries(dem_command_tests PRIVATE voidwave_cli GTest::gtest_main)
gtest_discover_tests(dem_command_tests TEST_PREFIX "dem." PROPERTIES LABELS "verification")

# The volume-averaged fluid alone (PHYSICS.md §4): Poiseuille convergence, uniform column,
# mass balance with a given voidage, Poisson pattern reuse, bad parameters.
add_executable(dem_fluid_tests fluid_test.cpp)
target_link_libraries(dem_fluid_tests PRIVATE voidwave_dem GTest::gtest_main)
gtest_discover_tests(dem_fluid_tests TEST_PREFIX "dem." PROPERTIES LABELS "verification")

# CFD-DEM coupling (PHYSICS.md §3–§4): exchange conservation, single bead, restart (unit);
# bed expansion and pressure drop of small homogeneous beds (verification).
add_executable(dem_coupling_tests coupling_test.cpp)
target_link_libraries(dem_coupling_tests PRIVATE voidwave_dem GTest::gtest_main)
gtest_discover_tests(dem_coupling_tests TEST_PREFIX "dem." PROPERTIES LABELS "verification")
