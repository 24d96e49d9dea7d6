"""Sec. IV-A (Fig. 2) and IV-B (Fig. 3 left): generic random grasps from D(2)."""

from __future__ import annotations

import numpy as np

import fgrasp
from fgrasp.experiments.base import Context, Experiment, Result

NORMAL_LAWS = ("uniform", "angles")
LAW_LABEL = {"uniform": "area-uniform normals", "angles": "uniform-angle normals"}

# Sec. IV-A text, and values read off Fig. 2 (reproduction notes).
PAPER_FIG2 = {0.2: 0.084, 0.3: 0.4, 0.4: 1.1, 0.5: 2.4, 1.0: 16.2, 5.0: 80.0}
PAPER_FIG2_FROM_TEXT = (0.2, 0.5, 1.0)
PAPER_W_PRIME = 29236  # |W'| among 1 000 000 grasps


# -- IV-A: the impact of friction on stability ------------------------------------------------
def _stability_params(scale: str) -> dict:
    return {
        "sets": 10,
        "per_set": 10_000 if scale == "paper" else 2_000,
        "mus": [round(0.1 * i, 10) for i in range(51)],
        "q_min": 0.001,
        "laws": list(NORMAL_LAWS),
    }


def _stability_run(p: dict, ctx: Context) -> Result:
    mus = np.array(p["mus"])
    probe = [0.2, 0.5, 1.0]
    shape = (len(p["laws"]), p["sets"], len(mus))
    stable_tol, stable_q = np.zeros(shape), np.zeros(shape)
    boundary = np.zeros((len(p["laws"]), p["sets"], len(probe)))
    jobs = [(li, law, s) for li, law in enumerate(p["laws"]) for s in range(p["sets"])]
    for li, law, s in ctx.progress(jobs, desc="Fig. 2: sets of random grasps"):

        def compute(law=law, s=s):
            c, n = fgrasp.sample_generic(
                p["per_set"], normals=law, seed=ctx.subseed("fig2", law, s), threads=ctx.threads
            )
            first = fgrasp.first_stable_index(c, n, mus, threads=ctx.threads)
            first_q = fgrasp.first_stable_index(c, n, mus, q_min=p["q_min"], threads=ctx.threads)
            signed = fgrasp.quality(c, n, probe, signed=True, threads=ctx.threads)
            return {"first": first, "first_q": first_q, "boundary": np.mean(signed == 0, axis=0)}

        r = ctx.step(f"{law}-{s}", compute)
        j = np.arange(len(mus))
        stable_tol[li, s] = 100 * np.mean(r["first"][:, None] <= j, axis=0)
        stable_q[li, s] = 100 * np.mean(r["first_q"][:, None] <= j, axis=0)
        boundary[li, s] = 100 * r["boundary"]
    numbers = {"mus": p["mus"], "probe_mus": probe}
    for li, law in enumerate(p["laws"]):
        for crit, arr in (("tol", stable_tol), ("q001", stable_q)):
            numbers[f"{law}/{crit}/mean"] = arr[li].mean(axis=0).tolist()
            numbers[f"{law}/{crit}/std"] = arr[li].std(axis=0, ddof=1).tolist()
        numbers[f"{law}/boundary_pct"] = boundary[li].mean(axis=0).tolist()
    return Result(numbers, {"stable_tol": stable_tol, "stable_q": stable_q})


def _crit_label(crit: str, q_min: float) -> str:
    return "Q > tol" if crit == "tol" else f"Q > {q_min}"


def _closest(paper: float, ours: dict[str, float]) -> str:
    return min(ours, key=lambda k: abs(ours[k] - paper))


