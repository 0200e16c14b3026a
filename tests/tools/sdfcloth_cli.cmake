sdfcloth_add_test(test_sdfcloth_cli ${CMAKE_CURRENT_LIST_DIR}/test_sdfcloth_cli.cpp)
target_compile_definitions(test_sdfcloth_cli PRIVATE SDFCLOTH_EXE="$<TARGET_FILE:sdfcloth_cli>")
add_dependencies(test_sdfcloth_cli sdfcloth_cli)
