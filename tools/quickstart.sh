#!/usr/bin/env bash
# README's first command: install, build, and run the main job end to end on shipped defaults:
#   1. bake data/meshes/box.obj into a level set (sdfbake), and describe it;
#   2. drape a 49 x 49 cloth over that baked box (sdfcloth simulate data/scenes/drape-box-vdb.json);
#   3. draw the last frame and the run's energies into build/quickstart/drape-box/run.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh --target sdfbake sdfcloth_cli
mkdir -p build/quickstart
./build/tools/sdfbake/sdfbake data/meshes/box.obj -o build/quickstart/box.vdb --resolution 128
echo
./build/tools/sdfbake/sdfbake --info build/quickstart/box.vdb | head -12
echo
# The scene names its grid as box.vdb beside it (data/scenes/box.vdb, not tracked by git).
cp build/quickstart/box.vdb data/scenes/box.vdb
./build/tools/sdfcloth/sdfcloth simulate data/scenes/drape-box-vdb.json -o build/quickstart/drape-box --overwrite
echo
PYTHONPATH=build/python /usr/bin/python3 tools/plot/render_run.py build/quickstart/drape-box --scene data/scenes/drape-box-vdb.json \
  --title "sdfcloth quick start: drape-box-vdb.json"
