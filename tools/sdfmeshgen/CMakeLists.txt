add_executable(sdfmeshgen main.cpp)
target_link_libraries(sdfmeshgen PRIVATE sdfcloth_cli_common CLI11::CLI11)
install(TARGETS sdfmeshgen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
