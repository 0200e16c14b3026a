"""Shared fixtures: where the repository, the build tree and the CLI binaries are.

ctest sets SDFCLOTH_SOURCE_DIR / SDFCLOTH_BUILD_DIR (python/CMakeLists.txt); run by hand,
    PYTHONPATH=build-py/python SDFCLOTH_BUILD_DIR=build-py /usr/bin/python3 -m pytest python/tests -q
"""
import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("SDFCLOTH_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2])).resolve()
BUILD_DIR = pathlib.Path(os.environ.get("SDFCLOTH_BUILD_DIR", SOURCE_DIR / "build")).resolve()
SHARED_MESHES = SOURCE_DIR.parent / "shared" / "data" / "meshes"


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def box_obj():
    return SOURCE_DIR / "data" / "meshes" / "box.obj"


def _tool(name):
    path = BUILD_DIR / "tools" / name / name
    if not path.exists():
        pytest.skip(f"{path} not built (SDFCLOTH_BUILD_TOOLS=OFF?)")
    return path


@pytest.fixture(scope="session")
def sdfcloth_cli():
    return _tool("sdfcloth")


@pytest.fixture(scope="session")
def sdfbake_cli():
    return _tool("sdfbake")


@pytest.fixture(scope="session")
def shared_meshes():
    if not SHARED_MESHES.is_dir():
        pytest.skip(f"{SHARED_MESHES} not found: shared-mesh tests SKIPPED")
    return SHARED_MESHES
