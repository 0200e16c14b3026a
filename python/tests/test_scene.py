"""Scene.from_dict validates like the CLI: same parser, messages with the key path."""
import json
import subprocess

import numpy as np
import pytest

import sdfcloth


def small_scene():
    return {
        "version": 1,
        "frames": 5,
        "cloth": {"rectangle": {"width": 0.5, "height": 0.5, "columns": 6, "rows": 6, "center": [0, 0.7, 0]}},
        "effects": {
            "gravity": {},
            "stretch": {},
            "colliders": [{"sdf": {"sphere": {"center": [0, 0.5, 0], "radius": 0.1}}, "thickness": 0.005}],
        },
    }


def test_bad_dict_names_key_path(sdfcloth_cli, tmp_path):
    d = small_scene()
    d["effects"]["colliders"][0]["thickness"] = -1.0
    with pytest.raises(ValueError) as e:
        sdfcloth.Scene.from_dict(d)
    msg = str(e.value)
    assert isinstance(e.value, sdfcloth.Error)
    assert "effects.colliders[0].thickness" in msg
    assert msg.startswith("scene: ")
    # The CLI prints the same message for the same JSON (after its own source name).
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    r = subprocess.run([str(sdfcloth_cli), "simulate", str(path), "-o", str(tmp_path / "out"), "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 1
    assert msg[len("scene: "):] in r.stderr
    # from_file: the message starts with the path, as the CLI's.
    with pytest.raises(sdfcloth.ValueError, match=r"bad\.json: effects\.colliders\[0\]\.thickness"):
        sdfcloth.Scene.from_file(path)


def test_unknown_key_and_wrong_type_are_format_errors():
    d = small_scene()
    d["effects"]["gravty"] = {}
    with pytest.raises(sdfcloth.FormatError, match=r"effects\.gravty"):
        sdfcloth.Scene.from_dict(d)
    d = small_scene()
    d["frames"] = "many"
    with pytest.raises(sdfcloth.FormatError, match="frames"):
        sdfcloth.Scene.from_dict(d, name="mine")
    with pytest.raises(sdfcloth.FormatError):
        sdfcloth.Scene.from_dict([1, 2])
    with pytest.raises(sdfcloth.FormatError, match="JSON"):
        sdfcloth.Scene.from_dict({"frames": object()})


def test_missing_vdb_is_io_error(tmp_path):
    d = small_scene()
    d["effects"]["colliders"][0]["sdf"] = {"vdb": "missing.vdb"}
    with pytest.raises(OSError, match=r"effects\.colliders\[0\]\.sdf\.vdb"):
        sdfcloth.Scene.from_dict(d, base_dir=tmp_path)


def test_dict_and_file_give_the_same_run(tmp_path):
    d = small_scene()
    path = tmp_path / "s.json"
    path.write_text(json.dumps(d))
    a = sdfcloth.Simulation(sdfcloth.Scene.from_dict(d))
    b = sdfcloth.Simulation(sdfcloth.Scene.from_file(path))
    a.run()
    b.run()
    assert a.frame == b.frame == 5
    assert np.array_equal(a.positions, b.positions)


def test_scene_properties(source_dir):
    s = sdfcloth.Scene.from_file(source_dir / "data" / "scenes" / "drag-plane.json")
    assert s.frames == 200 and s.substeps == 5 and s.frame_rate == 100
    assert s.output_format == "obj" and s.colliders == 1
    s.frames = 3
    assert s.frames == 3
    with pytest.raises(sdfcloth.ValueError):
        s.frames = 0
    assert "gravity" in s.describe()
