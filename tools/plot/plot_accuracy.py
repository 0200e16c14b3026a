#!/usr/bin/python3
"""Draws the pictures of a `sdfcloth bench accuracy` report: per scene, error against time for
each knob swept alone (REPORT/knobs-<scene>.png), and the Pareto front of solution error against
time with the quality presets marked (REPORT/pareto-<scene>.png).

usage: plot_accuracy.py REPORT [--scene NAME]

Reads REPORT/report.csv. Uses only Debian's python3-matplotlib and python3-numpy.
Exit codes: 0 ok, 1 missing or unreadable input.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

KNOBS = ["collider", "sampler", "read path", "band", "contacts", "optimizer", "iterations", "culling", "warm start",
         "substeps", "response"]
PRESET_STYLE = {"draft": ("tab:orange", "s"), "production": ("tab:blue", "D"), "hero": ("tab:purple", "*")}
# Errors of exactly zero (the reference itself) cannot be drawn on a log axis: shown at this floor, mm.
FLOOR_MM = 1e-4


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    need = {"scene", "knob", "value", "ms_per_frame", "solution_rms_m", "pen_max_m", "valid", "on_front"}
    if not rows or not need <= set(rows[0]):
        raise ValueError(f"{path}: not a report.csv (no rows, or missing columns {sorted(need - set(rows[0] if rows else []))})")
    for r in rows:
        r["t"] = float(r["ms_per_frame"])
        r["err"] = max(1e3 * float(r["solution_rms_m"]), FLOOR_MM)
        r["pen"] = 1e3 * float(r["pen_max_m"])
        r["valid"] = r["valid"] == "1"
        r["front"] = r["on_front"] == "1"
    return rows


def axis_scale(values):
    """"log" where the positive values span more than a factor of 5, else "linear"."""
    v = [x for x in values if x > 0]
    return "log" if v and max(v) > 5 * min(v) else "linear"


def knob_figure(scene, rows, out):
    knobs = [k for k in KNOBS if any(r["knob"] == k for r in rows)]
    cols = 4
    nrows = (len(knobs) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(4 * cols, 3.4 * nrows), squeeze=False)
    for ax, k in zip(axes.flat, knobs):
        pts = [r for r in rows if r["knob"] == k]
        ax.plot([r["t"] for r in pts], [r["err"] for r in pts], "-", color="0.7", zorder=1)
        for r in pts:
            ax.scatter(r["t"], r["err"], marker="o" if r["valid"] else "x", color="tab:blue" if r["valid"] else "tab:red",
                       zorder=2)
            ax.annotate(r["value"], (r["t"], r["err"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
        ax.set_title(k)
        # Log axes only where the values span a range: within a factor of a few, matplotlib's
        # log ticks label every minor tick and the labels overlap.
        ax.set_xscale(axis_scale([r["t"] for r in pts]))
        ax.set_yscale(axis_scale([r["err"] for r in pts]))
        ax.set_xlabel("ms / frame")
        ax.set_ylabel("solution RMS error (mm)")
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(knobs):]:
        ax.axis("off")
    fig.suptitle(f"{scene}: each knob alone (x: penetration beyond the thickness)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def pareto_figure(scene, rows, out):
    fig, ax = plt.subplots(figsize=(7, 5))
    seen = {}
    for r in rows:
        seen.setdefault((r["t"], r["err"], r["valid"], r["front"]), r)
    pts = list(seen.values())
    valid = [r for r in pts if r["valid"]]
    invalid = [r for r in pts if not r["valid"]]
    ax.scatter([r["t"] for r in valid], [r["err"] for r in valid], color="0.6", s=18, label="runs")
    if invalid:
        ax.scatter([r["t"] for r in invalid], [r["err"] for r in invalid], color="tab:red", marker="x", s=22,
                   label="penetrates beyond the thickness")
    front = sorted([r for r in pts if r["front"]], key=lambda r: r["t"])
    ax.step([r["t"] for r in front], [r["err"] for r in front], where="post", color="k", lw=1.5, label="Pareto front")
    ax.scatter([r["t"] for r in front], [r["err"] for r in front], color="k", s=22, zorder=3)
    for r in rows:
        if r["knob"] == "preset":
            c, m = PRESET_STYLE.get(r["value"], ("tab:green", "o"))
            ax.scatter(r["t"], r["err"], color=c, marker=m, s=120, zorder=4, edgecolor="k", label=f"preset {r['value']}")
        elif r["knob"] == "baseline":
            ax.scatter(r["t"], r["err"], facecolor="none", edgecolor="tab:green", s=140, zorder=4, label="scene as written")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("solver time (ms / frame)")
    ax.set_ylabel("solution RMS error vs reference (mm)")
    ax.set_title(f"{scene}: accuracy vs time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report", help="a folder written by `sdfcloth bench accuracy`")
    ap.add_argument("--scene", default=None, help="draw this scene only")
    args = ap.parse_args()
    path = os.path.join(args.report, "report.csv")
    if not os.path.exists(path):
        sys.exit(f"plot_accuracy.py: {path}: missing (run sdfcloth bench accuracy -o {args.report})")
    try:
        rows = read(path)
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"plot_accuracy.py: {e}")
    scenes = []
    for r in rows:
        if r["scene"] not in scenes:
            scenes.append(r["scene"])
    for s in scenes:
        if args.scene and s != args.scene:
            continue
        sr = [r for r in rows if r["scene"] == s]
        knob_figure(s, sr, os.path.join(args.report, f"knobs-{s}.png"))
        pareto_figure(s, sr, os.path.join(args.report, f"pareto-{s}.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
