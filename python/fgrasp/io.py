"""Readers of grasp datasets: ACRONYM's per-object ``.h5`` files and graspnetAPI's grasp arrays.

h5py is an optional dependency (``fgrasp[io]``), imported only by `read_acronym`.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v

__all__ = [
    "AcronymObject",
    "GraspnetGrasps",
    "read_acronym",
    "read_graspnet",
    "write_graspnet",
    "check_poses",
    "GRASPNET_COLUMNS",
]

GRASPNET_COLUMNS = 17
"""graspnetAPI's grasp array: score, width, height, depth, rotation (9, row-major), translation
(3), object id."""


@dataclass(frozen=True)
class AcronymObject:
    """One ACRONYM object and its grasps (Eppner et al., "ACRONYM", ICRA 2021).

    Attributes
    ----------
    mesh : fgrasp.Mesh or None
        The object's mesh, scaled by ``scale`` into the grasps' frame (None without a
        ``mesh_root``).
    mesh_file : str
        The mesh's path relative to the data root, as the file names it.
    poses : (N, 4, 4) float
        Grasp poses of the gripper in the object frame (the mesh scaled by ``scale``).
    success : (N,) bool
        The FleX simulator's ``object_in_gripper`` labels.
    friction, mass, scale : float
    center_of_mass : (3,) float
        As the file gives it (``object/com``).
    gripper : str
        The gripper type (``"panda"``).
    """

    mesh: object | None
    mesh_file: str
    poses: np.ndarray
    success: np.ndarray
    friction: float
    mass: float
    scale: float
    center_of_mass: np.ndarray
    gripper: str


def _h5_value(f, key: str, path: str):
    if key not in f:
        raise ValueError(
            f"{path}: expected the key {key!r} of an ACRONYM grasp file, it is missing"
        )
    value = f[key][()]
    return value.decode() if isinstance(value, bytes) else value


def read_acronym(
    path: str | os.PathLike, mesh_root: str | os.PathLike | None = None
) -> AcronymObject:
    """Read an ACRONYM object file (``.h5``): poses, success labels, friction, mass, centre of mass.

    With ``mesh_root`` (the directory that holds ACRONYM's ``meshes/``), the mesh named by
    ``object/file`` is loaded and scaled by ``object/scale``, into the frame of the poses.

    Raises
    ------
    ValueError
        Naming the file and the key or row: not an HDF5 file, a missing key, poses that are not
        rigid transforms, a mesh that is not found.
    ImportError
        Without h5py (``pip install 'fgrasp[io]'``).
    """
    try:
        import h5py
    except ImportError:
        raise ImportError("read_acronym needs h5py: pip install 'fgrasp[io]'") from None
    path = os.fspath(path)
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise ValueError(f"{path}: expected an ACRONYM HDF5 file, cannot read it ({e})") from None
    with f:
        poses = np.asarray(_h5_value(f, "grasps/transforms", path), dtype=float)
        success = np.asarray(_h5_value(f, "grasps/qualities/flex/object_in_gripper", path))
        mesh_file = str(_h5_value(f, "object/file", path))
        scale = float(_h5_value(f, "object/scale", path))
        friction = float(_h5_value(f, "object/friction", path))
        mass = float(_h5_value(f, "object/mass", path))
        com = np.asarray(_h5_value(f, "object/com", path), dtype=float)
        gripper = str(_h5_value(f, "gripper/type", path)) if "gripper/type" in f else "panda"
    poses = check_poses(poses, f"{path}: grasps/transforms")
    if success.shape != (len(poses),):
        raise ValueError(
            f"{path}: grasps/qualities/flex/object_in_gripper: expected {len(poses)} "
            f"labels, got shape {success.shape}"
        )
    if not (np.isfinite(scale) and scale > 0):
        raise ValueError(f"{path}: object/scale: expected a finite value > 0, got {scale}")
    mesh = None
    if mesh_root is not None:
        from fgrasp.mesh import Mesh, MeshWarning

        file = Path(mesh_root) / mesh_file
        if not file.is_file():
            raise ValueError(f"{path}: object/file: the mesh {file} is not found")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MeshWarning)  # said once, by the scaled mesh
            raw = Mesh.load(file)
        mesh = Mesh(raw.vertices * scale, raw.faces, name=file.stem)
    return AcronymObject(
        mesh, mesh_file, poses, success.astype(bool), friction, mass, scale, com, gripper
    )


def check_poses(poses: npt.ArrayLike, name: str = "poses") -> np.ndarray:
    """``(N, 4, 4)`` rigid transforms, or ValueError naming ``name`` and the first bad row.

    Rigid: finite, the last row (0, 0, 0, 1), the rotation orthonormal with determinant +1
    (within 1e-6; graspnetAPI and ACRONYM store single-precision rotations).
    """
    p = v.real_array(poses, name)
    if p.ndim == 2:
        p = p[None]
    if p.ndim != 3 or p.shape[1:] != (4, 4):
        raise v.fail(name, "poses of shape (N, 4, 4)", p)
    bad = ~np.isfinite(p).all(axis=(1, 2))
    bad |= np.abs(p[:, 3] - [0, 0, 0, 1]).max(axis=1, initial=0) > 1e-6
    r = np.where(bad[:, None, None], np.eye(3), p[:, :3, :3])
    bad |= np.abs(r @ np.swapaxes(r, 1, 2) - np.eye(3)).max(axis=(1, 2)) > 1e-6
    bad |= np.abs(np.linalg.det(r) - 1.0) > 1e-6
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(
            f"{name}: expected rigid transforms, row {i} is not one "
            "(NaN, a last row other than (0, 0, 0, 1), or no rotation)"
        )
    return v.core_array(p)


@dataclass(frozen=True)
class GraspnetGrasps:
    """graspnetAPI grasps: the columns of its ``(N, 17)`` arrays.

    ``poses`` are the grasp frames (rotation and translation) as 4 x 4 transforms; in
    graspnetAPI's frame the gripper approaches along x and closes along y.
    """

    score: np.ndarray  # (N,)
    width: np.ndarray  # (N,)
    height: np.ndarray  # (N,)
    depth: np.ndarray  # (N,)
    poses: np.ndarray  # (N, 4, 4)
    object_id: np.ndarray  # (N,) int

    @property
    def array(self) -> np.ndarray:
        """The ``(N, 17)`` array graspnetAPI stores."""
        out = np.empty((len(self.score), GRASPNET_COLUMNS))
        out[:, 0], out[:, 1], out[:, 2], out[:, 3] = self.score, self.width, self.height, self.depth
        out[:, 4:13] = self.poses[:, :3, :3].reshape(-1, 9)
        out[:, 13:16] = self.poses[:, :3, 3]
        out[:, 16] = self.object_id
        return out


def read_graspnet(source: npt.ArrayLike | str | os.PathLike) -> GraspnetGrasps:
    """graspnetAPI grasps from an ``(N, 17)`` array or a ``.npy`` file holding one.

    Raises
    ------
    ValueError
        Naming the file or array: not 17 columns, NaN, a rotation that is not one (row named).
    """
    name = "grasps"
    if isinstance(source, (str, os.PathLike)):
        name = os.fspath(source)
        try:
            source = np.load(name, allow_pickle=False)
        except (OSError, ValueError) as e:
            raise ValueError(f"{name}: expected a .npy file of graspnetAPI grasps ({e})") from None
    a = v.real_array(source, name)
    if a.ndim != 2 or a.shape[1] != GRASPNET_COLUMNS:
        raise v.fail(name, f"graspnetAPI grasps of shape (N, {GRASPNET_COLUMNS})", a)
    if not np.isfinite(a).all():
        row = int(np.argmax(~np.isfinite(a).all(axis=1)))
        raise ValueError(f"{name}: expected finite values, row {row} has NaN or inf")
    poses = np.zeros((len(a), 4, 4))
    poses[:, :3, :3] = a[:, 4:13].reshape(-1, 3, 3)
    poses[:, :3, 3] = a[:, 13:16]
    poses[:, 3, 3] = 1.0
    poses = check_poses(poses, f"{name}: rotation")
    return GraspnetGrasps(
        a[:, 0].copy(),
        a[:, 1].copy(),
        a[:, 2].copy(),
        a[:, 3].copy(),
        poses,
        a[:, 16].astype(np.int64),
    )


def write_graspnet(path: str | os.PathLike, grasps: GraspnetGrasps) -> None:
    """Write grasps as graspnetAPI's ``(N, 17)`` ``.npy`` array."""
    np.save(os.fspath(path), grasps.array)
