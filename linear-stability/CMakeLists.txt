# linear-stability: local dispersion relation (D) of PHYSICS.md §6, maps, global modes, the
# impulse response of the linearised model (FFTW, as common/ links it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
add_library(voidwave_stability src/local.cpp src/map.cpp src/global.cpp src/impulse.cpp src/report.cpp)
target_include_directories(voidwave_stability PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
voidwave_library(voidwave_stability stability)
target_link_libraries(voidwave_stability PUBLIC voidwave_twofluid PRIVATE OpenMP::OpenMP_CXX PkgConfig::FFTW3)
