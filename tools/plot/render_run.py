#!/usr/bin/python3
"""Draws a picture of a `sdfcloth simulate` run: the last frame (OBJ or PLY, frames ordered by
number) as a shaded surface, and the energies and peak speed per frame from metrics.csv.

usage: render_run.py OUTDIR [-o picture.png] [--title TEXT]

Uses only Debian's python3-matplotlib and python3-numpy (no network, no PyPI).
"""
import argparse
import csv
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402


def read_obj(path):
    """(V,3) positions and (T,3) zero-based triangles of a frame OBJ written by sdfcloth."""
    verts, tris = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                verts.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                tris.append([int(tok.split("/")[0]) - 1 for tok in line.split()[1:4]])
    return np.array(verts, dtype=float), np.array(tris, dtype=int)


def read_ply(path):
    """(V,3) positions and (T,3) triangles of a frame PLY written by sdfcloth (binary little
    endian: float x y z nx ny nz [vx vy vz] per vertex, uchar 3 + uint indices per face)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    counts = {ln.split()[1]: int(ln.split()[2]) for ln in header if ln.startswith("element ")}
    props = [ln.split()[-1] for ln in header if ln.startswith("property float")]
    nv, nt = counts["vertex"], counts["face"]
    v = np.frombuffer(data, dtype="<f4", count=nv * len(props), offset=end).reshape(nv, len(props))
    faces = np.frombuffer(data, dtype=np.dtype([("n", "u1"), ("i", "<u4", 3)]), count=nt,
                          offset=end + v.nbytes)
    return v[:, :3].astype(float), faces["i"].astype(int)


def frame_number(path):
    """The frame index in frame.<digits>.<ext>: frames sort by it, not as text (10000 after 5000)."""
    return int(os.path.basename(path).split(".")[1])


def read_metrics(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    col = lambda k: np.array([float(r[k]) for r in rows])  # noqa: E731
    return col("time_s"), col("kinetic_energy_j"), col("potential_energy_j"), col("max_speed_m_per_s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir", help="a folder written by `sdfcloth simulate`")
    ap.add_argument("-o", "--output", help="PNG to write (default: OUTDIR/run.png)")
    ap.add_argument("--title", default=None)
    args = ap.parse_args()

    frames = sorted((p for ext in ("obj", "ply") for p in glob.glob(os.path.join(args.outdir, f"frame.*.{ext}"))
                     if os.path.basename(p).split(".")[1].isdigit()), key=frame_number)
    metrics = os.path.join(args.outdir, "metrics.csv")
    if not frames or not os.path.exists(metrics):
        sys.exit(f"render_run.py: {args.outdir}: no frame.*.obj, frame.*.ply or metrics.csv (run sdfcloth simulate first)")
    x, t = (read_ply if frames[-1].endswith(".ply") else read_obj)(frames[-1])
    time, ke, pe, vmax = read_metrics(metrics)

    fig = plt.figure(figsize=(12, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    tri = x[t]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    light = np.array([0.4, 0.8, 0.45])
    shade = 0.35 + 0.65 * np.abs(n @ (light / np.linalg.norm(light)))
    colors = np.clip(np.outer(shade, [0.85, 0.45, 0.3]), 0, 1)
    # Matplotlib's y is depth here: show world Y (up) as the plot's vertical axis.
    poly = Poly3DCollection(tri[:, :, [0, 2, 1]], facecolors=colors, edgecolors="none")
    ax.add_collection3d(poly)
    lo, hi = x.min(axis=0), x.max(axis=0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2 + 1e-6
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[2] - r, c[2] + r)
    ax.set_zlim(c[1] - r, c[1] + r)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_zlabel("y (m)")
    ax.view_init(elev=25, azim=-60)
    ax.set_title(f"{os.path.basename(frames[-1])}: {len(x)} vertices, {len(t)} triangles")

    ax2 = fig.add_subplot(1, 2, 2)
    ax2.plot(time, ke, label="kinetic energy (J)")
    ax2.plot(time, pe - pe[-1], label="potential energy above final (J)")
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("energy (J)")
    ax2.set_yscale("symlog", linthresh=1e-4)
    ax3 = ax2.twinx()
    ax3.plot(time, vmax, color="gray", linestyle="--", label="max vertex speed (m/s)")
    ax3.set_ylabel("max speed (m/s)")
    lines = ax2.get_legend_handles_labels()
    lines3 = ax3.get_legend_handles_labels()
    ax2.legend(lines[0] + lines3[0], lines[1] + lines3[1], loc="upper right", fontsize=8)
    ax2.set_title("metrics.csv")
    if args.title:
        fig.suptitle(args.title)
    fig.tight_layout()
    out = args.output or os.path.join(args.outdir, "run.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)  # atomic: no half-written picture
    print(f"render_run.py: wrote {out}")


if __name__ == "__main__":
    main()
