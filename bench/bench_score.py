"""Exact friction-robust metrics against 25-sample Monte Carlo, and `fgrasp score` at scale.

    python bench/bench_score.py robust [--grasps N] [--population closed|generic]
    python bench/bench_score.py scale [--count N] [--columns q,valid] [--chunk C]
    python bench/bench_score.py memory [--count N] [--formats npy,npz,npz-compressed,csv,json]
        [--chunk C] [--compare-with PYTHONPATH]
    python bench/bench_score.py startup [--compare-with PYTHONPATH]

robust: the same grasps (random 3-contact grasps force-closed somewhere below mu = 1.5, or with
--population generic all grasps of sample_generic, most never force-closed) under four friction
laws. Reference: `fgrasp.robust_quality` with 256 nodes and the minimum friction
to 1e-10. Candidate: `robust_quality` at its defaults (at most 5 nodes, minimum-friction
brackets down to P_TOL = 1e-3 of probability; no quantiles, as Monte Carlo gives none). Baseline:
Dex-Net's estimator, the mean of Q at 25 draws of the law clipped at 0 (P(force closure) as the
fraction of draws with Q > 0). One thread each, timed in three alternating pairs (Monte Carlo,
then exact), best of each; "time x" is exact over Monte Carlo; error = |estimate - reference|
over the grasps.

scale: N random grasps (fgrasp.sample_generic) in a .npy file, scored by `fgrasp score` as a
local 2-thread run and on a LocalCluster of 2 worker processes x 1 thread (`--scheduler
local:2`), each a fresh process, wall-clock and peak resident memory (ru_maxrss); the two
outputs are compared byte for byte.

memory: the same N grasps written as each input format (written block by block, so the
benchmark itself stays small; .csv at %.17g), each scored by `fgrasp score --threads 2 --out
*.npz` in a fresh process: wall-clock and peak resident memory (ru_maxrss) of that process.
With --compare-with, the same files are also scored by the fgrasp found on that PYTHONPATH (e.g.
an older checkout), back to back with this one.

startup: wall-clock of `python -m fgrasp score --help` in a fresh process, best and median of 7,
interleaved with the same command of --compare-with's fgrasp.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import stats

import fgrasp
from fgrasp import _validate as v
from fgrasp.options import QualityOptions
from fgrasp.quality import evaluate

LAWS = {
    "norm(0.5, 0.1)": stats.norm(0.5, 0.1),
    "norm(0.5, 0.316) Dex-Net": stats.norm(0.5, 0.1**0.5),
    "uniform(0.2, 0.8)": stats.uniform(0.2, 0.8),
    "lognorm(0.5, scale=0.5)": stats.lognorm(0.5, scale=0.5),
}


def _best(f, repeats=3):
    best, out = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def monte_carlo(g, law, draws: int, seed: int):
    """Dex-Net's robust Ferrari-Canny: Q at ``draws`` friction values per grasp, clipped at 0."""
    count = len(g)
    mus = np.clip(law.rvs(size=(count, draws), random_state=np.random.default_rng(seed)), 0, None)
    rows = np.repeat(np.arange(count), draws)
    q = evaluate(g.subset(rows), mus.ravel(), "quality", QualityOptions(), 1, mu_per_grasp=True)
    q = q[:, 0].reshape(count, draws)
    return q.mean(axis=1), (q > 0).mean(axis=1)


