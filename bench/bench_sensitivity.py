"""Sensitivity on W' against 21 qhull evaluations per grasp, and the paper-scale IV-A/IV-B run.

    python bench/bench_sensitivity.py [--grasps N] [--threads T] [--paper-run]

Part 1 (same grasps, same run): S^20_{0.2,1} of grasps in W' = {Q_0.6 > 0.001} by
fgrasp.sensitivity (bisection, method "auto") against the baseline of 21 qhull evaluations per
grasp (fgrasp.quality at the 21 grid values, method "qhull"), checked equal.
Part 2 (--paper-run): `fgrasp reproduce --scale paper --only fig2_stability fig3_sensitivity`
into a fresh directory, timed end to end.
Part 3 (--min-friction): fgrasp.min_friction (bisection with certified predictions,
docs/algorithms/min-friction.md) against plain bisection with one force-closure core call per
round, both to tol 1e-6 on [0, 5], on the same random 3-contact grasps (from D(2), and those
force-closed below mu = 1.5); alternating, best of three; checked to agree within tol.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

import numpy as np

import fgrasp


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--grasps", type=int, default=1000)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--paper-run", action="store_true")
    p.add_argument("--min-friction", action="store_true")
    a = p.parse_args()
    print(
        f"machine {platform.processor() or platform.machine()}  cores {os.cpu_count()}  threads "
        f"{a.threads}"
    )

    c, n = fgrasp.sample_generic(60 * a.grasps, seed=11)
    q = fgrasp.quality(c, n, 0.6, threads=a.threads)
    keep = np.flatnonzero(q > 0.001)[: a.grasps]
    c, n = c[keep], n[keep]
    grid = fgrasp.friction_grid(0.2, 1.0, 20)

    t0 = time.perf_counter()
    q21 = fgrasp.quality(c, n, grid, method="qhull", threads=a.threads)
    t_base = time.perf_counter() - t0
    t0 = time.perf_counter()
    s = fgrasp.sensitivity(c, n, threads=a.threads)
    t_fast = time.perf_counter() - t0
    # The baseline's S from its 21 values (Definition 3.1 with m = 0, since W' is closed at 0.6
    # and may open below: take the first non-zero grid value).
    ref = fgrasp.sensitivity(c, n, algorithm="literal", method="qhull", threads=a.threads)
    print(
        f"W' grasps {len(c)}: 21 x qhull {1e6 * t_base / len(c):9.1f} us/grasp, "
        f"fgrasp.sensitivity {1e6 * t_fast / len(c):8.1f} us/grasp, "
        f"speed-up {t_base / t_fast:.0f}x, max |S - S_ref| {np.abs(s - ref).max():.1e}"
    )
    del q21

    if a.min_friction:
        bench_min_friction(a.grasps, a.threads)

    if a.paper_run:
        with tempfile.TemporaryDirectory() as out:
            from fgrasp.reproduce import reproduce

            t0 = time.perf_counter()
            reproduce(
                scale="paper",
                out=out,
                only=["fig2_stability", "fig3_sensitivity"],
                threads=a.threads,
                progress=False,
            )
            print(
                f"paper-scale fig2_stability + fig3_sensitivity (both normal conventions): "
                f"{time.perf_counter() - t0:.1f} s"
            )


def plain_bisection(c, n, mu_max: float, tol: float, threads: int) -> np.ndarray:
    """min_friction as plain bisection: one force-closure core call per round, halving in mu."""
    from fgrasp import _validate as v
    from fgrasp.options import QualityOptions
    from fgrasp.sensitivity import _per_grasp

    closed = fgrasp.force_closure(c, n, mu_max, threads=threads)
    at_zero = fgrasp.force_closure(c, n, 0.0, threads=threads)
    lo, hi = np.zeros(len(c)), np.full(len(c), mu_max)
    active = np.flatnonzero(closed & ~at_zero)
    while len(active):
        mid = 0.5 * (lo[active] + hi[active])
        g = v.grasp_batch(c[active], n[active])
        at = _per_grasp(g, mid, "force_closure", QualityOptions(), threads) > 0
        hi[active] = np.where(at, mid, hi[active])
        lo[active] = np.where(at, lo[active], mid)
        active = active[hi[active] - lo[active] > tol]
    out = np.where(closed, hi, np.inf)
    out[at_zero] = 0.0
    return out


def bench_min_friction(count: int, threads: int) -> None:
    rng = np.random.default_rng(5)
    d = rng.normal(size=(30 * count, 3, 3))
    c = d / np.linalg.norm(d, axis=2, keepdims=True) * rng.random((30 * count, 3, 1)) ** (1 / 3) * 2
    n = rng.normal(size=c.shape)
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    closed = np.flatnonzero(fgrasp.force_closure(c, n, 1.5, threads=threads))[:count]
    for name, (cc, nn) in {
        "D(2)": (c[:count], n[:count]),
        "closed < 1.5": (c[closed], n[closed]),
    }.items():
        t_plain = t_new = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            plain = plain_bisection(cc, nn, 5.0, 1e-6, threads)
            t_plain = min(t_plain, time.perf_counter() - t0)
            t0 = time.perf_counter()
            found = fgrasp.min_friction(cc, nn, mu_max=5.0, tol=1e-6, threads=threads)
            t_new = min(t_new, time.perf_counter() - t0)
        finite = np.isfinite(plain)
        assert np.array_equal(finite, np.isfinite(found))
        diff = np.abs(found[finite] - plain[finite]).max(initial=0.0)
        print(
            f"min_friction, {len(cc)} grasps {name} ({finite.sum()} closed at 5): plain bisection "
            f"{1e6 * t_plain / len(cc):.1f} us/grasp, with predictions {1e6 * t_new / len(cc):.1f}"
            f" us/grasp, {t_plain / t_new:.2f}x, max difference {diff:.1e}"
        )


if __name__ == "__main__":
    main()
