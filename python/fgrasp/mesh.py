"""Triangle meshes as grasped objects: loaded, repaired and queried by the C++ core on CGAL.

`Mesh` implements the contact-surface protocol (`fgrasp.contact_surface`), so triple statistics,
the ascents and Algorithm 1 run on a mesh as on a parametric surface. On a mesh a contact's
coordinates are its point on the surface, ``(3,)``; a step moves it along the surface by a
straightest-geodesic walk. Every normal fgrasp.Mesh returns points into the object, as
`fgrasp.quality` takes them. ``docs/algorithms/meshes.md`` has the repair policy and the walk.
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import numpy.typing as npt

from fgrasp import _core
from fgrasp import _validate as v

__all__ = ["Mesh", "MeshWarning", "ON_SURFACE_TOL"]

ON_SURFACE_TOL = 1e-6
"""Contact coordinates given to a mesh may lie this far off its surface, relative to
max(1, max_radius); they are projected onto it."""


class MeshWarning(UserWarning):
    """A mesh kept a problem after its repair (open, non-manifold, self-intersecting, ...)."""


class Mesh:
    """A repaired, validated triangle mesh, and a contact surface.

    Build one from arrays, ``Mesh(vertices, faces)`` (trimesh and Open3D users pass
    ``m.vertices, m.faces``), or from a file, ``Mesh.load(path)`` (OFF, OBJ, PLY, STL). Units are
    untouched. The repair triangulates polygons, merges duplicate vertices, removes degenerate
    faces and makes the orientation consistent (outward on a closed mesh); `repairs` says what
    it did. Problems it keeps raise a `MeshWarning` naming the problem and what follows from it
    (`problems` keeps them).

    Parameters
    ----------
    vertices : (V, 3) float
    faces : (F, k) int, k >= 3
        Polygons of vertex indices.
    name : str
        The mesh's name in warnings, errors and plots.

    Raises
    ------
    ValueError
        Naming the argument or file and the problem: no vertices or faces, NaN or infinite
        coordinates, face indices out of range, an unreadable or empty file.
    """

    coordinate_shape = (3,)

    def __init__(self, vertices: npt.ArrayLike, faces: npt.ArrayLike, *, name: str = "mesh"):
        vertices = v.real_array(vertices, "vertices")
        if vertices.ndim != 2 or vertices.shape[1] != 3:
            raise v.fail("vertices", "shape (V, 3)", vertices)
        f = np.asarray(faces)
        if f.ndim != 2 or f.shape[1] < 3 or (f.size and not np.issubdtype(f.dtype, np.integer)):
            raise v.fail("faces", "integer polygons of shape (F, k), k >= 3", f)
        self._set(_core.MeshCore(v.core_array(vertices), v.core_array(f, np.int64)), name)

    @classmethod
    def load(cls, path: str | os.PathLike, *, name: str | None = None) -> Mesh:
        """The mesh of an OFF, OBJ, PLY or STL file; ``name`` defaults to the file's stem."""
        path = os.fspath(path)
        mesh = cls.__new__(cls)
        mesh._set(_core.MeshCore.load(path), name or os.path.splitext(os.path.basename(path))[0])
        return mesh

    def _set(self, core, name: str) -> None:
        if not isinstance(name, str):
            raise v.fail("name", "a str", type(name).__name__)
        self._core, self.name = core, name
        for problem in core.warnings:
            warnings.warn(f"{name}: {problem}", MeshWarning, stacklevel=3)
        self._axes = _principal_axes(self)

    def __reduce__(self):
        """Pickles as the repaired vertices and faces (the core object cannot be pickled), so a
        mesh travels to Dask workers; rebuilding repeats the repair, which changes nothing."""
        return (_rebuild, (np.array(self.vertices), np.array(self.faces), self.name))

    def __repr__(self) -> str:
        closed = "closed" if self.is_closed else "open"
        return (
            f"Mesh({self.name!r}, {len(self.vertices)} vertices, {len(self.faces)} faces, {closed})"
        )

    # -- geometry --------------------------------------------------------------------------------
    @property
    def vertices(self) -> np.ndarray:
        """(V, 3) vertex coordinates after the repair, read-only."""
        return _read_only(self._core.vertices)

    @property
    def faces(self) -> np.ndarray:
        """(F, 3) triangles of vertex indices after the repair, read-only."""
        return _read_only(self._core.faces)

    @property
    def repairs(self) -> list[str]:
        """What the repair changed, one sentence each."""
        return list(self._core.repairs)

    @property
    def problems(self) -> list[str]:
        """The problems kept after the repair (each also raised as a `MeshWarning`)."""
        return list(self._core.warnings)

    @property
    def is_closed(self) -> bool:
        """Whether the surface has no border edge."""
        return bool(self._core.is_closed)

    @property
    def area(self) -> float:
        return float(self._core.area)

    @property
    def volume(self) -> float:
        """The enclosed volume of a closed mesh; NaN for an open one."""
        return float(self._core.volume)

    @property
    def center_of_mass(self) -> np.ndarray:
        """The solid's volume centroid at uniform density for a closed mesh, the surface's area
        centroid otherwise, ``(3,)``: the origin of the torques."""
        return np.array(self._core.center_of_mass, dtype=float)

    @property
    def max_radius(self) -> float:
        """The largest vertex distance from the centre of mass (GraspIt! divides torques by it)."""
        return float(self._core.max_radius)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3): the minimum and the maximum vertex coordinates."""
        return np.array(self._core.bounds, dtype=float)

    @property
    def face_normals(self) -> np.ndarray:
        """(F, 3) inward unit normals of the faces."""
        return -np.asarray(self._core.face_normals)

    @property
    def vertex_normals(self) -> np.ndarray:
        """(V, 3) inward unit vertex normals, the incident faces' weighted by their angles."""
        return -np.asarray(self._core.vertex_normals)

    # -- queries ---------------------------------------------------------------------------------
    def sample(
        self, count: int, seed: int = 0, *, smooth: bool = True, threads: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``count`` area-uniform points on the surface and their inward normals, each ``(N, 3)``.

        Seeded per sample, so the result does not depend on ``threads`` and a smaller sample is
        a prefix of a larger one. ``smooth=False`` gives face normals.
        """
        count = v.count(count, "count", 1)
        points, faces, bary = self._core.sample(count, v.seed(seed), v.threads(threads))
        return points, self._normals(faces, bary, smooth)

    def closest(
        self, points: npt.ArrayLike, *, smooth: bool = True, threads: int | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The closest surface point to each of ``points`` ``(N, 3)``: ``(points, normals,
        faces)``, inward normals."""
        q = _points(points, "points")
        near, faces, bary, _ = self._core.closest(q, v.threads(threads))
        return near, self._normals(faces, bary, smooth), faces

    def raycast(
        self,
        origins: npt.ArrayLike,
        directions: npt.ArrayLike,
        *,
        smooth: bool = True,
        threads: int | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The first hit of each ray ``origins + t directions``, ``t >= 0``.

        Returns ``(hit, points, normals, faces)``: ``hit`` False where a ray misses (its point
        and normal NaN, its face -1); inward normals.
        """
        hit, points, faces, bary = self.ray_hits(origins, directions, threads=threads)
        return hit, points, self.normals_at(faces, bary, smooth=smooth), faces

    def ray_hits(
        self, origins: npt.ArrayLike, directions: npt.ArrayLike, *, threads: int | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """`raycast` as surface locations: ``(hit, points, faces, barycentric)``, for callers
        that want both kinds of normal (`normals_at`)."""
        o, d = _points(origins, "origins"), _points(directions, "directions")
        hit, _, points, faces, bary = self._core.raycast(o, d, v.threads(threads))
        return hit, points, faces, bary

    def normals_at(self, faces: np.ndarray, barycentric: np.ndarray, *, smooth: bool = True):
        """Inward unit normals at surface locations ``(faces (N,), barycentric (N, 3))``; NaN
        where a face is -1 (a ray that missed)."""
        faces = np.asarray(faces)
        normals = np.full((len(faces), 3), np.nan)
        on = faces >= 0
        normals[on] = self._normals(faces[on], np.asarray(barycentric)[on], smooth)
        return normals

    def cone_tangent(
        self, points: npt.ArrayLike, normals: npt.ArrayLike | None = None
    ) -> np.ndarray:
        """The unit tangents ``(N, 3)`` from which fgrasp starts the friction-cone edges.

        The projection of the mesh's principal axis (the direction of largest spread of its
        surface) onto the tangent plane: smooth along the surface except at the isolated points
        whose normal is parallel to the axis, where the second axis takes over
        (``docs/algorithms/meshes.md``, "Cone tangents").
        """
        p = _points(points, "points")
        n = self.closest(p)[1] if normals is None else v.real_array(normals, "normals")
        return _tangent_field(n, self._axes)

    # -- the contact-surface protocol ------------------------------------------------------------
    def _locate(self, x: np.ndarray):
        flat = x.reshape(-1, 3)
        near, faces, bary, _ = self._core.closest(v.core_array(flat), 0)
        return near, faces, bary

    def check_coordinates(self, x: npt.ArrayLike, name: str = "coords") -> np.ndarray:
        """Points on the surface ``(..., 3)`` (projected onto it), or ValueError naming ``name``."""
        arr = v.real_array(x, name, finite=True)
        if arr.ndim < 1 or arr.shape[-1] != 3:
            raise v.fail(name, "points of shape (..., 3)", arr)
        near, _, _ = self._locate(arr)
        off = np.linalg.norm(near - arr.reshape(-1, 3), axis=1)
        limit = ON_SURFACE_TOL * max(1.0, self.max_radius)
        if off.size and off.max() > limit:
            raise v.fail(
                name,
                f"points on the surface of {self.name} (within {limit:.3g})",
                f"a point {off.max():.3g} away",
            )
        return near.reshape(arr.shape)

    def contact_frame(self, x: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Surface points, inward unit normals and cone tangents at ``x`` ``(..., 3)``."""
        x = np.asarray(x, dtype=float)
        near, faces, bary = self._locate(x)
        normals = self._normals(faces, bary, True)
        tangents = _tangent_field(normals, self._axes)
        shape = x.shape
        return near.reshape(shape), normals.reshape(shape), tangents.reshape(shape)

    def displace(self, x: np.ndarray, step: np.ndarray):
        """Each contact walked along the surface by ``step`` ``(..., 2)`` in the local basis
        (cone tangent, inward normal x cone tangent); see the contact-surface protocol."""
        x = np.asarray(x, dtype=float)
        step = np.asarray(step, dtype=float)
        s = step.reshape(-1, 2)
        points = x.reshape(-1, 3).copy()
        taken = np.zeros_like(s)
        cut = np.zeros(s.shape, dtype=bool)
        moving = np.flatnonzero(np.any(s != 0, axis=1))  # in a stencil, one contact in m moves
        if len(moving):
            _, faces, bary = self._locate(points[moving])
            normals = self._normals(faces, bary, True)
            t1 = _tangent_field(normals, self._axes)
            d = s[moving, :1] * t1 + s[moving, 1:] * np.cross(normals, t1)
            length = np.linalg.norm(d, axis=1)
            ends = self._core.walk(faces, bary, d / length[:, None], length, 0)
            walked, stopped = ends[4], ends[5]
            points[moving] = ends[2]
            taken[moving] = s[moving] * (walked / length)[:, None]
            cut[moving] = stopped[:, None] & (s[moving] != 0)
        return points.reshape(x.shape), taken.reshape(step.shape), cut.reshape(step.shape)

    def canonical(self, x: np.ndarray) -> np.ndarray:
        """Points on a mesh are their own canonical coordinates."""
        return np.asarray(x, dtype=float)

    def constrain(self, x: np.ndarray, direction: np.ndarray) -> np.ndarray:
        """Every tangent direction stays on the surface (a walk stops at a border by itself)."""
        return np.asarray(direction, dtype=float)

    def sample_coordinates(self, count: int, seed=0) -> np.ndarray:
        """``sample(count, seed)[0]``: area-uniform contact points ``(count, 3)``."""
        if isinstance(seed, np.random.Generator):
            seed = int(seed.integers(2**63))
        return self.sample(count, 0 if seed is None else seed)[0]

    # -- helpers ---------------------------------------------------------------------------------
    def _normals(self, faces: np.ndarray, bary: np.ndarray, smooth) -> np.ndarray:
        return -self._core.normals_at(faces, bary, v.flag(smooth, "smooth"))


def _rebuild(vertices: np.ndarray, faces: np.ndarray, name: str) -> Mesh:
    """A pickled `Mesh` (see ``Mesh.__reduce__``); its warnings were given when it was built."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)
        return Mesh(vertices, faces, name=name)


def _read_only(a) -> np.ndarray:
    out = np.array(a)
    out.setflags(write=False)
    return out


def _points(x: npt.ArrayLike, name: str) -> np.ndarray:
    a = v.real_array(x, name)
    if a.ndim != 2 or a.shape[1] != 3:
        raise v.fail(name, "shape (N, 3)", a)
    return v.core_array(a)


def _principal_axes(mesh: Mesh) -> np.ndarray:
    """(2, 3): the directions of largest and second-largest area-weighted spread of the surface."""
    tri = mesh.vertices[mesh.faces]
    centroids = tri.mean(axis=1)
    areas = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    d = centroids - mesh.center_of_mass
    moment = (d * areas[:, None]).T @ d
    _, vecs = np.linalg.eigh(moment)
    return vecs[:, ::-1][:, :2].T.copy()


def _tangent_field(normals: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """The principal axis projected onto each tangent plane, normalised; the second axis where
    the first is within 1e-6 of parallel to the normal."""
    out = np.empty_like(normals)
    first = axes[0] - (normals @ axes[0])[:, None] * normals
    norm = np.linalg.norm(first, axis=1)
    weak = norm < 1e-6
    out[~weak] = first[~weak] / norm[~weak, None]
    if weak.any():
        second = axes[1] - (normals[weak] @ axes[1])[:, None] * normals[weak]
        out[weak] = second / np.linalg.norm(second, axis=1, keepdims=True)
    return out
