# Whole-run DEM benchmark against LAMMPS: run_dem_vs_lammps.sh drives this program.
add_executable(dem_vs_lammps dem_vs_lammps.cpp)
target_link_libraries(dem_vs_lammps PRIVATE voidwave_dem)
