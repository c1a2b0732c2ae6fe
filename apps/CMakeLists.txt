# apps: the thin `voidwave` command.
add_library(voidwave_cli cli.cpp dem_command.cpp demo_command.cpp fit_command.cpp)
target_include_directories(voidwave_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voidwave_cli PUBLIC voidwave_stability voidwave_fitting voidwave_dem CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(voidwave main.cpp)
target_link_libraries(voidwave PRIVATE voidwave_cli)
