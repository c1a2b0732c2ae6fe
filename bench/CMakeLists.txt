# Google Benchmark kernels (benchmarks, not tests).
add_executable(bench_stability bench_stability.cpp)
target_link_libraries(bench_stability PRIVATE voidwave_stability benchmark::benchmark)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dem/CMakeLists.txt)
  add_subdirectory(dem)
endif()

add_executable(twofluid_work_precision twofluid_work_precision.cpp)
target_link_libraries(twofluid_work_precision PRIVATE voidwave_twofluid)
