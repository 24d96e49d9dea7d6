"""What `fgrasp score` reads: grasp files of every kind, as row ranges of raw arrays.

A `Source` knows how many grasps a file holds and reads any row range of them as raw arrays
(contacts and normals, contact coordinates on a surface or mesh, or gripper poses); `to_batch`
turns raw rows into contacts and normals where the geometry lives (a Dask worker holds the mesh).
``.npy``, ``.npz`` and ``.csv`` files are read row range by row range, so memory does not grow
with their length: a ``.npy`` file and an uncompressed ``.npz`` member by offset, a compressed
``.npz`` member by decompressing it front to back, a ``.csv`` file through an index of the byte
offset of every 1024th row, a ``.json`` object of arrays through an index of where every 1024th
element of each array starts. ACRONYM files are read whole. Values are checked as they are read;
every error names the file and the key, column or row.
"""

from __future__ import annotations

import csv
import io
import json
import os
import zipfile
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
    close: Callable[[], None] = lambda: None  # releases the files `read` keeps open


def _bad(path: str, what: str) -> ValueError:
    return ValueError(f"{path}: {what}")


# -- the formats --------------------------------------------------------------------------------
def _arrays_source(path: str, arrays: dict[str, np.ndarray], kind: str, geometry) -> Source:
    count = len(next(iter(arrays.values())))

    def read(start: int, stop: int) -> dict[str, np.ndarray]:
        return {k: a[start:stop] for k, a in arrays.items()}

    return Source(path, kind, count, read, geometry)


def _read_npy_header(f) -> tuple:
    """Shape, Fortran order and dtype of the .npy array that starts at ``f``'s position, leaving
    ``f`` at its data; ValueError if it is not one."""
    version = np.lib.format.read_magic(f)
    if version == (1, 0):
        return np.lib.format.read_array_header_1_0(f)
    return np.lib.format.read_array_header_2_0(f)


def _npy_rows(path: str):
    """Shape, dtype and a row reader of a .npy file that reads only the rows asked for."""
    with open(path, "rb") as f:
        try:
            shape, fortran, dtype = _read_npy_header(f)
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


@dataclass(frozen=True)
class _Column:
    """One array of a mapping file: its shape and dtype, and a reader of any row range of it."""

    shape: tuple
    dtype: np.dtype
    rows: Callable[[int, int], np.ndarray]


def _from_mapping(
    path: str, keys, column: Callable[[str], _Column], mode: str, geometry, what: str
) -> Source:
    """An .npz or .json file: named arrays (``keys``), each opened by ``column(key)``.

    Shapes and dtypes are checked here, from the headers; the values chunk by chunk as `read`
    reads them, each error naming the row in the file.
    """
    keys = set(keys)
    want = {
        "contacts": ("contacts", "normals"),
        "surface": ("coords",),
        "mesh": ("poses",) if "poses" in keys else ("points",),
    }
    need = want.get(mode, want["contacts"]) if mode != "contacts" else want["contacts"]
    for key in need:
        if key not in keys:
            have = ", ".join(sorted(keys)) or "none"
            raise _bad(path, f"expected the {what} key {key!r}, it is missing (keys: {have})")
    cols: dict[str, _Column] = {}
    extra = ("tangents", "center") if mode == "contacts" else ()
    for key in need + tuple(k for k in extra if k in keys):
        col = column(key)
        if not np.issubdtype(col.dtype, np.number) or np.issubdtype(col.dtype, np.complexfloating):
            raise _bad(path, f"{key}: expected real numbers, got dtype {col.dtype}")
        cols[key] = col
    shape = cols[need[0]].shape
    if len(shape) == 0 or shape[0] == 0:
        raise _bad(path, f"{need[0]}: expected at least one grasp, got shape {shape}")
    count = shape[0]
    fixed: dict[str, np.ndarray] = {}  # a centre shared by every grasp, read once
    if mode == "contacts":
        if len(shape) != 3 or shape[2] != 3 or shape[1] == 0:
            raise _bad(path, f"contacts: expected shape (N, m, 3), got shape {shape}")
        for key in ("normals", "tangents"):
            if key in cols and cols[key].shape != shape:
                raise _bad(
                    path,
                    f"{key}: expected the shape of contacts {shape}, got shape {cols[key].shape}",
                )
        if "center" in cols:
            if cols["center"].shape not in ((3,), (count, 3)):
                raise _bad(
                    path,
                    f"center: expected shape (3,) or ({count}, 3), got shape "
                    f"{cols['center'].shape}",
                )
            if cols["center"].shape == (3,):
                fixed["center"] = _check_numbers(path, "center", cols.pop("center").rows(0, 3))
        kind = "contacts"
    else:
        kind = _kind_of_shape(path, need[0], shape, mode)
        if kind == "graspnet":
            raise _bad(
                path,
                f"{need[0]}: expected points on the mesh (N, m, 3), got shape {shape} "
                "(graspnetAPI grasps are read from their .npy file)",
            )

    def read(start: int, stop: int) -> dict[str, np.ndarray]:
        rows = {k: _check_numbers(path, k, c.rows(start, stop), start) for k, c in cols.items()}
        for k, value in fixed.items():
            rows[k] = np.broadcast_to(value, (stop - start,) + value.shape)
        if kind in ("contacts", "poses"):
            return rows
        return {kind: rows[need[0]]}

    if kind == "poses":
        return _poses_source(path, None, geometry, read=read, count=count)
    return Source(path, kind, count, read, geometry)


