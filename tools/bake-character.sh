#!/usr/bin/env bash
# Bakes a team mesh as the character suite places it: ../shared/data/meshes/MESH.obj scaled and
# moved by tests/character/make_cases.py's FIT table, then `sdfbake` with its defaults (256^3,
# 3 + 3 voxel band). Writes OUT/MESH.obj (the placed mesh) and OUT/MESH.vdb; skips a bake whose
# .vdb is newer than the mesh. Used by the character benchmarks and comparisons.
#
# usage: tools/bake-character.sh MESH OUT
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
[ $# -eq 2 ] || { echo "usage: $0 MESH OUT" >&2; exit 2; }
m=$1 out=$2
src="$root/../shared/data/meshes/$m.obj"
[ -f "$src" ] || { echo "bake-character: $src not found (the team meshes)" >&2; exit 1; }
sdfbake="$root/build/tools/sdfbake/sdfbake"
[ -x "$sdfbake" ] || { echo "bake-character: $sdfbake missing: run tools/build.sh" >&2; exit 1; }
mkdir -p "$out"
[ "$out/$m.vdb" -nt "$src" ] && [ "$out/$m.vdb" -nt "$root/tests/character/make_cases.py" ] && exit 0
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" - "$root" "$src" "$out/$m.obj" "$m" <<'PY'
import importlib.util, sys
root, src, dst, name = sys.argv[1:5]
spec = importlib.util.spec_from_file_location("mc", root + "/tests/character/make_cases.py")
text = open(spec.origin).read()
fit = {}
exec(text[text.index("FIT = {"):text.index("RESOLUTIONS")], {}, fit)
scale, t, _ = fit["FIT"][name]
with open(dst, "w") as o:
    for line in open(src):
        if line.startswith("v "):
            x, y, z = (float(v) for v in line.split()[1:4])
            o.write("v %.7g %.7g %.7g\n" % (x * scale + t[0], y * scale + t[1], z * scale + t[2]))
        elif line.startswith("f "):
            o.write("f " + " ".join(v.split("/")[0] for v in line.split()[1:]) + "\n")
PY
"$sdfbake" "$out/$m.obj" -o "$out/$m.vdb" --quiet
