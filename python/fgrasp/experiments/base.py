"""The machinery of `fgrasp reproduce`: experiments, their parameters, caching and progress.

An experiment is a value: a name, parameters per scale, a `run` that computes results from the
parameters, and a `report` that turns results into a markdown section with figures. Results are
cached on disk under a hash of (name, parameters, seed, CACHE_VERSION), written atomically, so a
killed run resumes where it stopped and changed parameters invalidate the cache. Long
experiments cache their own steps too (`Context.step`), so they resume mid-way.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import tempfile
import warnings
import zipfile
import zlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fgrasp._progress import progress_bar

# Bump when a change to the code changes what an unchanged parameter set computes.
CACHE_VERSION = 2

# What reading a truncated, emptied or overwritten .npz can raise.
_DAMAGED = (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error)


class CacheWarning(UserWarning):
    """A cache entry of `fgrasp reproduce` was damaged and is recomputed."""


SCALES = ("quick", "paper")


@dataclass
class Result:
    """What an experiment computed: JSON numbers for results.json and arrays kept in the cache."""

    numbers: dict[str, Any]
    arrays: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True)
class Experiment:
    """One experiment of the paper.

    ``params(scale)`` gives its JSON-able parameters; ``run(params, ctx)`` computes a `Result`;
    ``report(params, result, ctx)`` returns a markdown section and writes its figures with
    ``ctx.figure(name)``. ``requires`` names experiments whose results ``run`` reads through
    ``ctx.result(name)``.
    """

    name: str
    title: str
    params: Callable[[str], dict]
    run: Callable[[dict, Context], Result]
    report: Callable[[dict, Result, Context], str]
    requires: tuple[str, ...] = ()


def _digest(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:16]


def _atomic_save_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_result(path: Path, result: Result) -> None:
    arrays = dict(result.arrays)
    arrays["__numbers__"] = np.array(json.dumps(result.numbers))
    _atomic_save_npz(path, arrays)


def read_npz(path: Path) -> dict[str, np.ndarray] | None:
    """The arrays of a cache file; None if there is none, and None with a `CacheWarning` if it
    is damaged (truncated, empty, not an npz): the caller then recomputes and overwrites it."""
    if not path.exists():
        return None
    try:
        with open(path, "rb") as f, np.load(f, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except _DAMAGED as e:
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        warnings.warn(
            f"cache entry {path} is damaged ({reason}); recomputing it", CacheWarning, stacklevel=2
        )
        return None


def load_result(path: Path) -> Result | None:
    arrays = read_npz(path)
    if arrays is None:
        return None
    try:
        numbers = json.loads(str(arrays.pop("__numbers__")))
    except (KeyError, ValueError):
        warnings.warn(
            f"cache entry {path} has no readable numbers; recomputing it",
            CacheWarning,
            stacklevel=2,
        )
        return None
    return Result(numbers, arrays)


class OutputLock:
    """An exclusive lock on an output directory, so that two runs into it do not both compute.

    The second run waits for the first (saying so once, through ``notify``) and then finds its
    results in the cache. The lock is an ``flock`` on ``OUT/.lock``, released when the process
    ends, however it ends.
    """

    def __init__(self, out: Path, notify: Callable[[str], None] | None = None) -> None:
        self.path = Path(out) / ".lock"
        self.notify = notify
        self._fd: int | None = None

    def __enter__(self) -> OutputLock:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as e:
            raise ValueError(
                f"out: cannot create the lock file {self.path} ({e.strerror})"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "another process"
            if self.notify:
                self.notify(f"{self.path.parent} is in use by {holder}; waiting for it to finish")
            fcntl.flock(fd, fcntl.LOCK_EX)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"fgrasp reproduce (pid {os.getpid()})".encode(), 0)
        self._fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing releases the flock
            self._fd = None


class Context:
    """What an experiment sees of the run: where to write, seeds, threads, progress, caches."""

    def __init__(
        self,
        out: Path,
        scale: str,
        seed: int,
        threads: int | None,
        resolve: Callable[[str], Result],
        progress: bool = True,
    ):
        self.out = Path(out)
        self.scale = scale
        self.seed = seed
        self.threads = threads
        self.figures = self.out / "figures"
        self.cache = self.out / "cache"
        self._resolve = resolve
        self._progress = progress
        self._step_dir: Path | None = None

    # -- results of other experiments -------------------------------------------------------
    def result(self, name: str) -> Result:
        """The result of experiment ``name`` (run, or loaded from the cache)."""
        return self._resolve(name)

    # -- step caching -----------------------------------------------------------------------
    def _enter(self, key: str) -> None:
        self._step_dir = self.cache / key

    def step(self, key: str, fn: Callable[[], dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
        """Run ``fn`` once: its arrays are cached under ``key`` within the running experiment."""
        assert self._step_dir is not None, "step() is only valid inside an experiment's run"
        path = self._step_dir / f"{key}.npz"
        cached = read_npz(path)
        if cached is not None:
            return cached
        arrays = fn()
        _atomic_save_npz(path, arrays)
        return arrays

    # -- output -----------------------------------------------------------------------------
    def figure(self, name: str) -> Path:
        """Path for a figure PNG; the report links it as ``figures/<name>.png``."""
        self.figures.mkdir(parents=True, exist_ok=True)
        return self.figures / f"{name}.png"

    def progress(self, iterable: Iterable, *, desc: str, total: int | None = None):
        """A progress bar over ``iterable`` (tqdm on stderr; hidden when stderr is no terminal)."""
        return progress_bar(iterable, desc=desc, total=total, enabled=self._progress)

    def workers(self) -> int:
        """How many independent chains `run_chains` runs at once: the run's thread count."""
        return self.threads or os.cpu_count() or 1

    def run_chains(self, chains: list[list[Callable[[int | None], None]]], *, desc: str) -> None:
        """Run independent chains of steps, each in order, `workers` chains at a time.

        A step is called with the thread count its core calls should use: 1 when chains run
        side by side (each on its own core, so Python's share of one chain overlaps the core
        calls of another), the run's ``threads`` otherwise. One progress bar counts the steps.
        Steps should cache themselves (`step`): on Ctrl-C the running steps finish and are
        kept, the others are dropped, and KeyboardInterrupt is raised again.
        """
        import threading
        from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait

        workers = min(self.workers(), len(chains))
        threads = 1 if workers > 1 else self.threads
        bar = self.progress(range(sum(len(c) for c in chains)), desc=desc)
        lock, stop = threading.Lock(), threading.Event()

        def run(chain):
            for step in chain:
                if stop.is_set():
                    return
                step(threads)
                with lock:
                    bar.update(1)

        try:
            if workers <= 1:
                for chain in chains:
                    run(chain)
                return
            with ThreadPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(run, chain) for chain in chains]
                try:
                    done, _ = wait(futures, return_when=FIRST_EXCEPTION)
                    for f in done:
                        f.result()  # the first error, if any
                finally:
                    stop.set()
                    for f in futures:
                        f.cancel()
        finally:
            bar.close()

    def subseed(self, *parts: Any) -> int:
        """A seed derived from the run's seed and ``parts``, stable across runs and machines."""
        return int(_digest([self.seed, *parts]), 16) % (2**63)


def cache_key(experiment: Experiment, params: dict, seed: int) -> str:
    return f"{experiment.name}-{_digest([experiment.name, params, seed, CACHE_VERSION])}"
