"""Soft-contact Q of force-closed grasps: fgrasp.quality against a scipy ConvexHull loop, one run.

    python bench/bench_soft.py [--grasps N] [--contacts M] [--model decoupled|elliptic]
                               [--torsion G] [--mu MU] [--edges L] [--threads T] [--seed S]

Grasps: M contacts from D(2) (`sample_generic`, seed S), kept where the qhull reference calls
them force-closed with soft contacts (gamma = G, fixed). The baseline gets the same wrench points
(`fgrasp.wrenches`, precomputed outside its timer) and times one `ConvexHull(w, "Qt")` and the
min over facet offsets per grasp; fgrasp's time includes the Python call and building the
wrenches. Prints us/grasp for both, the ratio and the largest difference.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from scipy.spatial import ConvexHull

import fgrasp


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--grasps", type=int, default=300)
    p.add_argument("--contacts", type=int, default=2)
    p.add_argument("--model", default="decoupled", choices=["decoupled", "elliptic"])
    p.add_argument("--torsion", type=float, default=0.1)
    p.add_argument("--mu", type=float, default=0.6)
    p.add_argument("--edges", type=int, default=8)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    model = dict(contact="soft", soft_model=a.model, torsion=a.torsion, edges=a.edges)

    c, n = fgrasp.sample_generic(80 * a.grasps, contacts=a.contacts, seed=a.seed)
    keep = fgrasp.force_closure(c, n, a.mu, method="qhull", **model)
    c, n = c[keep][: a.grasps], n[keep][: a.grasps]
    count = len(c)
    wrench_sets = [fgrasp.wrenches(c[i], n[i], a.mu, **model) for i in range(count)]

    t0 = time.perf_counter()
    ref = np.array(
        [np.min(-ConvexHull(w, qhull_options="Qt").equations[:, -1]) for w in wrench_sets]
    )
    t_scipy = time.perf_counter() - t0
    t0 = time.perf_counter()
    ours = fgrasp.quality(c, n, a.mu, threads=a.threads, **model)
    t_ours = time.perf_counter() - t0

    print(
        f"machine {platform.processor() or platform.machine()}  cores {os.cpu_count()}  "
        f"grasps {count} force-closed, {a.contacts} soft contacts ({a.model}, gamma "
        f"{a.torsion}), l {a.edges}, {len(wrench_sets[0])} wrenches, mu {a.mu}, seed {a.seed}"
    )
    print(f"scipy ConvexHull loop      {1e6 * t_scipy / count:9.2f} us/grasp")
    print(f"fgrasp.quality auto t={a.threads}  {1e6 * t_ours / count:9.2f} us/grasp")
    print(f"speed-up {t_scipy / t_ours:.1f}x   max |Q - scipy| {np.abs(ours - ref).max():.1e}")


if __name__ == "__main__":
    main()
