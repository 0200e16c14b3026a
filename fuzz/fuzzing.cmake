# Included by the top-level CMakeLists.txt before libsdfcloth when SDFCLOTH_BUILD_FUZZERS is ON:
# the whole build (library included, so libFuzzer sees its coverage) gets ASan + UBSan and
# libFuzzer's coverage instrumentation; the harnesses link -fsanitize=fuzzer (fuzz/CMakeLists.txt).
# Only clang 14 (Debian 12: clang-14 + libclang-rt-14-dev) is supported; use tools/fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR CMAKE_CXX_COMPILER_VERSION VERSION_LESS 14
   OR NOT CMAKE_CXX_COMPILER_VERSION VERSION_LESS 15)
  message(FATAL_ERROR "SDFCLOTH_BUILD_FUZZERS needs clang 14 (found ${CMAKE_CXX_COMPILER_ID} "
                      "${CMAKE_CXX_COMPILER_VERSION}): -DCMAKE_CXX_COMPILER=clang++-14, "
                      "apt-get install clang-14 libclang-rt-14-dev (or run tools/fuzz.sh)")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fsanitize-ignorelist=${CMAKE_CURRENT_LIST_DIR}/ubsan.ignorelist
                    -fno-omit-frame-pointer -gline-tables-only)
add_link_options(-fsanitize=address,undefined)
