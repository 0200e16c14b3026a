"""A simulation run from Python writes bitwise the frames `sdfcloth simulate` writes."""
import subprocess

import numpy as np
import pytest

import sdfcloth

FRAMES = 12


def run_python(scene_path, out, frames, fmt=None):
    scene = sdfcloth.Scene.from_file(scene_path)
    scene.frames = frames
    if fmt:
        scene.output_format = fmt
    sim = sdfcloth.Simulation(scene)
    every = scene.output_every
    out.mkdir()
    sim.write_frame(sim.frame_file_name(str(out)))
    while sim.frame < scene.frames:
        sim.step()
        if sim.frame % every == 0 or sim.frame == scene.frames:
            sim.write_frame(sim.frame_file_name(str(out)))
    return sim


def without_step_seconds(csv_text):
    rows = [line.split(",") for line in csv_text.strip().splitlines()]
    return [r[:2] + r[3:] for r in rows]


@pytest.mark.parametrize("scene_name,fmt", [("drape-sphere", None), ("drag-plane", "ply")])
def test_frames_bitwise_equal_cli(source_dir, sdfcloth_cli, tmp_path, scene_name, fmt):
    scene = source_dir / "data" / "scenes" / f"{scene_name}.json"
    cli_out = tmp_path / "cli"
    cmd = [str(sdfcloth_cli), "simulate", str(scene), "-o", str(cli_out), "--frames", str(FRAMES), "-q"]
    if fmt:
        cmd += ["--format", fmt]
    subprocess.run(cmd, check=True)
    py_out = tmp_path / "py"
    sim = run_python(scene, py_out, FRAMES, fmt)

    cli_frames = sorted(p.name for p in cli_out.glob("frame.*"))
    py_frames = sorted(p.name for p in py_out.glob("frame.*"))
    assert cli_frames == py_frames and len(cli_frames) >= 2
    for name in cli_frames:
        assert (cli_out / name).read_bytes() == (py_out / name).read_bytes(), name
    # The metrics too, except the wall-clock column.
    assert without_step_seconds((cli_out / "metrics.csv").read_text()) == without_step_seconds(sim.metrics_csv())


def test_state_views_and_metrics(source_dir):
    scene = sdfcloth.Scene.from_file(source_dir / "data" / "scenes" / "drape-sphere.json")
    sim = sdfcloth.Simulation(scene, threads=1)
    x = sim.positions
    v = sim.velocities
    n = sim.vertex_count
    assert x.shape == (n, 3) and x.dtype == np.float32 and v.shape == (n, 3)
    assert sim.triangles.shape[1] == 3 and sim.triangles.dtype == np.uint32
    assert not x.flags.writeable
    with pytest.raises(ValueError):
        x[0, 0] = 1.0
    before = x.copy()
    sim.step()
    assert sim.frame == 1 and sim.time == pytest.approx(0.01)
    assert not np.array_equal(before, x)  # a view: it follows the state
    assert np.array_equal(x, sim.positions)

    calls = []
    done = sim.run(10, callback=lambda s: calls.append(s.frame) or s.frame < 4)
    assert done == 3 and calls == [2, 3, 4] and sim.frame == 4

    m = sim.metrics
    header = "frame,time_s,step_seconds,kinetic_energy_j,potential_energy_j,max_speed_m_per_s,non_finite," \
             "first_bad_vertex,contacts,vertex_contacts,edge_contacts,face_contacts,culled,max_penetration_m," \
             "mean_penetration_m,contact_overflow"
    assert list(m.keys()) == header.split(",")
    assert all(a.shape == (5,) for a in m.values())
    assert list(m["frame"]) == [0, 1, 2, 3, 4]
    assert m["kinetic_energy_j"][4] > m["kinetic_energy_j"][1] > 0
    assert np.all(m["first_bad_vertex"] == -1)
    j = sim.jitter
    assert j is not None and j["frame"].shape == (5,) and j["trace_position_m"].shape == (5, 3)

    sim.set_velocities(np.zeros((n, 3)))
    assert np.all(sim.velocities == 0)
    with pytest.raises(sdfcloth.ValueError):
        sim.set_positions(np.zeros((n + 1, 3)))


