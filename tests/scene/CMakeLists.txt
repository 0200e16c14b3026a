sdfcloth_add_test(test_scene test_scene.cpp)
