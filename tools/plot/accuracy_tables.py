#!/usr/bin/python3
"""Prints the "What accuracy costs" tables of docs/benchmarks.md from a `sdfcloth bench accuracy`
report, so the numbers docs/benchmarks.md shows are the report's, not retyped: per scene the
knobs swept alone (selected rows), then one table of every scene's presets against its Pareto
front.

usage: accuracy_tables.py REPORT [--scene NAME]

Reads REPORT/report.csv and the presets tables of REPORT/report.md. Exit codes: 0 ok, 1 missing
or unreadable input.
"""
import argparse
import csv
import os
import sys

# The rows docs/benchmarks.md shows per scene: every value of each knob, except the iteration counts the
# report's own table has in full and the combinations (report.md keeps those).
KNOBS = ["reference", "collider", "sampler", "read path", "band", "contacts", "optimizer", "iterations", "culling", "warm start",
         "substeps", "response", "preset"]
SKIP = {("optimizer", "pgd"), ("culling", "on"), ("warm start", "on"), ("iterations", "2"), ("iterations", "20")}


def mm(v, digits=3):
    return f"{1e3 * float(v):.{digits}f}"


def row(r):
    grid = int(r["grid_cells"]) > 0
    pen = mm(r["pen_max_m"])
    if r["valid"] != "1":
        pen = f"**{pen}**"
    sdf = f"{mm(r['sdf_rms_m'])} / {mm(r['sdf_max_m'])}" if grid else "exact"
    vox = f"{float(r['sdf_rms_voxels']):.3f}" if grid else "-"
    bake = f"{float(r['bake_ms']):.0f}" if grid else "-"
    stages = f"{float(r['detect_ms']):.2f} / {float(r['respond_ms']):.2f} / {float(r['solve_ms']):.2f}"
    value = r["value"]
    if r["knob"] == "band":  # the width it gave, outside the surface
        value += f": {mm(r['band_exterior_m'], 1)} mm"
    cells = [r["knob"], value, f"{float(r['ms_per_frame']):.2f}", stages, mm(r["solution_rms_m"]), pen,
             mm(r["contact_rms_m"], 4), sdf, vox, bake, "yes" if r["on_front"] == "1" else ""]
    return "| " + " | ".join(cells) + " |"


def presets(md_path, scene):
    """The rows of report.md's '### <scene>: presets' table, with the scene prepended."""
    out, inside = [], False
    with open(md_path) as f:
        for line in f:
            if line.startswith("### "):
                inside = line.strip() == f"### {scene}: presets"
                continue
            if inside and line.startswith("| ") and not line.startswith("| preset |"):
                out.append(f"| {scene} " + line.rstrip("\n"))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report")
    ap.add_argument("--scene")
    a = ap.parse_args()
    csv_path, md_path = os.path.join(a.report, "report.csv"), os.path.join(a.report, "report.md")
    try:
        with open(csv_path) as f:
            rows = list(csv.DictReader(f))
        open(md_path).close()
    except OSError as e:
        print(f"accuracy_tables.py: {e}", file=sys.stderr)
        return 1
    need = {"scene", "knob", "value", "ms_per_frame", "grid_cells", "valid", "on_front", "frames"}
    if not rows or not need <= set(rows[0]):
        print(f"accuracy_tables.py: {csv_path}: not a report.csv", file=sys.stderr)
        return 1
    scenes = []
    for r in rows:
        if r["scene"] not in scenes and (not a.scene or r["scene"] == a.scene):
            scenes.append(r["scene"])
    header = ("| knob | value | ms/frame | detect / respond / solve (ms) | solution RMS (mm) | max pen (mm) | "
              "contact point RMS (mm) | SDF RMS / max (mm) | SDF RMS (voxels) | bake (ms) | on the front |")
    for s in scenes:
        mine = [r for r in rows if r["scene"] == s]
        print(f"#### {s} ({mine[0]['frames']} frames)\n")
        print(header)
        print("|" + "---|" * 11)
        for k in KNOBS:
            for r in mine:
                if r["knob"] == k and (k, r["value"]) not in SKIP:
                    print(row(r))
        print()
    print("| scene | preset | settings | ms/frame | solution RMS (mm) | max pen (mm) | front time at that error (ms) "
          "| time / front | on the front |")
    print("|" + "---|" * 9)
    for s in scenes:
        for line in presets(md_path, s):
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