def test_threads_do_not_change_results(source_dir):
    scene = sdfcloth.Scene.from_file(source_dir / "data" / "scenes" / "drag-plane.json")
    a = sdfcloth.Simulation(scene, threads=1)
    b = sdfcloth.Simulation(scene, threads=2)
    a.run(5)
    b.run(5)
    assert np.array_equal(a.positions, b.positions)


def test_non_finite_stops(source_dir):
    scene = sdfcloth.Scene.from_file(source_dir / "data" / "scenes" / "hang.json")
    sim = sdfcloth.Simulation(scene)
    v = sim.velocities.copy()
    v[3] = np.nan
    sim.set_velocities(v)
    with pytest.raises(sdfcloth.ValueError, match=r"frame 1: vertex \d+ is not finite"):
        sim.step()


PLATFORM = {
    "frames": 30, "frame_rate": 100, "substeps": 5,
    "cloth": {"rectangle": {"width": 0.3, "height": 0.3, "columns": 9, "rows": 9, "center": [0, 0.008, 0]}},
    "material": {"friction": 0.8},
    "effects": {"gravity": {}, "stretch": {}, "bending": {},
                "colliders": [{"sdf": {"box": {"center": [0, -0.1, 0], "half_extents": [0.3, 0.1, 0.3]}}}]},
}


def test_a_collider_driven_from_python_matches_the_same_keys():
    import copy
    pose = lambda k: ([0.04 * np.sin(0.2 * k), 0.0, 0.0], [0.0, 3.0 * k, 0.0])
    driven = sdfcloth.Simulation(sdfcloth.Scene.from_dict(PLATFORM, name="platform"))
    frames, times = [], [driven.time]
    for k in range(PLATFORM["frames"]):
        t, r = pose(k + 1)
        driven.set_collider_pose(0, translate=t, rotate_deg=r)
        driven.step()
        frames.append(driven.positions.copy())
        times.append(driven.time)  # the key times the host's poses got
    keyed = copy.deepcopy(PLATFORM)
    keyed["effects"]["colliders"][0]["motion"] = {
        "keys": [{"time": times[k], "translate": pose(k)[0], "rotate_deg": pose(k)[1]} for k in range(len(times))]}
    written = sdfcloth.Simulation(sdfcloth.Scene.from_dict(keyed, name="keyed"))
    for k in range(PLATFORM["frames"]):
        written.step()
        assert written.positions.tobytes() == frames[k].tobytes(), k
    with pytest.raises(ValueError, match="collider 1: no such collider"):
        driven.set_collider_pose(1)
    with pytest.raises(ValueError, match="slerp takes the shorter way round"):
        driven.set_collider_pose(0, rotate_deg=[0, 300, 0])


def test_a_vdb_collider_takes_a_grid_from_python(box_obj, tmp_path):
    import copy
    box_grid = sdfcloth.bake(box_obj, resolution=64)
    path = tmp_path / "box.vdb"
    box_grid.save(path)
    scene = copy.deepcopy(PLATFORM)
    scene["effects"]["colliders"] = [{"sdf": {"vdb": str(path)}}, {"sdf": {"plane": {"offset": -1}}}]
    scene["cloth"]["rectangle"]["center"] = [0, 0.6, 0]
    sim = sdfcloth.Simulation(sdfcloth.Scene.from_dict(scene, name="swap"))
    sim.step()
    sim.set_collider_grid(0, box_grid)  # the same solid again: accepted, read as the scene reads it
    sim.step()
    with pytest.raises(ValueError, match="not a vdb collider"):
        sim.set_collider_grid(1, box_grid)
    with pytest.raises(ValueError, match="no collider 2"):
        sim.set_collider_grid(2, box_grid)


