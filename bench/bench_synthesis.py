"""Time the Fig. 10 experiment (Sec. IV-E): Algorithm 1 on the bottle and the box.

    python bench/bench_synthesis.py [--runs 10] [--N 50] [--M 40] [--plain-steps 200]
                                    [--threads T] [--method auto] [--sample-steps 3]

Paper scale (the defaults): 2 surfaces x 10 runs x 120 grasps (all triples of 10 area-uniform
contacts) x N = 50 friction values x M = 40 steps; each step evaluates 7 points per grasp
(the grasp and its 6 forward-difference neighbours; 13 with --scheme central), in one core
call per surface and step: 2 x 10 x 120 x 7 x 2000 = 33.6 M quality evaluations.  The plain baseline (200 steps of
F_0.2) is timed separately (``--plain-steps 0`` skips it).

The qhull-only cost is not run end to end: the per-evaluation cost of ``method="qhull"`` is
measured on the actual stencil batches of ``--sample-steps`` steps of Algorithm 1 spread over
the friction schedule (and the same for the selected ``--method``), and multiplied by the
evaluation count.  That is an extrapolation and is printed as one.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import time

import numpy as np

import fgrasp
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


def _stable(surface, uv, mu, threads) -> float:
    fc = fgrasp.force_closure(surface.point(uv), surface.normal(uv), mu, center=surface.center_of_mass,
                              tangents=surface.cone_tangent(uv), threads=threads)
    return 100.0 * float(np.mean(fc))


def _per_eval(surface, x: np.ndarray, mus: np.ndarray, method: str, threads, sample_steps: int,
              scheme: str) -> float:
    """Seconds per evaluation of F_mu on the stencils of a few Alg. 1 iterates, with ``method``."""
    picks = np.linspace(0, len(mus) - 1, sample_steps).round().astype(int)
    total, count = 0.0, 0
    for i in picks:
        pts, _ = sy._stencil(x[i], sy.FD_STEP, scheme)
        pts = pts.reshape(-1, *x.shape[2:])
        t0 = time.perf_counter()
        sy.F_mu(surface, pts, float(mus[i]), method=method, threads=threads)
        total += time.perf_counter() - t0
        count += len(pts)
    return total / count


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--contacts", type=int, default=10)
    p.add_argument("--N", type=int, default=50)
    p.add_argument("--M", type=int, default=40)
    p.add_argument("--plain-steps", type=int, default=200)
    p.add_argument("--delta", type=float, default=0.05)
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--method", default="auto", choices=["auto", "qhull", "fast"])
    p.add_argument("--sample-steps", type=int, default=3)
    p.add_argument("--scheme", default="forward", choices=["forward", "central"])
    a = p.parse_args()

    threads = a.threads or os.cpu_count()
    grasps = len(all_triples(a.contacts))
    points = 1 + (4 if a.scheme == "central" else 2) * 3
    mus = sy.friction_schedule(1.0, 0.2, a.N)
    print(f"machine {_cpu()}  nproc {os.cpu_count()}  threads {threads}  method {a.method}")
    print(f"Algorithm 1: {len(SURFACE_NAMES)} surfaces x {a.runs} runs x {grasps} grasps x N {a.N} x M {a.M} "
          f"steps x {points} points = {len(SURFACE_NAMES) * a.runs * grasps * a.N * a.M * points / 1e6:.1f} M evaluations")
    t_alg = t_plain = 0.0
    shares: dict = {n: {"random": [], "alg1": [], "plain": []} for n in SURFACE_NAMES}
    sample = {}
    for name in SURFACE_NAMES:
        s = SURFACES[name]
        for run in range(a.runs):
            x = _grasps(name, run, a.contacts)
            shares[name]["random"].append(_stable(s, x, 0.2, threads))
            t0 = time.perf_counter()
            end, traj = sy.algorithm1(s, x, N=a.N, M=a.M, delta=a.delta, method=a.method, threads=threads,
                                      scheme=a.scheme, return_trajectory=True)
            t_alg += time.perf_counter() - t0
            shares[name]["alg1"].append(_stable(s, end, 0.2, threads))
            if run == 0:
                sample[name] = (traj[:-1:max(a.M, 1)][: a.N], mus)  # the iterate starting each stage
            if a.plain_steps:
                t0 = time.perf_counter()
                end = sy.ascend(s, x, 0.2, steps=a.plain_steps, delta=a.delta, method=a.method, threads=threads,
                                scheme=a.scheme)
                t_plain += time.perf_counter() - t0
                shares[name]["plain"].append(_stable(s, end, 0.2, threads))
        print(f"{name:7s} % stable at mu = 0.2: random {np.mean(shares[name]['random']):.1f}  "
              f"Alg. 1 {np.min(shares[name]['alg1']):.1f}-{np.max(shares[name]['alg1']):.1f} "
              f"(mean {np.mean(shares[name]['alg1']):.1f})" +
              (f"  plain {np.min(shares[name]['plain']):.1f}-{np.max(shares[name]['plain']):.1f} "
               f"(mean {np.mean(shares[name]['plain']):.1f})" if a.plain_steps else ""))
    evals = len(SURFACE_NAMES) * a.runs * grasps * a.N * a.M * points
    print(f"Algorithm 1 wall time      {t_alg:8.1f} s   ({1e6 * t_alg / evals:.2f} us/evaluation)")
    if a.plain_steps:
        pe = len(SURFACE_NAMES) * a.runs * grasps * a.plain_steps * points
        print(f"plain ascent wall time     {t_plain:8.1f} s   ({1e6 * t_plain / pe:.2f} us/evaluation, "
              f"{a.plain_steps} steps)")
    paper_evals = 2 * 10 * 120 * 50 * 40 * points
    for method in dict.fromkeys([a.method, "qhull"]):
        cost = np.mean([_per_eval(SURFACES[n], sample[n][0], sample[n][1], method, threads, a.sample_steps,
                                  a.scheme)
                        for n in SURFACE_NAMES])
        print(f"measured {method:6s} {1e6 * cost:8.2f} us/evaluation on Alg. 1 stencils -> paper-scale Alg. 1 "
              f"({paper_evals / 1e6:.1f} M evaluations) extrapolated: {cost * paper_evals:8.0f} s "
              f"= {cost * paper_evals / 60:.1f} min")


if __name__ == "__main__":
    main()
