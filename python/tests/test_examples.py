"""The examples and the benchmark script run headless and write what they say."""
import os
import subprocess
import sys

import pathlib

import pytest

import sdfcloth
from conftest import SOURCE_DIR

pytest.importorskip("matplotlib")
EXAMPLES = SOURCE_DIR / "python" / "examples"


def run(script, *args, cwd):
    env = dict(os.environ)
    # The package this test imported, by absolute path (PYTHONPATH may be relative to our cwd).
    package_root = str(pathlib.Path(sdfcloth.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([package_root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    subprocess.run([sys.executable, str(script), *map(str, args)], check=True, cwd=cwd, env=env,
                   capture_output=True, text=True)


def test_bake_slice(tmp_path):
    out = tmp_path / "slice.png"
    run(EXAMPLES / "bake_slice.py", "-o", out, "--resolution", 32, "--pixels", 80, cwd=tmp_path)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_drag_jitter(tmp_path):
    out = tmp_path / "drag.png"
    run(EXAMPLES / "drag_jitter.py", "-o", out, "--frames", 60, cwd=tmp_path)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bench_sample_runs(tmp_path):
    run(SOURCE_DIR / "python" / "bench_sample.py", SOURCE_DIR / "data" / "meshes" / "box.obj", "--resolution", 32,
        "--points", 20000, "--repeats", 1, cwd=tmp_path)
