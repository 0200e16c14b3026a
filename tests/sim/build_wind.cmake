# Scene -> simulation builder and the wind effect (included from tests/sim/CMakeLists.txt).
sdfcloth_add_test(test_build ${CMAKE_CURRENT_LIST_DIR}/test_build.cpp)
sdfcloth_add_test(test_wind ${CMAKE_CURRENT_LIST_DIR}/test_wind.cpp)
