sdfcloth_add_test(test_scene test_scene.cpp)
# The scene -> simulation builder.
sdfcloth_add_test(test_build test_build.cpp)
