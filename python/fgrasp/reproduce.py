"""`fgrasp reproduce`: run the paper's experiments, cache them, write report.md and results.json."""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from fgrasp import _validate as v
from fgrasp._files import OutputLock, atomic_write_text
from fgrasp.experiments import EXPERIMENTS, by_name
from fgrasp.experiments.base import (
    SCALES,
    Context,
    Experiment,
    Result,
    cache_key,
    load_result,
    save_result,
)

__all__ = ["reproduce"]


def _order(only: list[str] | None) -> list[Experiment]:
    """The experiments to run, with what they require, in report order."""
    known = by_name()
    if not only:
        return list(EXPERIMENTS)
    unknown = [n for n in only if n not in known]
    if unknown:
        raise ValueError(f"only: unknown experiment {unknown[0]!r}; known: {', '.join(known)}")
    wanted: set[str] = set()
    stack = list(only)
    while stack:
        name = stack.pop()
        if name not in wanted:
            wanted.add(name)
            stack.extend(known[name].requires)
    return [e for e in EXPERIMENTS if e.name in wanted]


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    return x


def reproduce(
    *,
    scale: str = "quick",
    out: str | os.PathLike = "fgrasp-out",
    only: list[str] | None = None,
    seed: int = 0,
    threads: int | None = None,
    overrides: dict[str, dict] | None = None,
    progress: bool = True,
    log: Callable[[str], None] | None = None,
) -> Path:
    """Run the experiments, reusing cached results, and write ``out/report.md`` and
    ``out/results.json``. Returns the report's path.

    Parameters
    ----------
    scale : {"quick", "paper"}
        ``"paper"`` uses the paper's sample sizes; ``"quick"`` smaller ones that still draw
        every figure.
    out : path
        Output directory (figures in ``out/figures``, caches in ``out/cache``).
    only : list of str, optional
        Experiment names to run (their prerequisites run too).
    seed : int
        Base seed; every experiment derives its own seeds from it.
    threads : int, optional
        OpenMP threads (results do not depend on it).
    overrides : dict, optional
        ``{experiment: {parameter: value}}`` replacing parameters of the chosen scale (the
        cache key includes them), e.g. ``{"fig3_sensitivity": {"count": 50000}}``.
    progress : bool
        Show progress bars (on stderr, when it is a terminal).
    log : callable, optional
        Receives one-line notices (e.g. that another run holds ``out`` and this one waits).

    A damaged cache entry (truncated, empty, overwritten) is reported as a `CacheWarning` and
    recomputed. Runs into one ``out`` take turns: the second waits for the first's lock and then
    reads its results from the cache.
    """
    v.choice(scale, "scale", SCALES)
    seed = v.seed(seed)
    out = Path(out)
    plan = _order(only)
    params = {e.name: e.params(scale) for e in by_name().values()}
    for name, values in (overrides or {}).items():
        if name not in params:
            raise v.fail("overrides", "the name of an experiment", name)
        unknown = set(values) - set(params[name])
        if unknown:
            raise v.fail(
                "overrides",
                f"a parameter of {name} ({', '.join(params[name])})",
                sorted(unknown)[0],
            )
        for key, value in values.items():
            check_override(f"{name}.{key}", params[name][key], value)
        params[name] = {**params[name], **values}
    with OutputLock(out, log):
        return _run(plan, params, scale, out, seed, threads, progress)


def check_override(key: str, default, value) -> None:
    """An override must have the type of the parameter it replaces; counts stay >= 1.

    Raises ValueError naming ``key`` and the expected type.
    """
    if isinstance(default, bool):
        v.flag(value, key)
    elif isinstance(default, int):
        v.integer(value, key, 1)
    elif isinstance(default, float):
        v.real(value, key)
    elif isinstance(default, str):
        if not isinstance(value, str):
            raise v.fail(key, "a string", value)
    elif isinstance(default, list):
        if not isinstance(value, list):
            raise v.fail(key, "a list", value)
        if default and value:
            for i, item in enumerate(value):
                check_override(f"{key}[{i}]", default[0], item)
    elif isinstance(default, dict):
        if not isinstance(value, dict) or set(value) - set(default):
            raise v.fail(key, f"a mapping of some of {', '.join(default)}", value)
        for sub, item in value.items():
            check_override(f"{key}.{sub}", default[sub], item)


def _run(plan, params, scale, out: Path, seed: int, threads, progress) -> Path:
    results: dict[str, Result] = {}
    timings: dict[str, float] = {}
    ctx_holder: list[Context] = []

    def resolve(name: str) -> Result:
        if name in results:
            return results[name]
        exp = by_name()[name]
        key = cache_key(exp, params[name], seed)
        path = out / "cache" / f"{key}.npz"
        cached = load_result(path)
        if cached is None:
            ctx = ctx_holder[0]
            ctx._enter(key)
            t0 = time.perf_counter()
            cached = exp.run(params[name], ctx)
            timings[name] = time.perf_counter() - t0
            save_result(path, cached)
        results[name] = cached
        return cached

    ctx = Context(out, scale, seed, threads, resolve, progress)
    ctx_holder.append(ctx)
    sections = []
    for exp in plan:
        result = resolve(exp.name)
        body = exp.report(params[exp.name], result, ctx)
        took = (
            f" (computed in {timings[exp.name]:.1f} s)"
            if exp.name in timings
            else " (from the cache)"
        )
        sections.append(f"## {exp.title}\n\n*Experiment `{exp.name}`{took}.*\n\n{body}\n")

    header = (
        "# fgrasp reproduction report\n\n"
        '"Friction Coefficients and Grasp Synthesis" (Hang, Pokorny, Kragic, IROS 2013), '
        f"reproduced with fgrasp at scale `{scale}`, seed {seed}. Every number here was measured "
        "by this run; the paper's values stand beside ours, and where they differ the text says "
        "why. Nothing is tuned to match.\n\n"
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}; "
        f"threads: {threads or 'all'}.\n"
    )
    atomic_write_text(out / "report.md", header + "\n" + "\n".join(sections))
    doc = {
        "scale": scale,
        "seed": seed,
        "experiments": {
            e.name: {"params": params[e.name], "results": _jsonable(results[e.name].numbers)}
            for e in plan
        },
    }
    atomic_write_text(out / "results.json", json.dumps(doc, indent=1))
    return out / "report.md"
