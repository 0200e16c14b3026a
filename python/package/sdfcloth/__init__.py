"""sdfcloth: bake meshes into OpenVDB level sets, sample them, simulate XPBD cloth against them.

Everything is in world units (metres, seconds, kilograms); arrays are numpy, (N, 3) float32 for
points. See __init__.pyi for the full API with shapes and units.
"""
from ._core import (  # noqa: F401
    __version__,
    Error,
    IoError,
    FormatError,
    ValueError,
    InterruptedError,
    MeshReport,
    Mesh,
    load_mesh,
    supported_mesh_extensions,
    Grid,
    bake,
    Scene,
    Simulation,
    _bench_cpp_sample,
)

# sdfcloth.ValueError and sdfcloth.InterruptedError shadow builtins' names: they are left out
# of __all__ so that `from sdfcloth import *` does not replace the builtins.
__all__ = [
    "Error", "IoError", "FormatError",
    "MeshReport", "Mesh", "load_mesh", "supported_mesh_extensions",
    "Grid", "bake", "Scene", "Simulation",
]
