"""`fgrasp.score`: a grasp file scored chunk by chunk into parts that survive a kill, then merged
into one output written at once.

The rules (``docs/scoring.md``): the grasps are cut into chunks of ``chunk`` rows; each chunk's
columns go to ``OUT.parts/part-NNNNNN.npz``, written atomically, and
``OUT.parts/manifest.json`` keys the parts by the input's identity and every option that
changes a value. A run finds the parts of an identical earlier run and computes only the missing
ones; parts of a different run are discarded. The output is assembled from the parts in row
order into a temporary file that replaces ``OUT`` at once; then the parts are removed. A chunk's
columns depend only on its rows and the options (never on threads, workers or chunk order), so a
resumed, a local and a Dask run write the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fgrasp import _validate as v
from fgrasp._files import OutputLock, atomic_save_npz, atomic_write_text, read_npz
from fgrasp.constants import (
    EDGES,
    METHOD,
    MU,
    MU_MAX,
    SENSITIVITY_A,
    SENSITIVITY_B,
    SENSITIVITY_N,
    TORQUE_SCALE,
)
from fgrasp.scoring.inputs import Batch, Source, open_source, to_batch
from fgrasp.scoring.outputs import FORMATS, Summary, write_output

__all__ = ["ScoreOptions", "ScoreResult", "score", "score_chunk", "COLUMN_GROUPS"]

COLUMN_GROUPS = ("valid", "q", "qhat", "phi", "s", "min_friction", "robust")
"""What `score` can compute; ``robust`` needs a friction law."""
CHUNK = 10_000


@dataclass(frozen=True)
class ScoreOptions:
    """Every option that changes a value in `score`'s output (the manifest records them)."""

    mus: tuple[float, ...] = (MU,)
    friction: str | None = None
    columns: tuple[str, ...] = COLUMN_GROUPS
    levels: tuple[float, ...] = (0.05, 0.5)
    a: float = SENSITIVITY_A
    b: float = SENSITIVITY_B
    n: int = SENSITIVITY_N
    edges: int = EDGES
    torque_scale: float = TORQUE_SCALE
    method: str = METHOD
    contact_model: tuple[tuple[str, Any], ...] = ()

    def quality_keywords(self) -> dict[str, Any]:
        """The contact-model keywords every quality function of a chunk gets."""
        return dict(
            edges=self.edges,
            torque_scale=self.torque_scale,
            method=self.method,
            **dict(self.contact_model),
        )

    def law(self):
        from fgrasp.scoring.laws import parse_law

        return None if self.friction is None else parse_law(self.friction)

    def names(self) -> list[str]:
        """The output's column names, in order."""
        out: list[str] = []
        mus = [f"{mu:g}" for mu in self.mus]
        for group in COLUMN_GROUPS:
            if group not in self.columns:
                continue
            if group in ("q", "qhat", "phi"):
                out += [f"{group}_mu{mu}" for mu in mus]
            elif group == "robust":
                out += ["p_force_closure", "expected_q"] + [f"q_p{lv:g}" for lv in self.levels]
            else:
                out.append(group)
        return out


def check_options(
    mu, friction, columns, levels, a, b, n, edges, torque_scale, method, contact_model
) -> ScoreOptions:
    """ScoreOptions from user arguments, or ValueError naming the argument."""
    from fgrasp.options import QualityOptions

    mus, _ = v.friction_values(mu)
    if len(mus) == 0:
        raise v.fail("mu", "at least one friction value", mu)
    if friction is not None:
        from fgrasp.scoring.laws import parse_law

        parse_law(friction)
    if columns is None:
        columns = tuple(c for c in COLUMN_GROUPS if c != "robust" or friction is not None)
    columns = tuple(columns)
    for c in columns:
        v.choice(c, "columns", COLUMN_GROUPS)
    if "robust" in columns and friction is None:
        raise v.fail(
            "friction", 'a friction law for the robust columns, e.g. "norm(0.5, 0.1)"', None
        )
    lv = v.real_array(levels, "levels", finite=True)
    if lv.ndim != 1 or np.any((lv <= 0) | (lv >= 1)):
        raise v.fail("levels", "a 1-D array of levels in (0, 1)", lv)
    a, b, n = v.friction_interval(a, b, n)
    QualityOptions(edges=edges, torque_scale=torque_scale, method=method)
    return ScoreOptions(
        tuple(float(x) for x in mus),
        friction,
        columns,
        tuple(float(x) for x in lv),
        a,
        b,
        n,
        int(edges),
        float(torque_scale),
        method,
        tuple(sorted(contact_model.items())),
    )


