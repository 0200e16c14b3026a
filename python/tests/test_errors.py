"""Library exceptions arrive as Python classes deriving from the right builtins, same messages."""
import pytest

import sdfcloth


def test_hierarchy():
    assert issubclass(sdfcloth.IoError, sdfcloth.Error) and issubclass(sdfcloth.IoError, OSError)
    assert issubclass(sdfcloth.FormatError, sdfcloth.Error) and issubclass(sdfcloth.FormatError, ValueError)
    assert issubclass(sdfcloth.ValueError, sdfcloth.Error) and issubclass(sdfcloth.ValueError, ValueError)
    assert issubclass(sdfcloth.InterruptedError, sdfcloth.Error)
    assert issubclass(sdfcloth.Error, Exception)


def test_missing_mesh_is_oserror(tmp_path):
    path = tmp_path / "nope.obj"
    with pytest.raises(OSError) as e:
        sdfcloth.load_mesh(str(path))
    assert type(e.value) is sdfcloth.IoError
    assert str(e.value).startswith(str(path))


def test_garbage_mesh_is_format_error(tmp_path):
    path = tmp_path / "garbage.obj"
    path.write_bytes(b"\x00\x01this is not an obj file\xff" * 10)
    with pytest.raises(sdfcloth.FormatError) as e:
        sdfcloth.load_mesh(path.as_posix())
    assert isinstance(e.value, ValueError)
    assert str(path) in str(e.value)


def test_not_a_vdb_is_format_error(tmp_path):
    path = tmp_path / "x.vdb"
    path.write_text("hello")
    with pytest.raises(sdfcloth.FormatError) as e:
        sdfcloth.Grid.load(path)
    assert str(e.value).startswith(str(path))


def test_bad_bake_setting_is_value_error(box_obj):
    with pytest.raises(sdfcloth.ValueError):
        sdfcloth.bake(box_obj, voxel_size=-1.0)
    with pytest.raises(sdfcloth.ValueError):
        sdfcloth.bake(box_obj, sign="sideways")
    with pytest.raises(sdfcloth.ValueError, match="not both"):
        sdfcloth.bake(box_obj, voxel_size=0.01, resolution=10)
