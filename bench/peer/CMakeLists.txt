# Standalone build of the peer benchmark driver (pbd_cloth_collision) against a built copy of
# Bender et al.'s PositionBasedDynamics. NOT part of sdfcloth's build (the top-level
# CMakeLists.txt does not add this folder); see README.md here for the peer's fetch and build.
#
#   cmake -S bench/peer -B /tmp/peer/driver -DPBD_ROOT=/tmp/peer/pbd -DPBD_BUILD=/tmp/peer/build
#   cmake --build /tmp/peer/driver
cmake_minimum_required(VERSION 3.16)
project(sdfcloth_peer_pbd LANGUAGES CXX)

set(PBD_ROOT "" CACHE PATH "PositionBasedDynamics source tree")
set(PBD_BUILD "" CACHE PATH "PositionBasedDynamics build tree (has lib/ and CMakeCache.txt)")
if(NOT EXISTS "${PBD_ROOT}/Simulation/SimulationModel.h")
  message(FATAL_ERROR "PBD_ROOT='${PBD_ROOT}' is not a PositionBasedDynamics source tree")
endif()
if(NOT EXISTS "${PBD_BUILD}/CMakeCache.txt")
  message(FATAL_ERROR "PBD_BUILD='${PBD_BUILD}' is not a configured PositionBasedDynamics build tree")
endif()

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Same optimisation as sdfcloth's Release and the peer's libraries here: -O3, no -march=native.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# Take the peer's own configuration, so the driver sees the same Real and the same headers.
load_cache("${PBD_BUILD}" READ_WITH_PREFIX PEER_
  USE_DOUBLE_PRECISION EIGEN3_INCLUDE_DIR GenericParameters_INCLUDE_DIR
  Discregrid_INCLUDE_DIR Discregrid_LIB)
if(NOT PEER_GenericParameters_INCLUDE_DIR)   # the peer fetched it itself (ExternalProject)
  set(PEER_GenericParameters_INCLUDE_DIR "${PBD_BUILD}/GenericParameters/include")
endif()
if(NOT PEER_Discregrid_LIB)
  set(PEER_Discregrid_INCLUDE_DIR "${PBD_BUILD}/Discregrid/include")
  set(PEER_Discregrid_LIB "${PBD_BUILD}/Discregrid/lib/libDiscregrid.a")
endif()
if(NOT PEER_EIGEN3_INCLUDE_DIR)
  set(PEER_EIGEN3_INCLUDE_DIR "${PBD_ROOT}/extern/eigen")
endif()

find_package(OpenMP REQUIRED)

add_executable(pbd_cloth_collision pbd_cloth_collision.cpp)
target_include_directories(pbd_cloth_collision PRIVATE
  "${PBD_ROOT}" "${PEER_EIGEN3_INCLUDE_DIR}" "${PEER_GenericParameters_INCLUDE_DIR}"
  "${PEER_Discregrid_INCLUDE_DIR}")
if(PEER_USE_DOUBLE_PRECISION)
  target_compile_definitions(pbd_cloth_collision PRIVATE USE_DOUBLE)
endif()
target_compile_definitions(pbd_cloth_collision PRIVATE PBD_MODELS_DIR="${PBD_ROOT}/data/models")
target_link_libraries(pbd_cloth_collision PRIVATE
  "${PBD_BUILD}/lib/libSimulation.a"
  "${PBD_BUILD}/lib/libPositionBasedDynamics.a"
  "${PBD_BUILD}/lib/libUtils.a"
  "${PEER_Discregrid_LIB}"
  OpenMP::OpenMP_CXX)
message(STATUS "pbd_cloth_collision: Real = ${PEER_USE_DOUBLE_PRECISION} (ON: double), Eigen ${PEER_EIGEN3_INCLUDE_DIR}")
