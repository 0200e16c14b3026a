#!/usr/bin/env bash
# README's second command (and what CI runs): build everything, run every test.
# Suites: unit, install (the CMake package), bench-smoke, and shared (needs ../shared beside
# the checkout; skipped, and said so, when it is missing).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
args=(--test-dir build --output-on-failure --timeout 900 -j 2)
if [ -d ../shared/data/meshes ]; then
  echo "test: ../shared/data/meshes found: running unit, install, bench-smoke and shared suites"
  ctest "${args[@]}"
else
  echo "test: ../shared/data/meshes not found: shared-mesh suite SKIPPED (unit, install, bench-smoke only)"
  ctest "${args[@]}" -LE shared
fi
