"""Sec. IV-D (Figs. 7-9) and IV-E (Fig. 10): grasp synthesis by gradient ascent.

``fig7_8_phi_ascent`` seeds one grasp per non-empty 0.025 x 0.025 box of the (Q_0.6, S) cloud
of ``fig6_surface_statistics`` (the same contacts and triples as Fig. 6) and ascends Phi;
``fig9_phi_trajectories`` draws one of those ascents per surface; ``fig10_algorithm1`` runs
Algorithm 1 and the plain baseline on the 120 triples of 10 random contacts, 10 times.
"""

from __future__ import annotations

import math

import numpy as np

import fgrasp
from fgrasp import surfaces as fs
from fgrasp import synthesis as sy
from fgrasp.experiments.base import Context, Experiment, Result

STATS = "fig6_surface_statistics"  # the (Q_0.6, S) clouds of Fig. 6 (experiments/surfaces.py)
SURFACE_NAMES = ("bottle", "box")
PAPER_PHI_FINAL = (0.4, 0.62)  # Fig. 8, read off the page render
PAPER_SEEDS = {"bottle": 48, "box": 70}  # bars in Fig. 8 (read off its x axes)
# Fig. 10, % stable at mu_end = 0.2 over the 10 runs (ranges read off the figure).
PAPER_FIG10 = {
    "bottle": {"alg1": (65, 90), "plain": (25, 60), "random": (0, 3)},
    "box": {"alg1": (25, 47), "plain": (10, 31), "random": (0, 3)},
}
SEGMENT = 50  # ascent steps per cached step, so that a killed run resumes mid-ascent


def _kw(ctx: Context) -> dict:
    return {"threads": ctx.threads}


def _grasps(surface, uv) -> dict:
    return {"contacts": surface.point(uv), "normals": surface.normal(uv)}


def _q_and_s(surface, uv, p, ctx) -> tuple[np.ndarray, np.ndarray]:
    g = _grasps(surface, uv)
    kw = dict(center=surface.center_of_mass, tangents=surface.cone_tangent(uv), **_kw(ctx))
    q = fgrasp.quality(g["contacts"], g["normals"], p["mu"], **kw)
    s = fgrasp.sensitivity(g["contacts"], g["normals"], p["a"], p["b"], p["n"], **kw)
    return np.asarray(q), np.asarray(s)


# -- Figs. 7 and 8: ascent on Phi from one seed per (Q, S) box -------------------------------
def _phi_params(scale: str) -> dict:
    return {
        "surfaces": list(SURFACE_NAMES),
        "steps": 200 if scale == "paper" else 100,
        "delta": 0.002,
        "h": sy.FD_STEP,
        "scheme": "forward",
        "rule": "normalized",
        "mu": 0.6,
        "a": 0.2,
        "b": 1.0,
        "n": 20,
        "box": 0.025,
        "region": [[0.01, 0.285], [0.01, 0.385]],
        # Both gradients side by side; Fig. 9 and the figures show the first.
        "gradients": ["analytic", "fd"],
    }


def _phi_key(name: str, gradient: str) -> str:
    """The result key of one surface and gradient: the surface's name for the exact gradient."""
    return name if gradient == "analytic" else f"{name}_{gradient}"


def _phi_columns(p: dict) -> list[tuple[str, str, str]]:
    """(key, surface, gradient) of every ascent, gradient-major."""
    return [(_phi_key(n, g), n, g) for g in p["gradients"] for n in p["surfaces"]]


def select_seeds(
    q: np.ndarray, s: np.ndarray, region, box: float, rng: np.random.Generator
) -> np.ndarray:
    """One index per non-empty ``box x box`` cell of ``region = [[q0, q1], [s0, s1]]`` in
    (Q, S), drawn uniformly among the points of the cell (Sec. IV-D: "picked a grasp from the
    grey sample points for each non-empty box"); cells in row-major order (Q, then S)."""
    (q0, q1), (s0, s1) = region
    nq, ns = round((q1 - q0) / box), round((s1 - s0) / box)
    inside = (q >= q0) & (q < q0 + nq * box) & (s >= s0) & (s < s0 + ns * box)
    idx = np.flatnonzero(inside)
    cell = np.floor((q[idx] - q0) / box).astype(int) * ns + np.floor((s[idx] - s0) / box).astype(
        int
    )
    picks = []
    for c in np.unique(cell):
        members = idx[cell == c]
        picks.append(int(members[rng.integers(len(members))]))
    return np.array(picks, dtype=np.intp)


