#!/usr/bin/env bash
# Side by side with Bender et al.'s PositionBasedDynamics (the "peer") on the scene of its
# ClothCollisionDemo: a 50 x 50, 10 m cloth falling onto a torus and a floor, dt = 5 ms in 5
# substeps (bench/peer/README.md says what is and is not the same). Runs, interleaved, best of
# N runs, at 1 and 2 threads (OMP_NUM_THREADS for the peer, --threads for ours):
#   peer               bench/peer's driver (pbd_cloth_collision): analytic torus + box SDFs,
#                      vertex (particle) contacts, double precision
#   ours vertex        data/scenes/peer-cloth-collision.json as written: analytic torus,
#                      vertex contacts
#   ours v+e+f         the same with vertex+edge+face contacts on the analytic torus
#   ours v+e+f grid    the same on the torus baked by sdfbake into a narrow-band grid (.vdb)
#                      from an OBJ torus this script writes (128 x 64 quads, voxel 2 cm)
# Time per step is the median over the run's steps (ours: metrics.csv's step_seconds over
# frames 1..F; the peer: its own per-step clock); a row's number is the best of the N runs'
# medians (other processes only slow a run down). "per sim s" is that times the 200 steps of
# one simulated second; "vs peer" is ours / peer at the same thread count (< 1: ours faster).
#
# usage: tools/bench-peer-pbd.sh [-n RUNS] [-f FRAMES] [-t "1 2"] [-o OUT] [DRIVER]
#   DRIVER (or env PBD_DRIVER): the built pbd_cloth_collision; without one this prints how to
#   build it and exits 0. PBD_MODELS: the peer's data/models, if not the one compiled in.
#   defaults: 3 runs, 400 frames (2 s: landing on the torus at ~0.55 s, draping after),
#   threads "1 2", OUT build/bench-peer (the table is also OUT/peer-pbd.md).
#   SDFCLOTH / SDFBAKE override build/tools/{sdfcloth,sdfbake}/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
runs=3 frames=400 threads="1 2" out=""
while getopts "n:f:t:o:" opt; do
  case $opt in
    n) runs=$OPTARG ;; f) frames=$OPTARG ;; t) threads=$OPTARG ;; o) out=$OPTARG ;;
    *) echo "usage: $0 [-n RUNS] [-f FRAMES] [-t \"1 2\"] [-o OUT] [DRIVER]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
driver=${1:-${PBD_DRIVER:-}}
if [ -z "$driver" ] || [ ! -x "$driver" ]; then
  cat <<EOF
bench-peer-pbd: no peer driver${driver:+ at '$driver'}: nothing to compare, skipping.
Build PositionBasedDynamics and bench/peer's driver as bench/peer/README.md says, in short:
  (fetch github:InteractiveComputerGraphics/PositionBasedDynamics, Discregrid, GenericParameters)
  cmake -S /tmp/peer/pbd -B /tmp/peer/build -DCMAKE_BUILD_TYPE=Release -DCI_BUILD=ON -DPBD_LIBS_ONLY=ON ...
  cmake -S $root/bench/peer -B /tmp/peer/driver -DPBD_ROOT=/tmp/peer/pbd -DPBD_BUILD=/tmp/peer/build
  cmake --build /tmp/peer/driver
then run  $0 /tmp/peer/driver/pbd_cloth_collision   (or set PBD_DRIVER).
EOF
  exit 0
fi
sdfcloth=${SDFCLOTH:-$root/build/tools/sdfcloth/sdfcloth}
sdfbake=${SDFBAKE:-$root/build/tools/sdfbake/sdfbake}
for t in "$sdfcloth" "$sdfbake"; do
  [ -x "$t" ] || { echo "bench-peer-pbd: $t missing: run tools/build.sh" >&2; exit 1; }
done
py=/usr/bin/python3
[ -x "$py" ] || py=python3
scene="$root/data/scenes/peer-cloth-collision.json"
[ -n "$out" ] || out="$root/build/bench-peer"
mkdir -p "$out"
models_arg=()
[ -z "${PBD_MODELS:-}" ] || models_arg=(--models "$PBD_MODELS")

# The OBJ torus (R 2, r 1, axis +Y, centre (0, 1.5, 0); outward-facing triangles), baked.
awk -v nu=128 -v nv=64 -v R=2 -v r=1 -v cy=1.5 'BEGIN { pi = atan2(0, -1)
  for (i = 0; i < nu; i++) for (j = 0; j < nv; j++) { u = 2*pi*i/nu; v = 2*pi*j/nv
    printf "v %.9f %.9f %.9f\n", (R + r*cos(v))*cos(u), cy + r*sin(v), (R + r*cos(v))*sin(u) }
  for (i = 0; i < nu; i++) for (j = 0; j < nv; j++) {
    a = i*nv + j + 1; b = i*nv + (j+1)%nv + 1; c = ((i+1)%nu)*nv + (j+1)%nv + 1; d = ((i+1)%nu)*nv + j + 1
    printf "f %d %d %d\nf %d %d %d\n", a, b, c, a, c, d } }' > "$out/torus.obj"
