#!/usr/bin/env bash
# SHA-256 of what the shipped scenes and the hard cases write, for a change that must not change
# a result (a refactoring): run it before and after and diff the two lists. Frames, metrics.csv
# and jitter.csv are hashed, metrics.csv without its wall-clock step_seconds; checkpoint.bin is
# not (it carries metrics.csv, clock and all): the resumed run's frames stand for it.
#
#   every data/scenes/*.json   sdfcloth simulate, FRAMES frames (default 40), 2 threads, every
#                              frame written and a checkpoint every 10; drape-box-vdb on a
#                              box.vdb baked here
#   resume(drape-box)          drape-box again, interrupted (SIGINT) once it has written a
#                              checkpoint, then resumed: hashes as the straight run
#   python(drape-sphere)       drape-sphere through the Python module (/usr/bin/python3), if built
#   hard/robustness.csv        sdfcloth robustness tests/hard/cases.json, without wall_s and bake_s
#
# usage: tools/output-hashes.sh [-f FRAMES] [-o OUT]  > hashes.txt
#   OUT (default build/output-hashes) holds the runs. SDFCLOTH / SDFBAKE override
#   build/tools/{sdfcloth,sdfbake}/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
frames=40 out=""
while getopts "f:o:" opt; do
  case $opt in
    f) frames=$OPTARG ;; o) out=$OPTARG ;;
    *) echo "usage: $0 [-f FRAMES] [-o OUT]" >&2; exit 2 ;;
  esac
done
sdfcloth=${SDFCLOTH:-$root/build/tools/sdfcloth/sdfcloth}
sdfbake=${SDFBAKE:-$root/build/tools/sdfbake/sdfbake}
for t in "$sdfcloth" "$sdfbake"; do
  [ -x "$t" ] || { echo "output-hashes: $t missing: run tools/build.sh" >&2; exit 1; }
done
py=/usr/bin/python3
[ -x "$py" ] || py=python3
[ -n "$out" ] || out="$root/build/output-hashes"
rm -rf "$out"
mkdir -p "$out/scenes"

# Prints the CSV file without the named columns, read as CSV (robustness.csv's descriptions
# hold commas).
drop_columns() { # file column...
  "$py" -c 'import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
keep = [i for i, name in enumerate(rows[0]) if name not in sys.argv[2:]]
out = csv.writer(sys.stdout, lineterminator="\n")
for row in rows:
    out.writerow([row[i] for i in keep])' "$@"
}

# Prints "sha256  label/file" for every output file of a run folder, sorted by name.
hash_run() { # dir label
  local f
  for f in $(cd "$1" && ls | LC_ALL=C sort); do
    case $f in
      metrics.csv) printf '%s  %s/%s\n' "$(drop_columns "$1/$f" step_seconds | sha256sum | cut -c1-64)" "$2" "$f" ;;
      *.obj | *.ply | *.csv | *.bin) [ "$f" = checkpoint.bin ] && continue
        printf '%s  %s/%s\n' "$(sha256sum < "$1/$f" | cut -c1-64)" "$2" "$f" ;;
    esac
  done
}

"$py" - "$root/data/scenes" "$out/scenes" "$frames" <<'EOF'
import glob, json, os, sys
src, dst, frames = sys.argv[1], sys.argv[2], int(sys.argv[3])
for path in sorted(glob.glob(os.path.join(src, "*.json"))):
    scene = json.load(open(path))
    scene["frames"] = frames
    scene.setdefault("output", {}).update({"every": 1, "checkpoint_every": 10})
    json.dump(scene, open(os.path.join(dst, os.path.basename(path)), "w"), indent=1)
EOF
"$sdfbake" -q "$root/data/meshes/box.obj" -o "$out/scenes/box.vdb"
for scene in "$out"/scenes/*.json; do
  name=$(basename "$scene" .json)
  "$sdfcloth" simulate -q "$scene" -o "$out/$name" --threads 2
  hash_run "$out/$name" "$name"
done

"$sdfcloth" simulate -q "$out/scenes/drape-box.json" -o "$out/resume" --threads 2 2> /dev/null &
pid=$!
while kill -0 "$pid" 2> /dev/null && [ ! -f "$out/resume/checkpoint.bin" ]; do sleep 0.05; done
kill -INT "$pid" 2> /dev/null || true
wait "$pid" || true
"$sdfcloth" simulate -q --resume "$out/resume" --threads 2 > /dev/null
hash_run "$out/resume" "resume(drape-box)"

if [ -x /usr/bin/python3 ] && [ -d "$root/build/python" ]; then
  /usr/bin/python3 - "$root/build/python" "$out/scenes/drape-sphere.json" "$out/python" "$frames" <<'EOF'
import json, os, sys
sys.path.insert(0, sys.argv[1])
import sdfcloth
scene_path, out, frames = sys.argv[2], sys.argv[3], int(sys.argv[4])
os.makedirs(out, exist_ok=True)
scene = json.load(open(scene_path))
sim = sdfcloth.Simulation(sdfcloth.Scene.from_dict(scene, base_dir=os.path.dirname(scene_path)), threads=2)
for _ in range(frames):
    sim.step()
sim.write_frame(os.path.join(out, "last.obj"))
with open(os.path.join(out, "state.bin"), "wb") as f:
    f.write(sim.positions.tobytes() + sim.velocities.tobytes())
EOF
  hash_run "$out/python" "python(drape-sphere)"
else
  echo "output-hashes: no /usr/bin/python3 or build/python: the Python run is left out" >&2
fi

"$sdfcloth" robustness "$root/tests/hard/cases.json" -o "$out/hard" -q > /dev/null
printf '%s  %s\n' "$(drop_columns "$out/hard/robustness.csv" wall_s bake_s | sha256sum | cut -c1-64)" "hard/robustness.csv"