def csv_columns(kind: str, m: int) -> list[str]:
    """The column names of a CSV file of ``m``-contact grasps of ``kind``."""
    if kind == "coords":
        return [f"{a}{i}" for i in range(m) for a in ("u", "theta")]
    if kind == "points":
        return [f"point{i}_{a}" for i in range(m) for a in "xyz"]
    return [f"{p}{i}_{a}" for i in range(m) for p in ("contact", "normal") for a in "xyz"]


CSV_EVERY = 1024
"""A CSV file's index keeps the byte offset of every this many rows (8 bytes each)."""
_BLOCK = 1 << 20  # bytes read at a time while indexing a CSV file or skipping in an .npz member
_NOT_A_ROW = (b"\n", b"\r", b"#")  # lines np.loadtxt skips: empty, or a comment from the start


def _csv_index(path: str, begin: int) -> tuple[int, np.ndarray]:
    """The number of rows after byte ``begin`` of a CSV file, and the byte offset of rows 0,
    `CSV_EVERY`, 2 `CSV_EVERY`, ... A line is a row unless it is empty or starts with ``#``
    (the lines np.loadtxt skips); the file is read a block at a time."""
    marks, count, pos, carry = [], 0, begin, b""
    with open(path, "rb") as f:
        f.seek(begin)
        while True:
            block = f.read(_BLOCK)
            data = carry + block
            if not data:
                break
            a = np.frombuffer(data, np.uint8)
            nl = np.flatnonzero(a == 10)
            if block:
                if len(nl) == 0:  # a line longer than the block so far
                    carry = data
                    continue
                complete = int(nl[-1]) + 1
            else:  # the last line, without a newline
                complete = len(data)
            starts = np.concatenate(([0], nl[nl + 1 < complete] + 1))
            first = a[starts]
            rows = starts[(first != 10) & (first != 13) & (first != 35)]
            index = np.arange(count, count + len(rows))
            marks.append(pos + rows[index % CSV_EVERY == 0])
            count += len(rows)
            carry, pos = data[complete:], pos + complete
            if not block:
                break
    return count, np.concatenate(marks).astype(np.int64) if marks else np.zeros(0, np.int64)


