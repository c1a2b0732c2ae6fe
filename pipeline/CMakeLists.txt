# pipeline: `voidwave pipeline` as a library (study.hpp), and the teaching demos (demo.hpp): the whole study as named phases over
# the modules' commands, with a step cache (steps.hpp). Runs each step through a command
# runner its caller passes in (apps: run_cli), so it sits below apps and above the modules.
# The figures' gnuplot scripts are files, gnuplot/NAME.gp, built into the executable (a
# generated gnuplot_scripts.cpp) so that a figure writes its script beside its data wherever
# the command runs (src/gnuplot.hpp).
set(gnuplot_scripts harmonic spectra closures map forced-bed convective convective-xt)
set(gnuplot_entries "")
foreach(name IN LISTS gnuplot_scripts)
  set(gp ${CMAKE_CURRENT_SOURCE_DIR}/gnuplot/${name}.gp)
  file(READ ${gp} body)
  string(APPEND gnuplot_entries "      {\"${name}\", R\"gnuplot(${body})gnuplot\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${gp})
endforeach()
configure_file(src/gnuplot_scripts.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/gnuplot_scripts.cpp @ONLY)
add_library(voidwave_pipeline src/steps.cpp src/study.cpp src/size.cpp src/ranks.cpp src/ensemble.cpp
  src/figures.cpp src/report.cpp src/demo_convective.cpp src/demo_forced_bed.cpp src/gnuplot.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/gnuplot_scripts.cpp)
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
