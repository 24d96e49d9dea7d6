"""What `fgrasp score` reads: grasp files of every kind, as row ranges of raw arrays.

A `Source` knows how many grasps a file holds and reads any row range of them as raw arrays
(contacts and normals, contact coordinates on a surface or mesh, or gripper poses); `to_batch`
turns raw rows into contacts and normals where the geometry lives (a Dask worker holds the mesh).
A ``.npy`` file is read row range by row range, so memory does not grow with its length; the
other formats are parsed whole. Every error names the file and the key, column or row.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fgrasp import _validate as v

__all__ = ["Source", "Batch", "open_source", "to_batch", "GRIPPERS", "csv_columns"]

GRIPPERS = ("panda", "graspnet")
KINDS = ("contacts", "coords", "points", "poses")


@dataclass(frozen=True)
class Batch:
    """Grasps ready for the quality functions, and which of them are grasps at all."""

    contacts: np.ndarray  # (n, m, 3)
    normals: np.ndarray  # (n, m, 3)
    tangents: np.ndarray | None  # (n, m, 3)
    center: np.ndarray | None  # (3,) or (n, 3)
    valid: np.ndarray  # (n,) bool: False where a gripper's pads found no contact


@dataclass
class Source:
    """A grasp file: ``count`` grasps of one ``kind``, readable by row range.

    ``kind`` is ``"contacts"`` (contacts and normals), ``"coords"`` (coordinates on a built-in
    surface), ``"points"`` (points on a mesh) or ``"poses"`` (gripper poses on a mesh);
    ``geometry`` is what `to_batch` needs for it (the surface, the mesh, the mesh and gripper).
    ``identity`` keys the resume manifest: the file's path, size and modification time and
    everything else that decides the grasps.
    """

    path: str
    kind: str
    count: int
    read: Callable[[int, int], dict[str, np.ndarray]]
    geometry: Any = None
    identity: dict = field(default_factory=dict)


def _bad(path: str, what: str) -> ValueError:
    return ValueError(f"{path}: {what}")


# -- the formats --------------------------------------------------------------------------------
def _arrays_source(path: str, arrays: dict[str, np.ndarray], kind: str, geometry) -> Source:
    count = len(next(iter(arrays.values())))

    def read(start: int, stop: int) -> dict[str, np.ndarray]:
        return {k: a[start:stop] for k, a in arrays.items()}

    return Source(path, kind, count, read, geometry)


def _npy_rows(path: str):
    """Shape, dtype and a row reader of a .npy file that reads only the rows asked for."""
    with open(path, "rb") as f:
        try:
            version = np.lib.format.read_magic(f)
            read_header = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, fortran, dtype = read_header(f)
        except ValueError as e:
            raise _bad(path, f"expected a .npy array file ({e})") from None
        offset = f.tell()
    if fortran or dtype.hasobject or len(shape) == 0:
        array = np.load(path, mmap_mode="r", allow_pickle=False)
        return array.shape, array.dtype, lambda a, b: np.array(array[a:b])
    row = int(np.prod(shape[1:], dtype=np.int64))

    def rows(start: int, stop: int) -> np.ndarray:
        with open(path, "rb") as f:
            f.seek(offset + start * row * dtype.itemsize)
            out = np.fromfile(f, dtype=dtype, count=(stop - start) * row)
        return out.reshape((stop - start,) + tuple(shape[1:]))

    return tuple(shape), dtype, rows


def _check_numbers(path: str, name: str, a: np.ndarray, start: int = 0) -> np.ndarray:
    if not np.issubdtype(a.dtype, np.number) or np.iscomplexobj(a):
        raise _bad(path, f"{name}: expected real numbers, got dtype {a.dtype}")
    a = np.asarray(a, dtype=float)
    if a.size and not np.isfinite(a).all():
        bad = ~np.isfinite(a.reshape(len(a), -1)).all(axis=1)
        raise _bad(
            path,
            f"{name}: expected finite values, row {start + int(np.argmax(bad))} has NaN or inf",
        )
    return a


def _kind_of_shape(path: str, name: str, shape: tuple, mode: str) -> str:
    """Which kind of grasps an array of ``shape`` holds, given the geometry options."""
    if mode == "surface":
        if len(shape) == 3 and shape[2] == 2:
            return "coords"
        raise _bad(
            path,
            f"{name}: expected contact coordinates (u, theta) of shape (N, m, 2) "
            f"on the surface, got shape {shape}",
        )
    if mode == "mesh":
        if len(shape) == 3 and shape[1:] == (4, 4):
            return "poses"
        if len(shape) == 2 and shape[1] == 17:
            return "graspnet"
        if len(shape) == 3 and shape[2] == 3:
            return "points"
        raise _bad(
            path,
            f"{name}: expected gripper poses (N, 4, 4), graspnetAPI grasps (N, 17) "
            f"or points on the mesh (N, m, 3), got shape {shape}",
        )
    if len(shape) == 3 and shape[2] == 6:
        return "contacts"
    raise _bad(
        path,
        f"{name}: expected contacts and normals of shape (N, m, 6), got shape "
        f"{shape} (contact coordinates need --surface, poses need --mesh)",
    )


def _from_npy(path: str, mode: str, geometry) -> Source:
    shape, dtype, rows = _npy_rows(path)
    kind = _kind_of_shape(path, "array", shape, mode)
    if kind == "graspnet":
        from fgrasp.io import read_graspnet

        g = read_graspnet(path)
        return _poses_source(
            path, g.poses, geometry, sizes=np.stack([g.width, g.height, g.depth], 1)
        )
    if shape[0] == 0:
        raise _bad(path, "expected at least one grasp, the array is empty")
    if len(shape) == 3 and shape[1] == 0:
        raise _bad(path, f"expected at least one contact per grasp, got shape {shape}")

    def read(start: int, stop: int) -> dict[str, np.ndarray]:
        a = _check_numbers(path, "array", rows(start, stop), start)
        if kind == "contacts":
            return {"contacts": a[..., :3], "normals": a[..., 3:]}
        return {"coords" if kind == "coords" else "poses" if kind == "poses" else "points": a}

    if kind == "poses":
        return _poses_source(path, None, geometry, read=read, count=shape[0])
    return Source(path, kind, shape[0], read, geometry)


def _from_mapping(path: str, data: dict, mode: str, geometry, what: str) -> Source:
    """An .npz or .json file: a mapping of named arrays."""
    want = {
        "contacts": ("contacts", "normals"),
        "surface": ("coords",),
        "mesh": ("poses",) if "poses" in data else ("points",),
    }
    need = want.get(mode, want["contacts"]) if mode != "contacts" else want["contacts"]
    for key in need:
        if key not in data:
            have = ", ".join(sorted(data)) or "none"
            raise _bad(path, f"expected the {what} key {key!r}, it is missing (keys: {have})")
    arrays: dict[str, np.ndarray] = {}
    for key in need + tuple(k for k in ("tangents", "center") if k in data):
        try:
            raw = np.asarray(data[key])
        except (TypeError, ValueError) as e:
            raise _bad(path, f"{key}: expected an array of numbers ({e})") from None
        if raw.dtype == object:
            raise _bad(
                path, f"{key}: expected a rectangular array of numbers, rows of different lengths"
            )
        arrays[key] = _check_numbers(path, key, raw)
    first = arrays[need[0]]
    if first.ndim == 0 or len(first) == 0:
        raise _bad(path, f"{need[0]}: expected at least one grasp, got shape {first.shape}")
    if mode == "contacts":
        c = arrays["contacts"]
        if c.ndim != 3 or c.shape[2] != 3 or c.shape[1] == 0:
            raise _bad(path, f"contacts: expected shape (N, m, 3), got shape {c.shape}")
        for key in ("normals", "tangents"):
            if key in arrays and arrays[key].shape != c.shape:
                raise _bad(
                    path,
                    f"{key}: expected the shape of contacts {c.shape}, got shape "
                    f"{arrays[key].shape}",
                )
        if "center" in arrays and arrays["center"].shape not in ((3,), (len(c), 3)):
            raise _bad(
                path,
                f"center: expected shape (3,) or ({len(c)}, 3), got shape {arrays['center'].shape}",
            )
        if "center" in arrays and arrays["center"].shape == (3,):
            arrays["center"] = np.broadcast_to(arrays["center"], (len(c), 3))
        return _arrays_source(path, arrays, "contacts", geometry)
    kind = _kind_of_shape(path, need[0], first.shape, mode)
    if kind == "poses":
        return _poses_source(path, first, geometry)
    return _arrays_source(path, {kind: first}, kind, geometry)


def csv_columns(kind: str, m: int) -> list[str]:
    """The column names of a CSV file of ``m``-contact grasps of ``kind``."""
    if kind == "coords":
        return [f"{a}{i}" for i in range(m) for a in ("u", "theta")]
    if kind == "points":
        return [f"point{i}_{a}" for i in range(m) for a in "xyz"]
    return [f"{p}{i}_{a}" for i in range(m) for p in ("contact", "normal") for a in "xyz"]


def _from_csv(path: str, mode: str, geometry) -> Source:
    with open(path, newline="") as f:
        header = next(csv.reader(f), None)
    if not header:
        raise _bad(path, "expected a header line of column names, the file is empty")
    header = [h.strip() for h in header]
    kind = {"surface": "coords", "mesh": "points"}.get(mode, "contacts")
    per = len(csv_columns(kind, 1))
    m = 0
    while csv_columns(kind, m + 1)[-per] in header:
        m += 1
    if m == 0:
        raise _bad(path, f"expected the column {csv_columns(kind, 1)[0]!r}, it is missing")
    names = csv_columns(kind, m)
    for name in names:
        if name not in header:
            raise _bad(path, f"expected the column {name!r}, it is missing")
    cols = [header.index(n) for n in names]
    try:
        table = np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    except ValueError as e:
        # numpy names the row (counting the header as row 0) and column; keep its words.
        raise _bad(path, f"expected numbers in columns {', '.join(names)} ({e})") from None
    if len(table) == 0:
        raise _bad(path, "expected at least one grasp row, there is only the header")
    if not np.isfinite(table).all():
        row = int(np.argmax(~np.isfinite(table).all(axis=1)))
        col = names[int(np.argmax(~np.isfinite(table[row])))]
        raise _bad(path, f"column {col!r}: expected finite values, row {row + 1} has NaN or inf")
    if kind == "coords":
        return _arrays_source(path, {"coords": table.reshape(len(table), m, 2)}, kind, geometry)
    if kind == "points":
        return _arrays_source(path, {"points": table.reshape(len(table), m, 3)}, kind, geometry)
    t = table.reshape(len(table), m, 2, 3)
    arrays = {"contacts": t[:, :, 0], "normals": t[:, :, 1]}
    return _arrays_source(path, arrays, "contacts", geometry)


def _poses_source(path, poses, geometry, *, sizes=None, read=None, count=None) -> Source:
    """Gripper poses on a mesh: ``geometry`` is ``(mesh, gripper name)``; graspnetAPI's grasps
    carry their gripper's width, height and depth each (``sizes`` ``(N, 3)``)."""
    from fgrasp.io import check_poses

    if geometry is None or geometry[1] is None:
        raise _bad(path, "gripper poses need a gripper: --gripper " + "|".join(GRIPPERS))
    if poses is not None:
        poses = check_poses(poses, f"{path}: poses")
        arrays = {"poses": poses}
        if sizes is not None:
            arrays["sizes"] = np.asarray(sizes, dtype=float)
        return _arrays_source(path, arrays, "poses", geometry)

    def checked(start: int, stop: int) -> dict[str, np.ndarray]:
        rows = read(start, stop)
        try:
            rows["poses"] = check_poses(rows["poses"], f"{path}: poses")
        except ValueError as e:  # name the row in the file, not in the chunk
            raise _shift_row(e, start) from None
        return rows

    return Source(path, "poses", count, checked, geometry)