def _from_csv(path: str, mode: str, geometry) -> Source:
    with open(path, "rb") as f:
        first = f.readline()
    header = next(csv.reader([first.decode("utf-8-sig", errors="replace")]), None)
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
    count, marks = _csv_index(path, len(first))
    if count == 0:
        raise _bad(path, "expected at least one grasp row, there is only the header")
    end = os.path.getsize(path)
    last: dict[int, int] = {}  # the offset a read ended at: where the next chunk starts

    def offset(row: int) -> int:
        """The byte offset of row ``row`` (0 = the first after the header)."""
        if row == count:
            return end
        if row in last:
            return last[row]
        pos, skip = int(marks[row // CSV_EVERY]), row % CSV_EVERY
        with open(path, "rb") as f:
            f.seek(pos)
            while skip:
                line = f.readline()
                if not line:
                    raise _bad(path, f"row {row + 1}: the file ended early (changed while read?)")
                pos += len(line)
                skip -= line[:1] not in _NOT_A_ROW
        return pos

    def read(start: int, stop: int) -> dict[str, np.ndarray]:
        lo, hi = offset(start), offset(stop)
        last.clear()
        last[stop] = hi
        table = np.empty((stop - start, len(cols)))
        done = 0
        # A block of whole lines at a time, so that the text never takes more than a block.
        with open(path, "rb") as f:
            f.seek(lo)
            left, carry = hi - lo, b""
            while left or carry:
                got = f.read(min(_BLOCK, left))
                if left and not got:
                    raise _bad(path, f"row {start + done + 1}: the file ended early")
                block, left = carry + got, left - len(got)
                cut = len(block) if left == 0 else block.rfind(b"\n") + 1
                if cut == 0:  # no line end in the block yet: read on
                    carry = block
                    continue
                lines, carry = block[:cut], block[cut:]
                try:
                    part = np.loadtxt(
                        io.BytesIO(lines), delimiter=",", usecols=cols, ndmin=2, encoding="utf-8"
                    )
                except ValueError as e:  # UnicodeDecodeError too
                    text = lines.decode("utf-8", errors="replace")
                    raise _bad(path, _csv_problem(text, names, cols, start + done, e)) from None
                if len(part) > stop - start - done:
                    break
                table[done : done + len(part)] = part
                done += len(part)
        if done != stop - start:
            raise _bad(path, f"rows {start + 1}-{stop}: expected {stop - start}, read {done}")
        if not np.isfinite(table).all():
            r = int(np.argmax(~np.isfinite(table).all(axis=1)))
            col = names[int(np.argmax(~np.isfinite(table[r])))]
            raise _bad(
                path,
                f"column {col!r}: expected finite values, row {start + r + 1} has NaN or inf",
            )
        n = len(table)
        if kind == "coords":
            return {"coords": table.reshape(n, m, 2)}
        if kind == "points":
            return {"points": table.reshape(n, m, 3)}
        t = table.reshape(n, m, 2, 3)
        return {"contacts": t[:, :, 0], "normals": t[:, :, 1]}

    return Source(path, kind, count, read, geometry)


def _csv_problem(text: str, names: list[str], cols: list[int], start: int, error) -> str:
    """What np.loadtxt could not read in ``text`` (the rows from ``start`` on): the first cell
    that is no number, by its column name and its row (the header is row 0)."""
    row = start
    for line in text.split("\n"):
        if line[:1] in ("", "\r", "#"):
            continue
        row += 1
        fields = line.rstrip("\r").split("#")[0].split(",")
        if len(fields) <= max(cols):
            return f"row {row}: expected {max(cols) + 1} columns, got {len(fields)}"
        for name, c in zip(names, cols):
            try:
                float(fields[c])
            except ValueError:
                return f"column {name!r}: expected a number, row {row} has {fields[c]!r}"
    # numpy counts rows from this chunk's first; name the chunk
    return f"rows {start + 1}-{row}: expected numbers in columns {', '.join(names)} ({error})"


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
        # ACRONYM files name their mesh relative to the root: another root, another mesh.
        "mesh_root": None
        if mesh_root is None or suffix != ".h5"
        else str(Path(mesh_root).resolve()),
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
    source.identity = {**identity, **source.identity}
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
    try:
        archive = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile, EOFError, ValueError) as e:
        raise _bad(path, f"expected an .npz archive of arrays ({e})") from None
    members = {
        (i.filename[:-4] if i.filename.endswith(".npy") else i.filename): i
        for i in archive.infolist()
    }
    streams: list[_MemberStream] = []

    def column(key: str) -> _Column:
        return _npz_member(path, archive, members[key], key, streams)

    def close() -> None:
        for stream in streams:
            stream.close()
        archive.close()

    try:
        source = _from_mapping(path, members, column, mode, geometry, ".npz")
    except BaseException:
        close()
        raise
    source.close = close
    return source


def _npz_member(path: str, archive, info, key: str, streams: list) -> _Column:
    """One array of an .npz archive, read by row range: an uncompressed member straight from
    the file at its offset, a compressed one by a `_MemberStream`."""
    try:
        with archive.open(info) as f:
            shape, fortran, dtype = _read_npy_header(f)
            header = f.tell()
    except (OSError, ValueError, EOFError, RuntimeError, zipfile.BadZipFile) as e:
        raise _bad(path, f"{key}: expected an array in the .npz archive ({e})") from None
    shape = tuple(shape)
    if dtype.hasobject:
        return _Column(shape, dtype, lambda a, b: None)  # refused by its dtype
    size = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if info.file_size != header + size:
        raise _bad(
            path,
            f"{key}: expected {header + size} bytes for shape {shape}, the archive member "
            f"has {info.file_size}",
        )
    if fortran or len(shape) == 0:  # rows are not contiguous: read the array whole
        with archive.open(info) as f:
            whole = np.lib.format.read_array(f, allow_pickle=False)
        return _Column(shape, dtype, lambda a, b: whole[a:b])
    row = int(np.prod(shape[1:], dtype=np.int64))
    tail = shape[1:]
    if info.compress_type == zipfile.ZIP_STORED and not info.flag_bits & 1:
        offset = _stored_offset(path, info) + header

        def rows(start: int, stop: int) -> np.ndarray:
            with open(path, "rb") as f:
                f.seek(offset + start * row * dtype.itemsize)
                out = np.fromfile(f, dtype=dtype, count=(stop - start) * row)
            return out.reshape((stop - start,) + tail)

        return _Column(shape, dtype, rows)
    stream = _MemberStream(path, key, archive, info)
    streams.append(stream)

    def rows(start: int, stop: int) -> np.ndarray:
        raw = stream.read(
            header + start * row * dtype.itemsize, (stop - start) * row * dtype.itemsize
        )
        return raw.view(dtype).reshape((stop - start,) + tail)

    return _Column(shape, dtype, rows)


def _stored_offset(path: str, info) -> int:
    """Where the bytes of an uncompressed zip member start in the file: after its local header,
    whose name and extra field may differ in length from the central directory's."""
    import struct

    with open(path, "rb") as f:
        f.seek(info.header_offset)
        local = f.read(30)
    if len(local) < 30 or local[:4] != b"PK\x03\x04":
        raise _bad(path, f"{info.filename}: expected a zip member at byte {info.header_offset}")
    name, extra = struct.unpack("<HH", local[26:30])
    return info.header_offset + 30 + name + extra


class _MemberStream:
    """A compressed .npz member read front to back: a read at or after the end of the last one
    continues the decompression (skipping a block at a time); a read before it starts over."""

    def __init__(self, path: str, key: str, archive, info):
        self.path, self.key, self.archive, self.info = path, key, archive, info
        self.file = None
        self.pos = 0

    def read(self, offset: int, size: int) -> np.ndarray:
        try:
            if self.file is None or offset < self.pos:
                self.close()
                self.file, self.pos = self.archive.open(self.info), 0
            while self.pos < offset:
                got = len(self.file.read(min(_BLOCK, offset - self.pos)))
                if got == 0:
                    raise EOFError("the member ends early")
                self.pos += got
            out = np.empty(size, np.uint8)
            view, done = memoryview(out), 0
            while done < size:
                got = self.file.readinto(view[done:])
                if not got:
                    raise EOFError("the member ends early")
                done += got
            self.pos += size
            return out
        except (OSError, EOFError, zipfile.BadZipFile) as e:
            self.close()
            raise _bad(self.path, f"{self.key}: the archive member is damaged ({e})") from None

    def close(self) -> None:
        if self.file is not None:
            self.file.close()
            self.file = None


@dataclass
class _JsonArray:
    """A top-level array of a JSON object file: the offsets of every `CSV_EVERY`-th element's
    start, the number of separators seen, its opening and closing brackets' offsets."""

    open: int
    marks: list
    commas: int = 0
    close: int = -1
    count: int = 0


_DELTA = np.zeros(256, np.int8)
_DELTA[[ord("["), ord("{")]] = 1
_DELTA[[ord("]"), ord("}")]] = -1
_STRUCTURE = np.zeros(256, bool)
_STRUCTURE[[ord(ch) for ch in '[]{},:"']] = True
_BLANK = b" \t\r\n"
_JSON_BLOCK = 1 << 18  # the index pass holds a few arrays of this many entries


def _unescaped_quotes(a: np.ndarray, carry: int) -> np.ndarray:
    """Positions of the quotes of a block that are not escaped: preceded by an even run of
    backslashes (``carry``: the run that ended the previous block)."""
    quotes = np.flatnonzero(a == 34)
    if len(quotes) == 0 or (carry == 0 and not (a == 92).any()):
        return quotes
    keep = []
    for q in quotes:  # only blocks with backslashes: escapes are rare in these files
        k = q - 1
        while k >= 0 and a[k] == 92:
            k -= 1
        run = q - 1 - k + (carry if k < 0 else 0)
        if run % 2 == 0:
            keep.append(q)
    return np.asarray(keep, dtype=np.intp)


def _json_index(path: str) -> tuple[dict[str, _JsonArray], list]:
    """One pass over a JSON object file, a block at a time: the top-level keys, and for each whose
    value is an array, where every `CSV_EVERY`-th element starts, how many there are and where it
    ends. numpy finds the characters outside strings and their bracket depth; only those at the
    object's own level (its braces, keys, colons, commas, and its values' brackets) go through
    Python, so the pass costs about as much as reading the file."""
    arrays: dict[str, _JsonArray] = {}
    keys: list = []
    depth, in_string, run = 0, False, 0  # the state where the next block starts
    state = "start"  # start, key, in-key, colon, value, in-value, next, end
    key_start, key = 0, None
    current: _JsonArray | None = None
    pos = 0
    with open(path, "rb") as f:
        while True:
            block = f.read(_JSON_BLOCK)
            if not block:
                break
            a = np.frombuffer(block, np.uint8)
            quotes = _unescaped_quotes(a, run if in_string else 0)
            toggles = np.zeros(len(a), np.uint8)
            toggles[0] = in_string
            toggles[quotes[quotes + 1 < len(a)] + 1] ^= 1
            inside = np.bitwise_xor.accumulate(toggles).view(bool)
            inside[quotes] = False  # a quote is structural, at the depth around its string
            in_string = bool((len(quotes) + in_string) % 2)
            stripped = len(block) - len(block.rstrip(b"\\"))
            run = stripped if stripped < len(block) else run + stripped
            where = np.flatnonzero(_STRUCTURE[a] & ~inside)
            chars = a[where]
            step = _DELTA[chars]
            after = depth + np.cumsum(step, dtype=np.int32)
            before = after - step
            if len(after):
                depth = int(after[-1])
            if (after < 0).any():
                raise _bad(path, "expected JSON (a closing bracket without its opening one)")
            separators = where[(chars == 44) & (before == 2)] + pos
            level = np.flatnonzero((before <= 1) | (after <= 1))
            lo = 0
            for t in level:
                i = pos + int(where[t])
                if current is not None:  # the open array's separators up to this event
                    lo = _count_separators(current, separators, lo, i)
                ch, b0 = chr(chars[t]), int(before[t])
                if state == "start":
                    if ch != "{" or b0 != 0:
                        raise _bad(path, "expected a JSON object of arrays")
                    state = "key"
                elif b0 == 1 and ch == "}" and state in ("key", "value", "next"):
                    state = "end"
                elif state == "end":
                    raise _bad(path, "expected JSON (text after the object)")
                elif state == "key" and ch == '"':
                    state, key_start = "in-key", i + 1
                elif state == "in-key" and ch == '"':
                    key = _json_key(path, key_start, i)
                    keys.append(key)
                    state = "colon"
                elif state == "colon" and ch == ":":
                    state = "value"
                elif state == "value" and ch == "[" and b0 == 1:
                    current = arrays[key] = _JsonArray(open=i, marks=[i + 1])
                    lo = int(np.searchsorted(separators, i))
                    state = "in-value"
                elif state == "value" and ch in '{"' and b0 == 1:
                    state = "in-value"  # an object or a string: not an array, skipped
                elif state == "in-value" and int(after[t]) == 1 and ch in "]}":
                    if current is not None:
                        current.close = i
                        current.count = current.commas + _nonblank(path, current.open + 1, i)
                        current = None
                    state = "next"
                elif state == "in-value" and b0 == 1 and ch == '"':
                    state = "next"  # the end of a string value
                elif state in ("value", "in-value", "next") and ch == "," and b0 == 1:
                    state = "key"
                elif b0 >= 1 and state == "in-value":
                    continue
                else:
                    raise _bad(path, f"expected JSON (unexpected {ch!r} at byte {i})")
            if current is not None:
                _count_separators(current, separators, lo, pos + len(a))
            pos += len(a)
    if state != "end" or depth != 0:
        raise _bad(path, "expected JSON (the file ends inside the object)")
    return arrays, keys


def _count_separators(array: _JsonArray, separators: np.ndarray, lo: int, hi: int) -> int:
    """Adds the separators of ``array`` at offsets below ``hi`` (from index ``lo`` of the block's
    sorted separators on), marking every `CSV_EVERY`-th element's start; returns the next index."""
    stop = max(lo, int(np.searchsorted(separators, hi)))
    chosen = separators[lo:stop]
    number = array.commas + 1 + np.arange(len(chosen))  # element `number` starts after it
    array.marks.extend((chosen[number % CSV_EVERY == 0] + 1).tolist())
    array.commas += len(chosen)
    return stop


def _json_key(path: str, start: int, stop: int) -> str:
    with open(path, "rb") as f:
        f.seek(start)
        raw = f.read(stop - start)
    try:
        return json.loads(b'"' + raw + b'"')
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise _bad(path, f"expected JSON (a key at byte {start}: {e})") from None


def _nonblank(path: str, start: int, stop: int) -> int:
    """1 if bytes [start, stop) hold anything but whitespace (an array's only element), else 0."""
    with open(path, "rb") as f:
        f.seek(start)
        left = stop - start
        while left > 0:
            chunk = f.read(min(_BLOCK, left))
            if not chunk:
                break
            if chunk.strip(_BLANK):
                return 1
            left -= len(chunk)
    return 0


def _from_json(path: str, mode: str, geometry) -> Source:
    """A JSON object of arrays, read row range by row range: one pass indexes where every
    `CSV_EVERY`-th element of each top-level array starts (`_json_index`); a chunk is then the
    text of its elements, parsed by `json.loads`."""
    arrays, keys = _json_index(path)

    def column(key: str) -> _Column:
        if key not in arrays:
            raise _bad(path, f"{key}: expected an array of numbers, got another JSON value")
        array = arrays[key]
        last: dict[int, int] = {}  # the offset where the previous read ended

        def offset(row: int) -> int:
            """The offset of element ``row``'s first byte (or of the closing bracket)."""
            if row == array.count:
                return array.close
            if row in last:
                return last[row]
            start, skip = array.marks[row // CSV_EVERY], row % CSV_EVERY
            return _skip_elements(path, key, start, skip, array.close)

        def rows(start: int, stop: int) -> np.ndarray:
            lo, hi = offset(start), offset(stop)
            last.clear()
            last[stop] = hi
            with open(path, "rb") as f:
                f.seek(lo)
                text = f.read(hi - lo).rstrip(_BLANK).rstrip(b",")
            try:
                values = json.loads(b"[" + text + b"]")
            except (json.JSONDecodeError, UnicodeDecodeError) as e:
                raise _bad(
                    path, f"{key}: expected JSON numbers, rows {start + 1}-{stop}: {e}"
                ) from None
            return _json_rows(path, key, values, start, inner)

        if array.count == 0:
            return _Column((0,), np.dtype(float), lambda a, b: np.zeros((0,)))
        first = json.loads(b"[" + _element_text(path, key, array) + b"]")[0]
        try:
            inner = np.asarray(first, dtype=float).shape
        except (TypeError, ValueError):  # ragged, or not numbers
            raise _bad(
                path, f"{key}: expected a rectangular array of numbers, row 1 is not"
            ) from None
        # true and false stay bool, which the shape checks reject as not numbers
        return _Column((array.count,) + inner, np.asarray(first).dtype, rows)

    return _from_mapping(path, keys, column, mode, geometry, "JSON")


def _element_text(path: str, key: str, array: _JsonArray) -> bytes:
    """The text of an array's first element (enough to learn its shape and type)."""
    if array.count == 1:
        stop = array.close
    else:
        stop = _skip_elements(path, key, array.open + 1, 1, array.close)
    with open(path, "rb") as f:
        f.seek(array.open + 1)
        return f.read(stop - array.open - 1).rstrip(_BLANK).rstrip(b",")


def _skip_elements(path: str, key: str, start: int, skip: int, close: int) -> int:
    """The offset of the element ``skip`` elements after the one starting at ``start`` (its
    first byte after the separating comma), found by tracking the bracket depth of the bytes in
    between; elements hold numbers only, so no strings need skipping."""
    pos, depth = start, 0
    with open(path, "rb") as f:
        f.seek(start)
        while skip:
            block = f.read(min(_BLOCK, close - pos))
            if not block:
                raise _bad(path, f"{key}: the file ended early (changed while read?)")
            a = np.frombuffer(block, np.uint8)
            if (a == 34).any():
                raise _bad(path, f"{key}: expected an array of numbers, it holds a string")
            marks = np.flatnonzero(_STRUCTURE[a])
            chars = a[marks]
            after = depth + np.cumsum(_DELTA[chars])
            before = after - _DELTA[chars]
            commas = marks[(chars == 44) & (before == 0)]
            if len(commas) >= skip:
                return pos + int(commas[skip - 1]) + 1
            skip -= len(commas)
            depth = int(after[-1]) if len(after) else depth
            pos += len(a)
    return pos


def _json_rows(path: str, key: str, values: list, start: int, inner: tuple) -> np.ndarray:
    """Rows parsed from JSON as one array, each of shape ``inner``, or ValueError naming the
    first row that is not."""
    try:
        out = np.asarray(values, dtype=float)
        if out.shape[1:] == inner:
            return out
    except (TypeError, ValueError):
        pass
    for r, value in enumerate(values):
        try:
            ok = np.asarray(value, dtype=float).shape == inner
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise _bad(
                path,
                f"{key}: expected rows of numbers of shape {inner}, row {start + r + 1} is not",
            )
    raise _bad(path, f"{key}: expected rows of numbers of shape {inner}")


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
    source = _poses_source(path, obj.poses, (obj_mesh, gripper))
    if mesh is None:  # the mesh file the root gave, so that editing it also changes the key
        source.identity = {"acronym_mesh": _file_identity(Path(mesh_root) / obj.mesh_file, "mesh")}
    return source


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
