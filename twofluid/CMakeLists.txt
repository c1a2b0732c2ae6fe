# twofluid: the continuum closures (shared by linear-stability and fitting) and the 1D
# two-fluid model of PHYSICS.md §5 with SUNDIALS time integration.
find_package(SUNDIALS 6.4 REQUIRED)
add_library(voidwave_twofluid src/closures.cpp src/column.cpp src/integrator.cpp src/run.cpp src/scene.cpp src/summary.cpp src/fixed_step.cpp)
target_include_directories(voidwave_twofluid PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
voidwave_library(voidwave_twofluid twofluid)
target_link_libraries(voidwave_twofluid
  PUBLIC voidwave_common Ceres::ceres Eigen3::Eigen
  PRIVATE SUNDIALS::cvodes_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunlinsolklu_shared)