def _phi_run(p: dict, ctx: Context) -> Result:
    stats = ctx.result(STATS)
    numbers: dict = {}
    arrays: dict = {}
    for key, name, gradient in _phi_columns(p):
        surface = fs.SURFACES[name]
        uv_c, q_c, s_c = (stats.arrays[f"{name}_{k}"] for k in ("uv", "q", "s"))
        triples = fs.all_triples(len(uv_c))
        seeds = select_seeds(
            q_c, s_c, p["region"], p["box"], np.random.default_rng(ctx.subseed("fig7", name))
        )
        x = uv_c[triples[seeds]]
        parts, values = [x], []
        for start in ctx.progress(
            range(0, p["steps"], SEGMENT), desc=f"Fig. 7: ascent on Phi, {name}, {gradient}"
        ):

            def compute(x=x, start=start, surface=surface, gradient=gradient):
                r = sy.ascend_phi(
                    surface,
                    x,
                    mu=p["mu"],
                    a=p["a"],
                    b=p["b"],
                    n=p["n"],
                    steps=min(SEGMENT, p["steps"] - start),
                    delta=p["delta"],
                    h=p["h"],
                    rule=p["rule"],
                    scheme=p["scheme"],
                    return_trajectory=True,
                    return_values=True,
                    gradient=gradient,
                    **_kw(ctx),
                )
                return {"traj": r.trajectory[1:], "values": r.values[:-1]}

            seg = ctx.step(f"{key}-steps-{start}", compute)
            parts.append(seg["traj"])
            values.append(seg["values"])
            x = seg["traj"][-1]
        traj = np.concatenate([parts[0][None], *parts[1:]])
        q1, s1 = _q_and_s(surface, traj[-1], p, ctx)
        q0, s0 = q_c[seeds], s_c[seeds]
        phi0, phi1 = fgrasp.phi_from(q0, s0), fgrasp.phi_from(q1, s1)
        vals = np.concatenate(values + [phi1[None]])  # (steps + 1, G), Phi along the ascent
        fin = np.isfinite(phi1)
        numbers[key] = {
            "cloud_contacts": int(len(uv_c)),
            "cloud_triples": int(len(q_c)),
            "seeds": int(len(seeds)),
            "phi_before_median": float(np.median(phi0)),
            "phi_before_max": float(phi0.max()),
            "phi_after_min": float(phi1[fin].min()) if fin.any() else None,
            "phi_after_median": float(np.median(phi1)),
            "phi_after_max": float(phi1[fin].max()) if fin.any() else None,
            "phi_after_inf": int(np.count_nonzero(~fin)),
            "improved": int(np.count_nonzero(phi1 > phi0)),
            "in_paper_band": int(
                np.count_nonzero((phi1 >= PAPER_PHI_FINAL[0]) & (phi1 <= PAPER_PHI_FINAL[1]))
            ),
            "last_below_best": float(np.max(np.where(fin, vals.max(axis=0) - phi1, 0.0))),
            "q_before_median": float(np.median(q0)),
            "q_after_median": float(np.median(q1)),
            "s_before_median": float(np.median(s0)),
            "s_after_median": float(np.median(s1)),
            "force_closed_after": int(np.count_nonzero(q1 > 0)),
        }
        arrays.update(
            {
                f"{key}_seeds": seeds,
                f"{key}_traj": traj,
                f"{key}_values": vals,
                f"{key}_q0": q0,
                f"{key}_s0": s0,
                f"{key}_q1": q1,
                f"{key}_s1": s1,
            }
        )
    return Result(numbers, arrays)


def fig9_pick(s0: np.ndarray) -> int:
    """The seed shown in Fig. 9: the one with the largest initial S (the top of the cloud,
    where the paper's red dots of Fig. 7 sit)."""
    return int(np.argmax(s0))


