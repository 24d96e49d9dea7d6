"""Sensitivity on W' against 21 qhull evaluations per grasp, and the paper-scale IV-A/IV-B run.

    python bench/bench_sensitivity.py [--grasps N] [--threads T] [--paper-run]

Part 1 (same grasps, same run): S^20_{0.2,1} of grasps in W' = {Q_0.6 > 0.001} by
fgrasp.sensitivity (bisection, method "auto") against the baseline of 21 qhull evaluations per
grasp (fgrasp.quality at the 21 grid values, method "qhull"), checked equal.
Part 2 (--paper-run): `fgrasp reproduce --scale paper --only fig2_stability fig3_sensitivity`
into a fresh directory, timed end to end.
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


if __name__ == "__main__":
    main()
