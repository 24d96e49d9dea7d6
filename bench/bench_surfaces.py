"""Time the surface statistics of Sec. IV-C (Fig. 6) end to end, at paper scale by default.

    python bench/bench_surfaces.py [--count 100] [--threads 2 1] [--method auto] [--seed 0]

For each of the four surfaces of Fig. 5: sample ``count`` area-uniform contacts and evaluate
Q_0.6 and S^20_{0.2,1} of all C(count, 3) triples (161 700 for 100) with
``fgrasp.surfaces.evaluate_triples``. Prints seconds per surface, split into Q_0.6 and S, and
the total, for each thread count. The issue's target: the four surfaces in under 3 minutes on a
2-core machine.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time

import numpy as np

import fgrasp
from fgrasp import surfaces as fs


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--count", type=int, default=100)
    p.add_argument("--threads", type=int, nargs="+", default=[2, 1])
    p.add_argument("--method", default="auto", choices=["auto", "qhull", "fast"])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--chunk", type=int, default=20_000)
    a = p.parse_args()

    triples = math.comb(a.count, 3)
    print(
        f"machine {platform.processor() or platform.machine()}  cores {os.cpu_count()}  "
        f"fgrasp {fgrasp.__version__}  method {a.method}  contacts {a.count}  "
        f"triples/surface {triples}  seed {a.seed}"
    )
    reference = {}
    for threads in a.threads:
        total = 0.0
        for name, surface in fs.SURFACES.items():
            t0 = time.perf_counter()
            q_only = fs.evaluate_triples(
                surface,
                a.count,
                seed=a.seed,
                with_sensitivity=False,
                chunk=a.chunk,
                method=a.method,
                threads=threads,
            )
            t_q = time.perf_counter() - t0
            t0 = time.perf_counter()
            r = fs.evaluate_triples(
                surface, a.count, seed=a.seed, chunk=a.chunk, method=a.method, threads=threads
            )
            t_all = time.perf_counter() - t0
            total += t_all
            if name in reference:  # results do not depend on the thread count
                assert np.array_equal(reference[name][0], r.q) and np.array_equal(
                    reference[name][1], r.s
                )
            reference[name] = (r.q, r.s)
            assert np.array_equal(q_only.q, r.q)
            print(
                f"threads {threads}  {name:13s} sample + Q_0.6 {t_q:7.2f} s   sample + Q_0.6 + S "
                f"{t_all:7.2f} s   "
                f"force-closed {100 * np.mean(r.q > 0):5.1f} %"
            )
        print(
            f"threads {threads}  four surfaces, sample + Q_0.6 + S, end to end: {total:.1f} s "
            f"({4 * triples} triples, {1e6 * total / (4 * triples):.1f} us/triple)"
        )


if __name__ == "__main__":
    main()
