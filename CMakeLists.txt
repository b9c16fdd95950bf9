# Top-level CMakeLists.txt of the ROSStuhl catkin workspace.
#
# The repository root is both the workspace and its source space: build it
# with `catkin_make --source .` (scripts/setup does) from the root.  This file
# does what catkin's own toplevel.cmake does, minus the search for a catkin
# inside the workspace (catkin comes from Debian, never from source here),
# and keeps catkin from mistaking build products for packages.
cmake_minimum_required(VERSION 3.10)
project(rosstuhl_workspace)

set(CATKIN_TOPLEVEL TRUE)

if(NOT DEFINED CMAKE_PREFIX_PATH AND NOT "$ENV{CMAKE_PREFIX_PATH}" STREQUAL "")
  string(REPLACE ":" ";" CMAKE_PREFIX_PATH "$ENV{CMAKE_PREFIX_PATH}")
endif()

set(CATKIN_TOPLEVEL_FIND_PACKAGE TRUE)
find_package(catkin QUIET NO_POLICY_SCOPE)
unset(CATKIN_TOPLEVEL_FIND_PACKAGE)
if(NOT catkin_FOUND)
  message(FATAL_ERROR "catkin not found: install Debian's 'catkin' package "
    "(scripts/setup does it) and build with scripts/setup or catkin_make.")
endif()

# catkin_workspace() looks for package.xml files under this folder; the build
# and devel spaces live here too and must not be searched.
foreach(_space "${CMAKE_BINARY_DIR}" "${CATKIN_DEVEL_PREFIX}")
  if(_space)
    file(MAKE_DIRECTORY "${_space}")
    file(WRITE "${_space}/CATKIN_IGNORE" "")
  endif()
endforeach()

catkin_workspace()
