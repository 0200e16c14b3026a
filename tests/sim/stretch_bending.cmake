# Stretch, shear and bending effects (included from tests/sim/CMakeLists.txt).
sdfcloth_add_test(test_stretch_bending ${CMAKE_CURRENT_LIST_DIR}/test_stretch_bending.cpp)
