# A project outside voidwave that uses its installed libraries (tests/install/install_test.sh):
# find_package(voidwave), link voidwave::stability, read an installed scene.
cmake_minimum_required(VERSION 3.25)
project(voidwave_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(voidwave 0.1 REQUIRED)
foreach(name common twofluid stability fitting dem)
  if(NOT TARGET voidwave::${name})
    message(FATAL_ERROR "find_package(voidwave) gave no voidwave::${name}")
  endif()
endforeach()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE voidwave::stability)
target_compile_definitions(consumer PRIVATE VOIDWAVE_SCENES_DIR="${voidwave_SCENES_DIR}")
