#!/usr/bin/env bash
# The contact responses side by side on curved baked surfaces: the character suite's damped
# drape (tests/character/scenes/drape-ogre.json: the 61 x 61 cloth, here at damping 1/s) on team meshes
# baked by `sdfbake` with its defaults (tools/bake-character.sh), run by `sdfcloth compare` once
# per response (pbd, velocity, split) for 4 s, jitter measured over 2-4 s at the contact
# vertices of the bake; the name `sampled-sphere` instead runs it on a sphere (r 0.3 m, top where
# the meshes' tops are) sampled into a grid at a 256^3 bake's voxel of a 0.6 m solid (2.34 mm).
# Prints one table (RMS normal motion of contact vertices per step and
# the ratios to split) and writes it to OUT/responses.md; each mesh's full comparison is in
# OUT/<mesh>/compare.md (.png).
#
# usage: tools/compare-character-responses.sh [-o OUT] [-t THREADS] [mesh ...]
#   defaults: OUT build/compare-character, 2 threads, meshes ogre spot sampled-sphere
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out="$root/build/compare-character" threads=2
while getopts "o:t:" opt; do
  case $opt in
    o) out=$OPTARG ;; t) threads=$OPTARG ;;
    *) echo "usage: $0 [-o OUT] [-t THREADS] [mesh ...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
meshes=("$@")
[ ${#meshes[@]} -gt 0 ] || meshes=(ogre spot sampled-sphere)
sdfcloth="$root/build/tools/sdfcloth/sdfcloth"
[ -x "$sdfcloth" ] || { echo "compare-character-responses: $sdfcloth missing: run tools/build.sh" >&2; exit 1; }
py=/usr/bin/python3
[ -x "$py" ] || py=python3
mkdir -p "$out"
for m in "${meshes[@]}"; do
  [ "$m" = sampled-sphere ] || "$root/tools/bake-character.sh" "$m" "$out"
  "$py" - "$root/tests/character/scenes/drape-ogre.json" "$out/drape-$m.json" "$out/$m.vdb" "$m" <<'PY'
import json, sys
src, dst, vdb, name = sys.argv[1:5]
s = json.load(open(src))
s["description"] = ("Damped drape (1/s) of the character suite's 61 x 61 cloth on %s baked by sdfbake's "
                    "defaults; jitter of the contact vertices from 2 s to 4 s." % name)
sdf = {"vdb": vdb}
if name == "sampled-sphere":
    s["description"] = ("Damped drape (1/s) of the character suite's 61 x 61 cloth on a sphere (r 0.3 m) sampled "
                        "at 2.34 mm voxels; jitter of the contact vertices from 2 s to 4 s.")
    sdf = {"sphere": {"center": [0, 0.3, 0], "radius": 0.3}, "sample": {"voxel_size": 0.6 / 256}}
s["frames"] = 400
# Damping 1/s, lighter than the suite's drape (which must come to rest by 5 s): the contact
# vertices still move between 2 s and 4 s, which is what the responses are compared on.
s["material"]["damping"] = 1.0
s["effects"]["colliders"][0]["sdf"] = sdf
s["metrics"] = {"jitter": {"collider": 0, "vertex": {"grid_row": 30, "grid_column": 30}, "start": 2.0}}
s["output"] = {"format": "obj", "every": 100}
json.dump(s, open(dst, "w"), indent=1)
PY
  echo "compare-character-responses: $m" >&2
  "$sdfcloth" compare "$out/drape-$m.json" -o "$out/$m" --threads "$threads" -q
done
"$py" - "$out" "${meshes[@]}" <<'PY' | tee "$out/responses.md"
import csv, sys
out, meshes = sys.argv[1], sys.argv[2:]
print("| solid (256^3) | response | RMS normal motion (m/step) | vs split | mean tangential motion (m/step) | ms/frame |")
print("|---|---|---|---|---|---|")
for m in meshes:
    rows = {r["response"]: r for r in csv.DictReader(open("%s/%s/compare.csv" % (out, m)))}
    split = float(rows["split"]["rms_normal_motion_m"])
    for name in ("pbd", "velocity", "split"):
        r = rows[name]
        rms = float(r["rms_normal_motion_m"])
        print("| %s | %s | %.3e | %.2fx | %.3e | %.1f |" % (m, name, rms, rms / split if split > 0 else float("nan"),
              float(r["mean_tangential_motion_m"]), float(r["ms_per_frame"])))
PY
