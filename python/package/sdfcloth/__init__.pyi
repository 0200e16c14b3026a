"""Type stubs for sdfcloth (the pybind11 extension sdfcloth._core, re-exported by the package).

Units: world units are metres; times are seconds; masses kilograms. Arrays are numpy:
points and vectors (N, 3) float32, triangle indices (M, 3) uint32. Inputs accept any
array-like (lists, float64, int64, ...): they are converted (copied) when not already
C-contiguous of the native dtype.
"""
import builtins
import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike]
ArrayLike = npt.ArrayLike

# ---- exceptions (the library's messages, unchanged: they start with the file or key path) ----
class Error(Exception):
    """Base of every error sdfcloth raises on purpose."""

class IoError(Error, OSError):
    """A file could not be opened, read or written (missing, permissions, disk full)."""

class FormatError(Error, builtins.ValueError):
    """A file was read but its contents are wrong (truncated, garbage, unsupported format, no
    triangles), or a scene has an unknown key, a wrong type or a missing key."""

class ValueError(Error, builtins.ValueError):
    """A setting or argument is out of range or inconsistent (voxel size <= 0, a bake over the
    voxel budget, a scene number out of range, an array of the wrong shape)."""

class InterruptedError(Error):
    """Long work was stopped because its progress callback returned False."""

# ---- meshes ----
class MeshReport:
    """What validation found. Errors (the mesh cannot be baked): non_finite_vertices,
    out_of_range_triangles, no triangles. Warnings: the rest."""
    vertices: int
    triangles: int
    non_finite_vertices: int
    out_of_range_triangles: int
    degenerate_triangles: int
    boundary_edges: int
    non_manifold_edges: int
    inconsistent_edges: int
    @property
    def has_errors(self) -> bool: ...
    @property
    def watertight(self) -> bool:
        """Closed, two-manifold, consistently oriented: flood-fill signs are reliable."""
    @property
    def summary(self) -> str: ...
    def as_dict(self) -> Dict[str, Union[int, bool]]: ...

class Mesh:
    """A triangle mesh in world units, validated on construction."""
    def __init__(self, vertices: ArrayLike, triangles: ArrayLike) -> None:
        """vertices (N, 3) float -> float32 copy; triangles (M, 3) integer -> uint32 copy,
        counter-clockwise seen from outside (negative indices count as out of range)."""
    @property
    def vertices(self) -> npt.NDArray[np.float32]:
        """(N, 3) float32 positions, world units. Read-only view onto the mesh (no copy)."""
    @property
    def triangles(self) -> npt.NDArray[np.uint32]:
        """(M, 3) uint32 vertex indices. Read-only view onto the mesh (no copy)."""
    @property
    def report(self) -> MeshReport: ...
    @property
    def source(self) -> str:
        """The file it was loaded from, or '<arrays>'."""
    @property
    def bounds(self) -> npt.NDArray[np.float32]:
        """(2, 3) float32: min and max corner of the finite vertices."""
    def save_obj(self, path: PathLike) -> None: ...

def load_mesh(path: PathLike, join_identical_vertices: bool = True) -> Mesh:
    """Every triangle of a mesh file (OBJ, STL, PLY, OFF, glTF/GLB, ... via assimp), validated.
    Raises IoError (missing, unreadable) or FormatError (empty, truncated, garbage)."""

def supported_mesh_extensions() -> List[str]: ...

# ---- grids ----
class Grid:
    """A narrow-band level set (OpenVDB FloatGrid): signed distance in world units, negative
    inside, gradient pointing out. Trilinear sampling (NanoVDB read path, built on first
    sample). Outside the band phi saturates at +-background and the gradient is zero."""
    @staticmethod
    def load(path: PathLike, grid_name: str = "") -> Grid:
        """The float grid `grid_name` of a .vdb file (default: the first, level sets first).
        Raises IoError or FormatError."""
    def save(self, path: PathLike) -> None:
        """Writes a .vdb atomically (temp file + rename). Raises IoError."""
    def sample(self, points: ArrayLike) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        """phi, grad = grid.sample(points). points (N, 3) world positions, m (float32
        C-contiguous avoids a copy) -> phi (N,) float32 signed distance, m; grad (N, 3) float32
        world-space gradient (unit length in the band, zero far outside). Vectorised,
        TBB-parallel, GIL released, deterministic. Pass points in a spatially coherent order
        for speed."""
    def voxel_values(self, ijk: ArrayLike) -> npt.NDArray[np.float32]:
        """Stored values at integer voxel coordinates (N, 3) -> (N,) float32, no interpolation."""
    def world_to_index(self, points: ArrayLike) -> npt.NDArray[np.float64]:
        """(N, 3) world positions -> (N, 3) float64 index coordinates (voxel centres are integers)."""
    def index_to_world(self, ijk: ArrayLike) -> npt.NDArray[np.float64]:
        """(N, 3) index coordinates -> (N, 3) float64 world positions."""
    @property
    def voxel_size(self) -> float:
        """Voxel edge, world units."""
    @property
    def background(self) -> float:
        """What phi saturates to outside the band, world units."""
    @property
    def name(self) -> str: ...
    @property
    def is_level_set(self) -> bool: ...
    @property
    def active_voxels(self) -> int: ...
    @property
    def memory_bytes(self) -> int: ...
    @property
    def index_bounds(self) -> npt.NDArray[np.int32]:
        """(2, 3) int32: min and max voxel coordinates (inclusive) of the active voxels."""
    @property
    def bounds(self) -> npt.NDArray[np.float64]:
        """(2, 3) float64: world min and max corner of the active voxels' cells (the band)."""
    @property
    def metadata(self) -> Dict[str, Any]:
        """The grid's metadata (sdfcloth:* keys on baked grids: voxel size, bands, sign
        method and reason, bake settings JSON, source file and hash, version)."""
    @property
    def bake_info(self) -> Optional[Dict[str, Any]]:
        """For grids from bake(): sign_used, sign_reason, voxel_size (m), total_seconds,
        distance_seconds, sign_seconds, active_voxels, leaf_nodes, memory_bytes,
        estimated_active_voxels, mesh_report (MeshReport). None for loaded grids."""

