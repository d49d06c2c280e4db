# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(granshock VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Event-driven code relies on honest infinities and IEEE comparisons: never -ffast-math / -Ofast.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -fno-fast-math)
option(GRANSHOCK_WERROR "Treat warnings as errors" OFF)
if(GRANSHOCK_WERROR)
  add_compile_options(-Werror)
endif()

find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE GRANSHOCK_GIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GRANSHOCK_GIT)
  set(GRANSHOCK_GIT "unknown")
endif()
configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/granshock/version.hpp @ONLY)

add_subdirectory(src/core)
add_subdirectory(src/fields)
add_subdirectory(src/md)
add_subdirectory(src/continuum)
add_subdirectory(src/track)
add_subdirectory(src/wedge)
add_subdirectory(apps/granshock)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
option(GRANSHOCK_BENCH "Build benchmarks" ON)
if(GRANSHOCK_BENCH)
  add_subdirectory(bench)
endif()
