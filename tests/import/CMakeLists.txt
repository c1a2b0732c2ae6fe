# `voidwave import lammps` (issue 21). unit: the dump reader and the import on hand-written
# dumps, every bad input (exit 2, the message). verification: the Debian lammps package's lmp
# runs a small vibrated bed (in.vibrated_bed), voidwave imports it (exact slab volumes, the
# weight of the settled bed, a stress fit); it fails, not skips, without lmp.
include(GoogleTest)
add_executable(import_unit_tests lammps_dump_test.cpp)
target_link_libraries(import_unit_tests PRIVATE voidwave_cli GTest::gtest_main)
gtest_discover_tests(import_unit_tests TEST_PREFIX "import." PROPERTIES LABELS "unit")

add_executable(import_lammps_tests lammps_external_test.cpp)
target_link_libraries(import_lammps_tests PRIVATE voidwave_cli GTest::gtest_main)
target_compile_definitions(import_lammps_tests PRIVATE VOIDWAVE_IMPORT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(import_lammps_tests TEST_PREFIX "import." PROPERTIES LABELS "verification" TIMEOUT 300)
