sdfcloth_add_test(test_sdfbake_cli test_sdfbake_cli.cpp)
target_compile_definitions(test_sdfbake_cli PRIVATE SDFBAKE_EXE="$<TARGET_FILE:sdfbake>")
add_dependencies(test_sdfbake_cli sdfbake)
include(${CMAKE_CURRENT_SOURCE_DIR}/sdfcloth_cli.cmake)
