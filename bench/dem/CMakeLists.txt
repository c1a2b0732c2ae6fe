# Whole-run DEM benchmark against LAMMPS: run_dem_vs_lammps.sh drives this program.
add_executable(dem_vs_lammps dem_vs_lammps.cpp)
target_link_libraries(dem_vs_lammps PRIVATE voidwave_dem)

# Google Benchmark: cost of each compiled variant of the hot loop.
add_executable(dem_kernels_bench dem_kernels_bench.cpp)
target_link_libraries(dem_kernels_bench PRIVATE voidwave_dem benchmark::benchmark)
