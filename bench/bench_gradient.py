"""Time the exact gradient of Q^ against plain signed quality and against finite differences.

    python bench/bench_gradient.py [--threads T] [--repeat 5] [--runs 1] [--N 50] [--M 40]
                                   [--plain-steps 200] [--skip-procedures] [--soft-only]

1. Per evaluation, on the grasps Algorithm 1 meets (all triples of 30 area-uniform contacts on
   the bottle and the box, at mu = 1.0, 0.6 and 0.2), in the same process on the same grasps:
   `fgrasp.quality(..., signed=True)` (the baseline), `fgrasp.quality_gradient` (value and
   every derivative), and the objective of one ascent step both ways: the exact gradient in
   (u, theta) (`SignedQuality.value_and_gradient`: quality, gradient and the frame's
   derivatives) and the forward-difference stencil (7 warm-started evaluations per grasp).
2. Fig. 10's procedures at the paper's sizes: Algorithm 1 (N = 50, M = 40) and the 200-step
   baseline on `--runs` runs of 120 triples per surface, with `gradient="analytic"` and
   `gradient="fd"`, in one batch per surface and procedure; the paper-scale experiment (10
   runs) is extrapolated from these, and printed as an extrapolation.
3. The core calls of 1. also with soft contacts (decoupled, fixed gamma; elliptic, gamma = rho
   mu), signed quality against quality and gradient of the same soft wrench sets
   (`--soft-only`: these alone).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

import fgrasp
from fgrasp import _core
from fgrasp import synthesis as sy
from fgrasp.options import QualityOptions
from fgrasp.surfaces import SURFACES, all_triples
from fgrasp.synthesis.gradients import evaluate_points, stencil
from fgrasp.synthesis.objectives import SignedQuality

SURFACE_NAMES = ("bottle", "box")
# Soft contacts of both models and both torsion conventions (the objects are about 1 across).
SOFT_MODELS = {
    "soft decoupled, gamma = 0.05": QualityOptions(contact="soft", torsion=0.05),
    "soft elliptic, gamma = 0.1 mu": QualityOptions(
        contact="soft", soft_model="elliptic", torsion_per_mu=0.1
    ),
}


def _best(repeat: int, fn, *args, **kwargs) -> float:
    """The least wall time of `repeat` calls of fn(*args, **kwargs)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(*args, **kwargs)
        times.append(time.perf_counter() - t0)
    return min(times)


def per_evaluation(threads, repeat: int) -> dict:
    out = {}
    for name in SURFACE_NAMES:
        s = SURFACES[name]
        uv, _, _ = s.sample(30, seed=11)
        x = uv[all_triples(30)]
        p, n, t = s.contact_frame(x)
        kw = dict(center=s.center_of_mass, tangents=t, threads=threads)
        for mu in (1.0, 0.6, 0.2):
            objective = SignedQuality(s, mu, QualityOptions(), threads)
            g = len(x)
            signed = _best(repeat, fgrasp.quality, p, n, mu, signed=True, **kw)
            grad = _best(repeat, fgrasp.quality_gradient, p, n, mu, **kw)
            step_exact = _best(repeat, objective.value_and_gradient, x)
            points, _ = stencil(s, x, sy.FD_STEP, "forward")
            step_fd = _best(repeat, evaluate_points, objective, points)
            value = fgrasp.quality(p, n, mu, signed=True, **kw)
            out[f"{name} mu={mu}"] = {
                "grasps": g,
                "plateau share": float(np.mean(value == 0.0)),
                "force-closed share": float(np.mean(value > 0.0)),
                "signed quality us/grasp": 1e6 * signed / g,
                "quality_gradient us/grasp": 1e6 * grad / g,
                "gradient / signed": grad / signed,
                "exact step us/grasp": 1e6 * step_exact / g,
                "fd step (7 evaluations) us/grasp": 1e6 * step_fd / g,
                "fd step / exact step": step_fd / step_exact,
            }
    return out


