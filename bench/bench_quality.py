"""Time fgrasp.quality against a scipy ConvexHull loop on the same seeded grasps, in one run.

    python bench/bench_quality.py [--grasps N] [--mu MU] [--threads T] [--seed S] [--method M]
                                  [--mix random|force-closed|not-force-closed|signed]
                                  [--want quality|signed]

The baseline is what Dex-Net-style Python code pays: one scipy.spatial.ConvexHull (qhull "Qt",
scipy adds "Qx" in 6-D) per grasp. It gets the wrench points precomputed outside its timer, so
only the hull and the min over facet offsets are timed. Prints us/grasp for both and the ratio.
The mix "signed" is the not-force-closed grasps with --want signed (the default want for every
other mix is signed too, as before; --want quality times Q, which the fast path can stop early for).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from scipy.spatial import ConvexHull

import fgrasp


def scipy_loop(wrench_sets: list[np.ndarray]) -> np.ndarray:
    return np.array(
        [np.min(-ConvexHull(w, qhull_options="Qt").equations[:, -1]) for w in wrench_sets]
    )


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--grasps", type=int, default=1000)
    p.add_argument("--mu", type=float, default=0.6)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--method", default="qhull", choices=["auto", "qhull", "fast"])
    p.add_argument(
        "--mix", default="random", choices=["random", "force-closed", "not-force-closed", "signed"]
    )
    p.add_argument("--want", default="signed", choices=["quality", "signed"])
    a = p.parse_args()
    signed = a.want == "signed" or a.mix == "signed"

    # Draw enough grasps for the requested mix, filtered with the qhull reference.
    c, n = fgrasp.sample_generic(a.grasps if a.mix == "random" else 60 * a.grasps, seed=a.seed)
    if a.mix != "random":
        fc = fgrasp.force_closure(c, n, a.mu, method="qhull")
        keep = fc if a.mix == "force-closed" else ~fc  # "signed": the not-force-closed ones
        c, n = c[keep][: a.grasps], n[keep][: a.grasps]
    count = len(c)
    wrench_sets = [fgrasp.wrenches(c[i], n[i], a.mu) for i in range(count)]

    t0 = time.perf_counter()
    ref = scipy_loop(wrench_sets)
    t_scipy = time.perf_counter() - t0
    t0 = time.perf_counter()
    ours = fgrasp.quality(c, n, a.mu, signed=signed, method=a.method, threads=a.threads)
    t_ours = time.perf_counter() - t0

    band = fgrasp.QUALITY_REL_TOL * np.array(
        [max(1.0, np.linalg.norm(w, axis=1).max()) for w in wrench_sets]
    )
    ref = np.where(np.abs(ref) <= band, 0.0, ref)
    err = np.abs(ours - (ref if signed else np.maximum(ref, 0.0))).max()
    print(
        f"machine {platform.processor() or platform.machine()}  cores {os.cpu_count()}  "
        f"grasps {count} ({a.mix}, {'signed' if signed else 'quality'})  mu {a.mu}  seed {a.seed}"
    )
    print(f"scipy ConvexHull loop      {1e6 * t_scipy / count:9.2f} us/grasp")
    print(f"fgrasp.quality {a.method:6s} t={a.threads} {1e6 * t_ours / count:9.2f} us/grasp")
    print(f"speed-up {t_scipy / t_ours:.1f}x   max |Q^ - scipy| {err:.1e}")


if __name__ == "__main__":
    main()
