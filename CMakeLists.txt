cmake_minimum_required(VERSION 3.25)
project(aeroact VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# The onboard computer's share alone (deploy/arm64/build.sh: the arm64 cross-build): the shared
# runtime, the onboard processes, the launcher, clock sync and their unit tests.
option(AEROACT_ONBOARD_ONLY "build only what runs on the onboard computer" OFF)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# Warnings for our own code only; generated code is compiled without them.
add_library(aeroact_warnings INTERFACE)
target_compile_options(aeroact_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

set(AEROACT_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
set(AEROACT_CONFIG_DIR ${CMAKE_SOURCE_DIR}/deploy/config)

include(CTest)
enable_testing()

add_subdirectory(services)
add_subdirectory(onboard)
if(NOT AEROACT_ONBOARD_ONLY)
  add_subdirectory(offboard)
endif()
add_subdirectory(tools)
add_subdirectory(tests)
