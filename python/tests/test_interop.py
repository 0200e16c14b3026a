"""Interop with Debian's pyopenvdb (python3-openvdb): our grids open there, theirs load and collide here."""
import numpy as np
import pytest

import sdfcloth

vdb = pytest.importorskip("pyopenvdb")


def test_baked_grid_opens_in_pyopenvdb(box_obj, tmp_path):
    g = sdfcloth.bake(box_obj, resolution=48)
    path = tmp_path / "box.vdb"
    g.save(path)
    theirs = vdb.read(str(path), "surface")
    assert theirs.gridClass == vdb.GridClass.LEVEL_SET
    assert theirs.transform.voxelSize()[0] == pytest.approx(g.voxel_size, rel=1e-12)
    assert theirs.background == g.background
    assert theirs.activeVoxelCount() == g.active_voxels
    lo, hi = g.index_bounds
    rng = np.random.default_rng(5)
    ijk = rng.integers(lo, hi + 1, size=(2000, 3))
    acc = theirs.getConstAccessor()
    their_values = np.array([acc.getValue(tuple(int(c) for c in p)) for p in ijk], np.float32)
    assert np.array_equal(their_values, g.voxel_values(ijk))
    # And their dense copy of the active box matches ours voxel for voxel.
    dense = np.zeros(tuple(int(x) for x in (hi - lo + 1)), np.float32)
    theirs.copyToArray(dense, ijk=tuple(int(x) for x in lo))
    i = rng.integers(0, dense.size, 3000)
    idx = np.stack(np.unravel_index(i, dense.shape), 1)
    assert np.array_equal(dense.reshape(-1)[i], g.voxel_values(idx + lo))


def test_pyopenvdb_level_set_loads_and_collides(tmp_path):
    radius, voxel = 0.3, 0.01
    sphere = vdb.createLevelSetSphere(radius=radius, center=(0, 0.5, 0), voxelSize=voxel, halfWidth=3.0)
    sphere.name = "ball"
    path = tmp_path / "ball.vdb"
    vdb.write(str(path), grids=[sphere])

    g = sdfcloth.Grid.load(path)
    assert g.name == "ball" and g.voxel_size == pytest.approx(voxel)
    rng = np.random.default_rng(2)
    d = rng.normal(size=(5000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    p = (np.array([0, 0.5, 0]) + d * (radius + rng.uniform(-2, 2, (5000, 1)) * voxel)).astype(np.float32)
    phi, grad = g.sample(p)
    exact = np.linalg.norm(p - [0, 0.5, 0], axis=1) - radius
    assert np.abs(phi - exact).max() < 0.2 * voxel
    assert np.percentile(np.abs(np.einsum("ij,ij->i", grad, d) - 1), 95) < 0.05

    thickness = 0.005

    def scene(with_collider):
        s = {
            "version": 1,
            "frames": 60,
            "substeps": 5,
            "cloth": {"rectangle": {"width": 0.8, "height": 0.8, "columns": 21, "rows": 21, "center": [0, 0.9, 0]}},
            "material": {"thickness": thickness},
            "effects": {"gravity": {}, "stretch": {}, "shear": {}, "bending": {}, "damping": {"coefficient": 0.5}},
        }
        if with_collider:
            s["effects"]["colliders"] = [{"sdf": {"vdb": "ball.vdb"}}]
        return sdfcloth.Scene.from_dict(s, base_dir=tmp_path)

    sim = sdfcloth.Simulation(scene(True))
    lowest = np.inf
    while sim.frame < 60:
        sim.step()
        phi, _ = g.sample(sim.positions)
        lowest = min(lowest, phi.min())
    assert lowest >= -0.5 * thickness, lowest        # stayed outside the ball
    assert phi.min() < 2 * thickness                 # and rests on it
    assert sim.metrics["vertex_contacts"][-1] > 0

    centre = 10 * 21 + 10
    assert sim.positions[centre, 1] > 0.5 + radius    # held on top of the ball
    free = sdfcloth.Simulation(scene(False))         # without the collider it falls through
    free.run()
    assert free.positions[centre, 1] < 0.5 - radius
