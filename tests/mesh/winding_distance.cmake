# Winding-number and point-mesh distance tests (included from tests/mesh/CMakeLists.txt).
#
# Each file holds self-contained tests and tests on ../shared meshes (suites named *Shared).
# sdfcloth_add_test labels a whole executable, so these are registered the same way by hand
# but discovered twice with complementary filters, and only the *Shared suites get the
# "shared" label. The labels are set by a small script run after discovery because
# gtest_discover_tests flattens a list-valued property (LABELS "unit;shared" arrives as
# LABELS unit shared, i.e. a bogus property named "shared"), whatever the escaping.
function(sdfcloth_add_split_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sdfcloth_testutil GTest::gtest_main)
  gtest_discover_tests(${name} TEST_FILTER "-*Shared.*"
    PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(${name} TEST_FILTER "*Shared.*" TEST_LIST ${name}_shared_tests
    DISCOVERY_TIMEOUT 60)
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${name}_shared_labels.cmake")
  file(WRITE "${script}"
    "if(${name}_shared_tests)\n"
    "  set_tests_properties(\${${name}_shared_tests} PROPERTIES LABELS \"unit;shared\")\n"
    "endif()\n")
  # Appended after gtest's own include files, so it runs once the test names are known.
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

sdfcloth_add_split_test(test_winding_number ${CMAKE_CURRENT_LIST_DIR}/test_winding_number.cpp)
sdfcloth_add_split_test(test_distance ${CMAKE_CURRENT_LIST_DIR}/test_distance.cpp)