def _phi_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.synthesis import plot_phi_bars, plot_phi_scatter

    stats = ctx.result(STATS)
    x = r.numbers
    panels, bars = {}, {}
    for name in p["surfaces"]:
        a = r.arrays
        key = _phi_key(name, p["gradients"][0])
        panels[f"{name}: {x[key]['seeds']} seed grasps"] = {
            "cloud_q": stats.arrays[f"{name}_q"],
            "cloud_s": stats.arrays[f"{name}_s"],
            "q0": a[f"{key}_q0"],
            "s0": a[f"{key}_s0"],
            "q1": a[f"{key}_q1"],
            "s1": a[f"{key}_s1"],
            "picked": [fig9_pick(a[f"{key}_s0"])],
        }
        bars[name] = (
            fgrasp.phi_from(a[f"{key}_q0"], a[f"{key}_s0"]),
            fgrasp.phi_from(a[f"{key}_q1"], a[f"{key}_s1"]),
        )
    f7 = plot_phi_scatter(panels, ctx.figure("fig7_phi_ascent"))
    f8 = plot_phi_bars(bars, ctx.figure("fig8_phi_bars"), paper_band=PAPER_PHI_FINAL)

    def fmt(v):
        return "-" if v is None else f"{v:.3f}"

    columns = _phi_columns(p)
    how = {"analytic": "exact gradient", "fd": "differences"}
    rows = [
        "| | paper | " + " | ".join(f"{n}, {how.get(g, g)}" for _, n, g in columns) + " |",
        "|---|---|" + "---|" * len(columns),
    ]
    table = [
        (
            "seed grasps (non-empty boxes)",
            f"bottle {PAPER_SEEDS['bottle']}, box {PAPER_SEEDS['box']} (bars of Fig. 8)",
            lambda d: f"{d['seeds']}",
        ),
        (
            "Phi raised by the ascent",
            "almost all (Fig. 7)",
            lambda d: f"{d['improved']} of {d['seeds']}",
        ),
        (
            "median Phi: seed -> final",
            "-",
            lambda d: f"{d['phi_before_median']:.3f} -> {d['phi_after_median']:.3f}",
        ),
        (
            "final Phi, min - max (finite)",
            "about 0.4 - 0.62 (Fig. 8)",
            lambda d: f"{fmt(d['phi_after_min'])} - {fmt(d['phi_after_max'])}",
        ),
        (
            "final Phi in [0.4, 0.62]",
            "most bars",
            lambda d: f"{d['in_paper_band']} of {d['seeds']}",
        ),
        ("final Phi = inf (S = 0 < Q)", "-", lambda d: f"{d['phi_after_inf']}"),
        (
            "median Q_0.6: seed -> final",
            "moves right (Fig. 7)",
            lambda d: f"{d['q_before_median']:.3f} -> {d['q_after_median']:.3f}",
        ),
        (
            "median S: seed -> final",
            "moves down (Fig. 7)",
            lambda d: f"{d['s_before_median']:.3f} -> {d['s_after_median']:.3f}",
        ),
        ("last iterate below the best one, max", "-", lambda d: f"{d['last_below_best']:.3f}"),
    ]
    for label, paper, cell in table:
        rows.append(
            f"| {label} | {paper} | " + " | ".join(cell(x[k]) for k, _, _ in columns) + " |"
        )
    first = x[_phi_key(p["surfaces"][0], p["gradients"][0])]
    last = x[_phi_key(p["surfaces"][-1], p["gradients"][0])]
    return "\n".join(
        [
            f"Seeds: one triple per non-empty {p['box']} x {p['box']} box of [{p['region'][0][0]}, "
            f"{p['region'][0][1]}] x [{p['region'][1][0]}, {p['region'][1][1]}] in (Q_0.6, S), "
            f"drawn at random "
            f"within the box, from the {first['cloud_triples']} triples of "
            f"{first['cloud_contacts']} contacts "
            f"of `{STATS}` (the grey cloud, the same as Fig. 6). Then {p['steps']} steps of "
            f"fixed-length "
            f"gradient ascent on H = Phi^{p['n']}_{{{p['a']},{p['b']},{p['mu']}}}: each step moves "
            f"the grasp by "
            f"delta = {p['delta']} in (u, theta) coordinates along the gradient, u clipped to "
            "[0, 1], theta wrapped (see `fgrasp.synthesis`), once with the exact gradient of Phi "
            f"(`fgrasp.phi_gradient`) and once with {p['scheme']} differences (h = {p['h']:g}); "
            "the figures show the first.",
            "",
            f"![Fig. 7](figures/{f7.name})",
            "",
            f"![Fig. 8](figures/{f8.name})",
            "",
            *rows,
            "",
            "What explains the differences. The seed counts depend on how many boxes the cloud "
            "fills, "
            "so on our closed-form stand-ins for the paper's unpublished surfaces and on the "
            "number of "
            "contacts of the cloud (fewer at the quick scale). The paper gives no step size for "
            "this "
            f"experiment; we use delta = {p['delta']}: Phi drops to its Q = 0 plateau at the edge "
            f"of force "
            "closure, where a fixed-step ascent stops for good, and on the box (whose rims are "
            "narrow bands "
            "in u) longer steps of 0.005-0.05 threw seeds onto it (see "
            "`fgrasp.synthesis.ascend_phi`). "
            f"The paper remarks that the final Phi seems bounded by similar values on both "
            f"surfaces; ours are "
            f"too: largest final Phi {fmt(first['phi_after_max'])} and "
            f"{fmt(last['phi_after_max'])} against the paper's about 0.62. Our "
            f"lowest final "
            "values lie below the paper's 0.4 where a seed starts far from any good grasp: with "
            "steps of "
            f"{p['delta']}, {p['steps']} steps travel {p['delta'] * p['steps']:.2g} coordinate "
            f"units"
            + (
                ", and the quick scale runs fewer steps than the paper's 200."
                if p["steps"] < 200
                else "."
            ),
        ]
    )


