# libsdfcloth: the library every tool, test and binding links.

add_library(sdfcloth
  src/scene/json_reader.cpp
  src/scene/scene.cpp
  src/util/atomic_file.cpp
  src/util/errors.cpp
  src/util/hash.cpp
  src/mesh/tri_mesh.cpp
  src/mesh/validate.cpp
  src/mesh/winding_number.cpp
  src/mesh/distance.cpp
  src/io/mesh_io.cpp
  src/io/mesh_precheck.cpp
  src/io/vdb_io.cpp
  src/io/vdb_precheck.cpp
  src/io/frame_writer.cpp
  src/run/checkpoint.cpp
  src/run/resume.cpp
  src/run/run.cpp
  src/run/run_folder.cpp
  src/sdf/analytic.cpp
  src/sdf/vdb_sdf.cpp
  src/sdf/far_field.cpp
  src/sdf/value_floor.cpp
  src/sdf/mesh_sdf.cpp
  src/contact/closest_point.cpp
  src/bake/bake.cpp
  src/bake/accuracy.cpp
  src/cloth/constraints.cpp
  src/cloth/chains.cpp
  src/cloth/coloring.cpp
  src/sim/stretch.cpp
  src/sim/bending.cpp
  src/cloth/model.cpp
  src/sim/solver.cpp
  src/sim/keyframes.cpp
  src/sim/metrics.cpp
  src/sim/gravity.cpp
  src/sim/damping.cpp
  src/sim/pins.cpp
  src/sim/tethers.cpp
  src/contact/contact.cpp
  src/contact/response.cpp
  src/contact/sweep.cpp
  src/sim/collider.cpp
  src/sim/wind.cpp
  src/scene/build.cpp
  src/sim/jitter.cpp
  src/sim/penetration.cpp
)
add_library(sdfcloth::sdfcloth ALIAS sdfcloth)

# No module includes one above it (docs/ARCHITECTURE.md, "Layers"): checked before every build
# of the library, so a back-include fails the build.
add_custom_target(sdfcloth_layers
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake
  COMMENT "Checking libsdfcloth's layers"
  VERBATIM)
add_dependencies(sdfcloth sdfcloth_layers)

target_compile_features(sdfcloth PUBLIC cxx_std_17)
set_target_properties(sdfcloth PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  CXX_VISIBILITY_PRESET default
  POSITION_INDEPENDENT_CODE ON
  EXPORT_NAME sdfcloth)
target_include_directories(sdfcloth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(sdfcloth PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OpenVDB and TBB appear in public headers (grids, the bake's result), and so does nlohmann's
# json (scene/json_reader.h); assimp and xxhash do not.
target_link_libraries(sdfcloth
  PUBLIC OpenVDB::openvdb TBB::tbb Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE assimp::assimp PkgConfig::XXHASH)
target_compile_options(sdfcloth PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
# GCC lets every function of a shared library be interposed, so calls between its own inline
# functions (NanoVDB's and OpenVDB's accessors, our kernels) go through the PLT and are not
# inlined; we never interpose them (clang assumes this already).
target_compile_options(sdfcloth PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)

configure_file(include/sdfcloth/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/sdfcloth/version.h @ONLY)

# ---- install: headers, library, and a relocatable CMake package -------------------------
include(CMakePackageConfigHelpers)
set(SDFCLOTH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sdfcloth)
install(TARGETS sdfcloth EXPORT sdfclothTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/sdfcloth DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/sdfcloth/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sdfcloth)
install(EXPORT sdfclothTargets NAMESPACE sdfcloth:: DESTINATION ${SDFCLOTH_CMAKE_DIR})
get_target_property(_sdfcloth_type sdfcloth TYPE)
if(_sdfcloth_type STREQUAL "STATIC_LIBRARY")
  set(SDFCLOTH_STATIC_LIBRARY ON)
else()
  set(SDFCLOTH_STATIC_LIBRARY OFF)
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sdfclothConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sdfclothConfig.cmake INSTALL_DESTINATION ${SDFCLOTH_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sdfclothConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/sdfclothConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/sdfclothConfigVersion.cmake
  DESTINATION ${SDFCLOTH_CMAKE_DIR})
