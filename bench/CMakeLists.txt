# Benchmarks (Google Benchmark). They are not tests: ctest only runs one tiny "smoke" case of
# each (label bench-smoke, SDFCLOTH_BENCH_SMOKE=1: an analytic sphere / a generated icosphere,
# no shared meshes) to prove they still build and run. Real runs: tools/run-benchmarks.sh.
find_package(benchmark REQUIRED)

# Same shared mesh folder as the tests (../shared/data/meshes beside the checkout).
get_filename_component(SDFCLOTH_SHARED_MESHES "${PROJECT_SOURCE_DIR}/../shared/data/meshes" ABSOLUTE)
# Baked grids are cached here so reruns do not re-bake (delete the folder to force a re-bake).
set(SDFCLOTH_BENCH_CACHE "${CMAKE_BINARY_DIR}/bench-cache")

add_library(sdfcloth_benchcommon STATIC common.cpp)
target_link_libraries(sdfcloth_benchcommon PUBLIC sdfcloth::sdfcloth benchmark::benchmark)
target_include_directories(sdfcloth_benchcommon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sdfcloth_benchcommon PUBLIC
  SDFCLOTH_SHARED_MESHES="${SDFCLOTH_SHARED_MESHES}"
  SDFCLOTH_BENCH_CACHE="${SDFCLOTH_BENCH_CACHE}")
target_compile_options(sdfcloth_benchcommon PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter>)

foreach(b bench_sdf_query bench_bake bench_solver bench_contact bench_far_field)
  add_executable(${b} ${b}.cpp)
  target_link_libraries(${b} PRIVATE sdfcloth_benchcommon sdfcloth::sdfcloth benchmark::benchmark)
endforeach()
# bench_far_field reads data/scenes/box.vdb from the checkout.
target_compile_definitions(bench_far_field PRIVATE SDFCLOTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(SDFCLOTH_BUILD_TESTS)
  add_test(NAME bench_sdf_query.smoke
           COMMAND bench_sdf_query --benchmark_filter=^Query/sphere/coherent/
                   --benchmark_min_time=0.01)
  add_test(NAME bench_bake.smoke
           COMMAND bench_bake --benchmark_filter=^Bake/icosphere/r32/ --benchmark_min_time=0.01)
  add_test(NAME bench_solver.smoke
           COMMAND bench_solver --benchmark_min_time=0.01)
  add_test(NAME bench_far_field.smoke COMMAND bench_far_field --benchmark_min_time=0.01)
  add_test(NAME bench_contact.smoke
           COMMAND bench_contact --benchmark_filter=/t1/|/i20/|/brute/ --benchmark_min_time=0.01)
  set_tests_properties(bench_sdf_query.smoke bench_bake.smoke bench_solver.smoke bench_contact.smoke
                       bench_far_field.smoke PROPERTIES
    LABELS bench-smoke ENVIRONMENT "SDFCLOTH_BENCH_SMOKE=1" TIMEOUT 60)
endif()
