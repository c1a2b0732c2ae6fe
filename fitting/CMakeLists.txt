# fitting: Ceres fits of P_p(phi) and mu_p(phi) to simulation data (stress, forced response,
# waveform; PHYSICS.md §6–§8), writing closures.toml. Reads run directories (files), not
# dem internals.
add_library(voidwave_fitting src/family.cpp src/data.cpp src/solve.cpp src/result.cpp src/stress_fit.cpp
  src/response_fit.cpp src/waveform_fit.cpp src/fit_runs.cpp)
target_include_directories(voidwave_fitting PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
voidwave_library(voidwave_fitting fitting)
target_link_libraries(voidwave_fitting PUBLIC voidwave_stability Ceres::ceres Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
