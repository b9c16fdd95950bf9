cmake_minimum_required(VERSION 3.10)
project(xenocan)

find_package(catkin REQUIRED)
find_package(Threads REQUIRED)
# catkin on Debian 13 finds Python with FindPython (Interpreter only), which
# sends pybind11 down its FindPython path without the Development
# part (no python_add_library).  Ask for that part here, on Debian 12 too.
if(NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE "${PYTHON_EXECUTABLE}")  # the one catkin uses
endif()
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 REQUIRED)

catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES xenocan
)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

add_library(xenocan STATIC
  cpp/frame.cpp
  cpp/transport.cpp
  cpp/udp_transport.cpp
  cpp/socketcan_transport.cpp
  cpp/memory_transport.cpp
  cpp/profile.cpp
  cpp/codec.cpp
  cpp/protocol.cpp
  cpp/interface.cpp
)
target_include_directories(xenocan PUBLIC include)
target_compile_options(xenocan PRIVATE -Wall -Wextra)
target_link_libraries(xenocan PUBLIC Threads::Threads)

pybind11_add_module(xenocan_native cpp/bindings.cpp)
target_link_libraries(xenocan_native PRIVATE xenocan)
target_compile_options(xenocan_native PRIVATE -Wall -Wextra)
set_target_properties(xenocan_native PROPERTIES
  OUTPUT_NAME _native
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

# The SocketCAN check that runs inside qemu (test/vcan_qemu.sh): static, so
# the guest's initramfs needs no shared libraries.
add_executable(xenocan_socketcan_check test/socketcan_check.cpp)
target_link_libraries(xenocan_socketcan_check PRIVATE xenocan -static)
target_compile_options(xenocan_socketcan_check PRIVATE -Wall -Wextra)
set_target_properties(xenocan_socketcan_check PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/xenocan)

# A copied / moved XenoProtocol must not refer to the original's profile (test_protocol.py runs it).
add_executable(xenocan_protocol_copy_check test/protocol_copy_check.cpp)
target_link_libraries(xenocan_protocol_copy_check PRIVATE xenocan)
target_compile_options(xenocan_protocol_copy_check PRIVATE -Wall -Wextra)
set_target_properties(xenocan_protocol_copy_check PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/xenocan)

install(TARGETS xenocan_native LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(TARGETS xenocan xenocan_socketcan_check
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/xenocan DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