def _shift_row(e: ValueError, start: int) -> ValueError:
    import re

    text = re.sub(r"row (\d+)", lambda m: f"row {int(m.group(1)) + start}", str(e))
    return ValueError(text)


def open_source(
    path: str | os.PathLike,
    *,
    surface: str | None = None,
    mesh: str | os.PathLike | None = None,
    gripper: str | None = None,
    mesh_root: str | os.PathLike | None = None,
) -> Source:
    """The grasps of ``path`` (.npz, .npy, .csv, .json, ACRONYM .h5), or ValueError naming it.

    ``surface`` names a built-in surface (`fgrasp.surfaces.SURFACES`) the file's contact
    coordinates lie on; ``mesh`` a mesh file the file's points or gripper poses refer to, with
    ``gripper`` for poses. ACRONYM files name their own mesh (found under ``mesh_root``, or
    ``mesh`` given explicitly) and gripper.
    """
    path = os.fspath(path)
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{path}: no such file")
    if surface is not None and mesh is not None:
        raise ValueError("surface: expected either a surface or a mesh, got both")
    if gripper is not None and gripper not in GRIPPERS:
        raise v.fail("gripper", "one of " + ", ".join(GRIPPERS), gripper)
    suffix = p.suffix.lower()
    if p.stat().st_size == 0:
        raise _bad(path, "expected grasps, the file is empty")
    mode, geometry = "contacts", None
    if surface is not None:
        from fgrasp.surfaces import SURFACES

        if surface not in SURFACES:
            raise v.fail("surface", "one of " + ", ".join(SURFACES), surface)
        mode, geometry = "surface", SURFACES[surface]
    elif mesh is not None or suffix == ".h5":
        mode = "mesh"
    identity = {
        "path": str(p.resolve()),
        "size": p.stat().st_size,
        "mtime_ns": p.stat().st_mtime_ns,
        "surface": surface,
        "mesh": None if mesh is None else _file_identity(mesh, "mesh"),
        "gripper": gripper,
    }
    if suffix == ".h5":
        source = _from_acronym(path, mesh, gripper, mesh_root)
    else:
        if mode == "mesh":
            geometry = (_load_mesh(mesh), gripper)
        if suffix == ".npy":
            source = _from_npy(path, mode, geometry)
        elif suffix == ".npz":
            source = _from_npz(path, mode, geometry)
        elif suffix == ".csv":
            source = _from_csv(path, mode, geometry)
        elif suffix == ".json":
            source = _from_json(path, mode, geometry)
        else:
            raise _bad(path, "expected a .npz, .npy, .csv, .json or ACRONYM .h5 file")
        if source.kind == "points":
            source.geometry = geometry[0]
    source.identity = identity
    return source


