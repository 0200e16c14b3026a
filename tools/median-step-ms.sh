#!/usr/bin/env bash
# The median of a run's step times in ms: metrics.csv's step_seconds over frames >= 1 (frame 0
# is the start state, not a step). Used by the benchmark scripts.
#
# usage: tools/median-step-ms.sh RUN/metrics.csv
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: $0 metrics.csv" >&2; exit 2; }
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "step_seconds") c = i; next }
         $1 >= 1 { print $c * 1000 }' "$1" | sort -g |
  awk '{ v[NR] = $1 } END { if (NR == 0) exit 1; printf "%.4f\n", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
