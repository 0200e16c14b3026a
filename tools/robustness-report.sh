#!/usr/bin/env bash
# Rewrites docs/robustness.md's measured parts in one go:
#   1. the hard-case table: `sdfcloth robustness tests/hard/cases.json --doc docs/robustness.md`
#      (build/ must hold a current sdfcloth: tools/build.sh);
#   2. the fuzz table: tools/fuzz.sh for SECONDS per harness (default 60) in build-san/, its
#      summary pasted between the "fuzz table" markers;
#   3. the sanitizer line: tools/sanitize.sh asan tsan, its per-mode times between the
#      "sanitizer table" markers.
# Exits non-zero when any part found something (the document is still rewritten, so the
# failure is on record).
#
#   tools/robustness-report.sh [SECONDS_PER_HARNESS]
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
rc=0
build/tools/sdfcloth/sdfcloth robustness tests/hard/cases.json -o build/robustness --doc docs/robustness.md -q || rc=1

replace_between() { # file, marker name, content file
  python3 - "$1" "$2" "$3" <<'PY'
import sys
path, name, content = sys.argv[1], sys.argv[2], open(sys.argv[3]).read()
begin, end = f"<!-- {name}: begin -->", f"<!-- {name}: end -->"
text = open(path).read()
if begin not in text or end not in text:
    sys.exit(f"{path}: markers '{begin}' / '{end}' not found")
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
tmp = path + ".tmp"
open(tmp, "w").write(head + begin + "\n" + content.rstrip() + "\n" + end + tail)
import os; os.replace(tmp, path)
PY
}

fuzzlog=$(mktemp)
FUZZ_BUILD=build-san bash tools/fuzz.sh "$seconds" >/dev/null 2>"$fuzzlog" || rc=1
{
  echo "Produced by \`tools/robustness-report.sh $seconds\` (\`tools/fuzz.sh $seconds\`, build-san, $(nproc) cores):"
  echo
  tail -n +3 build-san/fuzz-summary.md
} >"$fuzzlog.md"
replace_between docs/robustness.md "fuzz table" "$fuzzlog.md" || rc=1

sanlog=$(mktemp)
{
  echo "Produced by \`tools/robustness-report.sh\` (\`SANITIZE_LABELS='unit|hard|fuzz' SANITIZE_EXCLUDE='^BenchAccuracy[.]QuickSweep' tools/sanitize.sh asan tsan\`: the stability suite under ASan too):"
  echo
  echo '```'
  SANITIZE_LABELS='unit|hard|fuzz' SANITIZE_EXCLUDE='^BenchAccuracy[.]QuickSweep' bash tools/sanitize.sh asan tsan 2>&1 | grep -E '^sanitize:|tests passed|tests failed|SUMMARY' || true
  echo '```'
} >"$sanlog"
grep -q 'sanitize: no findings' "$sanlog" || rc=1
replace_between docs/robustness.md "sanitizer table" "$sanlog" || rc=1
rm -f "$fuzzlog" "$fuzzlog.md" "$sanlog"
exit $rc
