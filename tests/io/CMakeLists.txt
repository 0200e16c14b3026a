# test_mesh_io.cpp holds both suites: the self-contained one, and (with
# SDFCLOTH_TEST_SHARED_MESHES) the one over ../shared/data/meshes, labelled "shared".
# Imported targets are directory-scoped: libsdfcloth's find_package(assimp) is not visible here.
find_package(assimp REQUIRED)

sdfcloth_add_test(test_mesh_io test_mesh_io.cpp)
# Binary STL/PLY and glTF test files are written with Assimp::Exporter.
target_link_libraries(test_mesh_io PRIVATE assimp::assimp)

sdfcloth_add_test(test_mesh_io_shared test_mesh_io.cpp LABELS shared)
target_link_libraries(test_mesh_io_shared PRIVATE assimp::assimp)
target_compile_definitions(test_mesh_io_shared PRIVATE SDFCLOTH_TEST_SHARED_MESHES=1)
include(${CMAKE_CURRENT_SOURCE_DIR}/vdb_io.cmake)

# The shipped data/meshes must be exactly what the commands in data/meshes/README.md write.
if(TARGET sdfmeshgen)
  target_compile_definitions(test_mesh_io PRIVATE SDFMESHGEN_EXE="$<TARGET_FILE:sdfmeshgen>")
  add_dependencies(test_mesh_io sdfmeshgen)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/frame_writer.cmake)
