# voidwave_dem: 2D DEM core (PHYSICS.md §2). OpenMP is found by the top level.
add_library(voidwave_dem
  src/parameters.cpp
  src/system.cpp
  src/system_neighbours.cpp
  src/system_forces.cpp
  src/system_diagnostics.cpp
  src/checkpoint.cpp
  src/initial_conditions.cpp
  src/output.cpp
  src/scene.cpp
  src/summary.cpp
  src/run.cpp
  src/run_outputs.cpp
  src/run_setup.cpp
  src/coarse_grain.cpp
  src/lammps_dump.cpp
  src/lammps_import.cpp
  src/fluid.cpp
  src/coupling.cpp
  src/coupling_exchange.cpp
  src/energy_guard.cpp)
target_include_directories(voidwave_dem PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
voidwave_library(voidwave_dem dem)
# The PNG snapshots' gnuplot script is a file, gnuplot/snapshot.gp, built in (run_outputs.cpp).
voidwave_gnuplot_scripts(voidwave_dem voidwave::dem::detail gnuplot snapshot)
target_compile_features(voidwave_dem PUBLIC cxx_std_20)
# voidwave_common: scenes (scene.cpp), errors and atomic file writes (run.cpp).
target_link_libraries(voidwave_dem PUBLIC voidwave_common OpenMP::OpenMP_CXX)
# Eigen: the fluid's sparse pressure Poisson (fluid.hpp exposes Eigen types).
target_link_libraries(voidwave_dem PUBLIC Eigen3::Eigen)
