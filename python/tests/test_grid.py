"""bake -> save -> load -> sample: the same numbers as the C++ path, and the box's exact distance."""
import subprocess

import numpy as np
import pytest

import sdfcloth

HALF = np.array([0.4, 0.3, 0.2])  # data/meshes/box.obj: an axis-aligned box, these half extents


def box_distance(p):
    q = np.abs(p) - HALF
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(np.max(q, axis=1), 0.0)
    return outside + inside


def band_points(n, spread, seed=1):
    rng = np.random.default_rng(seed)
    p = rng.uniform(-1, 1, (n, 3)) * (HALF + spread)
    return p.astype(np.float32)


@pytest.fixture(scope="module")
def box_grid(box_obj):
    return sdfcloth.bake(box_obj, resolution=64)


def test_mesh_arrays(box_obj):
    m = sdfcloth.load_mesh(box_obj)
    assert m.vertices.shape == (210, 3) and m.vertices.dtype == np.float32
    assert m.triangles.shape == (416, 3) and m.triangles.dtype == np.uint32
    assert m.report.watertight and not m.report.has_errors
    assert m.report.as_dict()["boundary_edges"] == 0
    assert not m.vertices.flags.writeable
    np.testing.assert_allclose(m.bounds, [-HALF, HALF], atol=1e-6)
    # A mesh from arrays bakes the same as the file's mesh.
    m2 = sdfcloth.Mesh(m.vertices.astype(np.float64), m.triangles.astype(np.int64))
    p = band_points(1000, 0.03)
    a = sdfcloth.bake(m, resolution=32).sample(p)
    b = sdfcloth.bake(m2, resolution=32).sample(p)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_open_mesh_report():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    m = sdfcloth.Mesh(v, [[0, 1, 2]])
    assert m.report.boundary_edges == 3 and not m.report.watertight
    bad = sdfcloth.Mesh(v, [[0, 1, 7]])
    assert bad.report.has_errors
    with pytest.raises(sdfcloth.FormatError):
        sdfcloth.bake(bad, resolution=16)


def test_round_trip_bitwise(box_grid, tmp_path):
    p = band_points(20000, 0.04)
    phi, grad = box_grid.sample(p)
    assert phi.shape == (20000,) and phi.dtype == np.float32
    assert grad.shape == (20000, 3) and grad.dtype == np.float32
    path = tmp_path / "box.vdb"
    box_grid.save(path)
    loaded = sdfcloth.Grid.load(path)
    assert loaded.name == "surface" and loaded.is_level_set
    assert loaded.voxel_size == box_grid.voxel_size and loaded.active_voxels == box_grid.active_voxels
    phi2, grad2 = loaded.sample(p)
    assert np.array_equal(phi, phi2) and np.array_equal(grad, grad2)
    assert loaded.metadata["sdfcloth:sign_method"] == box_grid.metadata["sdfcloth:sign_method"]


def test_bake_equals_sdfbake(box_grid, box_obj, sdfbake_cli, tmp_path):
    """The grid baked here samples bitwise like the one the C++ tool (sdfbake) writes."""
    out = tmp_path / "cli.vdb"
    subprocess.run([str(sdfbake_cli), str(box_obj), "-o", str(out), "--resolution", "64", "--quiet",
                    "--no-accuracy"], check=True)
    cli = sdfcloth.Grid.load(out)
    p = band_points(20000, 0.04, seed=7)
    a, b = box_grid.sample(p), cli.sample(p)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_box_exact_distance(box_grid):
    h = box_grid.voxel_size
    p = band_points(50000, 2 * h, seed=3)
    exact = box_distance(p.astype(np.float64))
    near = np.abs(exact) < 2 * h  # well inside the 3-voxel band
    phi, grad = box_grid.sample(p[near])
    err = np.abs(phi - exact[near])
    assert near.sum() > 1000
    assert err.max() < 0.5 * h, err.max() / h
    assert np.sqrt(np.mean(err ** 2)) < 0.1 * h
    # Gradients are unit length away from edges and corners.
    q = np.abs(p[near]) - HALF
    faces = np.sort(q, axis=1)[:, -2] < -2 * h
    g = np.linalg.norm(grad[faces], axis=1)
    assert np.percentile(np.abs(g - 1), 95) < 0.03


def test_sample_outside_band_and_input_types(box_grid):
    far = np.array([[5, 5, 5], [0, 0, 0]], np.float64)
    phi, grad = box_grid.sample(far)
    # Outside the band: the background, no direction. Deeper inside than the band (the centre):
    # the far field's distance, below -background, pointing outward (VdbSdfSettings::farField).
    assert phi[0] == pytest.approx(box_grid.background) and np.all(grad[0] == 0)
    assert phi[1] < -box_grid.background and np.linalg.norm(grad[1]) > 0.5
    p = band_points(100, 0.03)
    a = box_grid.sample(p)
    b = box_grid.sample(p.astype(np.float64))  # converted, same values
    c = box_grid.sample(p.tolist())
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[0], c[0])
    with pytest.raises(sdfcloth.ValueError, match=r"\(N, 3\)"):
        box_grid.sample(np.zeros((4, 2)))
    phi0, grad0 = box_grid.sample(np.zeros((0, 3)))
    assert phi0.shape == (0,) and grad0.shape == (0, 3)


def test_voxel_values_and_transforms(box_grid):
    lo, hi = box_grid.index_bounds
    ijk = np.stack([np.arange(lo[0], hi[0] + 1), np.zeros(hi[0] - lo[0] + 1, int), np.zeros(hi[0] - lo[0] + 1, int)], 1)
    v = box_grid.voxel_values(ijk)
    w = box_grid.index_to_world(ijk)
    phi, _ = box_grid.sample(w)
    # At voxel centres trilinear = the stored value, except at saturated inside voxels (interior
    # tiles), where the far field answers with the distance instead.
    band = v > -box_grid.background * (1 - 1e-6)
    assert band.sum() > 4
    np.testing.assert_allclose(v[band], phi[band], atol=1e-6)
    assert np.all(phi[~band] <= v[~band] + 1e-6)
    np.testing.assert_allclose(box_grid.world_to_index(w.astype(np.float32)), ijk, atol=1e-4)


def test_progress_and_interrupt(box_obj):
    seen = []
    g = sdfcloth.bake(box_obj, resolution=32, progress=lambda stage, f: seen.append((stage, f)))
    assert g.bake_info["sign_used"] == "flood" and g.bake_info["mesh_report"].watertight
    stages = [s for s, _ in seen]
    assert "distance" in stages and all(0.0 <= f <= 1.0 for _, f in seen)
    with pytest.raises(sdfcloth.InterruptedError):
        sdfcloth.bake(box_obj, resolution=32, progress=lambda stage, f: False)

    def boom(stage, f):
        raise RuntimeError("from the callback")
    with pytest.raises(RuntimeError, match="from the callback"):
        sdfcloth.bake(box_obj, resolution=32, progress=boom)


def test_shared_meshes_bake(shared_meshes):
    bunny = shared_meshes / "stanford-bunny.obj"
    if not bunny.exists():
        pytest.skip("stanford-bunny.obj not in ../shared")
    g = sdfcloth.bake(bunny, resolution=64)  # open mesh: winding-number sign
    assert g.bake_info["sign_used"] == "winding"
    m = sdfcloth.load_mesh(bunny)
    phi, _ = g.sample(m.vertices)
    assert np.abs(phi).max() < g.voxel_size
