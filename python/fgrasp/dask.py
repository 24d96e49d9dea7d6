"""fgrasp on Dask: the batch functions on dask arrays, and `fgrasp score` on a cluster.

dask and distributed are optional dependencies, imported when a function here is called. Dask
workers start OpenMP with one thread; every function here takes ``threads`` and passes it to the
core explicitly (default 1: one thread per task, as many tasks as the workers have threads).
Results do not depend on chunking, threads or workers: the core's answer for a grasp is the same
whatever else is in its batch.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

__all__ = [
    "quality",
    "force_closure",
    "sensitivity",
    "phi",
    "min_friction",
    "map_grasps",
    "connect",
    "score_on_cluster",
]


def _da():
    try:
        import dask.array as da
    except ImportError:
        raise ImportError("fgrasp.dask needs dask: pip install 'dask[array]' distributed") from None
    return da


def map_grasps(func, contacts, normals, *, per_grasp: tuple[int, ...] = (), **kwargs):
    """``func(contacts_block, normals_block, **kwargs)`` on each block of grasps of dask arrays
    ``(N, m, 3)`` chunked along the grasps only; the result is a dask array ``(N, *per_grasp)``.

    The contact and coordinate axes are merged into one chunk (a block holds whole grasps).
    """
    da = _da()
    c = da.asarray(contacts)
    n = da.asarray(normals)
    if c.ndim != 3 or c.shape[2] != 3 or n.shape != c.shape:
        from fgrasp import _validate as v

        raise v.fail("contacts", "dask arrays of shape (N, m, 3) with normals alike", c.shape)
    c = c.rechunk({1: -1, 2: -1})
    n = n.rechunk(c.chunks)

    def block(cb, nb):
        return np.asarray(func(cb, nb, **kwargs), dtype=float).reshape((len(cb),) + per_grasp)

    new_axis = list(range(1, 1 + len(per_grasp))) if per_grasp else None
    chunks = (c.chunks[0],) + tuple((k,) for k in per_grasp)
    return da.map_blocks(
        block,
        c,
        n,
        dtype=float,
        chunks=chunks,
        drop_axis=[1, 2],
        new_axis=new_axis,
        meta=np.empty((0,) + per_grasp),
    )


def quality(contacts, normals, mu, *, threads: int = 1, **kwargs):
    """`fgrasp.quality` on dask arrays: ``(N,)`` for one ``mu``, ``(N, K)`` for K of them."""
    import fgrasp

    mus = np.atleast_1d(np.asarray(mu, dtype=float))
    per = () if np.ndim(mu) == 0 else (len(mus),)
    return map_grasps(
        fgrasp.quality, contacts, normals, per_grasp=per, mu=mu, threads=threads, **kwargs
    )


def force_closure(contacts, normals, mu, *, threads: int = 1, **kwargs):
    """`fgrasp.force_closure` on dask arrays, as floats 1.0 / 0.0 (``> 0`` gives booleans)."""
    import fgrasp

    per = () if np.ndim(mu) == 0 else (len(np.atleast_1d(mu)),)
    return map_grasps(
        fgrasp.force_closure, contacts, normals, per_grasp=per, mu=mu, threads=threads, **kwargs
    )


def sensitivity(contacts, normals, *args, threads: int = 1, **kwargs):
    """`fgrasp.sensitivity` on dask arrays, ``(N,)``."""
    import fgrasp

    return map_grasps(
        lambda c, n, **kw: fgrasp.sensitivity(c, n, *args, **kw),
        contacts,
        normals,
        threads=threads,
        **kwargs,
    )


def phi(contacts, normals, *args, threads: int = 1, **kwargs):
    """`fgrasp.phi` on dask arrays, ``(N,)``."""
    import fgrasp

    return map_grasps(
        lambda c, n, **kw: fgrasp.phi(c, n, *args, **kw),
        contacts,
        normals,
        threads=threads,
        **kwargs,
    )


def min_friction(contacts, normals, *, threads: int = 1, **kwargs):
    """`fgrasp.min_friction` on dask arrays, ``(N,)``."""
    import fgrasp

    return map_grasps(fgrasp.min_friction, contacts, normals, threads=threads, **kwargs)


def connect(scheduler: Any):
    """A distributed Client for ``scheduler``: a Client (returned as is), ``"local:N"`` (a
    LocalCluster of N worker processes with one thread each) or a scheduler address.

    Returns ``(client, owned)``: ``owned`` says the caller must close the client and its
    cluster.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError("--scheduler needs distributed: pip install distributed") from None
    if isinstance(scheduler, Client):
        return scheduler, False
    if not isinstance(scheduler, str) or not scheduler:
        from fgrasp import _validate as v

        raise v.fail("scheduler", 'a Dask scheduler address or "local:N"', scheduler)
    if scheduler.startswith("local:"):
        try:
            workers = int(scheduler[6:])
        except ValueError:
            workers = 0
        if workers < 1:
            raise ValueError(f'scheduler: expected "local:N" with N >= 1, got {scheduler!r}')
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=50,
        )
        return Client(cluster), True
    try:
        return Client(scheduler, timeout="10s"), True
    except OSError as e:
        raise ValueError(f"scheduler: cannot reach {scheduler} ({e})") from None


def score_on_cluster(
    scheduler: Any, source, options, chunk: int, starts: list[int], threads: int
) -> Iterator[tuple[int, dict[str, np.ndarray]]]:
    """(start, columns) of each chunk of ``source`` in ``starts``, scored on a Dask cluster.

    The geometry (a mesh, a surface) goes to every worker once (``scatter(broadcast=True)``);
    rows travel with their task, at most two tasks per worker thread in flight, so the client's
    memory stays bounded. Each chunk's result comes back once, through its future, however often
    Dask reruns the task after a worker dies; the caller writes it.
    """
    from distributed import as_completed

    from fgrasp.scoring.pipeline import score_rows

    client, owned = connect(scheduler)
    try:
        geometry = source.geometry
        if geometry is not None:
            geometry = client.scatter({"geometry": geometry}, broadcast=True)["geometry"]
        slots = max(2, 2 * sum(client.nthreads().values()))
        pending = iter(starts)
        running = as_completed()
        keys: dict[Any, int] = {}

        def submit() -> bool:
            start = next(pending, None)
            if start is None:
                return False
            stop = min(start + chunk, source.count)
            rows = source.read(start, stop)
            future = client.submit(
                score_rows,
                source.kind,
                rows,
                geometry,
                options,
                threads,
                key=f"fgrasp-score-{start}-{stop}-{id(running)}",
                retries=3,
                pure=False,
            )
            keys[future.key] = start
            running.add(future)
            return True

        for _ in range(slots):
            if not submit():
                break
        for future in running:
            columns = future.result()
            start = keys.pop(future.key)
            future.release()
            yield start, columns
            submit()
    finally:
        if owned:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()
