# DEM tests (PHYSICS.md §2). unit: seconds; verification: analytic limits.
include(GoogleTest)

add_executable(dem_unit_tests dem_unit_test.cpp)
target_link_libraries(dem_unit_tests PRIVATE voidwave_dem GTest::gtest_main)
gtest_discover_tests(dem_unit_tests TEST_PREFIX "dem." PROPERTIES LABELS "unit")

add_executable(dem_verification_tests dem_verification_test.cpp)
target_link_libraries(dem_verification_tests PRIVATE voidwave_dem GTest::gtest_main)
gtest_discover_tests(dem_verification_tests TEST_PREFIX "dem." PROPERTIES LABELS "verification")
