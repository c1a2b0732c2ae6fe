cmake_minimum_required(VERSION 3.25)
project(voidwave VERSION 0.1.0 LANGUAGES CXX)

# voidwave: voidage-wave instability in liquid-fluidized beds.
# CFD-DEM (dem/) -> fitted 1D two-fluid model (twofluid/, fitting/) -> linear
# stability (linear-stability/). All dependencies are Debian 12 packages; nothing is
# downloaded at build time. scripts/setup.sh installs them and builds.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VOIDWAVE_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(VOIDWAVE_BENCHMARKS "Build the Google Benchmark kernels in bench/" ON)
option(VOIDWAVE_TESTS "Build the GoogleTest suite in tests/" ON)
option(VOIDWAVE_FUZZ "Build the scene reader's libFuzzer target (clang only; scripts/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(VOIDWAVE_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Ceres 2.1 REQUIRED)  # ceres::Jet for closure derivatives; fitting/
find_package(OpenMP REQUIRED)

include(GNUInstallDirs)
include(cmake/voidwave_library.cmake)
include(cmake/voidwave_gnuplot.cmake)
set(VOIDWAVE_SCENES_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/voidwave/scenes)

add_subdirectory(common)
add_subdirectory(twofluid)
add_subdirectory(linear-stability)
add_subdirectory(fitting)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dem/CMakeLists.txt)
  add_subdirectory(dem)
endif()
add_subdirectory(pipeline)
add_subdirectory(apps)

# `cmake --install build --prefix PREFIX`: the voidwave command, the libraries with their
# public headers, scenes/, and the CMake package another project finds with
# find_package(voidwave) (then links voidwave::stability etc.).
install(TARGETS voidwave RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes/ DESTINATION ${VOIDWAVE_SCENES_INSTALL_DIR})
include(CMakePackageConfigHelpers)
set(VOIDWAVE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/voidwave)
install(EXPORT voidwaveTargets NAMESPACE voidwave:: DESTINATION ${VOIDWAVE_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/voidwaveConfig.cmake.in ${PROJECT_BINARY_DIR}/voidwaveConfig.cmake
  INSTALL_DESTINATION ${VOIDWAVE_CMAKE_INSTALL_DIR} PATH_VARS VOIDWAVE_SCENES_INSTALL_DIR)
# 0.x: a minor version may break the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/voidwaveConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/voidwaveConfig.cmake ${PROJECT_BINARY_DIR}/voidwaveConfigVersion.cmake
  DESTINATION ${VOIDWAVE_CMAKE_INSTALL_DIR})

if(VOIDWAVE_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VOIDWAVE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(VOIDWAVE_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
