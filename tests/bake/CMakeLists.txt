sdfcloth_add_test(test_bake test_bake.cpp)
sdfcloth_add_test(test_bake_sign test_bake_sign.cpp)
