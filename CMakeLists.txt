cmake_minimum_required(VERSION 3.20)
project(sdfcloth VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Cloth simulation against signed distance fields")

option(SDFCLOTH_BUILD_TESTS  "Build the unit and CLI tests"           ON)
option(SDFCLOTH_BUILD_TOOLS  "Build the sdfbake/sdfcloth command lines" ON)
option(SDFCLOTH_BUILD_BENCH  "Build the Google Benchmark programs"    ON)
option(SDFCLOTH_BUILD_FUZZERS "Build the libFuzzer harnesses (fuzz/; clang 14, ASan+UBSan)" OFF)
# The Python module (python/) defaults to ON when pybind11 and Python 3's headers are found.
# Debian: build against /usr/bin/python3 (where python3-numpy/-pytest/-openvdb live), not a
# python3 that happens to come first on PATH (pyenv, conda); -DPython3_EXECUTABLE overrides.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 the module is built for")
endif()
find_package(Python3 QUIET COMPONENTS Interpreter Development)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(_sdfcloth_python_default ON)
else()
  set(_sdfcloth_python_default OFF)
  message(STATUS "sdfcloth: Python module OFF by default (needs Python 3 headers and pybind11: "
                 "apt-get install python3-dev pybind11-dev)")
endif()
option(SDFCLOTH_BUILD_PYTHON "Build the Python module (python/)" ${_sdfcloth_python_default})
option(BUILD_SHARED_LIBS     "Build libsdfcloth as a shared library"  ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SdfclothDependencies)
# Private dependencies of libsdfcloth (not needed by consumers of the installed shared library),
# found here so tests and tools see the same imported targets.
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET GLOBAL libxxhash)

# Build-tree binaries find libsdfcloth.so; installed ones look next to themselves.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

if(SDFCLOTH_BUILD_FUZZERS)
  include(fuzz/fuzzing.cmake) # sanitizer + coverage flags for everything, the library included
endif()
add_subdirectory(libsdfcloth)
if(SDFCLOTH_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(SDFCLOTH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SDFCLOTH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SDFCLOTH_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SDFCLOTH_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
