"""Parallel-jaw pad contacts: the exact C++ sweep against the Python ray grid, in one run.

    python bench/bench_gripper.py [--acronym H5] [--mesh-root DIR] [--cgal-mesh PATH]
                                  [--poses N] [--grid G] [--repeat K]

Two workloads with the Franka hand (`ParallelJaw.panda()`, rule "flush"): the ACRONYM Mug
object's own 2 000 grasp poses (tiled to N), and N random frames about a CGAL demo mesh (default
elephant.off from the data set FGRASP_CGAL_DATA names, or Debian's libcgal-demo archive) scaled
to a 0.05 radius. Each reports poses per second of ``contacts(method="exact")`` on 1 and 2
threads and of ``contacts(method="rays", grid=G)`` (default 7) on 2 threads (the ray casts are
C++ too, the grid's set-up and reductions numpy), and how many poses are valid. Times are the
best of K repeats, wall clock, and the CPU time per pose on one thread (which a loaded
machine inflates less). The load average before and after is printed: on a shared machine two
threads are only worth as much as the cores the others leave.
"""

from __future__ import annotations

import argparse
import os
import platform
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from fgrasp.gripper import ParallelJaw
from fgrasp.io import read_acronym
from fgrasp.mesh import Mesh

ACRONYM = Path("/work/shared/data/acronym")
CGAL_ARCHIVE = "/usr/share/doc/libcgal-dev/data.tar.gz"


def machine() -> str:
    model = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return f"{model}, {os.cpu_count()} logical cores"


def best_time(call, repeat: int, clock=time.perf_counter) -> float:
    best = np.inf
    for _ in range(repeat):
        start = clock()
        call()
        best = min(best, clock() - start)
    return best


def cgal_mesh(path: str | None) -> Mesh:
    if path is None:
        root = os.environ.get("FGRASP_CGAL_DATA")
        if root:
            path = os.path.join(root, "data", "meshes", "elephant.off")
        else:
            tmp = tempfile.mkdtemp()
            with tarfile.open(CGAL_ARCHIVE) as archive:
                archive.extract("data/meshes/elephant.off", tmp, filter="data")
            path = os.path.join(tmp, "data", "meshes", "elephant.off")
    m = Mesh.load(path)
    scale = 0.05 / m.max_radius
    return Mesh((m.vertices - m.center_of_mass) * scale, m.faces, name=m.name)


def random_frames(rng, count: int, centre: np.ndarray, spread: float) -> np.ndarray:
    poses = np.tile(np.eye(4), (count, 1, 1))
    poses[:, :3, :3] = Rotation.random(count, random_state=rng.integers(1 << 31)).as_matrix()
    poses[:, :3, 3] = centre + rng.normal(scale=spread, size=(count, 3)) - 0.089 * poses[:, :3, 2]
    return poses


def run(name: str, mesh: Mesh, poses: np.ndarray, grid: int, repeat: int) -> None:
    g = ParallelJaw.panda()
    n = len(poses)
    exact = g.contacts(mesh, poses, threads=2)
    rate = {}
    for threads in (1, 2):
        call = lambda t=threads: g.contacts(mesh, poses, threads=t)  # noqa: E731
        rate[threads] = n / best_time(call, repeat)
    # CPU time on one thread: what a pose costs, whatever else the machine runs.
    cpu = best_time(lambda: g.contacts(mesh, poses, threads=1), repeat, time.process_time) / n
    few = poses[: max(1, n // 10)]  # the grid is slow: a tenth of the poses
    rays = g.contacts(mesh, few, method="rays", grid=grid, threads=2)
    t_rays = best_time(lambda: g.contacts(mesh, few, method="rays", grid=grid, threads=2), repeat)
    agree = np.mean(rays.valid == exact.valid[: len(few)])
    print(f"{name}: {len(mesh.faces)} faces, {n} poses, {exact.valid.mean():.1%} valid")
    print(f"  exact sweep, 1 thread : {rate[1]:12,.0f} poses/s")
    print(f"  exact sweep, 2 threads: {rate[2]:12,.0f} poses/s")
    print(f"  exact sweep, CPU time : {cpu * 1e6:12.1f} us per pose (1 thread)")
    print(
        f"  ray grid {grid}x{grid}, 2 threads: {len(few) / t_rays:8,.0f} poses/s "
        f"({len(few)} poses; exact is {rate[2] * t_rays / len(few):,.0f}x faster; "
        f"validity agrees on {agree:.1%})"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--acronym", default=str(next(ACRONYM.glob("Mug_*.h5"), "")))
    p.add_argument("--mesh-root", default=str(ACRONYM))
    p.add_argument("--cgal-mesh", default=None)
    p.add_argument("--poses", type=int, default=100_000)
    p.add_argument("--grid", type=int, default=7)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    print(f"machine: {machine()}, load average {os.getloadavg()[0]:.1f}")
    rng = np.random.default_rng(a.seed)
    mug = read_acronym(a.acronym, mesh_root=a.mesh_root)
    reps = -(-a.poses // len(mug.poses))
    run("ACRONYM Mug", mug.mesh, np.tile(mug.poses, (reps, 1, 1))[: a.poses], a.grid, a.repeat)
    mesh = cgal_mesh(a.cgal_mesh)
    poses = random_frames(rng, a.poses, mesh.center_of_mass, 0.02)
    run(f"CGAL {mesh.name} (radius 0.05)", mesh, poses, a.grid, a.repeat)
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
