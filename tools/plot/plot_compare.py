#!/usr/bin/python3
"""Draws the paper's two figures from a `sdfcloth compare` folder: Fig. 5, the height (phi) of
the traced vertex over time, and Fig. 7, the per-step RMS motion of contact vertices along the
contact normal (log scale), one line per contact response.

usage: plot_compare.py OUTDIR [--responses pbd,velocity,split] [-o compare.png] [--title TEXT]

Reads OUTDIR/<response>/jitter.csv (written by `sdfcloth simulate` for a scene with a
metrics.jitter block). Uses only Debian's python3-matplotlib and python3-numpy.
Exit codes: 0 ok, 1 missing or unreadable input.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ORDER = ["pbd", "velocity", "split"]
STYLE = {"pbd": ("tab:blue", "-"), "velocity": ("tab:red", "-"), "split": ("tab:green", "-")}
# Per-step normal motion of exactly zero cannot be drawn on a log axis: shown at this floor, m.
FLOOR = 1e-12


def column(rows, key):
    return np.array([float(r[key]) if r.get(key, "") != "" else np.nan for r in rows])


def read_jitter(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows or "rms_normal_motion_m" not in rows[0]:
        raise ValueError(f"{path}: not a jitter.csv (no rows or no rms_normal_motion_m column)")
    return {k: column(rows, k) for k in ("time_s", "rms_normal_motion_m", "trace_phi_m", "trace_y")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir", help="a folder written by `sdfcloth compare`")
    ap.add_argument("--responses", default=None, help="comma-separated (default: every one with a jitter.csv)")
    ap.add_argument("-o", "--output", help="PNG to write (default: OUTDIR/compare.png)")
    ap.add_argument("--title", default=None)
    ap.add_argument("--start", type=float, default=None, help="window start, s (drawn as a line)")
    args = ap.parse_args()

    names = args.responses.split(",") if args.responses else [
        r for r in ORDER if os.path.exists(os.path.join(args.outdir, r, "jitter.csv"))]
    runs = {}
    for r in names:
        path = os.path.join(args.outdir, r, "jitter.csv")
        if not os.path.exists(path):
            sys.exit(f"plot_compare.py: {path}: missing (run sdfcloth compare on a scene with metrics.jitter)")
        try:
            runs[r] = read_jitter(path)
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"plot_compare.py: {e}")
    if not runs:
        sys.exit(f"plot_compare.py: {args.outdir}: no <response>/jitter.csv found")

    fig, (a5, a7) = plt.subplots(1, 2, figsize=(13, 4.8))
    for r, d in runs.items():
        color, ls = STYLE.get(r, (None, "-"))
        t = d["time_s"]
        a5.plot(t, d["trace_phi_m"] * 1e3, color=color, ls=ls, lw=1.2, label=r)
        m = d["rms_normal_motion_m"]
        ok = ~np.isnan(m)
        a7.semilogy(t[ok], np.maximum(m[ok], FLOOR), color=color, ls=ls, lw=1.2, label=r)
    for ax in (a5, a7):
        if args.start is not None and args.start > 0:
            ax.axvline(args.start, color="0.6", lw=0.8, ls="--")
        ax.set_xlabel("time (s)")
        ax.grid(alpha=0.3)
        ax.legend()
    a5.set_ylabel("phi of the traced vertex (mm)")
    a5.set_title("Fig. 5: height of one cloth vertex")
    a7.set_ylabel("RMS normal motion per step (m)")
    a7.set_title(f"Fig. 7: motion of contact vertices along the normal (0 drawn at {FLOOR:g})")
    if args.title:
        fig.suptitle(args.title)
    fig.tight_layout()
    out = args.output or os.path.join(args.outdir, "compare.png")
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
