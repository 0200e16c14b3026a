#!/usr/bin/env bash
# The sanitizer and fuzz checks. `tools/test.sh --all` (what CI runs) runs all three.
#
#   tools/sanitize.sh asan   ASan + UBSan (clang 14): build-san/, every test labelled unit or
#                            fuzz (the harnesses replaying their seeds and kept crash inputs),
#                            not shared (the team-mesh bakes are minutes under ASan), nor the
#                            tests whose cost under ASan is repetition of code shorter tests run
#                            there too (SANITIZE_EXCLUDE, a ctest -E regex; '^$' runs them all):
#                            the accuracy bench's quick sweep (18 min; the solver and contacts
#                            of the unit tests), HardContactsLong (2000 steps of the scenes
#                            HardContacts.* run for 150 frames: 70 s) and the kill-and-resume
#                            loops Resume.Killed* and the CLI's interrupt-and-resume run
#                            Resume.InterruptedRun... (50-85 s each: the checkpoint and resume
#                            paths run under ASan in Checkpoint.*, Resume.ChangedScene... and the
#                            resume plan's tests, the bake's atomic write in AtomicFile.* and
#                            SdfbakeCli.*), and the
#                            long drapes and determinism runs of the solver, contact, far-field
#                            and bake tests (10-215 s each under ASan: BuildSimulation.DrapeOnASphere...,
#                            .UndampedSwinging... and .DragPlaneIsBitwise..., HardContacts.ThinRod,
#                            .SharpBoxEdge, .ConeTip and the 200-step bitwise run, four of the five
#                            DeepInside.* runs, three ExtremeParameters.*, JitterClaim.*,
#                            VdbSdf.FarFieldGivesDistance..., Bake.BitwiseDeterministic... and
#                            .WindingSignOnClosedMesh...; the same solver, contact, response,
#                            far-field and bake code runs under ASan in HardContacts.WarmStarts...,
#                            DeepInside.FarFieldPushes..., the other ExtremeParameters.*, the short
#                            BuildSimulation.*, VdbSdf.* and Bake.* tests; the determinism runs
#                            compare bits, which the Release suite does, and TSan runs the solver,
#                            contact and query tests at several thread counts);
#                            SANITIZE_LABELS='unit|hard|fuzz' adds the stability suite (10 more
#                            minutes of 2 cores); any sanitizer report fails the run
#   tools/sanitize.sh fuzz   the libFuzzer harnesses of the same build-san/, FUZZ_SECONDS each
#                            (default 20), tools/fuzz.sh; a crash, timeout or OOM fails the run
#   tools/sanitize.sh tsan   TSan (GCC): build-tsan/, the tests that run the solver, contacts and
#                            queries at several thread counts, on a TSan-built TBB from Debian's
#                            own source package (tools/tsan-tbb.sh), so TSan sees TBB's joins
#   tools/sanitize.sh        asan fuzz tsan
#   --configure-only         configure the build folder(s) and stop (tools/fuzz.sh uses it)
#
# One clang build serves ASan and fuzzing: fuzz/fuzzing.cmake compiles the whole tree with
# -fsanitize=fuzzer-no-link,address,undefined, so the unit tests run under ASan + UBSan and the
# harnesses link libFuzzer against the same library. -O1: sanitizer builds are mostly compile
# time on 2 cores, and -O1 is what the sanitizer documentation recommends for useful stacks;
# line tables only (reports name file and line; full debug info made the OpenVDB-heavy units
# 20 % slower to build). The test programs themselves build at -O0 (SDFCLOTH_TEST_COMPILE_OPTIONS):
# they are most of the build (OpenVDB's grid types instantiated to make test grids and files;
# the whole ASan build took 1248 s of CPU with them at -O1, 775 s at -O0), and what ASan checks
# runs in the library.
# OpenVDB and assimp come from Debian uninstrumented: ASan still checks every access our code
# makes and every allocation (malloc is intercepted process-wide).
set -euo pipefail
cd "$(dirname "$0")/.."
configure_only=0
modes=()
for a in "$@"; do
  case "$a" in
    --configure-only) configure_only=1 ;;
    asan|fuzz|tsan) modes+=("$a") ;;
    *) echo "sanitize.sh: unknown mode '$a' (asan, fuzz, tsan, --configure-only)" >&2; exit 2 ;;
  esac
