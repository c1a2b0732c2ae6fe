# Run at every build (cmake -P): writes OUTPUT from TEMPLATE with VOIDWAVE_VERSION and the
# source tree's `git describe --always --dirty` ("unknown" without git or outside a git
# tree). configure_file rewrites OUTPUT only when its text changes, so an unchanged
# revision recompiles nothing.
set(VOIDWAVE_GIT_REVISION unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
    WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE revision RESULT_VARIABLE result
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(result EQUAL 0 AND NOT revision STREQUAL "")
    set(VOIDWAVE_GIT_REVISION ${revision})
  endif()
endif()
configure_file(${TEMPLATE} ${OUTPUT} @ONLY)