"$sdfbake" -q "$out/torus.obj" -o "$out/torus.vdb" --voxel-size 0.02 --band 4

# The three variants of our scene, next to the grid (frames are written only at the end).
"$py" - "$scene" "$out" "$frames" <<'EOF'
import copy, json, sys
src, out, frames = sys.argv[1], sys.argv[2], int(sys.argv[3])
base = json.load(open(src))
base["output"] = {"format": "obj", "every": frames, "checkpoint_every": 0}
def write(name, torus_contacts, grid):
    s = copy.deepcopy(base)
    torus = s["effects"]["colliders"][0]
    torus["contacts"] = torus_contacts
    if grid:
        torus["sdf"] = {"vdb": "torus.vdb"}
    json.dump(s, open(f"{out}/{name}.json", "w"), indent=1)
write("ours-vertex", "vertex", False)
write("ours-vef", "vertex+edge+face", False)
write("ours-vef-grid", "vertex+edge+face", True)
EOF
variants=(ours-vertex ours-vef ours-vef-grid)
declare -A label=([peer]="peer (PBD, double, vertex)" [ours-vertex]="ours, analytic torus, vertex"
                  [ours-vef]="ours, analytic torus, vertex+edge+face"
                  [ours-vef-grid]="ours, baked torus grid, vertex+edge+face")


declare -A best
keep_best() { # key value
  if [ -z "${best[$1]:-}" ] || awk -v a="$2" -v b="${best[$1]}" 'BEGIN { exit !(a < b) }'; then best[$1]=$2; fi
}
peer_steps=$frames # one peer step = one of our frames (both dt = 5 ms, 5 substeps)
for ((run = 1; run <= runs; run++)); do
  for th in $threads; do
    log="$out/peer-t$th-r$run.txt"
    OMP_NUM_THREADS=$th "$driver" --steps "$peer_steps" --quiet "${models_arg[@]}" > "$log"
    ms=$(sed -n 's/^peer_ms_per_step=//p' "$log")
    [ -n "$ms" ] || { echo "bench-peer-pbd: the peer printed no peer_ms_per_step (see $log)" >&2; exit 1; }
    keep_best "peer/$th" "$ms"
    for v in "${variants[@]}"; do
      dir="$out/$v-t$th-r$run"
      "$sdfcloth" simulate -q "$out/$v.json" -o "$dir" --frames "$frames" --threads "$th" --overwrite
      ms=$("$root/tools/median-step-ms.sh" "$dir/metrics.csv")
      keep_best "$v/$th" "$ms"
    done
    echo "bench-peer-pbd: run $run/$runs, $th thread(s): peer ${best[peer/$th]} ms/step best so far" >&2
  done
done

{
  echo "PositionBasedDynamics' ClothCollisionDemo scene (50 x 50 cloth, torus + floor, dt 5 ms, 5 substeps), $frames steps ($(awk -v f="$frames" 'BEGIN { print f * 0.005 }') s simulated), best of $runs runs' median step time; $(nproc) cores, $(uname -m)."
  echo
  echo "| threads | run | ms/step | s per simulated s | vs peer (ours / peer) |"
  echo "|---|---|---|---|---|"
  for th in $threads; do
    p=${best[peer/$th]}
    for k in peer "${variants[@]}"; do
      ms=${best[$k/$th]}
      awk -v th="$th" -v name="${label[$k]}" -v ms="$ms" -v p="$p" -v k="$k" 'BEGIN {
        printf "| %s | %s | %.3f | %.3f | %s |\n", th, name, ms, ms * 200 / 1000, k == "peer" ? "1" : sprintf("%.2f", ms / p) }'
    done
  done
} | tee "$out/peer-pbd.md"
# Where each cloth ended up (the last run's), so a wildly different outcome is visible.
for th in $threads; do
  log="$out/peer-t$th-r$runs.txt"
  echo "peer, $th thread(s): cloth y in [$(sed -n 's/^peer_cloth_min_y=//p' "$log"), $(sed -n 's/^peer_cloth_max_y=//p' "$log")], contacts at most $(sed -n 's/^peer_contacts_max=//p' "$log")" >&2
  for v in "${variants[@]}"; do
    dir="$out/$v-t$th-r$runs"
    obj=$(printf '%s/frame.%04d.obj' "$dir" "$frames")
    [ -f "$obj" ] || continue
    echo "$v, $th thread(s): cloth y in [$(awk '$1 == "v" { if (n++ == 0 || $3 < lo) lo = $3; if (n == 1 || $3 > hi) hi = $3 } END { printf "%.4f, %.4f", lo, hi }' "$obj")], contacts at most $(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "contacts") c = i; next } $c > m { m = $c } END { print m + 0 }' "$dir/metrics.csv")" >&2
  done
done
echo "bench-peer-pbd: runs and table in $out" >&2
