# linear-stability: local dispersion relation (D) of PHYSICS.md §6, maps; later global modes.
add_library(voidwave_stability src/local.cpp src/map.cpp src/global.cpp)
target_include_directories(voidwave_stability PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(voidwave_stability PUBLIC voidwave_twofluid PRIVATE OpenMP::OpenMP_CXX)
