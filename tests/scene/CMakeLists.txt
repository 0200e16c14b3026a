sdfcloth_add_test(test_scene test_scene.cpp)
# The strict JSON reader the scene parser and the robustness case files share.
sdfcloth_add_test(test_json_reader test_json_reader.cpp)
# The scene -> simulation builder.
sdfcloth_add_test(test_build test_build.cpp)
# Wedges: one scene per combination of varied keys, with the files they reference.
sdfcloth_add_test(test_wedge test_wedge.cpp)
