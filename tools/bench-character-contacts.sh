#!/usr/bin/env bash
# What contacts cost on baked characters, side by side in one run: the 61 x 61 drop of the
# character suite (tests/character/scenes/drop-<mesh>.json) on team meshes baked by `sdfbake`
# with its defaults (256^3, 3 + 3 voxel band), simulated with
#   defaults       the scene as written: vertex+edge+face contacts, split response
#   vertex-pbd     the baseline: vertex contacts, pbd response, everything else the same
#   trilinear      the defaults reading the grid trilinearly (what the B-spline costs)
#   vertex-pbd-trilinear  the baseline reading it trilinearly (the cheapest contacts)
#   no-culling     the defaults with culling off (what culling buys)
#   no-strain-limit  the defaults without the strain limit (what it costs)
#   gauss-seidel   the defaults with stretch, shear and the strain limit swept edge by edge
#                  instead of by chains (what the chain solve costs)
# at 1 and 2 threads, interleaved, best of N runs (other processes only slow a run down).
# Prints ms/frame (median of the frames' step times, so a one-off far-field build does not
# count) and each variant's ratio to the baseline; writes the table to OUT/contacts.md.
#
# usage: tools/bench-character-contacts.sh [-n RUNS] [-f FRAMES] [-o OUT] [mesh ...]
#   defaults: 3 runs, 60 frames, OUT build/bench-character, meshes ogre spot stanford-bunny
# Needs ../shared/data/meshes and a Release build in build/ (tools/build.sh).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
runs=3 frames=60 out="$root/build/bench-character"
while getopts "n:f:o:" opt; do
  case $opt in
    n) runs=$OPTARG ;; f) frames=$OPTARG ;; o) out=$OPTARG ;;
    *) echo "usage: $0 [-n RUNS] [-f FRAMES] [-o OUT] [mesh ...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
meshes=("$@")
[ ${#meshes[@]} -gt 0 ] || meshes=(ogre spot stanford-bunny)
shared="$root/../shared/data/meshes"
[ -d "$shared" ] || { echo "bench-character-contacts: $shared not found (the team meshes)" >&2; exit 1; }
sdfbake="$root/build/tools/sdfbake/sdfbake" sdfcloth="$root/build/tools/sdfcloth/sdfcloth"
for t in "$sdfbake" "$sdfcloth"; do [ -x "$t" ] || { echo "bench-character-contacts: $t missing: run tools/build.sh" >&2; exit 1; }; done
mkdir -p "$out"
py=/usr/bin/python3
for m in "${meshes[@]}"; do
  "$root/tools/bake-character.sh" "$m" "$out" # placed as the suite places it, then baked
  for v in defaults vertex-pbd trilinear vertex-pbd-trilinear no-culling no-strain-limit gauss-seidel; do
    "$py" - "$root/tests/character/scenes/drop-$m.json" "$out/$m-$v.json" "$out/$m.vdb" "$v" "$frames" <<'EOF'
import json, sys
src, dst, vdb, variant, frames = sys.argv[1:6]
s = json.load(open(src))
s["frames"] = int(frames)
s["output"] = {"format": "obj", "every": 100000}
c = s["effects"]["colliders"][0]
c["sdf"] = {"vdb": vdb}
if variant.startswith("vertex-pbd"):
    for col in s["effects"]["colliders"]:
        col["contacts"], col["response"] = "vertex", "pbd"
if variant.endswith("trilinear"):
    c["interpolation"] = "trilinear"
if variant == "no-culling":
    for col in s["effects"]["colliders"]:
        col["search"] = {"culling": False}
if variant == "no-strain-limit":
    s["effects"]["stretch"]["strain_limit"] = False
if variant == "gauss-seidel":
    s["effects"]["stretch"]["solver"] = "gauss-seidel"
    s["effects"]["shear"]["solver"] = "gauss-seidel"
json.dump(s, open(dst, "w"))
EOF
  done
done
results="$out/times.csv"
echo "mesh,variant,threads,run,ms_per_frame" > "$results"
for r in $(seq 1 "$runs"); do
  for m in "${meshes[@]}"; do
    for t in 1 2; do
      for v in vertex-pbd defaults trilinear vertex-pbd-trilinear no-culling no-strain-limit gauss-seidel; do
        d="$out/run-$m-$v-$t"
        "$sdfcloth" simulate "$out/$m-$v.json" -o "$d" --threads "$t" --overwrite > /dev/null
        ms=$("$root/tools/median-step-ms.sh" "$d/metrics.csv")
        echo "$m,$v,$t,$r,$ms" >> "$results"
        echo "run $r/$runs: $m $v, $t thread(s): $ms ms/frame" >&2
      done
    done
  done
done
"$py" - "$results" "$out/contacts.md" "$runs" "$frames" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
best = {}
for r in rows:
    k = (r["mesh"], r["variant"], r["threads"])
    best[k] = min(best.get(k, 1e30), float(r["ms_per_frame"]))
meshes = sorted({r["mesh"] for r in rows}, key=[r["mesh"] for r in rows].index)
out = ["| mesh (256^3) | threads | vertex + pbd (baseline) ms/frame | defaults ms/frame | defaults / baseline | defaults, trilinear ms/frame | defaults / trilinear | vertex + pbd, trilinear ms/frame | defaults / vertex + pbd trilinear | culling off ms/frame | culling off / defaults | strain limit off ms/frame | defaults / strain limit off | Gauss-Seidel stretch ms/frame | defaults / Gauss-Seidel |",
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for m in meshes:
    for t in ("1", "2"):
        b, d, n = best[(m, "vertex-pbd", t)], best[(m, "defaults", t)], best[(m, "no-culling", t)]
        tl, btl = best[(m, "trilinear", t)], best[(m, "vertex-pbd-trilinear", t)]
        sl, gs = best[(m, "no-strain-limit", t)], best[(m, "gauss-seidel", t)]
        out.append("| %s | %s | %.2f | %.2f | %.2fx | %.2f | %.2fx | %.2f | %.2fx | %.2f | %.2fx | %.2f | %.2fx | %.2f | %.2fx |" % (
            m, t, b, d, d / b, tl, d / tl, btl, d / btl, n, n / d, sl, d / sl, gs, d / gs))
text = "\n".join(out) + "\n\nBest of %s interleaved runs, %s frames each, median frame; defaults: 20 substeps per 10 ms.\n" % (sys.argv[3], sys.argv[4])
open(sys.argv[2], "w").write(text)
print(text)
EOF
