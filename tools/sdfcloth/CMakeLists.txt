# The executable is "sdfcloth"; the target has another name because the library owns "sdfcloth".
add_executable(sdfcloth_cli main.cpp)
set_target_properties(sdfcloth_cli PROPERTIES OUTPUT_NAME sdfcloth)
target_link_libraries(sdfcloth_cli PRIVATE sdfcloth_cli_common CLI11::CLI11)
install(TARGETS sdfcloth_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
