"""Type stub of the compiled core (cpp/bindings); use the fgrasp package's functions instead."""

import numpy as np
import numpy.typing as npt

_Floats = npt.NDArray[np.float64]
_Indices = npt.NDArray[np.int64]
_Bools = npt.NDArray[np.bool_]

__version__: str
QUALITY_REL_TOL: float
MAX_MAGNITUDE: float
MAX_EDGES: int
MAX_CONTACTS: int
MAX_SAMPLES: int
MESH_BARYCENTRIC_TOL: float

def quality_batch(
    contacts: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mus: list[float],
    centers: npt.NDArray[np.float64] | None,
    tangents: npt.NDArray[np.float64] | None,
    edges: int,
    torque_scale: float,
    want: str,
    method: str,
    mu_per_grasp: bool,
    threads: int,
    group: int = 1,
    contact: str = "point",
    soft_model: str = "decoupled",
    torsion: float = 0.0,
    torsion_per_mu: bool = False,
    circumscribed: bool = False,
) -> npt.NDArray[np.float64]: ...
def min_friction_step(
    contacts: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mus: list[float],
    closed_at: list[float],
    half_width: float,
    centers: npt.NDArray[np.float64] | None,
    tangents: npt.NDArray[np.float64] | None,
    edges: int,
    torque_scale: float,
    method: str,
    threads: int,
    contact: str = "point",
    soft_model: str = "decoupled",
    torsion: float = 0.0,
    torsion_per_mu: bool = False,
) -> npt.NDArray[np.float64]: ...
def min_friction_search(
    contacts: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    lower: list[float],
    upper: list[float],
    width: list[float],
    half_width: float,
    centers: npt.NDArray[np.float64] | None,
    tangents: npt.NDArray[np.float64] | None,
    edges: int,
    torque_scale: float,
    method: str,
    threads: int,
    contact: str = "point",
    soft_model: str = "decoupled",
    torsion: float = 0.0,
    torsion_per_mu: bool = False,
) -> npt.NDArray[np.float64]: ...
def nearest_point(
    contacts: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mus: list[float],
    centers: npt.NDArray[np.float64] | None,
    tangents: npt.NDArray[np.float64] | None,
    edges: int,
    torque_scale: float,
    mu_per_grasp: bool,
    threads: int,
    contact: str = "point",
    soft_model: str = "decoupled",
    torsion: float = 0.0,
    torsion_per_mu: bool = False,
    circumscribed: bool = False,
) -> npt.NDArray[np.float64]: ...
def gradient_batch(
    contacts: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mus: list[float],
    centers: npt.NDArray[np.float64] | None,
    tangents: npt.NDArray[np.float64] | None,
    edges: int,
    torque_scale: float,
    method: str,
    threads: int,
    contact: str = "point",
    soft_model: str = "decoupled",
    torsion: float = 0.0,
    torsion_per_mu: bool = False,
) -> dict[str, npt.NDArray[np.float64] | npt.NDArray[np.bool_]]: ...
def wrenches(
    contacts: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    mu: float,
    centers: npt.NDArray[np.float64] | None,
    tangents: npt.NDArray[np.float64] | None,
    edges: int,
    torque_scale: float,
    contact: str = "point",
    soft_model: str = "decoupled",
    torsion: float = 0.0,
    torsion_per_mu: bool = False,
    circumscribed: bool = False,
) -> npt.NDArray[np.float64]: ...
def sample_generic(
    count: int, contacts: int, radius: float, normals: str, seed: int, threads: int
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

class MeshCore:
    """A repaired, validated triangle mesh (fgrasp::Mesh); fgrasp.Mesh wraps it."""

    def __init__(self, vertices: _Floats, faces: _Indices, source: str = "faces") -> None: ...
    @staticmethod
    def load(path: str) -> MeshCore: ...
    @property
    def vertices(self) -> _Floats: ...
    @property
    def faces(self) -> _Indices: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def repairs(self) -> list[str]: ...
    @property
    def is_closed(self) -> bool: ...
    @property
    def area(self) -> float: ...
    @property
    def volume(self) -> float: ...
    @property
    def center_of_mass(self) -> _Floats: ...
    @property
    def max_radius(self) -> float: ...
    @property
    def bounds(self) -> _Floats: ...
    @property
    def face_normals(self) -> _Floats: ...
    @property
    def vertex_normals(self) -> _Floats: ...
    def normals_at(self, faces: _Indices, barycentric: _Floats, smooth: bool = True) -> _Floats: ...
    def sample(self, count: int, seed: int, threads: int) -> tuple[_Floats, _Indices, _Floats]: ...
    def closest(
        self, points: _Floats, threads: int
    ) -> tuple[_Floats, _Indices, _Floats, _Floats]: ...
    def raycast(
        self, origins: _Floats, directions: _Floats, threads: int
    ) -> tuple[_Bools, _Floats, _Floats, _Indices, _Floats]: ...
    def walk(
        self,
        faces: _Indices,
        barycentric: _Floats,
        directions: _Floats,
        lengths: _Floats,
        threads: int,
    ) -> tuple[_Indices, _Floats, _Floats, _Floats, _Floats, _Bools]: ...

def pad_contacts(
    mesh: MeshCore,
    poses: _Floats,
    opening: float,
    depth_start: float,
    depth_end: float,
    pad_width: float,
    approach: int,
    closing: int,
    squeeze: float,
    rule: str,
    threads: int,
) -> tuple[_Floats, _Floats, _Floats, _Bools, _Floats]: ...
