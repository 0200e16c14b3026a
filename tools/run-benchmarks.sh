#!/usr/bin/env bash
# Builds the benchmarks (Release) and runs them, writing console output and JSON to bench/results/:
#   bench_sdf_query.{txt,json}  bench_bake.{txt,json}  bench_solver.{txt,json}
#   bench_contact.{txt,json}    latest.txt (machine header + the consoles of this run)
#
# usage: tools/run-benchmarks.sh [--only query|bake|solver|contact] [--reps N] [--bake-reps N]
#                                [--solver-reps N] [--contact-reps N]
#                                [--query-filter REGEX] [--bake-filter REGEX]
#                                [--solver-filter REGEX] [--contact-filter REGEX] [--no-build]
#                                [--build DIR]
#   --reps N          repetitions of each query benchmark, randomly interleaved (default 9)
#   --bake-reps N     repetitions of each bake, randomly interleaved (default 3; each takes
#                     0.5-10 s). The summary tables show the best repetition (other processes
#                     only slow a run down); the JSON files hold every repetition.
#   --solver-reps N   repetitions of each solver benchmark, randomly interleaved (default 3)
#   --contact-reps N  repetitions of each contact benchmark, randomly interleaved (default 3)
#   --query-filter    --benchmark_filter for bench_sdf_query (default: all, ^Query/)
#   --bake-filter     --benchmark_filter for bench_bake (default: all, ^Bake/)
#   --solver-filter   --benchmark_filter for bench_solver (default: all, .)
#   --contact-filter  --benchmark_filter for bench_contact (default: all, .)
#   --no-build        run the binaries already in the build folder (e.g. while a library
#                     source is mid-edit and does not compile)
#   --build DIR       build folder (default build-bench); baked query grids are cached in
#                     DIR/bench-cache, so only the first run bakes them (~2 min on 2 cores)
# The machine's load goes into latest.txt: on a shared box, rerun when `uptime` is low.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$root/build-bench"
only=""
no_build=0
reps=9
bake_reps=3
solver_reps=3
contact_reps=3
query_filter='^Query/'
bake_filter='^Bake/'
solver_filter='.'
contact_filter='.'
while [[ $# -gt 0 ]]; do
  case "$1" in
    --only) only="$2"; shift 2 ;;
    --reps) reps="$2"; shift 2 ;;
    --bake-reps) bake_reps="$2"; shift 2 ;;
    --solver-reps) solver_reps="$2"; shift 2 ;;
    --contact-reps) contact_reps="$2"; shift 2 ;;
    --query-filter) query_filter="$2"; shift 2 ;;
    --bake-filter) bake_filter="$2"; shift 2 ;;
    --solver-filter) solver_filter="$2"; shift 2 ;;
    --contact-filter) contact_filter="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --no-build) no_build=1; shift ;;
    -h|--help) sed -n '2,/^set /{/^#/p}' "$0"; exit 0 ;;
    *) echo "run-benchmarks.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$only" in ""|query|bake|solver|contact) ;;
  *) echo "run-benchmarks.sh: --only takes query, bake, solver or contact" >&2; exit 2 ;; esac
targets=(bench_sdf_query bench_bake bench_solver bench_contact)
[[ -n "$only" ]] && targets=("bench_${only/query/sdf_query}")

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [[ $no_build -eq 0 ]]; then
  if [[ ! -f "$build/CMakeCache.txt" ]]; then
    cmake -S "$root" -B "$build" "${generator[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release -DSDFCLOTH_BUILD_BENCH=ON
  else
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSDFCLOTH_BUILD_BENCH=ON >/dev/null
  fi
  cmake --build "$build" --parallel "${JOBS:-2}" --target "${targets[@]}"
fi

out="$root/bench/results"
mkdir -p "$out"
header() {
  echo "sdfcloth benchmarks, $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "commit: $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?')$(git -C "$root" diff --quiet HEAD -- 2>/dev/null || echo ' (+ local changes)')"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) hardware threads"
  echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "build: $(grep -m1 '^CMAKE_BUILD_TYPE:' "$build/CMakeCache.txt" 2>/dev/null | cut -d= -f2) ($build)$([[ $no_build -eq 1 ]] && echo ', not rebuilt (--no-build)')"
}
header > "$out/header.txt"
cat "$out/header.txt"

status=0
ran=()
run() { # name, filter, extra flags...
  local name="$1" filter="$2"; shift 2
  ran+=("$name")
  echo "== $name --benchmark_filter='$filter' $*" | tee "$out/$name.txt"
  set +e
  "$build/bench/$name" --benchmark_filter="$filter" --benchmark_color=false \
    --benchmark_out="$out/$name.json" --benchmark_out_format=json "$@" 2>&1 | tee -a "$out/$name.txt"
  local rc=${PIPESTATUS[0]}
  set -e
  if [[ $rc -ne 0 ]]; then
    echo "$name exited with status $rc (a benchmark reported an error: see above)" | tee -a "$out/$name.txt"
    status=1
  fi
}
if [[ -z "$only" || "$only" == query ]]; then
  run bench_sdf_query "$query_filter" --benchmark_repetitions="$reps" \
    --benchmark_enable_random_interleaving=true --benchmark_min_time=0.1
fi
if [[ -z "$only" || "$only" == bake ]]; then
  run bench_bake "$bake_filter" --benchmark_repetitions="$bake_reps" \
    --benchmark_enable_random_interleaving=true
fi
if [[ -z "$only" || "$only" == solver ]]; then
  run bench_solver "$solver_filter" --benchmark_repetitions="$solver_reps" \
    --benchmark_enable_random_interleaving=true --benchmark_min_time=0.3
fi
if [[ -z "$only" || "$only" == contact ]]; then
  run bench_contact "$contact_filter" --benchmark_repetitions="$contact_reps" \
    --benchmark_enable_random_interleaving=true --benchmark_min_time=0.2
fi

{
  cat "$out/header.txt"
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo
  for n in "${ran[@]}"; do # only this run's consoles, not older files of programs --only skipped
    cat "$out/$n.txt"; echo
  done
} > "$out/latest.txt"
rm -f "$out/header.txt"
echo "results: $out/latest.txt (+ bench_*.json)"
exit $status
