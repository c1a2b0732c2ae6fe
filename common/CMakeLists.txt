# common: properties, drag law, scene reading. Used by every module.
file(READ ${PROJECT_SOURCE_DIR}/scenes/seed.toml VOIDWAVE_SEED_SCENE)
file(READ ${PROJECT_SOURCE_DIR}/scenes/seed-dem-u030-vibrated.toml VOIDWAVE_SEED_DEM_SCENE)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/schema/scene.toml VOIDWAVE_SCENE_SCHEMA)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/schema/dem.toml VOIDWAVE_SCENE_SCHEMA_DEM)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/seed.toml
  ${PROJECT_SOURCE_DIR}/scenes/seed-dem-u030-vibrated.toml ${CMAKE_CURRENT_SOURCE_DIR}/schema/scene.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/schema/dem.toml)
configure_file(src/builtin_scenes.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenes.cpp @ONLY)

add_library(voidwave_common
  src/drag.cpp
  src/properties.cpp
  src/io.cpp
  src/gnuplot.cpp
  src/interrupt.cpp
  src/progress.cpp
  src/spectra.cpp
  src/analysis.cpp
  src/wave_statistics.cpp
  src/ensemble_statistics.cpp
  src/scene.cpp
  src/scene_schema.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenes.cpp)
target_include_directories(voidwave_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
voidwave_library(voidwave_common common)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
target_link_libraries(voidwave_common PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::FFTW3)
