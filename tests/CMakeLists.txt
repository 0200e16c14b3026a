# Tests mirror libsdfcloth/src: tests/<module>/test_<unit>.cpp. Each file is its own gtest
# executable, registered with ctest by gtest_discover_tests so every TEST is one ctest test.
find_package(GTest REQUIRED)
include(GoogleTest)

# Meshes shared by the team live in ../shared/data/meshes beside the checkout. Tests that need
# them carry the "shared" label and report themselves skipped when the folder is missing.
get_filename_component(SDFCLOTH_SHARED_MESHES "${PROJECT_SOURCE_DIR}/../shared/data/meshes" ABSOLUTE)

add_library(sdfcloth_testutil STATIC util/test_paths.cpp util/run_command.cpp util/test_meshes.cpp)
target_link_libraries(sdfcloth_testutil PUBLIC sdfcloth::sdfcloth GTest::gtest)
target_include_directories(sdfcloth_testutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sdfcloth_testutil PRIVATE
  SDFCLOTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SDFCLOTH_SHARED_MESHES="${SDFCLOTH_SHARED_MESHES}"
  SDFCLOTH_BINARY_DIR="${PROJECT_BINARY_DIR}")

# sdfcloth_add_test(<name> <source>... [LABELS shared])
# Test suites whose name ends in "Shared" need ../shared/data/meshes: they get the label
# "shared" (and skip themselves when it is missing); all others get "unit". With LABELS shared
# the whole executable is "shared". Otherwise the executable is discovered twice with
# complementary filters, because gtest_discover_tests flattens list-valued properties
# (LABELS "unit;shared" would arrive as two arguments).
function(sdfcloth_add_test name)
  cmake_parse_arguments(T "" "" "LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE sdfcloth_testutil GTest::gtest_main)
  if("shared" IN_LIST T_LABELS)
    gtest_discover_tests(${name} PROPERTIES LABELS shared DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} TEST_FILTER "-*Shared.*" PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
    gtest_discover_tests(${name} TEST_FILTER "*Shared.*" TEST_LIST ${name}_shared_TESTS
                         PROPERTIES LABELS shared DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(util)
add_subdirectory(mesh)
add_subdirectory(io)
add_subdirectory(sdf)
add_subdirectory(bake)
add_subdirectory(cloth)
add_subdirectory(contact)
add_subdirectory(scene)
add_subdirectory(sim)
add_subdirectory(fuzz)
if(SDFCLOTH_BUILD_TOOLS)
  add_subdirectory(tools)
  add_subdirectory(hard) # the stability suite runs the sdfcloth tool
  add_subdirectory(character) # so does the character suite
endif()

# The installed CMake package works for a pipeline: install, then build tests/consumer against it.
add_test(NAME install.consumer_find_package
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer-test -DGENERATOR=${CMAKE_GENERATOR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(install.consumer_find_package PROPERTIES LABELS install TIMEOUT 600)
