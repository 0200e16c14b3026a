sdfcloth_add_test(test_validate test_validate.cpp)
include(${CMAKE_CURRENT_SOURCE_DIR}/winding_distance.cmake)
