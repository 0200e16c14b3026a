# The executable is "sdfcloth"; the target has another name because the library owns "sdfcloth".
add_executable(sdfcloth_cli main.cpp compare.cpp report_util.cpp bench_accuracy.cpp robustness.cpp)
# compare and bench accuracy draw their pictures with tools/plot/*.py: from the source tree, or installed.
target_compile_definitions(sdfcloth_cli PRIVATE SDFCLOTH_PLOT_DIR="${PROJECT_SOURCE_DIR}/tools/plot"
  SDFCLOTH_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  # robustness reads tests/hard/cases.json of the source tree by default.
  SDFCLOTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/plot/plot_compare.py ${PROJECT_SOURCE_DIR}/tools/plot/plot_accuracy.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/sdfcloth)
set_target_properties(sdfcloth_cli PROPERTIES OUTPUT_NAME sdfcloth)
target_link_libraries(sdfcloth_cli PRIVATE sdfcloth_cli_common CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS sdfcloth_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
