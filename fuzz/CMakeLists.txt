# libFuzzer harnesses, built with -DSDFCLOTH_BUILD_FUZZERS=ON (clang 14 only,
# fuzzing.cmake). tools/fuzz.sh builds them into build-fuzz/ and runs each for a bounded time.
# The harness bodies live in fuzz_entries.cpp, which tests/fuzz/ also compiles into a plain
# GoogleTest that replays corpus/ and regressions/ in every build.
add_library(sdfcloth_fuzz_entries STATIC fuzz_entries.cpp)
target_link_libraries(sdfcloth_fuzz_entries PUBLIC sdfcloth::sdfcloth)
target_include_directories(sdfcloth_fuzz_entries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

set(SDFCLOTH_FUZZ_HARNESSES fuzz_mesh_obj fuzz_mesh_ply fuzz_mesh_stl fuzz_mesh_off fuzz_scene_json fuzz_vdb)
enable_testing()
foreach(h IN LISTS SDFCLOTH_FUZZ_HARNESSES)
  add_executable(${h} ${h}.cpp)
  target_link_libraries(${h} PRIVATE sdfcloth_fuzz_entries)
  target_link_options(${h} PRIVATE -fsanitize=fuzzer)
  # Each harness once over its seeds and kept crash inputs (no fuzzing): -runs=0.
  set(_dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
    list(APPEND _dirs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h})
  endif()
  add_test(NAME fuzz.${h}.replay COMMAND ${h} -runs=0 -timeout=10 -rss_limit_mb=2048 ${_dirs})
  set_tests_properties(fuzz.${h}.replay PROPERTIES LABELS fuzz TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endforeach()
