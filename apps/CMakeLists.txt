# apps: the thin `voidwave` command (parse, call the libraries, print).
# version.cpp: the version and git revision of `voidwave --version`, regenerated at every
# build (rewritten only when the revision changes).
add_custom_target(voidwave_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVOIDWAVE_VERSION=${PROJECT_VERSION}
          -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "voidwave: git revision for --version")
add_library(voidwave_cli cli.cpp analyze_command.cpp dem_command.cpp demo_command.cpp fit_command.cpp import_command.cpp pipeline_command.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_dependencies(voidwave_cli voidwave_revision)
target_include_directories(voidwave_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voidwave_cli PUBLIC voidwave_pipeline voidwave_stability voidwave_fitting voidwave_dem CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(voidwave main.cpp)
target_link_libraries(voidwave PRIVATE voidwave_cli)
