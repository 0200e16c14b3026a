#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/, clang 14, ASan + UBSan) into build-san/ (or $FUZZ_BUILD) and runs each
# for a bounded time, then writes a summary (executions, crashes per harness).
#
#   tools/fuzz.sh [SECONDS_PER_HARNESS (default 60)] [HARNESS...]
#
# Each run starts from fuzz/corpus/<harness>/ (read-only: new inputs go to
# <build>/corpus/<harness>/), with -timeout=10 per input and -rss_limit_mb=2048; crashes,
# timeouts and out-of-memory inputs land in <build>/artifacts/<harness>/. Keep one as a
# regression by copying it to fuzz/regressions/<harness>/ (tests/fuzz/ replays them in every
# build). The summary is <build>/fuzz-summary.md; the script exits 1 when any harness found
# something. Needs clang-14 and libclang-rt-14-dev (Debian 12).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(fuzz_mesh_obj fuzz_mesh_ply fuzz_mesh_stl fuzz_mesh_off fuzz_scene_json fuzz_vdb)
build=${FUZZ_BUILD:-build-san}
# The same clang ASan + UBSan build as `tools/sanitize.sh asan` (fuzz/fuzzing.cmake instruments the
# whole tree), so one build serves the unit tests under ASan and the harnesses.
if [ ! -f $build/CMakeCache.txt ]; then
  [ "$build" = build-san ] || { echo "fuzz.sh: $build is not configured" >&2; exit 1; }
  bash tools/sanitize.sh --configure-only asan
fi
cmake --build $build -j "${FUZZ_JOBS:-$(nproc)}" --target "${harnesses[@]}"

# Leak checking is off: OpenVDB and TBB keep process-lifetime allocations that LSan reports.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
summary=$build/fuzz-summary.md
{
  echo "# Fuzz run $(date -u +%Y-%m-%dT%H:%MZ), ${seconds} s per harness"
  echo
  echo "| harness | seconds | executions | exec/s | corpus | crashes | timeouts | ooms |"
  echo "|---|---|---|---|---|---|---|---|"
} >"$summary"
# One harness: runs it, writes its summary row to $build/artifacts/<h>.row, exits 1 on a finding.
run_one() {
  local h=$1
  mkdir -p $build/corpus/$h $build/artifacts/$h
  local log=$build/artifacts/$h.log t0 t1 rc execs crashes timeouts ooms corpus secs maxlen
  t0=$(date +%s)
  # -max_len: the largest seed, so the vdb harness can grow a whole file.
  maxlen=$(find fuzz/corpus/$h -type f -printf '%s\n' | sort -n | tail -1)
  set +e
  $build/fuzz/$h $build/corpus/$h fuzz/corpus/$h -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -max_len=$((maxlen > 4096 ? maxlen : 4096)) -print_final_stats=1 \
    -artifact_prefix=$build/artifacts/$h/ >"$log" 2>&1
  rc=$?
  set -e
  t1=$(date +%s)
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
  [ -n "$execs" ] || execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#' || true)
  crashes=$(find $build/artifacts/$h -name 'crash-*' | wc -l)
  timeouts=$(find $build/artifacts/$h -name 'timeout-*' | wc -l)
  ooms=$(find $build/artifacts/$h -name 'oom-*' | wc -l)
  corpus=$(find $build/corpus/$h -type f | wc -l)
  secs=$((t1 - t0))
  echo "| $h | $secs | ${execs:-0} | $(( ${execs:-0} / (secs > 0 ? secs : 1) )) | $corpus | $crashes | $timeouts | $ooms |" \
    >$build/artifacts/$h.row
  if [ $rc -ne 0 ] || [ $((crashes + timeouts + ooms)) -gt 0 ]; then
    echo "fuzz: $h: exit $rc, see $log and $build/artifacts/$h/" >&2
    return 1
  fi
}

# libFuzzer is single-threaded: FUZZ_PARALLEL harnesses (default: one per core) run at once,
# each still for $seconds, so the whole run takes ceil(harnesses / cores) x $seconds.
parallel=${FUZZ_PARALLEL:-$(nproc)}
found=0
pids=()
for h in "${harnesses[@]}"; do
  rm -f $build/artifacts/$h.row
  run_one "$h" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$parallel" ]; then
    wait "${pids[0]}" || found=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || found=1; done
for h in "${harnesses[@]}"; do
  cat $build/artifacts/$h.row >>"$summary" 2>/dev/null || { echo "| $h | - | - | - | - | - | - | - |" >>"$summary"; found=1; }
done
cat "$summary"
exit $found
