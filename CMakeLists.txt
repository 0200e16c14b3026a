cmake_minimum_required(VERSION 3.20)
project(sdfcloth VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Cloth simulation against signed distance fields")

option(SDFCLOTH_BUILD_TESTS  "Build the unit and CLI tests"           ON)
option(SDFCLOTH_BUILD_TOOLS  "Build the sdfbake/sdfcloth command lines" ON)
option(SDFCLOTH_BUILD_BENCH  "Build the Google Benchmark programs"    ON)
option(SDFCLOTH_BUILD_PYTHON "Build the Python module (python/)"      OFF)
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