def test_run_into_a_folder_writes_the_clis_folder_and_the_cli_resumes_it(source_dir, sdfcloth_cli, tmp_path):
    # Simulation.run(output=...) writes the folder `sdfcloth simulate -o` writes (frames,
    # metrics.csv, jitter.csv, checkpoint.bin); stopped early, `sdfcloth simulate --resume`
    # finishes it with the frames of an uninterrupted CLI run.
    scene_path = source_dir / "data" / "scenes" / "drape-sphere.json"
    cli_out = tmp_path / "cli"
    subprocess.run([str(sdfcloth_cli), "simulate", str(scene_path), "-o", str(cli_out), "--frames", str(FRAMES), "-q"],
                   check=True)
    scene = sdfcloth.Scene.from_file(scene_path)
    scene.frames = FRAMES
    py_out = tmp_path / "py"
    sim = sdfcloth.Simulation(scene)
    assert sim.run(FRAMES // 2, output=py_out) == FRAMES // 2
    assert (py_out / "checkpoint.bin").exists()
    subprocess.run([str(sdfcloth_cli), "simulate", "--resume", str(py_out), "-q"], check=True)
    names = sorted(p.name for p in cli_out.iterdir())
    assert names == sorted(p.name for p in py_out.iterdir())
    assert "jitter.csv" in names and "checkpoint.bin" in names
    for name in names:
        if name.startswith("frame.") or name == "jitter.csv":
            assert (cli_out / name).read_bytes() == (py_out / name).read_bytes(), name
    assert without_step_seconds((cli_out / "metrics.csv").read_text()) == \
        without_step_seconds((py_out / "metrics.csv").read_text())
    # Whole, in one go, the same; an earlier run there is refused unless overwrite=True.
    with pytest.raises(sdfcloth.IoError, match="holds an earlier run"):
        sdfcloth.Simulation(scene).run(output=py_out)
    again = sdfcloth.Simulation(scene)
    assert again.run(output=py_out, overwrite=True) == FRAMES
    for name in names:
        if name.startswith("frame."):
            assert (cli_out / name).read_bytes() == (py_out / name).read_bytes(), name
    # A folder starts at frame 0.
    with pytest.raises(ValueError, match="starts at frame 0"):
        again.run(1, output=tmp_path / "late")

    # A callback's error stops the run as an interruption (a checkpoint of its last frame), is
    # raised, and the CLI finishes the folder as if nothing had happened.
    def fail_at_3(s):
        if s.frame == 3:
            raise RuntimeError("stop here")

    broken = tmp_path / "broken"
    with pytest.raises(RuntimeError, match="stop here"):
        sdfcloth.Simulation(scene).run(callback=fail_at_3, output=broken)
    subprocess.run([str(sdfcloth_cli), "simulate", "--resume", str(broken), "-q"], check=True)
    for name in names:
        if name.startswith("frame.") or name == "jitter.csv":
            assert (cli_out / name).read_bytes() == (broken / name).read_bytes(), name


def test_a_run_folder_keeps_no_frame_that_is_not_finite(tmp_path):
    # A kinematic pin thrown to 3e38 m: frame 1 is not finite. The folder gets metrics.csv
    # (frames 0 and 1) and frame 0's file, not frame 1's, as `sdfcloth simulate` leaves it.
    scene = sdfcloth.Scene.from_dict({"frames": 10, "cloth": {"rectangle": {"columns": 5, "rows": 5}},
                                      "effects": {"stretch": {}, "kinematic_pins": [{"vertices": [0], "keys": [
                                          {"time": 0}, {"time": 0.02, "translate": [3e38, 3e38, 0]}]}]}})
    out = tmp_path / "blowup"
    with pytest.raises(ValueError, match="not finite"):
        sdfcloth.Simulation(scene).run(output=out)
    assert sorted(p.name for p in out.glob("frame.*")) == ["frame.0000.obj"]
    assert len((out / "metrics.csv").read_text().strip().splitlines()) == 3  # header, frames 0 and 1
    # A run folder ends at scene.frames.
    with pytest.raises(ValueError, match="past the scene's last frame"):
        sdfcloth.Simulation(scene).run(11, output=tmp_path / "long")