def _file_identity(path, name: str) -> dict:
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{name}: the mesh {path} is not found")
    return {"path": str(p.resolve()), "size": p.stat().st_size, "mtime_ns": p.stat().st_mtime_ns}


def _load_mesh(path):
    from fgrasp.mesh import Mesh

    if path is None:
        raise ValueError("mesh: expected a mesh file (--mesh) for these grasps")
    _file_identity(path, "mesh")
    try:
        return Mesh.load(path)
    except ValueError as e:
        raise ValueError(f"mesh: {e}") from None


def _from_npz(path: str, mode: str, geometry) -> Source:
    import zipfile

    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise _bad(path, f"expected an .npz archive of arrays ({e})") from None
    return _from_mapping(path, data, mode, geometry, ".npz")


def _from_json(path: str, mode: str, geometry) -> Source:
    try:
        with open(path) as f:
            data = json.load(f)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise _bad(path, f"expected JSON ({e})") from None
    if not isinstance(data, dict):
        raise _bad(path, f"expected a JSON object of arrays, got a {type(data).__name__}")
    return _from_mapping(path, data, mode, geometry, "JSON")


def _from_acronym(path: str, mesh, gripper, mesh_root) -> Source:
    from fgrasp.io import read_acronym
    from fgrasp.mesh import Mesh

    obj = read_acronym(path, mesh_root if mesh is None else None)
    if mesh is not None:
        raw = _load_mesh(mesh)
        obj_mesh = Mesh(raw.vertices * obj.scale, raw.faces, name=raw.name)
    elif obj.mesh is None:
        raise ValueError(f"{path}: object/file: the mesh needs --mesh-root (or --mesh)")
    else:
        obj_mesh = obj.mesh
    gripper = gripper or obj.gripper
    if gripper not in GRIPPERS:
        raise ValueError(
            f"{path}: gripper/type: expected one of {', '.join(GRIPPERS)}, got {gripper!r}"
        )
    return _poses_source(path, obj.poses, (obj_mesh, gripper))


