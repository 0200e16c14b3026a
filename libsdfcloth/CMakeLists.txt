# libsdfcloth: the library every tool, test and binding links.

set(SDFCLOTH_SOURCES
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
  src/sdf/analytic.cpp
  src/sdf/vdb_sdf.cpp
  src/sdf/far_field.cpp
  src/sdf/value_floor.cpp
  src/sdf/mesh_sdf.cpp
  src/bake/bake.cpp
  src/bake/accuracy.cpp
  src/cloth/constraints.cpp
  src/cloth/chains.cpp
  src/cloth/coloring.cpp
  src/cloth/model.cpp
  src/contact/closest_point.cpp
  src/contact/contact.cpp
  src/contact/response.cpp
  src/contact/sweep.cpp
  src/sim/stretch.cpp
  src/sim/bending.cpp
  src/sim/solver.cpp
  src/sim/keyframes.cpp
  src/sim/metrics.cpp
  src/sim/gravity.cpp
  src/sim/damping.cpp
  src/sim/pins.cpp
  src/sim/tethers.cpp
  src/sim/collider.cpp
  src/sim/wind.cpp
  src/sim/jitter.cpp
  src/sim/penetration.cpp
  src/scene/json_reader.cpp
  src/scene/scene.cpp
  src/scene/build.cpp
  src/scene/wedge.cpp
  src/run/checkpoint.cpp
  src/run/resume.cpp
  src/run/run.cpp
  src/run/run_folder.cpp
)

# ---- layers ------------------------------------------------------------------------------
# Each module (docs/ARCHITECTURE.md, "Layers") compiles as its own object library that sees
# only its own headers and those of the modules below it: layers/<module>/ in the build tree
# links exactly those folders of include/sdfcloth/ and src/, and is the only sdfcloth include
# path its sources get. A back-include does not compile. (cmake/CheckLayers.cmake, the
# layers.* tests, also reads the include graph against the page.)
include(SdfclothLayers)
sdfcloth_read_layers(${PROJECT_SOURCE_DIR}/docs/ARCHITECTURE.md SDFCLOTH_LAYERS)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/ARCHITECTURE.md)
set(SDFCLOTH_LAYER_ROOT ${CMAKE_CURRENT_BINARY_DIR}/layers)
set(SDFCLOTH_LAYERS ${SDFCLOTH_LAYERS} PARENT_SCOPE)
set(SDFCLOTH_LAYER_ROOT ${SDFCLOTH_LAYER_ROOT} PARENT_SCOPE)
configure_file(include/sdfcloth/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/sdfcloth/version.h @ONLY)

# Third-party usage each module's sources compile with (the library links all of them).
set(_public_deps OpenVDB::openvdb TBB::tbb Threads::Threads nlohmann_json::nlohmann_json)
set(_private_deps_io assimp::assimp)
set(_private_deps_util PkgConfig::XXHASH)

set(_below "")
set(_objects "")
foreach(_m IN LISTS SDFCLOTH_LAYERS)
  list(APPEND _below ${_m})
  set(_root ${SDFCLOTH_LAYER_ROOT}/${_m})
  file(REMOVE_RECURSE ${_root})
  file(MAKE_DIRECTORY ${_root}/include/sdfcloth ${_root}/src)
  foreach(_seen IN LISTS _below)
    foreach(_part include/sdfcloth src)
      if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_part}/${_seen})
        file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${_part}/${_seen} ${_root}/${_part}/${_seen} SYMBOLIC)
      endif()
    endforeach()
  endforeach()
  file(CREATE_LINK ${CMAKE_CURRENT_BINARY_DIR}/include/sdfcloth/version.h ${_root}/include/sdfcloth/version.h SYMBOLIC)

  set(_sources ${SDFCLOTH_SOURCES})
  list(FILTER _sources INCLUDE REGEX "^src/${_m}/")
  if(NOT _sources)
    continue()
  endif()
  add_library(sdfcloth_${_m} OBJECT ${_sources})
  target_include_directories(sdfcloth_${_m} PRIVATE ${_root}/include ${_root}/src)
  target_link_libraries(sdfcloth_${_m} PRIVATE ${_public_deps} ${_private_deps_${_m}})
  target_compile_features(sdfcloth_${_m} PRIVATE cxx_std_17)
  set_target_properties(sdfcloth_${_m} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET default)
  target_compile_options(sdfcloth_${_m} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)
  # GCC lets every function of a shared library be interposed, so calls between its own inline
  # functions (NanoVDB's and OpenVDB's accessors, our kernels) go through the PLT and are not
  # inlined; we never interpose them (clang assumes this already).
  target_compile_options(sdfcloth_${_m} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
  list(APPEND _objects $<TARGET_OBJECTS:sdfcloth_${_m}>)
endforeach()
set(_listed ${SDFCLOTH_SOURCES})
foreach(_m IN LISTS SDFCLOTH_LAYERS)
  list(FILTER _listed EXCLUDE REGEX "^src/${_m}/")
endforeach()
if(_listed)
  message(FATAL_ERROR "libsdfcloth: sources outside every module of docs/ARCHITECTURE.md's layer line: ${_listed}")
endif()

add_library(sdfcloth ${_objects})
add_library(sdfcloth::sdfcloth ALIAS sdfcloth)

target_compile_features(sdfcloth PUBLIC cxx_std_17)
set_target_properties(sdfcloth PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  LINKER_LANGUAGE CXX
  EXPORT_NAME sdfcloth)
target_include_directories(sdfcloth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# OpenVDB and TBB appear in public headers (grids, the bake's result), and so does nlohmann's
# json (scene/json_reader.h); assimp and xxhash do not.
target_link_libraries(sdfcloth
  PUBLIC ${_public_deps}
  PRIVATE assimp::assimp PkgConfig::XXHASH)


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
