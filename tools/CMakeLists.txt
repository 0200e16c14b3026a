find_package(CLI11 REQUIRED)

# Shared by every command line: progress bar, exit codes, formatting.
add_library(sdfcloth_cli_common STATIC common/cli_common.cpp)
target_link_libraries(sdfcloth_cli_common PUBLIC sdfcloth::sdfcloth)
target_include_directories(sdfcloth_cli_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)

add_subdirectory(sdfbake)
add_subdirectory(sdfmeshgen)
add_subdirectory(sdfcloth)
