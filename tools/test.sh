#!/usr/bin/env bash
# README's test command. `.ci/run` runs `tools/test.sh --all`.
#
#   tools/test.sh         build everything in build/ (Release) and run every ctest suite: unit,
#                         hard (the stability suite), install, python, bench-smoke, and shared
#                         (needs ../shared beside the checkout; skipped, and said so, when missing)
#   tools/test.sh --all   then the sanitizer and fuzz checks as well (tools/sanitize.sh):
#                           asan  the unit suite and the fuzz replays under ASan + UBSan (clang 14, build-san/)
#                           fuzz  every libFuzzer harness for FUZZ_SECONDS (default 20) each, from
#                                 the same build; any crash, timeout or out-of-memory fails
#                           tsan  the threaded tests under TSan on a TSan-built TBB (build-tsan/)
set -euo pipefail
cd "$(dirname "$0")/.."
all=0
for a in "$@"; do
  case "$a" in
    --all) all=1 ;;
    *) echo "test.sh: unknown option '$a' (--all)" >&2; exit 2 ;;
  esac
done
bash tools/build.sh
args=(--test-dir build --output-on-failure --timeout 900 -j 2)
if [ -d ../shared/data/meshes ]; then
  echo "test: ../shared/data/meshes found: running every suite, shared included"
  ctest "${args[@]}"
else
  echo "test: ../shared/data/meshes not found: shared-mesh suite SKIPPED (the others run)"
  ctest "${args[@]}" -LE shared
fi
if [ $all -eq 1 ]; then
  bash tools/sanitize.sh asan fuzz tsan
fi