ProgressCallback = Callable[[str, float], Optional[bool]]

def bake(
    mesh_or_path: Union[Mesh, PathLike],
    *,
    voxel_size: Optional[float] = None,
    resolution: Optional[int] = None,
    band: float = 3.0,
    exterior_band: Optional[float] = None,
    interior_band: Optional[float] = None,
    sign: str = "auto",
    max_voxels: Optional[int] = None,
    progress: Optional[ProgressCallback] = None,
    threads: int = 0,
) -> Grid:
    """Bakes a mesh into a level-set Grid named 'surface' (what `sdfbake` writes).

    voxel_size: voxel edge in world units; or resolution: voxels along the longest bounding-box
    axis (default 256); not both. band: narrow-band half-width in voxels on each side
    (exterior_band / interior_band override one side). sign: 'auto' (flood fill when the mesh
    is watertight, winding numbers otherwise), 'flood' or 'winding'. max_voxels: refuse bakes
    estimated above this many active voxels (default 4e8). threads: TBB worker limit (0: all).
    progress(stage, fraction): stage in 'validate', 'distance', 'sign', 'finish', fraction in
    [0, 1]; called with the GIL held while the bake runs without it; returning False raises
    InterruptedError, an exception it raises propagates, and Ctrl-C raises KeyboardInterrupt.
    Raises FormatError (mesh errors), ValueError (settings, budget), IoError (file)."""

def _bench_cpp_sample(grid: Grid, points: ArrayLike, repeats: int = 5) -> float:
    """Best-of-repeats seconds of the C++ batched query on `points` (for bench_sample.py)."""

