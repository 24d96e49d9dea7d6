"""The long soak of the fuzz suite: the invariants of tests/python/test_fuzz.py over hundreds of
thousands of grasps, in batches.

    python bench/soak_quality.py --grasps 200000 [--first-batch B] [--state SHARD.json]
        [--qhull-every 10] [--threads 2] [--seed 0] [--batch-timeout 600]
    python bench/soak_quality.py --merge SHARD.json [SHARD.json ...]

Every batch is 1000 grasps of one family, contact count and cone size (tests/python/
grasp_families.py) at all nine friction values. Checked per batch: auto and fast agree on Q^
(qhull too on every --qhull-every-th batch); force closure is Q > 0; Q = max(Q^, 0); Q is
non-decreasing in mu; flat sets give the reference -dist(0, aff W); a permutation of the
contacts and a rigid motion change nothing; 1 and 2 threads give the same bits; the batch ends
within --batch-timeout seconds (it runs in a worker process, which is killed and replaced when it
does not: a stall is a finding, not the end of the soak). Prints the throughput and every finding
(at most 5 examples per invariant); exits 1 if there is one.

Batch b draws from its own generator (seed, b), so a soak is sharded by batch range: shards run
on different machines or days (`--first-batch`) cover disjoint grasps, and `--merge` adds their
counts. With `--state`, the shard's tally is rewritten atomically after every batch and a run
with the same state file continues after its last finished batch: an interrupted soak loses at
most the batch it was in.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import signal
import sys
import time
import traceback
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
import fgrasp  # noqa: E402
from grasp_families import FAMILIES, FRICTIONS, draw, reference  # noqa: E402

BATCH = 1000
INVARIANTS = (
    "fast = auto (Q^)",
    "qhull = auto (Q^)",
    "force closure = (Q > 0)",
    "Q = max(Q^, 0)",
    "Q non-decreasing in mu",
    "flat Q^ = -dist(0, aff W)",
    "permutation invariance",
    "rigid-motion invariance",
    "1 thread = 2 threads (bits)",
    "batch ends within the timeout",
)


class Tally:
    """Checks and violations per invariant, with the first few violations as examples."""

    def __init__(self) -> None:
        self.checked: dict[str, int] = defaultdict(int)
        self.violations: dict[str, int] = defaultdict(int)
        self.examples: dict[str, list] = defaultdict(list)

    def to_json(self) -> dict:
        return {"checked": self.checked, "violations": self.violations, "examples": self.examples}

    def add_json(self, d: dict) -> None:
        for name in INVARIANTS:
            self.checked[name] += d["checked"].get(name, 0)
            self.violations[name] += d["violations"].get(name, 0)
            room = max(0, 5 - len(self.examples[name]))
            self.examples[name].extend(tuple(e) for e in d["examples"].get(name, [])[:room])

    def record(
        self, name: str, bad: np.ndarray, label: tuple, got: np.ndarray, want: np.ndarray
    ) -> None:
        self.checked[name] += bad.size
        self.violations[name] += int(bad.sum())
        for idx in np.argwhere(bad)[: max(0, 5 - len(self.examples[name]))]:
            i = tuple(int(k) for k in idx)
            self.examples[name].append((*label, i, float(got[i]), float(want[i])))


def soak_batch(
    tally: Tally, rng: np.random.Generator, family: str, with_qhull: bool, threads: int
) -> int:
    """One batch; returns the number of quality evaluations it made."""
    m = 1 if family == "single" else int(rng.integers(1, 9))
    edges = int(rng.integers(3, 13))
    mus = np.array(FRICTIONS)
    # One cone size and torque scale for the batch (the references must see the same).
    cases = [replace(draw(rng, family, m), edges=edges, torque_scale=1.0) for _ in range(BATCH)]
    c = np.stack([x.contacts for x in cases])
    n = np.stack([x.normals for x in cases])
    t = np.stack([x.tangents for x in cases])
    z = np.stack([x.center for x in cases])
    kw = dict(tangents=t, center=z, edges=edges, threads=threads)
    label = (family, m, edges)
    # The agreement band of test_fuzz: 1e-9 x max(1, max |w|) per grasp and friction value
    # (|f| = sqrt(1 + mu^2), lever arms |c - z|), plus the conditioning of facets spanned by
    # cone edges only mu apart, 4 eps |w| / mu.
    arm = np.linalg.norm(c - z[:, None], axis=-1).max(axis=1)
    scale = np.sqrt(1 + mus**2)[None, :] * (1 + arm)[:, None]
    with np.errstate(divide="ignore"):
        band = 1e-9 * scale + np.where(mus > 0, 4 * np.finfo(float).eps * scale / mus, 0.0)

    signed = fgrasp.quality(c, n, mus, signed=True, **kw)
    unsigned = fgrasp.quality(c, n, mus, **kw)
    closed = fgrasp.force_closure(c, n, mus, **kw)
    fast = fgrasp.quality(c, n, mus, signed=True, method="fast", **kw)
    evaluations = 4
    tally.record(INVARIANTS[0], np.abs(fast - signed) > band, label, fast, signed)
    if with_qhull:
        qhull = fgrasp.quality(c, n, mus, signed=True, method="qhull", **kw)
        evaluations += 1
        tally.record(INVARIANTS[1], np.abs(qhull - signed) > band, label, qhull, signed)
    tally.record(INVARIANTS[2], closed != (unsigned > 0), label, closed.astype(float), unsigned)
    clipped = np.maximum(signed, 0.0)
    tally.record(INVARIANTS[3], np.abs(unsigned - clipped) > band, label, unsigned, clipped)
    order = np.argsort(mus)
    rise = np.diff(unsigned[:, order], axis=1)
    tally.record(INVARIANTS[4], rise < -band[:, order[1:]], label, rise, np.zeros_like(rise))
    expected = np.array(
        [[np.nan if (r := reference(x, mu)) is None else r for mu in mus] for x in cases]
    )
    known = ~np.isnan(expected)
    tolerance = 1e-10 * np.abs(np.nan_to_num(expected)) + 1e-11
    off = np.abs(signed - np.nan_to_num(expected)) > tolerance
    tally.record(INVARIANTS[5], off[known], label, signed[known], expected[known])

    perm = rng.permutation(m)
    permuted = fgrasp.quality(
        c[:, perm], n[:, perm], mus, signed=True, **{**kw, "tangents": t[:, perm]}
    )
    tally.record(INVARIANTS[6], np.abs(permuted - signed) > band, label, permuted, signed)
    R = Rotation.random(random_state=int(rng.integers(2**31))).as_matrix()
    s = rng.normal(size=3)
    moved = fgrasp.quality(
        c @ R.T + s, n @ R.T, mus, signed=True, **{**kw, "tangents": t @ R.T, "center": z @ R.T + s}
    )
    tally.record(INVARIANTS[7], np.abs(moved - signed) > band, label, moved, signed)
    one = fgrasp.quality(c, n, mus, signed=True, **{**kw, "threads": 1})
    tally.record(INVARIANTS[8], one != signed, label, one, signed)
    return (evaluations + 3) * BATCH * len(mus)


def run_batch(seed: int, b: int, qhull_every: int, threads: int) -> tuple[dict, int]:
    """Batch b of the soak seeded `seed`, in a worker process: its tally and evaluations."""
    tally = Tally()
    rng = np.random.default_rng([seed, b])
    family = FAMILIES[b % len(FAMILIES)]
    evaluations = soak_batch(tally, rng, family, b % qhull_every == 0, threads)
    return tally.to_json(), evaluations


class Worker:
    """A spawned process that runs batches, so that a stalled one can be killed and replaced."""

    def __init__(self) -> None:
        context = multiprocessing.get_context("spawn")
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child,), daemon=True)
        self.process.start()

    def run(self, args: tuple, timeout: float) -> tuple[dict, int] | None:
        """run_batch(*args) in the worker, or None when it takes longer than `timeout` s."""
        self.conn.send(args)
        if not self.conn.poll(timeout):
            return None
        ok, value = self.conn.recv()
        if not ok:
            raise RuntimeError(f"batch {args[1]} failed in the worker:\n{value}")
        return value

    def kill(self) -> None:
        self.process.kill()
        self.process.join()


def _serve(conn) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when a soak stops
    while True:
        try:
            args = conn.recv()
        except EOFError:
            return
        try:
            conn.send((True, run_batch(*args)))
        except Exception:
            conn.send((False, traceback.format_exc()))


def report(tally: Tally, grasps: int, evaluations: int, elapsed: float, threads) -> None:
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores; threads {threads}; "
        f"fgrasp {fgrasp.__version__}"
    )
    print(
        f"{grasps} grasps x {len(FRICTIONS)} friction values, {evaluations} quality "
        f"evaluations in {elapsed:.1f} s: {grasps / max(elapsed, 1e-9):.1f} grasps/s, "
        f"{evaluations / max(elapsed, 1e-9):.0f} evaluations/s"
    )
    for name in INVARIANTS:
        print(
            f"{name:30s} {tally.checked[name]:>10d} checks, {tally.violations[name]} violations"
            + "".join(f"\n    {tuple(e)}" for e in tally.examples[name])
        )


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def _write_state(path: Path, state: dict) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(state, indent=1))
    os.replace(tmp, path)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=200_000)
    ap.add_argument("--first-batch", type=int, default=0)
    ap.add_argument("--state", type=Path, help="the shard's tally, rewritten after every batch")
    ap.add_argument("--merge", type=Path, nargs="+", help="add up the tallies of these shards")
    ap.add_argument("--qhull-every", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--batch-timeout", type=float, default=600.0, help="seconds per batch")
    a = ap.parse_args()
    if a.merge:
        tally, grasps, evaluations, elapsed = Tally(), 0, 0, 0.0
        for path in a.merge:
            d = json.loads(path.read_text())
            tally.add_json(d["tally"])
            stalled = d["tally"]["violations"].get(INVARIANTS[-1], 0)
            grasps += (d["batches_done"] - stalled) * BATCH
            evaluations += d["evaluations"]
            elapsed += d["seconds"]
            print(f"{path}: batches {d['first_batch']}..{d['first_batch'] + d['batches_done'] - 1}")
        report(tally, grasps, evaluations, elapsed, "as in each shard")
        return 1 if sum(tally.violations.values()) else 0
    batches = (a.grasps + BATCH - 1) // BATCH
    tally = Tally()
    done, evaluations, elapsed = 0, 0, 0.0
    settings = {"seed": a.seed, "first_batch": a.first_batch, "qhull_every": a.qhull_every}
    if a.state and a.state.exists():
        d = json.loads(a.state.read_text())
        if {k: d[k] for k in settings} != settings:
            sys.exit(f"{a.state}: a shard of other settings ({ {k: d[k] for k in settings} })")
        tally.add_json(d["tally"])
        done, evaluations, elapsed = d["batches_done"], d["evaluations"], d["seconds"]
        print(f"{a.state}: continuing after {done} batches", flush=True)
    start = time.perf_counter() - elapsed
    signal.signal(signal.SIGTERM, _interrupt)  # a killed shard reports what it finished
    worker = Worker()
    try:
        for b in range(a.first_batch + done, a.first_batch + batches):
            outcome = worker.run((a.seed, b, a.qhull_every, a.threads), a.batch_timeout)
            stalled = outcome is None
            if stalled:
                worker.kill()
                worker = Worker()
                print(f"  batch {b} stalled past {a.batch_timeout:.0f} s: killed", flush=True)
            else:
                tally.add_json(outcome[0])
                evaluations += outcome[1]
            name = INVARIANTS[-1]
            tally.checked[name] += 1
            tally.violations[name] += stalled
            if stalled and len(tally.examples[name]) < 5:
                tally.examples[name].append((FAMILIES[b % len(FAMILIES)], b, a.batch_timeout))
            done += 1
            if a.state:
                state = {**settings, "batches_done": done, "evaluations": evaluations}
                state.update(seconds=time.perf_counter() - start, tally=tally.to_json())
                _write_state(a.state, state)
            if done % 20 == 0:
                seconds = time.perf_counter() - start
                print(f"  {done}/{batches} batches, {seconds:.0f} s", flush=True)
    except KeyboardInterrupt:
        print(f"interrupted: {done} batches finished", flush=True)
    finally:
        worker.kill()
    stalls = tally.violations[INVARIANTS[-1]]
    report(tally, (done - stalls) * BATCH, evaluations, time.perf_counter() - start, a.threads)
    return 1 if sum(tally.violations.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