def score_chunk(batch: Batch, options: ScoreOptions, threads: int | None) -> dict[str, np.ndarray]:
    """The output columns of one batch of grasps; rows that are no grasp (``valid`` false) get
    the values of a grasp never force-closed: 0, and ``min_friction = inf``."""
    import fgrasp
    from fgrasp.robust import robust_quality

    count = len(batch.valid)
    kw = options.quality_keywords()
    keep = np.flatnonzero(batch.valid)
    c, nn = batch.contacts[keep], batch.normals[keep]
    t = None if batch.tangents is None else batch.tangents[keep]
    z = batch.center
    if z is not None and np.ndim(z) == 2:
        z = z[keep]
    mus = list(options.mus)
    cols = options.columns
    out: dict[str, np.ndarray] = {}

    def full(values: np.ndarray, fill: float) -> np.ndarray:
        a = np.full(count, fill)
        a[keep] = values
        return a

    have = len(keep) > 0
    q = qhat = s = mf = None
    if have and ("q" in cols or "phi" in cols):
        q = np.asarray(fgrasp.quality(c, nn, mus, center=z, tangents=t, threads=threads, **kw))
    if have and "qhat" in cols:
        qhat = np.asarray(
            fgrasp.quality(c, nn, mus, center=z, tangents=t, signed=True, threads=threads, **kw)
        )
    if have and ("s" in cols or "phi" in cols):
        s = fgrasp.sensitivity(
            c, nn, options.a, options.b, options.n, center=z, tangents=t, threads=threads, **kw
        )
    if have and ("min_friction" in cols or "robust" in cols):
        mf = fgrasp.min_friction(c, nn, mu_max=MU_MAX, center=z, tangents=t, threads=threads, **kw)
    for group in COLUMN_GROUPS:
        if group not in cols:
            continue
        if group == "valid":
            out["valid"] = batch.valid.astype(bool)
        for k, mu in enumerate(options.mus):
            name = f"{group}_mu{mu:g}"
            if group == "q":
                out[name] = full(q[:, k], 0.0) if have else np.zeros(count)
            elif group == "qhat":
                out[name] = full(qhat[:, k], 0.0) if have else np.zeros(count)
            elif group == "phi":
                out[name] = full(fgrasp.phi_from(q[:, k], s), 0.0) if have else np.zeros(count)
        if group == "s":
            out["s"] = full(s, 0.0) if have else np.zeros(count)
        elif group == "min_friction":
            out["min_friction"] = full(mf, np.inf) if have else np.full(count, np.inf)
        elif group == "robust":
            names = ["p_force_closure", "expected_q"] + [f"q_p{lv:g}" for lv in options.levels]
            if have:
                r = robust_quality(
                    c,
                    nn,
                    options.law(),
                    levels=options.levels,
                    min_friction=mf,
                    center=z,
                    tangents=t,
                    threads=threads,
                    **kw,
                )
                values = [r.p_force_closure, r.expected_quality] + list(r.quantiles.T)
                for name, value in zip(names, values):
                    out[name] = full(value, 0.0)
            else:
                for name in names:
                    out[name] = np.zeros(count)
    return out


def score_rows(kind: str, rows: dict, geometry, options: ScoreOptions, threads) -> dict:
    """`score_chunk` of raw rows of a `Source`: the unit of work of a local or Dask run."""
    return score_chunk(to_batch(kind, rows, geometry), options, threads)