# -- raw rows to contacts ------------------------------------------------------------------------
def to_batch(kind: str, rows: dict[str, np.ndarray], geometry) -> Batch:
    """Contacts and normals of raw rows read from a `Source` of ``kind`` on ``geometry``."""
    if kind == "contacts":
        c = rows["contacts"]
        return Batch(
            np.ascontiguousarray(c),
            np.ascontiguousarray(rows["normals"]),
            rows.get("tangents"),
            rows.get("center"),
            np.ones(len(c), dtype=bool),
        )
    if kind in ("coords", "points"):
        x = geometry.check_coordinates(rows[kind], kind)
        points, normals, tangents = geometry.contact_frame(x)
        center = np.asarray(geometry.center_of_mass, dtype=float)
        return Batch(points, normals, tangents, center, np.ones(len(x), dtype=bool))
    mesh, name = geometry
    pads = _pad_contacts(mesh, name, rows["poses"], rows.get("sizes"))
    return Batch(
        np.ascontiguousarray(pads[0]),
        np.ascontiguousarray(pads[1]),
        None,
        np.asarray(mesh.center_of_mass, dtype=float),
        np.asarray(pads[2], dtype=bool),
    )


def _pad_contacts(mesh, name: str, poses: np.ndarray, sizes: np.ndarray | None):
    try:
        from fgrasp.gripper import ParallelJaw
    except ImportError:
        raise ValueError("gripper: scoring gripper poses needs fgrasp.gripper") from None
    if name == "panda" or sizes is None:
        jaw = ParallelJaw.panda() if name == "panda" else ParallelJaw.graspnet(0.1)
        pads = jaw.contacts(mesh, poses)
        return pads.contacts, pads.normals, pads.valid
    # graspnetAPI grasps each have their own gripper (width, height, depth): one per size.
    count = len(poses)
    contacts, normals = np.zeros((count, 2, 3)), np.zeros((count, 2, 3))
    valid = np.zeros(count, dtype=bool)
    unique, which = np.unique(sizes, axis=0, return_inverse=True)
    for k, (width, height, depth) in enumerate(unique):
        rows = np.flatnonzero(which.ravel() == k)
        jaw = ParallelJaw.graspnet(float(width), float(height), float(depth))
        pads = jaw.contacts(mesh, poses[rows])
        contacts[rows], normals[rows], valid[rows] = pads.contacts, pads.normals, pads.valid
    return contacts, normals, valid