def _stability_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.generic import plot_stable_fractions

    x = r.numbers
    mus = np.array(x["mus"])
    curves = {}
    for law in p["laws"]:
        curves[f"{LAW_LABEL[law]}, Q > tol"] = (
            np.array(x[f"{law}/tol/mean"]),
            np.array(x[f"{law}/tol/std"]),
        )
        curves[f"{LAW_LABEL[law]}, Q > {p['q_min']}"] = (
            np.array(x[f"{law}/q001/mean"]),
            np.array(x[f"{law}/q001/std"]),
        )
    fig = plot_stable_fractions(mus, curves, ctx.figure("fig2_stable_fraction"), paper=PAPER_FIG2)
    cols = [(law, crit) for law in p["laws"] for crit in ("tol", "q001")]
    head = " | ".join(f"{LAW_LABEL[law]}, {_crit_label(crit, p['q_min'])}" for law, crit in cols)
    lines = [f"| mu | paper | {head} |", "|---|---|" + "---|" * len(cols)]
    verdicts = []
    for mu, paper in PAPER_FIG2.items():
        j = int(np.argmin(np.abs(mus - mu)))
        ours = {}
        cells = []
        for law, crit in cols:
            m, s = x[f"{law}/{crit}/mean"][j], x[f"{law}/{crit}/std"][j]
            ours[f"{LAW_LABEL[law]}, {_crit_label(crit, p['q_min'])}"] = m
            cells.append(f"{m:.3g} ± {s:.2g} %")
        src = "text" if mu in PAPER_FIG2_FROM_TEXT else "read off Fig. 2"
        lines.append(f"| {mu:g} | {paper:g} % ({src}) | " + " | ".join(cells) + " |")
        verdicts.append(f"mu = {mu:g}: {_closest(paper, ours)}")
    bnd = "; ".join(
        f"{LAW_LABEL[law]}: "
        + ", ".join(
            f"{v:.2f} % at mu = {m:g}" for m, v in zip(x["probe_mus"], x[f"{law}/boundary_pct"])
        )
        for law in p["laws"]
    )
    return "\n".join(
        [
            f"{p['sets']} sets of {p['per_set']} grasps from D(2) per normal convention, mu = 0, "
            f"0.1, ..., 5; "
            'mean ± standard deviation over the sets. "Q > tol" is fgrasp\'s force-closure test '
            f'(Q^ above {fgrasp.QUALITY_REL_TOL:g} x the largest wrench norm); "Q > {p["q_min"]}" '
            "is the threshold the paper uses for W'.",
            "",
            f"![Fig. 2](figures/{fig.name})",
            "",
            *lines,
            "",
            "Closest of our columns to each paper value: " + "; ".join(verdicts) + ".",
            "",
            "What explains the differences. The paper does not say how it drew the unit normals, "
            "and the "
            "two readings differ: uniform spherical angles crowd the poles and give more stable "
            "grasps "
            'than area-uniform normals. It also counts "Q > 0" in floating point. A grasp with a '
            "facet "
            "through the origin (for a contact pair whose wrenches span a hyperplane through the "
            "origin "
            "with the third cone on one side) has Q = 0 exactly, but floating point returns "
            "+-1e-17 and a "
            "naive test counts about half of them as stable; fgrasp snaps them to 0. Share of such "
            f"grasps measured here: {bnd}. So the paper's Fig. 2 numbers are expected above our "
            '"Q > tol" columns with area-uniform normals; nothing here is tuned to match.',
        ]
    )


GENERIC_STABILITY = Experiment(
    name="fig2_stability",
    title="IV-A, Fig. 2: the impact of friction on grasp stability",
    params=_stability_params,
    run=_stability_run,
    report=_stability_report,
)


# -- IV-B: friction sensitivity of generic grasps ---------------------------------------------
def _sensitivity_params(scale: str) -> dict:
    return {
        "count": 1_000_000 if scale == "paper" else 200_000,
        "chunk": 100_000,
        "mu": 0.6,
        "q_min": 0.001,
        "a": 0.2,
        "b": 1.0,
        "n": 20,
        "laws": list(NORMAL_LAWS),
    }


