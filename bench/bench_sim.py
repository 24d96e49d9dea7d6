"""The physics check's cost: `fgrasp.sim.slip_friction` with full-length disturbances against
early stopping, and on one process against two, in one run.

    python bench/bench_sim.py [--grasps N] [--fingers M] [--seed S]

N grasps (default 12) of M contacts (default 3) on the ellipsoid of the `physics_check`
experiment (semi-axes 1, 0.7, 0.5, face normals, minimum friction in [0.05, 1.2]), simulated
with the default settings on the experiment's bracket [0.02, 2.5]. Prints wall seconds per
grasp for each variant, the load average before and after, and whether the answers agree.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from fgrasp import sim
from fgrasp.experiments.physics import ellipsoid_mesh, sample_grasps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=12)
    ap.add_argument("--fingers", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    mesh = ellipsoid_mesh()
    c, n, _ = sample_grasps(mesh, args.grasps, args.fingers, (0.05, 1.2), args.seed, 8)
    common = dict(mu_min=0.02, mu_max=2.5)
    print(f"load average before: {os.getloadavg()}")
    results = {}
    for label, kw in (
        ("full length, 1 process (baseline)", dict(early_stop=False, processes=1)),
        ("early stop, 1 process", dict(early_stop=True, processes=1)),
        ("early stop, 2 processes", dict(early_stop=True, processes=2)),
    ):
        start = time.perf_counter()
        results[label] = sim.slip_friction(mesh, c, n, **common, **kw)
        seconds = (time.perf_counter() - start) / args.grasps
        print(f"{label}: {seconds:.3f} s per grasp")
    print(f"load average after: {os.getloadavg()}")
    base = next(iter(results.values()))
    for label, r in results.items():
        same = int(np.sum(r == base))
        print(f"{label}: {same} of {len(r)} answers identical to the baseline")


if __name__ == "__main__":
    main()