def core_ratio(repeat: int, contact: QualityOptions | None = None) -> dict:
    """The core calls alone on one thread, baseline and candidate interleaved so that a loaded
    machine slows both alike: the median of the per-pair ratios, and each call's least time
    (`contact`: the contact model of both, point contacts by default)."""
    model = (contact or QualityOptions()).core_contact
    out = {}
    for name in SURFACE_NAMES:
        s = SURFACES[name]
        uv, _, _ = s.sample(30, seed=11)
        p, n, t = (np.ascontiguousarray(a) for a in s.contact_frame(uv[all_triples(30)]))
        z = np.asarray(s.center_of_mass, dtype=float)[None]
        for mu in (1.0, 0.6, 0.2):
            signed, grad = [], []
            for _ in range(repeat):
                t0 = time.perf_counter()
                _core.quality_batch(
                    p, n, [mu], z, t, 8, 1.0, "signed", "auto", False, 1, 1, **model
                )
                signed.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                _core.gradient_batch(p, n, [mu], z, t, 8, 1.0, "auto", 1, **model)
                grad.append(time.perf_counter() - t0)
            ratio = np.array(grad) / np.array(signed)
            out[f"{name} mu={mu}"] = {
                "signed us/grasp": 1e6 * min(signed) / len(p),
                "gradient us/grasp": 1e6 * min(grad) / len(p),
                "median ratio": float(np.median(ratio)),
            }
    return out


def procedures(threads, runs: int, N: int, M: int, plain_steps: int) -> dict:
    out = {}
    for name in SURFACE_NAMES:
        s = SURFACES[name]
        x = np.concatenate(
            [s.sample(10, seed=1000 * run + 7)[0][all_triples(10)] for run in range(runs)]
        )
        for gradient in ("analytic", "fd"):
            t0 = time.perf_counter()
            end = sy.algorithm1(s, x, N=N, M=M, threads=threads, gradient=gradient).coords
            alg1 = time.perf_counter() - t0
            t0 = time.perf_counter()
            plain = sy.ascend(s, x, 0.2, steps=plain_steps, delta=0.05, threads=threads,
                              gradient=gradient).coords  # fmt: skip
            base = time.perf_counter() - t0
            stable = []
            for e in (end, plain):
                points, normals, tangents = s.contact_frame(e)
                closed = fgrasp.force_closure(
                    points, normals, 0.2, center=s.center_of_mass, tangents=tangents,
                    threads=threads,
                )  # fmt: skip
                stable.append(100.0 * float(np.mean(closed)))
            out[f"{name} {gradient}"] = {
                "grasps": len(x),
                "algorithm1 s": alg1,
                "plain s": base,
                "stable % alg1": stable[0],
                "stable % plain": stable[1],
            }
    total = {
        g: sum(out[f"{n} {g}"]["algorithm1 s"] + out[f"{n} {g}"]["plain s"] for n in SURFACE_NAMES)
        for g in ("analytic", "fd")
    }
    out["paper-scale Fig. 10 extrapolated (x 10 / runs) s"] = {
        g: t * 10 / runs for g, t in total.items()
    }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--N", type=int, default=50)
    ap.add_argument("--M", type=int, default=40)
    ap.add_argument("--plain-steps", type=int, default=200)
    ap.add_argument("--skip-procedures", action="store_true")
    ap.add_argument("--soft-only", action="store_true", help="only the soft-contact core ratios")
    a = ap.parse_args()
    result = {"threads": a.threads or os.cpu_count(), "load average": os.getloadavg()}
    if not a.soft_only:
        result["core, one thread, interleaved"] = core_ratio(2 * a.repeat + 1)
    for label, model in SOFT_MODELS.items():
        result[f"core, one thread, interleaved, {label}"] = core_ratio(2 * a.repeat + 1, model)
    if a.soft_only:
        print(json.dumps(result, indent=2))
        return
    result["per evaluation"] = per_evaluation(a.threads, a.repeat)
    if not a.skip_procedures:
        result["procedures"] = procedures(a.threads, a.runs, a.N, a.M, a.plain_steps)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