def bench_robust(count: int, population: str) -> None:
    if population == "closed":
        rng = np.random.default_rng(7)
        d = rng.normal(size=(30 * count, 3, 3))
        r = rng.random((30 * count, 3, 1)) ** (1 / 3)
        c = d / np.linalg.norm(d, axis=2, keepdims=True) * r
        n = rng.normal(size=c.shape)
        n /= np.linalg.norm(n, axis=2, keepdims=True)
        keep = np.flatnonzero(fgrasp.force_closure(c, n, 1.5))[:count]
        c, n = c[keep], n[keep]
        what = "force-closed at mu = 1.5"
    else:
        c, n = fgrasp.sample_generic(count, seed=7)
        what = "from D(2) (sample_generic), most never force-closed"
    g = v.grasp_batch(c, n)
    print(f"{len(c)} grasps {what}; times per grasp, 1 thread\n")
    print(
        f"{'law':<26} {'MC25 us':>8} {'exact us':>8} {'time x':>6} {'E[Q] err MC25':>14} "
        f"{'exact':>9} {'ratio':>6} {'P err MC25':>11} {'exact':>9}"
    )
    for name, law in LAWS.items():
        top = min(float(law.ppf(1 - fgrasp.robust.TAIL)), 5.0)
        exact_mf = fgrasp.min_friction(c, n, mu_max=top, tol=1e-10)
        ref = fgrasp.robust_quality(c, n, law, nodes=256, min_friction=exact_mf, levels=())
        t_mc = t_ex = np.inf
        for _ in range(3):  # alternating, so that a drift of the machine hits both alike
            t, (e_mc, p_mc) = _best(lambda law=law: monte_carlo(g, law, 25, 1), repeats=1)
            t_mc = min(t_mc, t)
            t, r = _best(
                lambda law=law: fgrasp.robust_quality(c, n, law, levels=(), threads=1), repeats=1
            )
            t_ex = min(t_ex, t)
        err_mc = np.abs(e_mc - ref.expected_quality)
        err_ex = np.abs(r.expected_quality - ref.expected_quality)
        perr_mc = np.abs(p_mc - ref.p_force_closure)
        perr_ex = np.abs(r.p_force_closure - ref.p_force_closure)
        print(
            f"{name:<26} {t_mc / len(c) * 1e6:>8.1f} {t_ex / len(c) * 1e6:>8.1f} "
            f"{t_ex / t_mc:>6.2f} {err_mc.mean():>14.2e} {err_ex.mean():>9.2e} "
            f"{err_mc.mean() / err_ex.mean():>6.0f} "
            f"{perr_mc.mean():>11.2e} {perr_ex.mean():>9.2e}"
        )
        print(
            f"{'  (max error)':<26} {'':>8} {'':>8} {'':>6} {err_mc.max():>14.2e} "
            f"{err_ex.max():>9.2e} "
            f"{'':>6} {perr_mc.max():>11.2e} {perr_ex.max():>9.2e}"
        )


def write_grasps(path: Path, count: int, block: int = 500_000) -> None:
    """``count`` random grasps as one (N, 3, 6) .npy, written block by block."""
    with open(path, "wb") as f:
        header = {"descr": "<f8", "fortran_order": False, "shape": (count, 3, 6)}
        np.lib.format.write_array_header_1_0(f, header)
        for k, start in enumerate(range(0, count, block)):
            c, n = fgrasp.sample_generic(min(block, count - start), seed=100 + k)
            f.write(np.ascontiguousarray(np.concatenate([c, n], axis=2)).tobytes())


def _blocks(count: int, block: int = 500_000):
    """The grasps of `write_grasps`, block by block: (contacts, normals)."""
    for k, start in enumerate(range(0, count, block)):
        yield fgrasp.sample_generic(min(block, count - start), seed=100 + k)


def write_input(path: Path, fmt: str, count: int) -> None:
    """``count`` grasps of `write_grasps` as ``fmt`` (npy, npz, npz-compressed, csv, json)."""
    import zipfile

    from fgrasp.scoring.inputs import csv_columns

    if fmt == "npy":
        write_grasps(path, count)
    elif fmt.startswith("npz"):
        mode = zipfile.ZIP_DEFLATED if fmt == "npz-compressed" else zipfile.ZIP_STORED
        with zipfile.ZipFile(path, "w", compression=mode, allowZip64=True) as z:
            for which, key in enumerate(("contacts", "normals")):
                with z.open(f"{key}.npy", "w", force_zip64=True) as f:
                    header = {"descr": "<f8", "fortran_order": False, "shape": (count, 3, 3)}
                    np.lib.format.write_array_header_1_0(f, header)
                    for pair in _blocks(count):
                        f.write(np.ascontiguousarray(pair[which]).tobytes())
    elif fmt == "json":
        import json

        with open(path, "w") as f:
            for which, key in enumerate(("contacts", "normals")):
                f.write(("{" if which == 0 else ", ") + json.dumps(key) + ": [")
                for k, pair in enumerate(_blocks(count)):
                    text = json.dumps(pair[which].tolist())[1:-1]
                    f.write((", " if k else "") + text)
                f.write("]")
            f.write("}")
    else:
        with open(path, "w") as f:
            f.write(",".join(csv_columns("contacts", 3)) + "\n")
            for c, n in _blocks(count):
                np.savetxt(f, np.stack([c, n], axis=2).reshape(len(c), -1), "%.17g", ",")


def bench_memory(count: int, formats: list[str], chunk: int, columns: str, other) -> None:
    with tempfile.TemporaryDirectory(dir=os.environ.get("FGRASP_BENCH_DIR")) as tmp:
        tmp = Path(tmp)
        for fmt in formats:
            path = tmp / ("g." + fmt.split("-")[0])
            t0 = time.perf_counter()
            write_input(path, fmt, count)
            size = path.stat().st_size / 2**20
            written = time.perf_counter() - t0
            args = [str(path), "--columns", columns, "--chunk", str(chunk), "--no-progress"]
            args += ["--threads", "2", "--out", str(tmp / "o.npz")]
            runs = [("this", None)] + ([("other", other)] if other else [])
            for name, pythonpath in runs:
                t, rss = run_score(args, pythonpath)
                print(
                    f"{fmt:15s} {count:>9d} grasps {size:8.0f} MiB (written in {written:5.1f} s)"
                    f"  {name:5s}: {t:7.1f} s  peak RSS {rss:6.0f} MiB  load "
                    f"{os.getloadavg()[0]:.1f}",
                    flush=True,
                )
            path.unlink()


