#!/usr/bin/env python3
"""Grid.sample from Python vs the C++ batched query (VdbSdf::wsSample) on the same 1M points.

    PYTHONPATH=build/python /usr/bin/python3 python/bench_sample.py [mesh] [--resolution 256]

Points: 1M within +-2.5 voxels of the mesh's surface (random points on its triangles, offset
along the normal), in a coherent order (sorted by 8^3-voxel leaf) and in random order, as
bench/bench_sdf_query does. Both sides run the same query on the same grid with the same
threads; the Python side is the whole call (array checks, output allocation, GIL release).
Best of --repeats interleaved runs. Prints one line per order and the ratio python / C++
(--fail-above 1.5 turns the issue's bound into the exit code).
Default mesh: ../shared/data/meshes/stanford-bunny.obj when present, else data/meshes/box.obj.
"""
import argparse
import pathlib
import sys
import time

import numpy as np

import sdfcloth

ROOT = pathlib.Path(__file__).resolve().parents[1]


def surface_points(mesh, n, voxel, rng):
    v = mesh.vertices.astype(np.float64)
    t = mesh.triangles.astype(np.int64)
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    cr = np.cross(b - a, c - a)
    area = np.linalg.norm(cr, axis=1)
    tri = rng.choice(len(t), size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    p = (1 - s)[:, None] * a[tri] + (s * (1 - r2))[:, None] * b[tri] + (s * r2)[:, None] * c[tri]
    normal = cr[tri] / np.maximum(area[tri], 1e-30)[:, None]
    return (p + normal * rng.uniform(-2.5, 2.5, (n, 1)) * voxel).astype(np.float32)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    default = ROOT.parent / "shared" / "data" / "meshes" / "stanford-bunny.obj"
    if not default.exists():
        default = ROOT / "data" / "meshes" / "box.obj"
    ap.add_argument("mesh", nargs="?", default=str(default))
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--fail-above", type=float, default=0.0,
                    help="exit 1 when python / C++ exceeds this ratio (0: never)")
    args = ap.parse_args()

    mesh = sdfcloth.load_mesh(args.mesh)
    grid = sdfcloth.bake(mesh, resolution=args.resolution)
    rng = np.random.default_rng(0)
    pts = surface_points(mesh, args.points, grid.voxel_size, rng)
    leaf = np.floor(grid.world_to_index(pts) / 8.0).astype(np.int64)
    coherent = np.ascontiguousarray(pts[np.lexsort((leaf[:, 2], leaf[:, 1], leaf[:, 0]))])
    shuffled = np.ascontiguousarray(pts[rng.permutation(len(pts))])

    name = pathlib.Path(args.mesh).stem
    print(f"bench_sample: {name} at {args.resolution} (voxel {grid.voxel_size:.4g}, "
          f"{grid.active_voxels} active voxels), {args.points} points, best of {args.repeats}")
    worst = 0.0
    for order, p in (("coherent", coherent), ("random", shuffled)):
        grid.sample(p)  # warm: builds the sampler, faults the pages in
        best_py, best_cpp = float("inf"), float("inf")
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            phi, grad = grid.sample(p)
            best_py = min(best_py, time.perf_counter() - t0)
            best_cpp = min(best_cpp, sdfcloth._bench_cpp_sample(grid, p, repeats=1))
        ratio = best_py / best_cpp
        worst = max(worst, ratio)
        print(f"  {order:8s}  python Grid.sample {best_py * 1e3:7.2f} ms ({len(p) / best_py / 1e6:5.1f} Mpts/s)"
              f"   C++ wsSample {best_cpp * 1e3:7.2f} ms ({len(p) / best_cpp / 1e6:5.1f} Mpts/s)"
              f"   python / C++ {ratio:.2f}x")
    return 1 if args.fail_above > 0 and worst > args.fail_above else 0


if __name__ == "__main__":
    sys.exit(main())
