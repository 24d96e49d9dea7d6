"""`fgrasp score`'s output: Parquet, CSV or .npz by suffix, streamed part by part into a
temporary file that replaces the output at once, and the summary table."""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from fgrasp._files import atomic_write

__all__ = ["FORMATS", "Summary", "write_output", "read_output"]

FORMATS = (".parquet", ".csv", ".npz")


class Summary:
    """Running count, mean, min and max of each column over the valid grasps (finite values)."""

    def __init__(self, names: list[str]) -> None:
        self.names = [n for n in names if n != "valid"]
        self.count = 0
        self.valid = 0
        self._sum = dict.fromkeys(self.names, 0.0)
        self._finite = dict.fromkeys(self.names, 0)
        self._min = dict.fromkeys(self.names, np.inf)
        self._max = dict.fromkeys(self.names, -np.inf)
        self._positive = dict.fromkeys(self.names, 0)

    def add(self, part: dict[str, np.ndarray]) -> None:
        rows = len(next(iter(part.values())))
        valid = part.get("valid", np.ones(rows, dtype=bool)).astype(bool)
        self.count += rows
        self.valid += int(valid.sum())
        for name in self.names:
            x = part[name][valid]
            x = x[np.isfinite(x)]
            self._finite[name] += len(x)
            self._sum[name] += float(x.sum())
            self._positive[name] += int((x > 0).sum())
            if len(x):
                self._min[name] = min(self._min[name], float(x.min()))
                self._max[name] = max(self._max[name], float(x.max()))

    def rows(self) -> list[tuple[str, float, float, float, float]]:
        """(column, mean, min, max, fraction > 0) over the valid grasps with finite values."""
        out = []
        for name in self.names:
            k = self._finite[name]
            mean = self._sum[name] / k if k else float("nan")
            frac = self._positive[name] / self.valid if self.valid else float("nan")
            out.append((name, mean, self._min[name], self._max[name], frac))
        return out

    def table(self) -> str:
        lines = [
            f"{self.count} grasps, {self.valid} valid",
            f"{'column':<18} {'mean':>11} {'min':>11} {'max':>11} {'> 0':>7}",
        ]
        for name, mean, lo, hi, frac in self.rows():
            lines.append(f"{name:<18} {mean:>11.4g} {lo:>11.4g} {hi:>11.4g} {frac:>7.1%}")
        return "\n".join(lines)


def write_output(out: Path, names: list[str], parts: Iterable[dict[str, np.ndarray]]) -> None:
    """The parts, in order, as one file by ``out``'s suffix, written atomically."""
    suffix = out.suffix.lower()
    writer = {".parquet": _write_parquet, ".csv": _write_csv, ".npz": _write_npz}[suffix]
    atomic_write(out, lambda tmp: writer(tmp, names, parts))


def _write_parquet(tmp: str, names, parts) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = pa.schema([(n, pa.bool_() if n == "valid" else pa.float64()) for n in names])
    with pq.ParquetWriter(tmp, schema) as w:
        for part in parts:
            w.write_table(pa.table({n: part[n] for n in names}, schema=schema))


def _write_csv(tmp: str, names, parts) -> None:
    with open(tmp, "w") as f:
        f.write(",".join(names) + "\n")
        for part in parts:
            table = np.column_stack([part[n].astype(float) for n in names])
            fmt = ["%d" if n == "valid" else "%.17g" for n in names]
            np.savetxt(f, table, fmt=fmt, delimiter=",")


def _write_npz(tmp: str, names, parts) -> None:
    """An .npz np.load reads, built column by column from raw spill files, so that memory does
    not grow with the number of rows."""
    spill = Path(tempfile.mkdtemp(prefix="fgrasp-npz-", dir=Path(tmp).parent))
    try:
        files = {n: open(spill / f"{i}.raw", "wb") for i, n in enumerate(names)}
        rows = 0
        dtypes: dict[str, np.dtype] = {}
        for part in parts:
            for n in names:
                a = np.ascontiguousarray(part[n])
                dtypes[n] = a.dtype
                files[n].write(a.tobytes())
            rows += len(part[names[0]])
        for f in files.values():
            f.close()
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED, allowZip64=True) as z:
            for i, n in enumerate(names):
                dtype = dtypes.get(n, np.dtype(bool if n == "valid" else float))
                with z.open(f"{n}.npy", "w", force_zip64=True) as entry:
                    header = {
                        "descr": np.lib.format.dtype_to_descr(dtype),
                        "fortran_order": False,
                        "shape": (rows,),
                    }
                    np.lib.format.write_array_header_1_0(entry, header)
                    with open(spill / f"{i}.raw", "rb") as raw:
                        shutil.copyfileobj(raw, entry, 1 << 20)
    finally:
        shutil.rmtree(spill, ignore_errors=True)


def read_output(path: str | Path) -> dict[str, np.ndarray]:
    """The columns of a `fgrasp score` output file (any of its formats)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".parquet":
        import pyarrow.parquet as pq

        t = pq.read_table(path)
        return {n: t.column(n).to_numpy() for n in t.column_names}
    if suffix == ".npz":
        with np.load(path) as z:
            return {k: z[k] for k in z.files}
    with open(path) as f:
        names = f.readline().strip().split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: (table[:, i] != 0) if n == "valid" else table[:, i] for i, n in enumerate(names)}
