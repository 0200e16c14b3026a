# The executable is "sdfcloth"; the target has another name because the library owns "sdfcloth".
add_executable(sdfcloth_cli main.cpp compare.cpp)
# compare draws its picture with tools/plot/plot_compare.py: from the source tree, or installed.
target_compile_definitions(sdfcloth_cli PRIVATE
  SDFCLOTH_PLOT_COMPARE_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plot/plot_compare.py")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/plot/plot_compare.py DESTINATION ${CMAKE_INSTALL_DATADIR}/sdfcloth)
set_target_properties(sdfcloth_cli PROPERTIES OUTPUT_NAME sdfcloth)
target_link_libraries(sdfcloth_cli PRIVATE sdfcloth_cli_common CLI11::CLI11)
install(TARGETS sdfcloth_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
