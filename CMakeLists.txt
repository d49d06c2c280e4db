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
# AddressSanitizer + UndefinedBehaviorSanitizer for the engine's tests (`make test-sanitize`, part
# of `make test`): any report aborts the test
option(GRANSHOCK_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(GRANSHOCK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # GCC 12's -Wmaybe-uninitialized misfires inside libstdc++ (std::regex, std::function) under ASan
  add_compile_options(-Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
# the Python module links the same static libraries: they are built position-independent
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# ... without the cost of symbol interposition, which nothing here relies on (GCC otherwise stops
# inlining and interprocedural optimisation of exported functions under -fPIC)
add_compile_options(-fno-semantic-interposition)
# Debian's /usr/bin/python3 (the python3 first on PATH may be another interpreter without numpy)
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
set(PYBIND11_PYTHON_VERSION 3 CACHE STRING "")
set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "")
find_package(pybind11 CONFIG REQUIRED)

execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE GRANSHOCK_GIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GRANSHOCK_GIT)
  set(GRANSHOCK_GIT "unknown")
endif()
configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/granshock/version.hpp @ONLY)

include(GNUInstallDirs)
# `cmake --install BUILD --prefix PREFIX`: PREFIX/bin/granshock, PREFIX/share/granshock/configs,
# PREFIX/lib/python3/dist-packages/granshock (the package, its compiled core and the figure
# scripts), the docs in PREFIX/share/doc/granshock; the executable finds its configs and scripts
# there (src/paper/paper.cpp)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/granshock/configs)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

add_subdirectory(src/core)
add_subdirectory(src/grains)
add_subdirectory(src/fields)
add_subdirectory(src/md)
add_subdirectory(src/dsmc)
add_subdirectory(src/continuum)
add_subdirectory(src/track)
add_subdirectory(src/parallel)
add_subdirectory(src/setups/wedge)
add_subdirectory(src/analysis)
add_subdirectory(src/drivers)
add_subdirectory(src/paper)
add_subdirectory(apps/granshock)
add_subdirectory(python)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
option(GRANSHOCK_BENCH "Build benchmarks" ON)
if(GRANSHOCK_BENCH)
  add_subdirectory(bench)
endif()