PHI_ASCENT = Experiment(
    name="fig7_8_phi_ascent",
    title="IV-D, Figs. 7 and 8: gradient ascent on Phi",
    params=_phi_params,
    run=_phi_run,
    report=_phi_report,
    requires=(STATS,),
)


# -- Fig. 9: two ascents drawn on the surfaces -----------------------------------------------
def _traj_params(scale: str) -> dict:
    return {"mus": [round(0.2 + 0.02 * i, 10) for i in range(41)], "phi_ascent": _phi_params(scale)}


def _traj_run(p: dict, ctx: Context) -> Result:
    ascent = ctx.result(PHI_ASCENT.name)
    pa = p["phi_ascent"]
    numbers, arrays = {}, {"mus": np.array(p["mus"])}
    for name in pa["surfaces"]:
        surface = fs.SURFACES[name]
        key = _phi_key(name, pa["gradients"][0])  # the ascent the figures show
        i = fig9_pick(ascent.arrays[f"{key}_s0"])
        traj = ascent.arrays[f"{key}_traj"][:, i]
        curves = []
        for g in (traj[0], traj[-1]):
            kw = dict(center=surface.center_of_mass, tangents=surface.cone_tangent(g), **_kw(ctx))
            curves.append(
                np.asarray(fgrasp.quality(surface.point(g), surface.normal(g), p["mus"], **kw))
            )
        vals = ascent.arrays[f"{key}_values"][:, i]
        first = [
            float(np.array(p["mus"])[np.argmax(c > 0)]) if np.any(c > 0) else None for c in curves
        ]
        numbers[name] = {
            "seed": i,
            "phi_before": float(vals[0]),
            "phi_after": float(vals[-1]),
            "q0.6_before": float(ascent.arrays[f"{key}_q0"][i]),
            "q0.6_after": float(ascent.arrays[f"{key}_q1"][i]),
            "s_before": float(ascent.arrays[f"{key}_s0"][i]),
            "s_after": float(ascent.arrays[f"{key}_s1"][i]),
            "first_stable_mu_before": first[0],
            "first_stable_mu_after": first[1],
            "q_at_0.2": [float(c[0]) for c in curves],
            "q_at_1": [float(c[-1]) for c in curves],
        }
        arrays.update(
            {f"{name}_traj": traj, f"{name}_before": curves[0], f"{name}_after": curves[1]}
        )
    return Result(numbers, arrays)