@dataclass
class ScoreResult:
    """What a `score` run wrote (or, without ``out``, computed)."""

    count: int
    columns: dict[str, np.ndarray] | None
    path: Path | None
    summary: Summary
    resumed_chunks: int = 0
    computed_chunks: int = 0
    notes: list[str] = field(default_factory=list)


def score(
    input: str | os.PathLike,
    out: str | os.PathLike | None = None,
    *,
    surface: str | None = None,
    mesh: str | os.PathLike | None = None,
    gripper: str | None = None,
    mesh_root: str | os.PathLike | None = None,
    mu: float | Any = MU,
    friction: str | None = None,
    columns: Any = None,
    levels: Any = (0.05, 0.5),
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    edges: int = EDGES,
    torque_scale: float = TORQUE_SCALE,
    method: str = METHOD,
    chunk: int = CHUNK,
    threads: int | None = None,
    scheduler: Any = None,
    progress: bool = True,
    log: Callable[[str], None] | None = None,
    **contact_model,
) -> ScoreResult:
    """Score every grasp of a file: Q, Q^, Phi at each ``mu``, S, the minimum friction, the
    friction-robust metrics under ``friction`` and validity, one row per grasp.

    Parameters
    ----------
    input : path
        ``.npz`` (keys ``contacts``, ``normals``, optional ``tangents``, ``center``; or
        ``coords`` / ``points`` / ``poses`` with a surface or mesh), ``.npy`` (``(N, m, 6)``
        contacts and normals; ``(N, m, 2)`` coordinates with ``surface``; ``(N, m, 3)`` points,
        ``(N, 4, 4)`` poses or graspnetAPI's ``(N, 17)`` grasps with ``mesh``), ``.csv``
        (columns ``contact0_x .. normal0_z ...``, ``u0, theta0 ...`` or ``point0_x ...``),
        ``.json`` (an object with the npz keys) or an ACRONYM ``.h5``.
    out : path, optional
        ``.parquet``, ``.csv`` or ``.npz``; written atomically, resumable through
        ``OUT.parts/``. Without it the columns are returned in memory.
    surface, mesh, gripper, mesh_root
        The geometry the grasps refer to (see `fgrasp.scoring.inputs.open_source`).
    mu : float or sequence of float
        Friction values of the Q, Q^ and Phi columns.
    friction : str, optional
        A friction law, e.g. ``"norm(0.5, 0.1)"``, for the robust columns.
    columns : sequence of str, optional
        Column groups of `COLUMN_GROUPS` (default all; ``robust`` only with a law).
    levels : sequence of float
        Quantile levels of the robust ``q_p`` columns.
    a, b, n
        The sensitivity's friction interval and grid (`fgrasp.sensitivity`).
    edges, torque_scale, method, **contact_model
        Passed to every quality function.
    chunk : int
        Grasps per chunk: memory grows with it, not with the input (.npy, .npz, .csv and .json
        inputs are read chunk by chunk, ACRONYM files whole; see docs/scoring.md).
    threads : int, optional
        OpenMP threads per chunk (default: all cores; 1 per task on Dask).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address, ``"local:N"`` for a LocalCluster of N processes, or a Client.
    progress : bool
        Show a progress bar on stderr.
    log : callable, optional
        Receives notices (resumed parts, discarded parts).

    Raises
    ------
    ValueError
        Naming the file and the key, column or row, or the argument.
    """
    options = check_options(
        mu, friction, columns, levels, a, b, n, edges, torque_scale, method, contact_model
    )
    chunk = v.count(chunk, "chunk", 1)
    if threads is not None:
        threads = v.threads(threads)
    if out is not None:
        out = Path(out)
        if out.suffix.lower() not in FORMATS:
            raise v.fail("out", "a .parquet, .csv or .npz file", str(out))
        if out.suffix.lower() == ".parquet":
            try:
                import pyarrow  # noqa: F401
            except ImportError:
                raise ValueError("out: Parquet output needs pyarrow: pip install pyarrow") from None
    source = open_source(input, surface=surface, mesh=mesh, gripper=gripper, mesh_root=mesh_root)
    try:
        return _score(source, out, options, chunk, threads, scheduler, progress, log)
    finally:
        source.close()