def bench_startup(other: str | None, repeats: int = 7) -> None:
    runs = {"this": None, **({"other": other} if other else {})}
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, pythonpath in runs.items():  # interleaved: the load slows both alike
            env = None if pythonpath is None else dict(os.environ, PYTHONPATH=pythonpath)
            cmd = [sys.executable, "-m", "fgrasp", "score", "--help"]
            t0 = time.perf_counter()
            subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
            times[name].append(time.perf_counter() - t0)
    for name, ts in times.items():
        ts.sort()
        print(
            f"fgrasp score --help, {name:5s}: best {ts[0] * 1e3:6.0f} ms  median "
            f"{ts[len(ts) // 2] * 1e3:6.0f} ms  load {os.getloadavg()[0]:.1f}"
        )


def run_score(args: list[str], pythonpath: str | None = None) -> tuple[float, float]:
    """Wall-clock seconds and peak RSS (MiB) of `fgrasp score ARGS` in a fresh process."""
    code = (
        "import resource, subprocess, sys, time\n"
        "t0 = time.perf_counter()\n"
        "done = subprocess.run(sys.argv[1:])\n"
        "t = time.perf_counter() - t0\n"
        "print(done.returncode, t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
    )
    cmd = [sys.executable, "-c", code, sys.executable, "-m", "fgrasp", "score", *args]
    env = None if pythonpath is None else dict(os.environ, PYTHONPATH=pythonpath)
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env).stdout.split()
    rc, seconds, rss_kib = int(out[-3]), float(out[-2]), int(out[-1])
    if rc != 0:
        raise SystemExit(f"fgrasp score {' '.join(args)} failed")
    return seconds, rss_kib / 1024


def bench_scale(count: int, columns: str, chunk: int) -> None:
    with tempfile.TemporaryDirectory(dir=os.environ.get("FGRASP_BENCH_DIR")) as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        write_grasps(tmp / "g.npy", count)
        print(
            f"{count} grasps written in {time.perf_counter() - t0:.1f} s "
            f"({(tmp / 'g.npy').stat().st_size / 2**20:.0f} MiB); columns {columns}, chunk {chunk}"
        )
        common = [str(tmp / "g.npy"), "--columns", columns, "--chunk", str(chunk), "--no-progress"]
        t_local, m_local = run_score(common + ["--threads", "2", "--out", str(tmp / "l.npz")])
        t_dask, m_dask = run_score(common + ["--scheduler", "local:2", "--out", str(tmp / "d.npz")])
        same = (tmp / "l.npz").read_bytes() == (tmp / "d.npz").read_bytes()
        print(
            f"local, 2 threads:            {t_local:8.1f} s  {count / t_local:10.0f} grasps/s  "
            f"peak RSS {m_local:7.0f} MiB"
        )
        print(
            f"LocalCluster 2 x 1 thread:   {t_dask:8.1f} s  {count / t_dask:10.0f} grasps/s  "
            f"peak RSS {m_dask:7.0f} MiB (client process)"
        )
        print(f"Dask / local time: {t_dask / t_local:.3f}; outputs byte-identical: {same}")


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("part", choices=["robust", "scale", "memory", "startup"])
    p.add_argument("--formats", default="npy,npz,npz-compressed,csv")
    p.add_argument("--compare-with", default=None, metavar="PYTHONPATH")
    p.add_argument("--grasps", type=int, default=1000)
    p.add_argument("--population", choices=["closed", "generic"], default="closed")
    p.add_argument("--count", type=int, default=100_000)
    p.add_argument("--columns", default="q,valid")
    p.add_argument("--chunk", type=int, default=100_000)
    a = p.parse_args()
    print(
        f"machine {platform.processor() or platform.machine()}  cores {os.cpu_count()}  "
        f"load {os.getloadavg()[0]:.1f}"
    )
    if a.part == "robust":
        bench_robust(a.grasps, a.population)
    elif a.part == "startup":
        bench_startup(a.compare_with)
    elif a.part == "memory":
        bench_memory(a.count, a.formats.split(","), a.chunk, a.columns, a.compare_with)
    else:
        bench_scale(a.count, a.columns, a.chunk)


if __name__ == "__main__":
    main()
