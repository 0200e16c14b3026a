#!/usr/bin/env python3
"""Bake a mesh with sdfcloth and plot one slice of its signed distance field (headless, PNG).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/bake_slice.py [mesh] [-o slice.png]
        [--resolution 128] [--axis z] [--at 0.5]

The slice is the plane through the grid's band box at fraction --at along --axis. Left: phi
(world units, saturating at +-background outside the narrow band) with the zero contour, the
surface; right: |grad phi| (1 in the band, 0 far outside).
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sdfcloth  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh", nargs="?", default=str(ROOT / "data" / "meshes" / "uv-sphere.obj"))
    ap.add_argument("-o", "--output", default="slice.png")
    ap.add_argument("--resolution", type=int, default=128)
    ap.add_argument("--band", type=float, default=3.0)
    ap.add_argument("--axis", choices="xyz", default="z")
    ap.add_argument("--at", type=float, default=0.5, help="fraction along the axis, 0..1")
    ap.add_argument("--pixels", type=int, default=400)
    args = ap.parse_args()

    mesh = sdfcloth.load_mesh(args.mesh)
    grid = sdfcloth.bake(mesh, resolution=args.resolution, band=args.band)
    info = grid.bake_info
    print(f"bake_slice: {args.mesh}: {len(mesh.triangles)} triangles, sign {info['sign_used']} "
          f"({info['sign_reason']}), voxel {grid.voxel_size:.4g}, {grid.active_voxels} active voxels, "
          f"{info['total_seconds']:.2f} s")

    lo, hi = grid.bounds
    axis = "xyz".index(args.axis)
    u, v = [i for i in range(3) if i != axis]
    pad = 0.1 * (hi - lo)
    us = np.linspace(lo[u] - pad[u], hi[u] + pad[u], args.pixels)
    vs = np.linspace(lo[v] - pad[v], hi[v] + pad[v], args.pixels)
    U, V = np.meshgrid(us, vs)
    pts = np.zeros((U.size, 3), np.float32)
    pts[:, u], pts[:, v] = U.ravel(), V.ravel()
    pts[:, axis] = lo[axis] + args.at * (hi[axis] - lo[axis])
    phi, grad = grid.sample(pts)
    phi = phi.reshape(U.shape)
    gnorm = np.linalg.norm(grad, axis=1).reshape(U.shape)

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    b = grid.background
    im = ax[0].imshow(phi, origin="lower", extent=(us[0], us[-1], vs[0], vs[-1]), cmap="RdBu", vmin=-b, vmax=b)
    ax[0].contour(U, V, phi, levels=[0.0], colors="k", linewidths=1)
    fig.colorbar(im, ax=ax[0], label="phi (world units)")
    ax[0].set_title(f"phi on {args.axis} = {pts[0, axis]:.3g} (black: phi = 0)")
    im = ax[1].imshow(gnorm, origin="lower", extent=(us[0], us[-1], vs[0], vs[-1]), cmap="viridis", vmin=0, vmax=1.2)
    fig.colorbar(im, ax=ax[1], label="|grad phi|")
    ax[1].set_title("|grad phi| (1 in the band, 0 outside)")
    for a in ax:
        a.set_xlabel("xyz"[u])
        a.set_ylabel("xyz"[v])
        a.set_aspect("equal")
    fig.suptitle(f"{pathlib.Path(args.mesh).name}: {args.resolution} voxels along the longest axis, band {args.band:g}")
    fig.savefig(args.output, dpi=110)
    print(f"bake_slice: wrote {args.output}")


if __name__ == "__main__":
    main()
