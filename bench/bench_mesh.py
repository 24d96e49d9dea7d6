"""Closest points and ray casts on a mesh of 100 000+ faces: fgrasp against trimesh, in one run.

    python bench/bench_mesh.py [--mesh PATH] [--queries N] [--baseline-queries M] [--noise F]
                               [--rays R] [--seed S] [--repeat K]

The mesh (default: CGAL's armadillo.off, 52 000 faces, from the data set FGRASP_CGAL_DATA
names) is split by trimesh's midpoint subdivision until it has 100 000 faces or more; trimesh
and fgrasp get the same vertices and faces. Query points are area-uniform surface samples moved
by Gaussian noise of F (default 0.01) times the bounding-box diagonal. The baseline,
trimesh.proximity.closest_point (rtree candidates, then exact distances), runs on the first M;
fgrasp's MeshCore.closest on the same M gives the ratio, and on all N at 1 and 2 threads the
queries per second. Rays start on a sphere of one diagonal about the box centre and aim at
query points: MeshCore.raycast on all R at 1 and 2 threads (trimesh's own ray tests, without
embree, build candidate lists too large for rays across a mesh this size). fgrasp's times are
the best of K repeats. Needs trimesh and rtree, and an fgrasp whose _core has MeshCore.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np
import rtree
import trimesh

from fgrasp import _core


def machine() -> str:
    model = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    return f"{model}, {os.cpu_count()} CPUs, load average {load}"


def best_time(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    data = Path(os.environ.get("FGRASP_CGAL_DATA", "/tmp/cgaldata"))
    p.add_argument("--mesh", type=Path, default=data / "data" / "meshes" / "armadillo.off")
    p.add_argument("--min-faces", type=int, default=100_000)
    p.add_argument("--queries", type=int, default=1_000_000)
    p.add_argument("--baseline-queries", type=int, default=20_000)
    p.add_argument("--noise", type=float, default=0.01)
    p.add_argument("--rays", type=int, default=1_000_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()

    mesh = trimesh.load(a.mesh, process=False, force="mesh")
    while len(mesh.faces) < a.min_faces:
        mesh = mesh.subdivide()
    t0 = time.perf_counter()
    core = _core.MeshCore(mesh.vertices, mesh.faces)
    t_build = time.perf_counter() - t0
    assert len(core.faces) == len(mesh.faces), core.repairs

    rng = np.random.default_rng(a.seed)
    diagonal = float(np.linalg.norm(mesh.bounds[1] - mesh.bounds[0]))
    count = max(a.queries, a.rays)
    surface, _ = trimesh.sample.sample_surface(mesh, count, seed=a.seed)
    queries = surface + a.noise * diagonal * rng.standard_normal(surface.shape)
    centre = mesh.bounds.mean(axis=0)
    around = rng.standard_normal((a.rays, 3))
    origins = centre + diagonal * around / np.linalg.norm(around, axis=1, keepdims=True)
    directions = queries[: a.rays] - origins

    print(f"machine {machine()}")
    print(
        f"trimesh {trimesh.__version__}, rtree {rtree.__version__}, numpy {np.__version__}; "
        f"mesh {a.mesh.name} subdivided to {len(mesh.faces)} faces, {len(mesh.vertices)} vertices; "
        f"noise {a.noise} x diagonal; MeshCore built (repair + tree) in {t_build:.2f} s"
    )

    m = a.baseline_queries
    t0 = time.perf_counter()
    _, distance, _ = trimesh.proximity.closest_point(mesh, queries[:m])
    t_trimesh = time.perf_counter() - t0
    t_same = {t: best_time(lambda t=t: core.closest(queries[:m], t), a.repeat) for t in (1, 2)}
    ours = core.closest(queries[:m], 2)[3]
    print(
        f"closest  trimesh.proximity.closest_point (1 thread) {m / t_trimesh:10.0f} q/s on {m}; "
        f"fgrasp on the same: 1 thread {t_trimesh / t_same[1]:.0f}x, "
        f"2 threads {t_trimesh / t_same[2]:.0f}x; "
        f"max |distance - trimesh| {np.abs(ours - distance).max():.1e}"
    )
    n = a.queries
    for threads in (1, 2):
        t = best_time(lambda t=threads: core.closest(queries[:n], t), a.repeat)
        print(f"closest  fgrasp MeshCore.closest   threads {threads} {n / t:10.0f} q/s on {n}")

    r = a.rays
    for threads in (1, 2):
        t = best_time(lambda t=threads: core.raycast(origins, directions, t), a.repeat)
        hits = core.raycast(origins, directions, threads)[0].mean()
        print(
            f"rays     fgrasp MeshCore.raycast   threads {threads} {r / t:10.0f} rays/s on {r} "
            f"({100 * hits:.1f} % hit)"
        )


if __name__ == "__main__":
    main()
