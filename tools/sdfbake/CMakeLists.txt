add_executable(sdfbake main.cpp)
target_link_libraries(sdfbake PRIVATE sdfcloth_cli_common CLI11::CLI11)
install(TARGETS sdfbake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