def _score(source: Source, out, options, chunk, threads, scheduler, progress, log) -> ScoreResult:
    log = log or (lambda message: None)
    starts = list(range(0, source.count, chunk))
    if out is None:
        parts = dict(_compute(source, options, chunk, starts, threads, scheduler, progress))
        cols = {name: np.concatenate([parts[s][name] for s in starts]) for name in options.names()}
        summary = Summary(options.names())
        for s in starts:
            summary.add(parts[s])
        return ScoreResult(source.count, cols, None, summary, 0, len(starts))
    parts_dir = Path(str(out) + ".parts")
    manifest = {
        "input": source.identity,
        "options": asdict(options),
        "chunk": chunk,
        "count": source.count,
        "kind": source.kind,
    }
    key = hashlib.sha256(json.dumps(manifest, sort_keys=True, default=str).encode()).hexdigest()
    with OutputLock(parts_dir, notify=log, owner="fgrasp score"):
        done = _resume(parts_dir, key, manifest, starts, log)
        todo = [s for s in starts if s not in done]
        for start, columns_ in _compute(
            source, options, chunk, todo, threads, scheduler, progress, done_rows=len(done) * chunk
        ):
            atomic_save_npz(_part(parts_dir, start), columns_)
        summary = Summary(options.names())

        def parts_in_order() -> Iterator[dict[str, np.ndarray]]:
            for s in starts:
                part = read_npz(_part(parts_dir, s))
                if part is None:  # vanished or damaged since it was written: recompute
                    rows = source.read(s, min(s + chunk, source.count))
                    part = score_rows(source.kind, rows, source.geometry, options, threads)
                summary.add(part)
                yield part

        write_output(out, options.names(), parts_in_order())
    shutil.rmtree(parts_dir, ignore_errors=True)
    return ScoreResult(source.count, None, out, summary, len(done), len(todo))


def _part(parts_dir: Path, start: int) -> Path:
    return parts_dir / f"part-{start:012d}.npz"


def _resume(parts_dir: Path, key: str, manifest: dict, starts: list[int], log) -> set[int]:
    """The chunk starts whose parts an identical earlier run left; other parts are removed."""
    path = parts_dir / "manifest.json"
    old = None
    if path.exists():
        try:
            old = json.loads(path.read_text()).get("key")
        except (json.JSONDecodeError, OSError, AttributeError):
            old = None
    if old != key:
        stale = list(parts_dir.glob("part-*.npz"))
        if stale:
            log(f"discarding {len(stale)} parts of a run with other input or options")
        for p in stale:
            p.unlink(missing_ok=True)
        atomic_write_text(path, json.dumps({"key": key, **manifest}, indent=1, default=str))
        return set()
    done = {s for s in starts if _part(parts_dir, s).exists()}
    if done:
        log(f"resuming: {len(done)} of {len(starts)} chunks already scored")
    return done


def _compute(source: Source, options, chunk, starts, threads, scheduler, progress, done_rows=0):
    """(start, columns) of each chunk in ``starts``, locally or on a Dask cluster."""
    from fgrasp._progress import progress_bar

    bar = progress_bar(desc="fgrasp score", total=source.count, enabled=progress, unit="grasp")
    bar.update(done_rows)
    try:
        if scheduler is None:
            for start in starts:
                stop = min(start + chunk, source.count)
                rows = source.read(start, stop)
                yield start, score_rows(source.kind, rows, source.geometry, options, threads)
                bar.update(stop - start)
        else:
            from fgrasp.dask import score_on_cluster

            for start, columns in score_on_cluster(
                scheduler, source, options, chunk, starts, 1 if threads is None else threads
            ):
                yield start, columns
                bar.update(len(next(iter(columns.values()))))
    finally:
        bar.close()