def _traj_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.synthesis import plot_ascent_trajectories

    names = p["phi_ascent"]["surfaces"]
    x = r.numbers
    rows = [
        {
            "surface": fs.SURFACES[n],
            "trajectory": r.arrays[f"{n}_traj"],
            "mus": r.arrays["mus"],
            "q_before": r.arrays[f"{n}_before"],
            "q_after": r.arrays[f"{n}_after"],
            "title": f"{n}: Phi {x[n]['phi_before']:.3f} -> {x[n]['phi_after']:.3f}",
        }
        for n in names
    ]
    fig = plot_ascent_trajectories(rows, ctx.figure("fig9_phi_trajectories"))

    def mu(v):
        return "never" if v is None else f"{v:g}"

    lines = [
        "| | paper (Fig. 9, read off) | " + " | ".join(names) + " |",
        "|---|---|" + "---|" * len(names),
    ]
    lines.append(
        "| Q_0.6, S: seed -> final | bottle: red stable from mu ~ 0.55, steep; blue stable from "
        "0.2, "
        "flat | "
        + " | ".join(
            f"({x[n]['q0.6_before']:.3f}, {x[n]['s_before']:.3f}) -> ({x[n]['q0.6_after']:.3f}, "
            f"{x[n]['s_after']:.3f})"
            for n in names
        )
        + " |"
    )
    lines.append(
        "| first stable mu: seed -> final | bottle ~0.55 -> 0.2; box ~0.5 -> 0.2 | "
        + " | ".join(
            f"{mu(x[n]['first_stable_mu_before'])} -> {mu(x[n]['first_stable_mu_after'])}"
            for n in names
        )
        + " |"
    )
    lines.append(
        "| Q_1: seed -> final | bottle 0.16 -> 0.03; box 0.17 -> 0.21 | "
        + " | ".join(f"{x[n]['q_at_1'][0]:.3f} -> {x[n]['q_at_1'][1]:.3f}" for n in names)
        + " |"
    )
    return "\n".join(
        [
            "For each surface the seed grasp of Fig. 7 with the largest initial S (red in Fig. 7; "
            "the paper's red "
            "dots sit at the top of the cloud too): Q_mu over mu in [0.2, 1] for the seed (red) "
            "and the ascended "
            "grasp (blue), and the contacts' paths over the ascent (faint lines; red sticks the "
            "seed, blue the "
            "result).",
            "",
            f"![Fig. 9](figures/{fig.name})",
            "",
            *lines,
            "",
            "The paper's example grasps are not given in coordinates, so ours are different "
            "grasps; what should "
            "agree is the shape: the seed is stable only at high friction with a steep Q_mu, the "
            "result stable "
            "over (most of) [0.2, 1] with a flatter one.",
        ]
    )


PHI_TRAJECTORIES = Experiment(
    name="fig9_phi_trajectories",
    title="IV-D, Fig. 9: two ascents on Phi",
    params=_traj_params,
    run=_traj_run,
    report=_traj_report,
    requires=(PHI_ASCENT.name,),
)


# -- Fig. 10: Algorithm 1 against plain ascent and random triples -----------------------------
def _alg1_params(scale: str) -> dict:
    paper = scale == "paper"
    return {
        "surfaces": list(SURFACE_NAMES),
        "runs": 10 if paper else 2,
        "contacts": 10,
        "mu_start": 1.0,
        "mu_end": 0.2,
        "N": 50 if paper else 8,
        "M": 40 if paper else 8,
        "plain_steps": 200 if paper else 64,
        "delta": 0.05,
        "h": sy.FD_STEP,
        "scheme": "forward",
        "rule": "normalized",
        # Both gradients side by side: the exact one (the default) and the forward differences.
        "gradients": ["analytic", "fd"],
    }


def _method_key(what: str, gradient: str) -> str:
    """``plain`` / ``alg1`` for the default analytic gradient, ``plain_fd`` / ``alg1_fd`` else."""
    return what if gradient == "analytic" else f"{what}_{gradient}"


def _stable(surface, uv, mu, ctx) -> np.ndarray:
    g = _grasps(surface, uv)
    return np.asarray(
        fgrasp.force_closure(
            g["contacts"],
            g["normals"],
            mu,
            center=surface.center_of_mass,
            tangents=surface.cone_tangent(uv),
            **_kw(ctx),
        )
    )


# Checkpoints of Fig. 10: Algorithm 1 in stages of this many friction values, the baseline in
# stages of this many steps (a stage continues from the previous one's result, so the stages
# together are one run: see algorithm1's `levels`).
_ALG1_STAGE_LEVELS = 5
_PLAIN_STAGE_STEPS = 50
_FIG10_BLOCK = 5


