# The fuzz harnesses' bodies (fuzz/fuzz_entries.cpp) over their seed corpora and every kept
# crash input (fuzz/corpus/<harness>/, fuzz/regressions/<harness>/), without libFuzzer: runs in
# every build, so CI replays the regressions whether or not the fuzzers are built.
sdfcloth_add_test(test_fuzz_regressions test_fuzz_regressions.cpp ${PROJECT_SOURCE_DIR}/fuzz/fuzz_entries.cpp)
target_include_directories(test_fuzz_regressions PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
target_compile_definitions(test_fuzz_regressions PRIVATE SDFCLOTH_FUZZ_DIR="${PROJECT_SOURCE_DIR}/fuzz")