# ---- scenes and simulation ----
class Scene:
    """A validated scene (docs/scene-format.md). Errors name the source and the key path, the
    CLI's messages: "scene: effects.colliders[0].thickness: must be >= 0, got -0.01"."""
    @staticmethod
    def from_file(path: PathLike) -> Scene:
        """Reads a scene JSON file; relative paths inside resolve against its folder."""
    @staticmethod
    def from_dict(scene: Dict[str, Any], base_dir: Optional[PathLike] = None, name: str = "scene") -> Scene:
        """A scene from a dict shaped like the JSON file (converted with json.dumps and parsed
        by the library's parser). Relative paths resolve against base_dir (default: the current
        directory); `name` starts error messages. Raises FormatError (unknown key, wrong type,
        missing key, not JSON-representable), ValueError (out of range), IoError (missing file)."""
    @staticmethod
    def from_json(text: str, base_dir: Optional[PathLike] = None, name: str = "scene") -> Scene: ...
    frames: int
    """Frames to simulate (>= 1); setting it is `sdfcloth simulate --frames`."""
    output_format: str
    """'obj' or 'ply'; setting it is `sdfcloth simulate --format`."""
    @property
    def output_every(self) -> int: ...
    @property
    def frame_rate(self) -> float:
        """Hz."""
    @property
    def frame_dt(self) -> float:
        """s."""
    @property
    def substeps(self) -> int: ...
    @property
    def duration(self) -> float:
        """frames / frame_rate, s."""
    @property
    def description(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def base_dir(self) -> str: ...
    @property
    def colliders(self) -> int: ...
    def describe(self) -> str: ...

class Simulation:
    """A scene built into the XPBD solver plus its state, stepped exactly as `sdfcloth simulate`
    steps it: write_frame() after the same steps writes bitwise the same files.

    Views vs copies: positions, velocities, triangles and rest_positions are READ-ONLY numpy
    VIEWS onto the simulation's own arrays (no copy; they keep the Simulation alive). positions
    and velocities therefore change when the simulation steps: use .copy() to keep a frame.
    metrics, jitter and inv_mass are copies. Change the state with set_positions /
    set_velocities (copied in). Not thread-safe: step one Simulation from one thread at a time
    (steps release the GIL, so other Python threads run meanwhile)."""
    def __init__(self, scene: Scene, *, threads: int = 0) -> None:
        """Builds the cloth and the effects the scene names and measures frame 0. threads: TBB
        worker limit (0: all cores); results are bitwise identical at any count."""
    def step(self) -> None:
        """One frame: frame_dt seconds in scene.substeps substeps (GIL released). Raises
        ValueError ("<scene>: frame k: vertex i is not finite ...") when the state blows up."""
    def run(self, frames: Optional[int] = None, callback: Optional[Callable[[Simulation], Optional[bool]]] = None,
            *, output: Optional[PathLike] = None, overwrite: bool = False) -> int:
        """Steps `frames` frames (default: until scene.frames); callback(sim) after each,
        returning False stops. Returns the frames stepped. Ctrl-C: KeyboardInterrupt between frames.
        output: a run folder (from frame 0) as `sdfcloth simulate -o` writes it, checkpoint.bin
        included for a Scene.from_file (`sdfcloth simulate --resume` continues it); an earlier
        run there is refused unless overwrite=True."""
    def write_frame(self, path: PathLike, format: Optional[str] = None) -> None:
        """Current positions as a frame file: 'obj' (v, vn, f) or 'ply' (binary); None: the
        scene's output.format. Atomic."""
    def frame_file_name(self, dir: PathLike, frame: Optional[int] = None) -> str:
        """'<dir>/frame.0001.obj', the CLI's name for `frame` (default: the current one)."""
    @property
    def positions(self) -> npt.NDArray[np.float32]:
        """(V, 3) float32 positions, m. Read-only view; follows the state as it steps."""
    @property
    def velocities(self) -> npt.NDArray[np.float32]:
        """(V, 3) float32 velocities, m/s. Read-only view; follows the state as it steps."""
    def set_positions(self, positions: ArrayLike) -> None:
        """(V, 3) m, copied into the state."""
    def set_velocities(self, velocities: ArrayLike) -> None:
        """(V, 3) m/s, copied into the state."""
    def set_collider_pose(self, index: int, translate: Sequence[float] = (0.0, 0.0, 0.0),
                          rotate_deg: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        """Drives collider `index` from the host: at the end of the next step() it stands at
        translate (m) and rotate_deg (degrees about x, then y, then z), moving there as its
        track interpolates keys. The same poses written as one key per frame give the same
        frames bit for bit (linear keys). ValueError for an index out of range, a collider
        whose scene keys reach past the current time, or a key its track refuses."""
    def set_collider_grid(self, index: int, grid: Grid) -> None:
        """Gives vdb collider `index` the level set `grid` (its own frame) from the next step
        on, read as the scene reads its file. The field jumps between frames (no time
        interpolation). ValueError for an index out of range, an analytic collider or a grid
        that is not a level set."""
    @property
    def triangles(self) -> npt.NDArray[np.uint32]:
        """(T, 3) uint32 triangle vertex indices. Read-only view."""
    @property
    def rest_positions(self) -> npt.NDArray[np.float32]:
        """(V, 3) float32 rest shape, m. Read-only view."""
    @property
    def inv_mass(self) -> npt.NDArray[np.float32]:
        """(V,) float32 inverse masses, 1/kg (0: pinned or kinematic). A copy."""
    @property
    def frame(self) -> int:
        """Frames stepped so far (0: rest state)."""
    @property
    def time(self) -> float:
        """Simulated time, s."""
    @property
    def frame_dt(self) -> float:
        """s."""
    @property
    def vertex_count(self) -> int: ...
    @property
    def metrics(self) -> Dict[str, np.ndarray]:
        """Per-frame metrics, frame 0 included: one (F,) array per metrics.csv column: frame,
        time_s, step_seconds (wall clock), kinetic_energy_j, potential_energy_j,
        max_speed_m_per_s, non_finite, first_bad_vertex (-1: none), contacts,
        vertex_contacts, edge_contacts, face_contacts, culled, max_penetration_m,
        mean_penetration_m, contact_overflow. A copy."""
    def metrics_csv(self) -> str:
        """The metrics.csv text `sdfcloth simulate` writes for the frames so far."""
    @property
    def jitter(self) -> Optional[Dict[str, Any]]:
        """Scenes with metrics.jitter: (F,) arrays frame, time_s, contact_vertices,
        rms_normal_motion_m, peak_normal_motion_m, rms_phi_second_diff_m,
        mean_tangential_motion_m, trace_phi_m, max_penetration_m (NaN where a value has no
        samples), trace_position_m (F, 3), and 'summary' (dict over the window). Else None."""
    def explain(self) -> str:
        """The solver's effect list with parameters."""
