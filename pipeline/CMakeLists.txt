# pipeline: `voidwave pipeline` as a library (study.hpp), and the teaching demos (demo.hpp): the whole study as named phases over
# the modules' commands, with a step cache (steps.hpp). Runs each step through a command
# runner its caller passes in (apps: run_cli), so it sits below apps and above the modules.
add_library(voidwave_pipeline src/steps.cpp src/study.cpp src/dem_phase.cpp src/size.cpp
  src/ranks.cpp src/ensemble.cpp src/figures.cpp src/report.cpp src/demo_convective.cpp src/demo_forced_bed.cpp src/gnuplot.cpp)
# The figures' gnuplot scripts are files, gnuplot/NAME.gp, built in (src/gnuplot.hpp).
voidwave_gnuplot_scripts(voidwave_pipeline voidwave::pipeline gnuplot
  harmonic spectra closures map forced-bed convective convective-xt)
# Not installed as a voidwave:: package library: it is the command's own study driver
# (and links MPI when found), not an interface other projects build on.
target_include_directories(voidwave_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(voidwave_pipeline PUBLIC voidwave_fitting voidwave_dem nlohmann_json::nlohmann_json)
# MPI is optional (issue 8): with Open MPI the pipeline deals its CFD-DEM runs over the ranks
# of `mpirun -np N voidwave pipeline`; without it the build still works (one process).
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(voidwave_pipeline PRIVATE MPI::MPI_CXX)
  target_compile_definitions(voidwave_pipeline PRIVATE VOIDWAVE_HAVE_MPI)
  message(STATUS "voidwave: MPI found (${MPI_CXX_LIBRARY_VERSION_STRING}): pipeline runs over mpirun ranks")
else()
  message(STATUS "voidwave: MPI not found: the pipeline runs in one process")
endif()
