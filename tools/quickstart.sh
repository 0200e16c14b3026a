#!/usr/bin/env bash
# README's first command: install, build, and run the main job on the shipped default.
# Bakes data/meshes/box.obj into build/quickstart/box.vdb and describes the result.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh --target sdfbake
mkdir -p build/quickstart
./build/tools/sdfbake/sdfbake data/meshes/box.obj -o build/quickstart/box.vdb --resolution 128
echo
./build/tools/sdfbake/sdfbake --info build/quickstart/box.vdb
