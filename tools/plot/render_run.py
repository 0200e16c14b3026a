#!/usr/bin/python3
"""Draws a picture of a `sdfcloth simulate` run: the last frame (OBJ or PLY, frames ordered by
number) as a shaded surface, with the scene's colliders (--scene: their surfaces as grey points,
moved by their keyframed translation at the last frame; rotations are not drawn), equal axes,
and the energies and peak speed per frame from metrics.csv.

usage: render_run.py OUTDIR [-o picture.png] [--title TEXT] [--scene scene.json]

Uses only Debian's python3-matplotlib and python3-numpy (no network, no PyPI); a .vdb collider
is drawn with the sdfcloth module if it imports (PYTHONPATH=build/python), else not at all.
"""
import argparse
import csv
import glob
import json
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


def shape_phi(kind, d, p):
    """phi of one analytic collider shape of the scene format at points p (N,3), or None."""
    c = np.array(d.get("center", [0, 0, 0]), dtype=float)
    if kind == "plane":
        n = np.array(d.get("normal", [0, 1, 0]), dtype=float)
        return p @ (n / np.linalg.norm(n)) - d.get("offset", 0.0)
    if kind == "sphere":
        return np.linalg.norm(p - c, axis=1) - d["radius"]
    if kind == "box":
        q = np.abs(p - c) - (np.array(d["half_extents"], dtype=float) - d.get("rounding", 0.0))
        return np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0) - d.get("rounding", 0.0)
    if kind == "capsule":
        a, b = np.array(d["a"], dtype=float), np.array(d["b"], dtype=float)
        t = np.clip((p - a) @ (b - a) / max((b - a) @ (b - a), 1e-30), 0, 1)
        return np.linalg.norm(p - (a + t[:, None] * (b - a)), axis=1) - d["radius"]
    if kind == "torus":
        q = p - c
        return np.hypot(np.hypot(q[:, 0], q[:, 2]) - d["major_radius"], q[:, 1]) - d["minor_radius"]
    if kind == "cone":  # the slanted side and the base disk, as distances to a solid of revolution
        base, apex = np.array(d["base"], dtype=float), np.array(d["apex"], dtype=float)
        h = np.linalg.norm(apex - base)
        axis = (apex - base) / h
        y = (p - base) @ axis
        r = np.linalg.norm((p - base) - y[:, None] * axis, axis=1)
        side = (r - d["base_radius"] * (1 - y / h)) * h / np.hypot(h, d["base_radius"])
        return np.maximum(np.maximum(side, -y), y - h)
    return None


def motion_offset(col, t):
    """The translation (3,) of a collider's keyframed motion at time t, interpolated linearly
    between its keys (held before the first and after the last), and whether it also rotates
    (not drawn)."""
    keys = col.get("motion", {}).get("keys", [])
    if not keys:
        return np.zeros(3), False
    times = [k.get("time", 0.0) for k in keys]
    moves = np.array([k.get("translate", [0, 0, 0]) for k in keys], dtype=float)
    rotates = any(np.any(np.array(k.get("rotate_deg", [0, 0, 0])) != 0) for k in keys)
    return np.array([np.interp(t, times, moves[:, a]) for a in range(3)]), rotates


def collider_points(scene_path, lo, hi, cells=48, time=None):
    """Points on each collider's surface within the box [lo, hi] (of a lattice of cells^3, those
    next to a sign change of phi: a grid's saturated band has none), moved by its keyframed
    translation at `time` (default: the scene's end): a list of (label, (N,3))."""
    with open(scene_path) as f:
        scene = json.load(f)
    base = os.path.dirname(os.path.abspath(scene_path))
    axes = [np.linspace(lo[i], hi[i], cells) for i in range(3)]
    p = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    out = []
    if time is None:
        time = scene.get("frames", 100) / scene.get("frame_rate", 100.0)
    lattice = p
    for i, col in enumerate(scene.get("effects", {}).get("colliders", [])):
        offset, rotates = motion_offset(col, time)
        p = lattice - offset  # the collider's own frame (translation only)
        sdf = col.get("sdf", {})
        kinds = [k for k in sdf if k != "sample"]
        if not kinds:
            continue
        kind = kinds[0]
        phi = None
        if kind == "union":
            parts = [shape_phi(next(iter(m)), m[next(iter(m))], p) for m in sdf["union"]]
            parts = [q for q in parts if q is not None]
            phi = np.min(parts, axis=0) if parts else None
        elif kind == "vdb":
            path = sdf["vdb"] if os.path.isabs(sdf["vdb"]) else os.path.join(base, sdf["vdb"])
            try:
                import sdfcloth  # noqa: F401 (the built module, if on PYTHONPATH)
                phi, _ = sdfcloth.Grid.load(path).sample(p.astype(np.float32))
                phi = np.asarray(phi, dtype=float)
            except Exception:  # no module or no grid: nothing to draw but a note
                phi = None
        else:
            phi = shape_phi(kind, sdf[kind], p)
        if phi is not None:
            g = phi.reshape(cells, cells, cells) < 0
            edge = np.zeros_like(g)
            for a in range(3):
                lo_side = [slice(None)] * 3
                hi_side = [slice(None)] * 3
                lo_side[a], hi_side[a] = slice(0, -1), slice(1, None)
                flip = g[tuple(lo_side)] != g[tuple(hi_side)]
                edge[tuple(lo_side)] |= flip
            label = f"collider {i}: {kind}" + (" (rotation not drawn)" if rotates else "")
            out.append((label, lattice[edge.reshape(-1)]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir", help="a folder written by `sdfcloth simulate`")
    ap.add_argument("-o", "--output", help="PNG to write (default: OUTDIR/run.png)")
    ap.add_argument("--title", default=None)
    ap.add_argument("--scene", default=None, help="the run's scene file: draws its colliders")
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
    c, r = (lo + hi) / 2, (hi - lo).max() / 2 * 1.15 + 1e-6
    if args.scene:
        # The colliders within the (cubic) view of the cloth, behind it.
        for label, pts in collider_points(args.scene, c - r, c + r, time=float(time[-1])):
            if len(pts):
                ax.scatter(pts[:, 0], pts[:, 2], pts[:, 1], s=0.5, c="0.5", alpha=0.25, depthshade=False,
                           label=label)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left", fontsize=7, markerscale=6)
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
