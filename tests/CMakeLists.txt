# Tests mirror libsdfcloth/src: tests/<module>/test_<unit>.cpp. Each file is its own gtest
# executable, registered with ctest by gtest_discover_tests so every TEST is one ctest test.
find_package(GTest REQUIRED)
include(GoogleTest)

# Extra compile options for the test programs alone (not the library they test): the sanitizer
# build (tools/sanitize.sh) builds them at -O0, three times faster to compile.
set(SDFCLOTH_TEST_COMPILE_OPTIONS "" CACHE STRING "Extra compile options of the test programs")
separate_arguments(_sdfcloth_test_options UNIX_COMMAND "${SDFCLOTH_TEST_COMPILE_OPTIONS}")
add_compile_options(${_sdfcloth_test_options})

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
# COST <n>: ctest's scheduling weight for every test of the executable (about its seconds), so a
# parallel run starts the long ones first instead of ending on one of them alone.
function(sdfcloth_add_test name)
  cmake_parse_arguments(T "" "COST" "LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE sdfcloth_testutil GTest::gtest_main)
  set(_cost 0)
  if(T_COST)
    set(_cost ${T_COST})
  endif()
  if("shared" IN_LIST T_LABELS)
    gtest_discover_tests(${name} PROPERTIES LABELS shared COST ${_cost} DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} TEST_FILTER "-*Shared.*" PROPERTIES LABELS unit COST ${_cost} DISCOVERY_TIMEOUT 60)
    gtest_discover_tests(${name} TEST_FILTER "*Shared.*" TEST_LIST ${name}_shared_TESTS
                         PROPERTIES LABELS shared COST ${_cost} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# sdfcloth_add_robustness_cases(<suite> <cases.json> TIMEOUT <s> [ONLY <label>]
#                                [LONG <regex> LONG_TIMEOUT <s>])
# One ctest test per case of a `sdfcloth robustness` case file: `<suite>.<case>`, running
# `sdfcloth robustness <cases.json> --case <case>` into <build>/<suite>/<case>, label <suite>
# (plus "shared" for the cases that bake a team mesh: they exit 77, reported as skipped, when
# ../shared/data/meshes is missing). ONLY: just the cases that carry that label; LONG: cases
# whose name matches get LONG_TIMEOUT instead of TIMEOUT.
function(sdfcloth_add_robustness_cases suite cases)
  cmake_parse_arguments(R "" "TIMEOUT;ONLY;LONG;LONG_TIMEOUT" "" ${ARGN})
  # The runner writes into <build>/<suite>/<case> and refuses a missing parent folder.
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/${suite})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${cases})
  file(READ ${cases} _json)
  string(JSON _n LENGTH ${_json} cases)
  math(EXPR _last "${_n} - 1")
  foreach(i RANGE ${_last})
    string(JSON _name GET ${_json} cases ${i} name)
    string(JSON _case_labels ERROR_VARIABLE _no_labels GET ${_json} cases ${i} labels)
    if(_no_labels)
      set(_case_labels "")
    endif()
    if(R_ONLY AND NOT _case_labels MATCHES "${R_ONLY}")
      continue()
    endif()
    set(_labels ${suite})
    if(_case_labels MATCHES "shared")
      list(APPEND _labels shared)
    endif()
    add_test(NAME ${suite}.${_name}
      COMMAND $<TARGET_FILE:sdfcloth_cli> robustness ${cases} --case ${_name} -o ${PROJECT_BINARY_DIR}/${suite}/${_name} --quiet)
    set(_timeout ${R_TIMEOUT})
    if(R_LONG AND _name MATCHES "${R_LONG}")
      set(_timeout ${R_LONG_TIMEOUT})
    endif()
    # Started before the short unit tests (COST: about their seconds), so a parallel ctest does
    # not end on one of them alone.
    set_tests_properties(${suite}.${_name} PROPERTIES LABELS "${_labels}" SKIP_RETURN_CODE 77 TIMEOUT ${_timeout}
                                                      COST 30)
  endforeach()
endfunction()

# The layer order of docs/ARCHITECTURE.md holds for libsdfcloth's includes, and a back-include
# (a sim file including scene) is caught, naming the file and the include.
add_test(NAME layers.NoModuleIncludesOneAboveIt
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
add_test(NAME layers.ABackIncludeIsReported
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DEXTRA_FILE=${CMAKE_CURRENT_SOURCE_DIR}/layers/sim_includes_scene.h -DEXTRA_MODULE=sim
                 -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
add_test(NAME layers.AClimbingIncludeIsReported
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DEXTRA_FILE=${CMAKE_CURRENT_SOURCE_DIR}/layers/sim_climbs_to_scene.h -DEXTRA_MODULE=sim
                 -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layers.AClimbingIncludeIsReported PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "sim_climbs_to_scene[.]h: #include \"[.][.]/scene/scene[.]h\": a relative include that climbs")
# The build's own enforcement: a sim source sees only sim's headers and those below it
# (libsdfcloth/CMakeLists.txt, "layers"), so the same back-include does not compile.
add_test(NAME layers.ABackIncludeDoesNotCompile
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -I${SDFCLOTH_LAYER_ROOT}/sim/include
                 -x c++ ${CMAKE_CURRENT_SOURCE_DIR}/layers/sim_includes_scene.h)
set_tests_properties(layers.ABackIncludeDoesNotCompile PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "sdfcloth/scene/scene[.]h: No such file;sdfcloth/scene/scene[.]h' file not found")
# The control: the same tree compiles a sim file that includes sim and the modules below it.
add_test(NAME layers.AnIncludeFromBelowCompiles
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -I${SDFCLOTH_LAYER_ROOT}/sim/include
                 -x c++ ${CMAKE_CURRENT_SOURCE_DIR}/layers/sim_includes_contact.h)
set_tests_properties(layers.AnIncludeFromBelowCompiles PROPERTIES LABELS unit)
set_tests_properties(layers.NoModuleIncludesOneAboveIt PROPERTIES LABELS unit)
set_tests_properties(layers.ABackIncludeIsReported PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "sim_includes_scene[.]h: #include <sdfcloth/scene/scene[.]h>: 'sim' may not include 'scene', which is above it")

add_subdirectory(util)
add_subdirectory(mesh)
add_subdirectory(io)
add_subdirectory(sdf)
add_subdirectory(bake)
add_subdirectory(cloth)
add_subdirectory(contact)
add_subdirectory(scene)
add_subdirectory(sim)
add_subdirectory(run)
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
