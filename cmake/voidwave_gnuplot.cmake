# voidwave_gnuplot_scripts(TARGET NAMESPACE FOLDER NAME...): a module's gnuplot scripts are
# files, FOLDER/NAME.gp (FOLDER relative to the module's source directory), built into TARGET
# as NAMESPACE::gnuplot_body(NAME) (a generated gnuplot_scripts.cpp from
# cmake/gnuplot_scripts.cpp.in), so that a command writes or runs them wherever it runs
# (common/gnuplot.hpp). Editing a script reconfigures the build.
function(voidwave_gnuplot_scripts target namespace folder)
  set(gnuplot_entries "")
  foreach(name IN LISTS ARGN)
    set(gp ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/${name}.gp)
    file(READ ${gp} body)
    string(APPEND gnuplot_entries "      {\"${name}\", R\"gnuplot(${body})gnuplot\"},\n")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${gp})
  endforeach()
  set(gnuplot_namespace ${namespace})
  file(RELATIVE_PATH gnuplot_folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${folder})
  configure_file(${PROJECT_SOURCE_DIR}/cmake/gnuplot_scripts.cpp.in
    ${CMAKE_CURRENT_BINARY_DIR}/gnuplot_scripts.cpp @ONLY)
  target_sources(${target} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gnuplot_scripts.cpp)
endfunction()
