# voidwave_library(TARGET NAME): a module library as another project sees it after
# `cmake --install`: voidwave::NAME (an ALIAS in this build, an imported target from
# find_package(voidwave)), its public headers (the module's include/) installed to
# ${CMAKE_INSTALL_INCLUDEDIR}, the archive to ${CMAKE_INSTALL_LIBDIR}, in the export set
# voidwaveTargets that voidwaveConfig.cmake loads.
include(GNUInstallDirs)
function(voidwave_library target name)
  add_library(voidwave::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS ${target} EXPORT voidwaveTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