done
[ ${#modes[@]} -gt 0 ] || modes=(asan fuzz tsan)
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
jobs="${JOBS:-$(nproc)}"
[ "$jobs" -ge 1 ] 2>/dev/null || { echo "sanitize.sh: JOBS must be a whole number >= 1, got '$jobs'" >&2; exit 2; }
common=(-DSDFCLOTH_BUILD_BENCH=OFF -DSDFCLOTH_BUILD_PYTHON=OFF)

# TSan: the tests that run our parallel code (solver, effects, contacts, batched queries) at
# several thread counts, as <target>:<gtest filter>. Whole binaries where they are quick; the
# hard-contact scenes only at their 200-step bitwise-determinism test (not the 2000-step one:
# minutes under TSan for the same threaded code). Tests that bake or build far
# fields spend minutes matching OpenVDB's suppressed reports (tools/tsan.supp), so only the
# batched-query tests of test_vdb_sdf run.
# Longest first (they run one per core at a time).
tsan_runs=(
  "test_hard_contacts:HardContacts.*Bitwise*"
  "test_contact:*"
  "test_collider:*"
  "test_vdb_sdf:*Batch*:*Thread*"
  "test_build:*Bitwise*:*Thread*"
  "test_stretch_bending:*"
  "test_solver:*"
)

configure_san() {
  [ -f build-san/CMakeCache.txt ] && return 0
  command -v clang++-14 >/dev/null || { echo "sanitize: needs clang-14 and libclang-rt-14-dev (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 1; }
  cmake -S . -B build-san "${gen[@]}" "${launcher[@]}" "${common[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
    -DSDFCLOTH_TEST_COMPILE_OPTIONS=-O0 \
    -DSDFCLOTH_BUILD_FUZZERS=ON -DSDFCLOTH_BUILD_TESTS=ON -DSDFCLOTH_BUILD_TOOLS=ON >/dev/null
}
configure_tsan() {
  [ -f build-tsan/CMakeCache.txt ] && return 0
  local flags="-fsanitize=thread -fno-omit-frame-pointer"
  cmake -S . -B build-tsan "${gen[@]}" "${launcher[@]}" "${common[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSDFCLOTH_BUILD_FUZZERS=OFF -DSDFCLOTH_BUILD_TOOLS=OFF -DSDFCLOTH_TEST_COMPILE_OPTIONS=-O0 \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" >/dev/null
}

for mode in "${modes[@]}"; do
  case "$mode" in
    asan|fuzz) configure_san ;;
    tsan) configure_tsan ;;
  esac
done
[ $configure_only -eq 1 ] && exit 0

for mode in "${modes[@]}"; do
  t0=$(date +%s)
  case "$mode" in
    asan)
      labels="${SANITIZE_LABELS:-unit|fuzz}"
      exclude="${SANITIZE_EXCLUDE-^(BenchAccuracy[.]QuickSweep|HardContactsLong[.]|Resume[.](Killed|InterruptedRun)|BuildSimulation[.](DrapeOnASphere|UndampedSwinging|DragPlaneIsBitwise)|HardContacts[.](ThinRod|SharpBoxEdge|ConeTip$|EveryHardSceneIsBitwise)|DeepInside[.](RecoveryIsBitwise|TheDepenetrationCap|RecoveryDoesNotLaunch|WithoutTheFarField)|ExtremeParameters[.](VerySoft|ZeroCompliance|HeavyDrapeIsBitwise)|VdbSdf[.]FarFieldGivesDistance|JitterClaim[.]|Bake[.](BitwiseDeterministic|WindingSignOnClosedMeshMatchesExactSdfToo))}"
      echo "sanitize: ASan + UBSan (clang 14), suites '$labels', not '$exclude' (build-san)"
      cmake --build build-san -j "$jobs"
      # detect_leaks=0: OpenVDB's and TBB's process-lifetime singletons are reported as leaks.
      ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        ctest --test-dir build-san --output-on-failure --timeout 1800 -j 2 -L "$labels" -LE shared -E "$exclude"
      ;;
    fuzz)
      echo "sanitize: libFuzzer, ${FUZZ_SECONDS:-20} s per harness (build-san)"
      FUZZ_BUILD=build-san bash tools/fuzz.sh "${FUZZ_SECONDS:-20}"
      ;;
    tsan)
      echo "sanitize: TSan, threaded tests, on a TSan-built TBB (build-tsan)"
      tbb=$(bash tools/tsan-tbb.sh | tail -n1)
      targets=()
      for r in "${tsan_runs[@]}"; do targets+=("${r%%:*}"); done
      cmake --build build-tsan -j "$jobs" --target "${targets[@]}"
      # One run per core at a time (most of them are one or two threads at a time); each
      # writes its own log, printed in list order once all have ended.
      logs=build-tsan/logs
      rm -rf "$logs" && mkdir -p "$logs"
      n=0
      for r in "${tsan_runs[@]}"; do
        while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
        t=${r%%:*}
        exe=$(find build-tsan/tests -name "$t" -type f -perm -u+x | head -n1)
        log="$logs/$n"
        n=$((n + 1))
        (
          echo "== $t --gtest_filter=${r#*:}"
          rc=0
          LD_LIBRARY_PATH="$tbb${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
          TSAN_OPTIONS="halt_on_error=1:abort_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tools/tsan.supp" \
            "$exe" --gtest_filter="${r#*:}" --gtest_brief=1 || rc=$?
          echo "$rc" > "$log.rc"
        ) > "$log" 2>&1 &
      done
      wait
      failed=0
      for ((k = 0; k < n; k++)); do
        cat "$logs/$k"
        [ "$(cat "$logs/$k.rc" 2>/dev/null)" = 0 ] || { echo "sanitize: tsan: the run above failed" >&2; failed=1; }
      done
      [ $failed -eq 0 ] || exit 1
      ;;
  esac
  echo "sanitize: $mode clean ($(( $(date +%s) - t0 )) s)"
done
echo "sanitize: no findings"
