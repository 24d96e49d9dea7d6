"""The machinery of `fgrasp reproduce`: experiments, their parameters, caching and progress.

An experiment is a value: a name, parameters per scale, a `run` that computes results from the
parameters, and a `report` that turns results into a markdown section with figures. Results are
cached on disk under a hash of (name, parameters, seed, CACHE_VERSION), written atomically, so a
killed run resumes where it stopped and changed parameters invalidate the cache. Long
experiments cache their own steps too (`Context.step`), so they resume mid-way.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fgrasp._files import CacheWarning, atomic_save_npz, read_npz
from fgrasp._progress import progress_bar

# Bump when a change to the code changes what an unchanged parameter set computes.
CACHE_VERSION = 2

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


def save_result(path: Path, result: Result) -> None:
    arrays = dict(result.arrays)
    arrays["__numbers__"] = np.array(json.dumps(result.numbers))
    atomic_save_npz(path, arrays)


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
        atomic_save_npz(path, arrays)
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