def _alg1_run(p: dict, ctx: Context) -> Result:
    common = dict(delta=p["delta"], h=p["h"], rule=p["rule"], scheme=p["scheme"])
    methods = [
        (what, gradient) for gradient in p["gradients"] for what in ("alg1", "plain")
    ]  # fmt: skip
    keys = ["random"] + [_method_key(*m) for m in methods]
    pct = {(n, k): [] for n in p["surfaces"] for k in keys}
    arrays: dict = {}
    triples = math.comb(p["contacts"], 3)
    # The runs of a surface ascend in batches of _FIG10_BLOCK runs (the grasps are independent:
    # the same result as run by run, with a fraction of the per-call cost), each method and
    # block a chain of checkpointed stages; the chains run side by side.
    alg1_stages = [
        range(a, min(a + _ALG1_STAGE_LEVELS, p["N"])) for a in range(0, p["N"], _ALG1_STAGE_LEVELS)
    ]
    plain_stages = [
        min(_PLAIN_STAGE_STEPS, p["plain_steps"] - a)
        for a in range(0, p["plain_steps"], _PLAIN_STAGE_STEPS)
    ]
    start: dict = {}
    for name in p["surfaces"]:
        runs = [
            fs.SURFACES[name].sample(p["contacts"], seed=ctx.subseed("fig10", name, run))[0]
            for run in range(p["runs"])
        ]
        start[name] = np.concatenate([uv[fs.all_triples(p["contacts"])] for uv in runs])
    blocks = [range(a, min(a + _FIG10_BLOCK, p["runs"])) for a in range(0, p["runs"], _FIG10_BLOCK)]
    # The current iterate of each chain: (surface, method, first run of the block) -> (G, 3, 2).
    x = {
        (n, _method_key(*m), blk.start): start[n][blk.start * triples : blk.stop * triples]
        for n in p["surfaces"]
        for m in methods
        for blk in blocks
    }

    def stage(name, what, gradient, block, key, arg):
        surface = fs.SURFACES[name]
        method = _method_key(what, gradient)

        def run(threads):
            here = x[name, method, block.start]
            if what == "plain":

                def compute():
                    return {
                        "x": sy.ascend(
                            surface,
                            here,
                            p["mu_end"],
                            steps=arg,
                            threads=threads,
                            gradient=gradient,
                            **common,
                        ).coords
                    }
            else:

                def compute():
                    return {
                        "x": sy.algorithm1(
                            surface,
                            here,
                            mu_start=p["mu_start"],
                            mu_end=p["mu_end"],
                            N=p["N"],
                            M=p["M"],
                            levels=arg,
                            threads=threads,
                            gradient=gradient,
                            **common,
                        ).coords
                    }

            x[name, method, block.start] = ctx.step(
                f"{name}-{what}-{gradient}-runs{block.start}-{key}", compute
            )["x"]

        return run

    # The long chains first, so that the short ones fill the cores at the end.
    chains = [
        [stage(n, "alg1", gradient, blk, levels.start, levels) for levels in alg1_stages]
        for gradient in p["gradients"]
        for n in p["surfaces"]
        for blk in blocks
    ]
    chains += [
        [stage(n, "plain", gradient, blk, k, steps) for k, steps in enumerate(plain_stages)]
        for gradient in p["gradients"]
        for n in p["surfaces"]
        for blk in blocks
    ]
    ctx.run_chains(chains, desc="Fig. 10: Algorithm 1 and plain ascent")
    for name in p["surfaces"]:
        surface = fs.SURFACES[name]
        ends = {"random": start[name]}
        for k in keys[1:]:
            ends[k] = np.concatenate([x[name, k, blk.start] for blk in blocks])
        stable = {k: _stable(surface, end, p["mu_end"], ctx) for k, end in ends.items()}
        for run in range(p["runs"]):
            rows = slice(run * triples, (run + 1) * triples)
            for k in ends:
                pct[name, k].append(100.0 * float(np.mean(stable[k][rows])))
            for k in keys[1:]:
                arrays[f"{name}_{run}_{k}_end"] = ends[k][rows]
    numbers: dict = {}
    for name in p["surfaces"]:
        numbers[name] = {}
        for k in keys:
            v = np.array(pct[name, k])
            numbers[name][k] = {
                "runs": v.tolist(),
                "min": float(v.min()),
                "max": float(v.max()),
                "mean": float(v.mean()),
            }
    return Result(numbers, arrays)