def _sensitivity_run(p: dict, ctx: Context) -> Result:
    numbers: dict = {"count": p["count"]}
    arrays: dict = {}
    chunks = [(law, k) for law in p["laws"] for k in range(0, p["count"], p["chunk"])]
    parts: dict[str, list] = {law: [] for law in p["laws"]}
    for law, start in ctx.progress(chunks, desc="Fig. 3: Q_0.6 and S of random grasps"):

        def compute(law=law, start=start):
            size = min(p["chunk"], p["count"] - start)
            # Chunk k of a larger sample: the seed names the chunk, so chunks are independent.
            c, n = fgrasp.sample_generic(
                size, normals=law, seed=ctx.subseed("fig3", law, start), threads=ctx.threads
            )
            q = fgrasp.quality(c, n, p["mu"], threads=ctx.threads)
            keep = np.flatnonzero(q > p["q_min"])
            s = fgrasp.sensitivity(c[keep], n[keep], p["a"], p["b"], p["n"], threads=ctx.threads)
            return {"q": q[keep], "s": s, "stable_tol": np.array(np.count_nonzero(q > 0))}

        parts[law].append(ctx.step(f"{law}-{start}", compute))
    for law in p["laws"]:
        q = np.concatenate([c["q"] for c in parts[law]])
        s = np.concatenate([c["s"] for c in parts[law]])
        arrays[f"{law}_q"], arrays[f"{law}_s"] = q, s
        numbers[f"{law}/w_prime"] = int(len(q))
        numbers[f"{law}/w_prime_per_million"] = len(q) * 1e6 / p["count"]
        numbers[f"{law}/stable_tol_pct"] = (
            100 * sum(int(c["stable_tol"]) for c in parts[law]) / p["count"]
        )
        numbers[f"{law}/s_mean"] = float(s.mean()) if len(s) else 0.0
        numbers[f"{law}/q_max"] = float(q.max()) if len(q) else 0.0
        numbers[f"{law}/s_max"] = float(s.max()) if len(s) else 0.0
    return Result(numbers, arrays)


def _sensitivity_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.generic import plot_quality_sensitivity

    x = r.numbers
    panels = {LAW_LABEL[law]: (r.arrays[f"{law}_q"], r.arrays[f"{law}_s"]) for law in p["laws"]}
    fig = plot_quality_sensitivity(
        panels,
        ctx.figure("fig3_left_quality_sensitivity"),
        title=r"Fig. 3 (left): $(Q_{0.6}, S^{20}_{0.2,1})$ of W'",
    )
    frac_paper = PAPER_W_PRIME / 1e6
    lines = [
        "| | paper | " + " | ".join(LAW_LABEL[l] for l in p["laws"]) + " |",
        "|---|---|" + "---|" * len(p["laws"]),
    ]
    cells = []
    for law in p["laws"]:
        w = x[f"{law}/w_prime"]
        se = np.sqrt(frac_paper * (1 - frac_paper) / p["count"]) * 1e6
        cells.append(
            f"{w} of {p['count']} ({x[f'{law}/w_prime_per_million']:.0f} per million, "
            f"{(x[f'{law}/w_prime_per_million'] - PAPER_W_PRIME) / se:+.1f} s.e. from the paper)"
        )
    lines.append(
        f"| W' = {{Q_0.6 > {p['q_min']}}} | {PAPER_W_PRIME} of 1000000 | "
        + " | ".join(cells)
        + " |"
    )
    lines.append(
        "| Q_0.6 > tol (force-closed) | - | "
        + " | ".join(f"{x[f'{l}/stable_tol_pct']:.2f} %" for l in p["laws"])
        + " |"
    )
    lines.append(
        "| mean S over W' | - | " + " | ".join(f"{x[f'{l}/s_mean']:.3f}" for l in p["laws"]) + " |"
    )
    closest = min(p["laws"], key=lambda l: abs(x[f"{l}/w_prime_per_million"] - PAPER_W_PRIME))
    return "\n".join(
        [
            f"{p['count']} grasps from D(2) per normal convention; W' = {{Q_0.6 > {p['q_min']}}}; "
            f"S^{p['n']}_{{{p['a']},{p['b']}}} of every grasp in W' (bisection path, held to the "
            f"literal "
            "definition in the tests).",
            "",
            f"![Fig. 3 left](figures/{fig.name})",
            "",
            *lines,
            "",
            f"The paper's |W'| lies closest to {LAW_LABEL[closest]}. The threshold 0.001 is immune "
            f"to the "
            "floating-point artifact of facets through the origin, so here only the normal "
            "convention "
            "matters; the standard errors (s.e.) are binomial at the paper's rate.",
        ]
    )


GENERIC_SENSITIVITY = Experiment(
    name="fig3_sensitivity",
    title="IV-B, Fig. 3 (left): friction sensitivity of generic grasps",
    params=_sensitivity_params,
    run=_sensitivity_run,
    report=_sensitivity_report,
)
