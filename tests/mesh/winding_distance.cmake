# Winding-number and point-mesh distance tests (included from tests/mesh/CMakeLists.txt).
# Their *Shared suites use ../shared meshes (see sdfcloth_add_test in tests/CMakeLists.txt).
sdfcloth_add_test(test_winding_number ${CMAKE_CURRENT_LIST_DIR}/test_winding_number.cpp)
sdfcloth_add_test(test_distance ${CMAKE_CURRENT_LIST_DIR}/test_distance.cpp)
