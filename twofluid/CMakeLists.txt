# twofluid: the continuum closures (shared by linear-stability and fitting) and, later,
# the 1D two-fluid model on SUNDIALS.
add_library(voidwave_twofluid src/closures.cpp)
target_include_directories(voidwave_twofluid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(voidwave_twofluid PUBLIC voidwave_common Ceres::ceres Eigen3::Eigen)