def _alg1_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.synthesis import plot_stable_runs

    x = r.numbers
    # The figure shows the first gradient of the list (the exact one by default).
    shown = p["gradients"][0]
    panels = {
        f"{n}: {math.comb(p['contacts'], 3)} triples per run, % with Q_{p['mu_end']} > 0": {
            "random": x[n]["random"]["runs"],
            **{k: x[n][_method_key(k, shown)]["runs"] for k in ("plain", "alg1")},
            "paper": PAPER_FIG10[n],
        }
        for n in p["surfaces"]
    }
    fig = plot_stable_runs(panels, ctx.figure("fig10_algorithm1"))
    gradient_label = {"analytic": "exact gradient", "fd": "forward differences"}
    label = {"random": "random triples"}
    for gradient in p["gradients"]:
        how = gradient_label.get(gradient, gradient)
        label[_method_key("plain", gradient)] = (
            f"plain ascent of F_{p['mu_end']} (M = {p['plain_steps']}), {how}"
        )
        label[_method_key("alg1", gradient)] = f"Algorithm 1 (N = {p['N']}, M = {p['M']}), {how}"
    rows = [
        "| surface | method | paper (range over 10 runs) | ours: min - max (mean) | ours per run |",
        "|---|---|---|---|---|",
    ]
    for n in p["surfaces"]:
        for k in label:
            lo, hi = PAPER_FIG10[n][k.split("_")[0]]
            d = x[n][k]
            rows.append(
                f"| {n} | {label[k]} | about {lo} - {hi} % | {d['min']:.1f} - {d['max']:.1f} % "
                f"({d['mean']:.1f} %) | " + ", ".join(f"{v:.0f}" for v in d["runs"]) + " |"
            )
    reduced = p["N"] != 50 or p["M"] != 40 or p["plain_steps"] != 200 or p["runs"] != 10
    return "\n".join(
        [
            f"{p['runs']} runs per surface; each run samples {p['contacts']} area-uniform contacts "
            f"and takes all "
            f"{math.comb(p['contacts'], 3)} triples. Stable: Q_{p['mu_end']} > 0 under fgrasp's "
            f"force-closure "
            f"tolerance. Algorithm 1: mu from {p['mu_start']} to {p['mu_end']} in N = {p['N']} "
            f"values, M = {p['M']} "
            f"ascent steps of F_mu each; baseline: {p['plain_steps']} steps on F_{p['mu_end']}; "
            f"both with fixed-length "
            f"steps delta = {p['delta']} in (u, theta) (see `fgrasp.synthesis`), each with the "
            "exact gradient of F_mu (`fgrasp.quality_gradient`, one evaluation per grasp and "
            f"step) and with forward differences (h = {p['h']:g}, 7 evaluations); the figure "
            f"shows the {gradient_label.get(shown, shown)}."
            + (
                " **Reduced sizes (quick scale)**: fewer runs and steps than the paper's 10 runs, "
                "N = 50, M = 40, "
                "200 baseline steps, so these shares need not match paper-size runs "
                "(bench/RESULTS.md has one "
                "run per surface at the paper's sizes; `--scale paper` runs all ten)."
                if reduced
                else ""
            ),
            "",
            f"![Fig. 10](figures/{fig.name})",
            "",
            *rows,
            "",
            "What explains the differences. The ordering (random << plain ascent < Algorithm 1, "
            "bottle above box) "
            "is the paper's claim and what to check. The exact shares depend on the surfaces "
            "(closed-form "
            "stand-ins for the paper's unpublished ones: the box's flat faces and thin rim leave "
            "few triples "
            'that can be force-closed at mu = 0.2), on the reading of "fixed step size" (we move a '
            "fixed length "
            "delta per step; a raw step delta * gradient, with |grad F_mu| between about 0.15 and "
            "8 here, moves "
            "0.15-8 times as far and changes these shares visibly: compare with `--set "
            "fig10_algorithm1.rule=gradient`), "
            "and, with 120 grasps per run, on sampling noise of about +-4 points per run.",
        ]
    )


ALGORITHM1 = Experiment(
    name="fig10_algorithm1",
    title="IV-E, Fig. 10: Algorithm 1 for low friction",
    params=_alg1_params,
    run=_alg1_run,
    report=_alg1_report,
)

SYNTHESIS_EXPERIMENTS = (PHI_ASCENT, PHI_TRAJECTORIES, ALGORITHM1)
