#!/usr/bin/env bash
# The unit suite under sanitizers (issue 7, item 3). Not part of README's test command by
# default: tools/test.sh runs it when SDFCLOTH_SANITIZE=1 (CI sets it).
#
#   tools/sanitize.sh asan   ASan + UBSan (GCC), every `unit` test; any report fails the run
#   tools/sanitize.sh tsan   TSan (GCC), the tests that run the parallel solver, contacts and
#                            queries at several thread counts. NOT CLEAN YET, and not run by
#                            default: Debian's libtbb is not instrumented, so TSan cannot see
#                            the join at the end of a parallel_for and reports every write in
#                            one loop and read in the next as a race (tools/tsan.supp removes
#                            TBB's internal reports, not these). Needs a TSan-built TBB.
#   tools/sanitize.sh        asan
#
# Build folders: build-asan, build-tsan (RelWithDebInfo, no benchmarks, no Python). TBB and
# OpenVDB come from Debian uninstrumented: ASan still sees every access our code makes; TSan
# sees our threads' accesses, and TBB's own synchronisation through its futex/atomic calls.
set -euo pipefail
cd "$(dirname "$0")/.."
modes=("${@:-asan}")
read -r -a modes <<< "${modes[*]}"
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
jobs="${JOBS:-$(nproc)}"

# Tests that exercise threads: determinism at 1/2/8 threads, parallel effects and contacts.
tsan_targets=(test_solver test_stretch_bending test_collider test_contact test_build test_vdb_sdf)
tsan_filter='*Deterministic*:*Bitwise*:*Thread*:*SameBits*:Effects.*:VdbSdf.*Batch*:VertexCollider.*:Collider.*'

configure() { # dir, flags
  local dir="$1" flags="$2"
  cmake -S . -B "$dir" "${gen[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSDFCLOTH_BUILD_BENCH=OFF -DSDFCLOTH_BUILD_PYTHON=OFF -DSDFCLOTH_BUILD_FUZZERS=OFF \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" >/dev/null
}

for mode in "${modes[@]}"; do
  case "$mode" in
    asan)
      echo "sanitize: ASan + UBSan, unit suite (build-asan)"
      configure build-asan "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
      cmake --build build-asan -j "$jobs"
      # detect_leaks=0: OpenVDB's and TBB's process-lifetime singletons are reported as leaks.
      ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1 \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        ctest --test-dir build-asan --output-on-failure --timeout 900 -j 2 -L unit
      ;;
    tsan)
      echo "sanitize: TSan, threaded tests (build-tsan)"
      configure build-tsan "-fsanitize=thread -fno-omit-frame-pointer"
      cmake --build build-tsan -j "$jobs" --target "${tsan_targets[@]}"
      for t in "${tsan_targets[@]}"; do
        exe=$(find build-tsan/tests -name "$t" -type f -perm -u+x | head -n1)
        echo "== $t"
        TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tools/tsan.supp" \
          "$exe" --gtest_filter="$tsan_filter" --gtest_brief=1
      done
      ;;
    *) echo "sanitize.sh: unknown mode '$mode' (asan, tsan)" >&2; exit 2 ;;
  esac
done
echo "sanitize: no findings"
