"""Time the Fig. 10 experiment (Sec. IV-E): Algorithm 1 on the bottle and the box.

    python bench/bench_synthesis.py [--runs 10] [--N 50] [--M 40] [--plain-steps 200]
                                    [--threads T] [--sample-steps 3] [--skip-run]

1. End to end: the experiment exactly as ``fgrasp reproduce --scale paper --only
   fig10_algorithm1`` runs it (fresh output directory, so nothing is cached), at the paper's
   sizes by default: 2 surfaces x 10 runs x 120 grasps (all triples of 10 area-uniform
   contacts) x N = 50 friction values x M = 40 steps, each step evaluating 7 points per grasp
   (the grasp and its 6 forward-difference neighbours): 33.6 M quality evaluations for
   Algorithm 1, and 3.36 M for the 200-step baseline.
2. Per evaluation, in the same process on the same stencils (the iterates that start
   ``--sample-steps`` stages of one Algorithm 1 run per surface, spread over the friction
   schedule): ``method="qhull"`` (the reference path alone), the fast path with every grasp on
   its own (``similar=1``), and the fast path as the ascent calls it (``similar=7``: each
   stencil warm-started from its centre). The qhull-only cost of the paper-scale experiment is
   this per-evaluation cost times the evaluation count: an extrapolation, printed as one.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from fgrasp import synthesis as sy
from fgrasp.surfaces import SURFACES, all_triples

SURFACE_NAMES = ("bottle", "box")


def _cpu() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return platform.processor() or platform.machine()


def _grasps(name: str, run: int, contacts: int) -> np.ndarray:
    uv, _, _ = SURFACES[name].sample(contacts, seed=1000 * run + 7)
    return uv[all_triples(contacts)]


def _per_eval(surface, x: np.ndarray, mus: np.ndarray, threads, sample_steps: int) -> dict:
    """Seconds per evaluation of F_mu on the stencils of a few Alg. 1 iterates, per variant."""
    picks = np.linspace(0, len(mus) - 1, sample_steps).round().astype(int)
    variants = {
        "qhull": dict(method="qhull"),
        "auto, alone": dict(method="auto"),
        "auto, similar=7": dict(method="auto", similar=7),
    }
    total = dict.fromkeys(variants, 0.0)
    count = 0
    for i in picks:
        pts, _ = sy._stencil(x[i], sy.FD_STEP, "forward")
        pts = pts.reshape(-1, *x.shape[2:])
        values = {}
        for name, kw in variants.items():
            t0 = time.perf_counter()
            values[name] = sy.F_mu(surface, pts, float(mus[i]), threads=threads, **kw)
            total[name] += time.perf_counter() - t0
        assert np.abs(values["auto, similar=7"] - values["auto, alone"]).max() <= 1e-9
        assert np.abs(values["qhull"] - values["auto, alone"]).max() <= 1e-9
        count += len(pts)
    return {k: v / count for k, v in total.items()}


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--N", type=int, default=50)
    p.add_argument("--M", type=int, default=40)
    p.add_argument("--plain-steps", type=int, default=200)
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--sample-steps", type=int, default=3)
    p.add_argument("--skip-run", action="store_true", help="only the per-evaluation comparison")
    a = p.parse_args()

    threads = a.threads or os.cpu_count()
    grasps = len(all_triples(10))
    evals = 2 * a.runs * grasps * 7 * (a.N * a.M + a.plain_steps)
    print(f"machine {_cpu()}  nproc {os.cpu_count()}  threads {threads}")
    if not a.skip_run:
        from fgrasp.reproduce import reproduce

        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            reproduce(
                scale="paper",
                only=["fig10_algorithm1"],
                out=out,
                threads=a.threads,
                progress=False,
                overrides={
                    "fig10_algorithm1": {
                        "runs": a.runs,
                        "N": a.N,
                        "M": a.M,
                        "plain_steps": a.plain_steps,
                    }
                },
            )
            wall = time.perf_counter() - t0
            numbers = json.loads((Path(out) / "results.json").read_text())
        r = numbers["experiments"]["fig10_algorithm1"]["results"]
        print(
            f"Fig. 10 end to end: {a.runs} runs per surface, N {a.N}, M {a.M}, baseline "
            f"{a.plain_steps} steps: "
            f"{evals / 1e6:.2f} M evaluations in {wall:.1f} s = {wall / 60:.2f} min "
            f"({1e6 * wall / evals:.2f} us per evaluation, everything included)"
        )
        for name in SURFACE_NAMES:
            d = r[name]
            print(
                f"  {name:7s} % stable at mu = 0.2, mean over runs: random "
                f"{d['random']['mean']:.1f}  "
                f"plain {d['plain']['mean']:.1f}  Alg. 1 {d['alg1']['mean']:.1f}"
            )
    paper_evals = 2 * 10 * 120 * 7 * (50 * 40 + 200)
    mus = sy.friction_schedule(1.0, 0.2, a.N)
    per = []
    for name in SURFACE_NAMES:
        s = SURFACES[name]
        x = _grasps(name, 0, 10)
        _, traj = sy.algorithm1(s, x, N=a.N, M=a.M, threads=threads, return_trajectory=True)
        per.append(_per_eval(s, traj[: -1 : max(a.M, 1)][: a.N], mus, threads, a.sample_steps))
    for variant in per[0]:
        cost = float(np.mean([d[variant] for d in per]))
        print(
            f"per evaluation on Alg. 1 stencils, {variant:16s} {1e6 * cost:8.2f} us -> paper-scale "
            f"Fig. 10 "
            f"({paper_evals / 1e6:.1f} M evaluations): {cost * paper_evals:8.0f} s = "
            f"{cost * paper_evals / 60:.1f} "
            f"min (extrapolated)"
        )


if __name__ == "__main__":
    main()
