"""Sec. I and IV-C (Figs. 1, 5 and 6): grasps on the four parametric surfaces.

``fig6_surface_statistics`` samples the contacts and evaluates ``Q_0.6`` and ``S^20_{0.2,1}``
of all their triples (the expensive step, cached per surface); ``fig5_surfaces`` renders the
surfaces with the contacts and the example grasps chosen there; ``fig1_twisted_tube`` picks a
low- and a high-sensitivity grasp among the twisted tube's triples and plots ``Q_mu`` over
``mu``. Both read the statistics through ``ctx.result``, so the contacts are the same everywhere.
"""

from __future__ import annotations

import inspect
import math
import os
import shutil
from pathlib import Path

import numpy as np

import fgrasp
from fgrasp import surfaces as fs
from fgrasp.experiments.base import Context, Experiment, Result

STATS = "fig6_surface_statistics"
PAPER_FIG5 = "friction-paper-fig5-surfaces.png"
QUICK_COUNT = 60  # contacts per surface at the quick scale: C(60, 3) = 34 220 triples
PAPER_COUNT = 100  # the paper's 100 contacts: C(100, 3) = 161 700 triples

# The red points of the paper's Fig. 6, read off the page render (to about +-0.005 in Q and
# +-0.01 in S); the example grasps of Fig. 5 are the triples nearest to them.
PAPER_RED = {
    "bottle": (0.045, 0.14),
    "jar": (0.078, 0.22),
    "box": (0.055, 0.15),
    "twisted_tube": (0.056, 0.17),
}
PAPER_FIG1_S = {"blue": 0.1640, "red": 0.2287}  # Sec. III-A
LABEL = {
    "bottle": "bottle (S1)",
    "jar": "jar (S3)",
    "box": "box (S5)",
    "twisted_tube": "twisted tube (S7)",
}
FIG6_AXES = {"q": (0.0, 0.2), "s": (0.0, 0.5)}


def _surface_seed(ctx: Context, name: str) -> int:
    """The sampling seed of a surface's contacts, shared by all three experiments."""
    return ctx.subseed("surfaces", name)


# -- Fig. 6: (Q_0.6, S) of all triples -------------------------------------------------------
def _stats_params(scale: str) -> dict:
    return {
        "count": PAPER_COUNT if scale == "paper" else QUICK_COUNT,
        "mu": 0.6,
        "a": 0.2,
        "b": 1.0,
        "n": 20,
        "chunk": 20_000,
        "surfaces": list(fs.SURFACES),
        "example_targets": {k: list(v) for k, v in PAPER_RED.items()},
    }


def _nearest(q: np.ndarray, s: np.ndarray, target) -> int:
    """Index of the force-closed triple nearest to ``target`` in (Q, S), each axis scaled by
    the extent of Fig. 6 (0.2 in Q, 0.5 in S)."""
    fc = np.flatnonzero(q > 0)
    d = ((q[fc] - target[0]) / FIG6_AXES["q"][1]) ** 2 + (
        (s[fc] - target[1]) / FIG6_AXES["s"][1]
    ) ** 2
    return int(fc[np.argmin(d)])


def _stats_run(p: dict, ctx: Context) -> Result:
    numbers: dict = {"count": p["count"], "triples": math.comb(p["count"], 3)}
    arrays: dict = {}
    for name in p["surfaces"]:
        surface = fs.SURFACES[name]

        def compute(name=name, surface=surface):
            r = fs.evaluate_triples(
                surface,
                p["count"],
                seed=_surface_seed(ctx, name),
                mu=p["mu"],
                a=p["a"],
                b=p["b"],
                n=p["n"],
                chunk=p["chunk"],
                threads=ctx.threads,
                progress=lambda it: ctx.progress(it, desc=f"Fig. 6: Q and S of {name} triples"),
            )
            return {"uv": r.uv, "q": r.q, "s": r.s}

        r = ctx.step(name, compute)
        q, s = r["q"], r["s"]
        fc = q > 0
        phi = fgrasp.phi_from(q, s)
        example = _nearest(q, s, p["example_targets"][name])
        inside = (q <= FIG6_AXES["q"][1]) & (s <= FIG6_AXES["s"][1])
        numbers[name] = {
            "force_closed_pct": 100.0 * float(fc.mean()),
            "s_mean_fc": float(s[fc].mean()) if fc.any() else 0.0,
            "s_median_fc": float(np.median(s[fc])) if fc.any() else 0.0,
            "q_median_fc": float(np.median(q[fc])) if fc.any() else 0.0,
            "q_max": float(q.max()),
            "s_max": float(s.max()),
            "phi_max": float(phi[np.isfinite(phi)].max()) if fc.any() else 0.0,
            "phi_inf": int(np.count_nonzero(np.isinf(phi))),
            "phi_median_fc": float(np.median(phi[fc])) if fc.any() else 0.0,
            "outside_axes_pct": 100.0 * float(1.0 - inside.mean()),
            "example": example,
            "example_q": float(q[example]),
            "example_s": float(s[example]),
            "example_phi": float(phi[example]),
        }
        arrays[f"{name}_uv"], arrays[f"{name}_q"], arrays[f"{name}_s"] = r["uv"], q, s
    return Result(numbers, arrays)


def _stats_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.surfaces import plot_surface_statistics

    x = r.numbers
    names = p["surfaces"]
    panels = {LABEL[k]: (r.arrays[f"{k}_q"], r.arrays[f"{k}_s"]) for k in names}
    highlight = {LABEL[k]: [[x[k]["example_q"], x[k]["example_s"]]] for k in names}
    fig = plot_surface_statistics(
        panels,
        ctx.figure("fig6_surface_statistics"),
        highlight=highlight,
        xlim=FIG6_AXES["q"],
        ylim=FIG6_AXES["s"],
    )
    rows = [
        ("force-closed at mu = 0.6 (Q_0.6 > tol)", "force_closed_pct", "{:.1f} %"),
        ("median Q_0.6 over force-closed", "q_median_fc", "{:.4f}"),
        ("mean S over force-closed", "s_mean_fc", "{:.4f}"),
        ("median S over force-closed", "s_median_fc", "{:.4f}"),
        ("max Q_0.6", "q_max", "{:.4f}"),
        ("max S", "s_max", "{:.4f}"),
        ("median Phi over force-closed", "phi_median_fc", "{:.3f}"),
        ("max Phi (finite)", "phi_max", "{:.3f}"),
        ("triples outside the axes [0, 0.2] x [0, 0.5]", "outside_axes_pct", "{:.2f} %"),
    ]
    lines = ["| | " + " | ".join(LABEL[k] for k in names) + " |", "|---|" + "---|" * len(names)]
    for label, key, fmt in rows:
        lines.append(f"| {label} | " + " | ".join(fmt.format(x[k][key]) for k in names) + " |")
    lines.append(
        "| example grasp (red): (Q_0.6, S), ours | "
        + " | ".join(f"({x[k]['example_q']:.3f}, {x[k]['example_s']:.3f})" for k in names)
        + " |"
    )
    lines.append(
        "| red point of the paper's Fig. 6 (read off) | "
        + " | ".join(f"({PAPER_RED[k][0]:.3f}, {PAPER_RED[k][1]:.2f})" for k in names)
        + " |"
    )
    conc = sorted(names, key=lambda k: x[k]["q_median_fc"])
    fringe = max(names, key=lambda k: x[k]["outside_axes_pct"])
    inf_note = ""
    if any(x[k]["phi_inf"] for k in names):
        inf_note = (
            " Triples with S = 0 < Q_0.6 (Phi = inf: the quality does not change over [0.2, 1]) "
            "are left out of max Phi: "
            + ", ".join(f"{LABEL[k]} {x[k]['phi_inf']}" for k in names)
            + "."
        )
    scale_note = ""
    if p["count"] != PAPER_COUNT:
        scale_note = (
            f" At this (quick) scale each surface has {p['count']} contacts, i.e. {x['triples']} "
            f"triples instead of the paper's 161 700, to keep the run short; `--scale paper` "
            "uses 100 contacts. The shares and medians are estimates of the same quantities."
        )
    return "\n".join(
        [
            f"{p['count']} area-uniform contacts per surface (Arvo's stratified sampling, seeded "
            f"per surface), "
            f"all C({p['count']}, 3) = {x['triples']} triples, Q_{p['mu']} and "
            f"S^{p['n']}_{{{p['a']},{p['b']}}} "
            "of every triple (cone edges from the surface tangent t_theta, z = the surface's "
            "area-weighted "
            f"centre of mass). The paper's axes: Q in [0, 0.2], S in [0, 0.5].{scale_note}",
            "",
            f"![Fig. 6](figures/{fig.name})",
            "",
            *lines,
            "",
            "The paper gives no numbers for Fig. 6, only its axes and three observations: the "
            "cloud is "
            "concentrated towards the origin on every surface, the box has sparse fringes, and the "
            "bottle "
            "(top left) and the twisted tube (bottom right) are more concentrated towards the "
            "origin. Here, "
            "by median Q_0.6 of the force-closed triples, from most to least concentrated: "
            + ", ".join(f"{LABEL[k]} ({x[k]['q_median_fc']:.4f})" for k in conc)
            + f"; the surface with the largest share of triples beyond the axes is "
            f"{LABEL[fringe]}. "
            + (
                "This agrees with the paper: bottle and twisted tube are the two most "
                "concentrated. "
                if set(conc[:2]) == {"bottle", "twisted_tube"}
                else f"This agrees with the paper only in part: our two most concentrated are "
                f"{LABEL[conc[0]]} and "
                f"{LABEL[conc[1]]} (the medians are close, see the table; the paper's statement is "
                f"by eye). "
            )
            + "Differences to the paper's clouds come from the surfaces themselves: neither paper "
            "publishes the "
            "functions f, so ours are closed-form stand-ins (see Fig. 5) whose size, taper and cap "
            "shapes only "
            "resemble the renders, and Q scales with the torque arms, i.e. with the object's size "
            "about z." + inf_note,
            "",
            "Example grasps (red): the force-closed triple nearest, in axis-scaled distance, to "
            "the red point "
            "of the paper's Fig. 6 (read off the page render); they are drawn in Fig. 5.",
        ]
    )


SURFACE_STATISTICS = Experiment(
    name=STATS,
    title="IV-C, Fig. 6: grasp quality and friction sensitivity on the four surfaces",
    params=_stats_params,
    run=_stats_run,
    report=_stats_report,
)


# -- Fig. 5: the surfaces with contacts and example grasps ------------------------------------
def _fig5_params(scale: str) -> dict:
    return {"statistics": _stats_params(scale), "mu": 0.6}


def _fig5_run(p: dict, ctx: Context) -> Result:
    stats = ctx.result(STATS)
    numbers: dict = {}
    arrays: dict = {}
    for name in p["statistics"]["surfaces"]:
        uv = stats.arrays[f"{name}_uv"]
        example = stats.numbers[name]["example"]
        triple = fs.all_triples(len(uv))[example]
        arrays[f"{name}_uv"] = uv
        arrays[f"{name}_grasp"] = uv[triple]
        numbers[name] = {
            "triple": [int(i) for i in triple],
            "q": stats.numbers[name]["example_q"],
            "s": stats.numbers[name]["example_s"],
        }
    return Result(numbers, arrays)


def _paper_figure(name: str) -> Path | None:
    """The original figure: $FGRASP_PAPER_DIR (the paper directory or its figures/), else
    ../shared/paper/figures relative to the working directory, else relative to the checkout."""
    candidates = []
    env = os.environ.get("FGRASP_PAPER_DIR")
    if env:
        candidates += [Path(env) / "figures" / name, Path(env) / name]
    candidates.append(Path.cwd() / ".." / "shared" / "paper" / "figures" / name)
    repo = Path(fgrasp.__file__).resolve().parents[2]  # python/fgrasp/__init__.py in a checkout
    candidates.append(repo / ".." / "shared" / "paper" / "figures" / name)
    return next((c.resolve() for c in candidates if c.is_file()), None)


def _closed_form(name: str) -> str:
    doc = inspect.getdoc(getattr(fs, name)) or ""
    body = doc.split("\n\n", 1)
    return body[1].strip() if len(body) > 1 else doc


def _fig5_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.surfaces import plot_surfaces_grid

    names = p["statistics"]["surfaces"]
    ours = plot_surfaces_grid(
        {LABEL[k]: fs.SURFACES[k] for k in names},
        ctx.figure("fig5_surfaces"),
        contacts={LABEL[k]: r.arrays[f"{k}_uv"] for k in names},
        grasps={LABEL[k]: r.arrays[f"{k}_grasp"] for k in names},
        mu=p["mu"],
    )
    src = _paper_figure(PAPER_FIG5)
    if src is not None:
        dst = ctx.figure("paper_fig5_surfaces")
        shutil.copyfile(src, dst)
        side = [
            "| ours | the paper's Fig. 5 |",
            "|---|---|",
            f"| ![Fig. 5, ours](figures/{Path(ours).name}) | ![Fig. 5, paper](figures/{dst.name}) "
            f"|",
        ]
    else:
        side = [
            f"![Fig. 5, ours](figures/{Path(ours).name})",
            "",
            f"(The paper's figure `{PAPER_FIG5}` was not found: set FGRASP_PAPER_DIR to the paper "
            "directory to show it here.)",
        ]
    forms = []
    for k in names:
        forms += [f"**{LABEL[k]}** (`fgrasp.surfaces.{k}`):", "", "```", _closed_form(k), "```", ""]
    ex = "; ".join(
        f"{LABEL[k]}: contacts {r.numbers[k]['triple']}, (Q_0.6, S) = "
        f"({r.numbers[k]['q']:.3f}, {r.numbers[k]['s']:.3f})"
        for k in names
    )
    return "\n".join(
        [
            f"Each surface with its {p['statistics']['count']} sampled contacts (dots) and the "
            f"example grasp "
            f"(red: friction cones of half-angle atan({p['mu']}) about the inward normals, sticks "
            f"along the "
            "outward normals), the red point of Fig. 6. " + ex + ".",
            "",
            *side,
            "",
            'Neither the friction paper nor "Grasp Moduli Spaces" publishes the radius functions f '
            "of "
            "S_{f,a,b} = {(f(u,theta) cos theta, f(u,theta) sin theta, (1-u) a + u b)}; these "
            "closed forms "
            "were chosen to look like the renders, so shapes and proportions match by eye only:",
            "",
            *forms,
        ]
    )


FIG5_SURFACES = Experiment(
    name="fig5_surfaces",
    title="IV-C, Fig. 5: the four surfaces, sampled contacts and example grasps",
    params=_fig5_params,
    run=_fig5_run,
    report=_fig5_report,
    requires=(STATS,),
)


# -- Fig. 1: two grasps on the twisted tube ---------------------------------------------------
def _fig1_params(scale: str) -> dict:
    return {
        "statistics": _stats_params(scale),
        "surface": "twisted_tube",
        "margin": PAIR_MARGIN,
        "mus": [round(0.2 + 0.02 * i, 10) for i in range(41)],
    }


PAIR_MARGIN = 1.1  # red beats blue at mu = 0.6 and at mu = 1 by at most 10 %


def select_pair(
    q02: np.ndarray, q06: np.ndarray, q1: np.ndarray, s: np.ndarray, margin: float = PAIR_MARGIN
) -> tuple[int, int] | None:
    """The rule choosing Fig. 1's pair among triples with Q at mu = 0.2, 0.6, 1 and S.

    A pair (blue, red) is admissible when blue is force-closed at mu = 0.2 and red is not, red
    beats blue narrowly at the assumed friction and at high friction
    (``Q(blue) < Q(red) <= margin Q(blue)`` at mu = 0.6 and at mu = 1, so a ranking by Q_0.6
    prefers red while the two grasps are of the same quality, as in the paper), and blue is a
    good grasp (Q_0.6 at least the median over the force-closed triples). Of the admissible
    pairs, the one with the largest ratio S(red) / S(blue). Returns (blue, red) or None.
    """
    fc = q06 > 0
    if not fc.any():
        return None
    low = q02 == 0
    best, pair = 0.0, None
    for b in np.flatnonzero((q02 > 0) & (q06 >= np.median(q06[fc]))):
        rivals = np.flatnonzero(
            low & (q06 > q06[b]) & (q06 <= margin * q06[b]) & (q1 > q1[b]) & (q1 <= margin * q1[b])
        )
        if len(rivals) and s[b] > 0:
            r = int(rivals[np.argmax(s[rivals])])
            if s[r] / s[b] > best:
                best, pair = s[r] / s[b], (int(b), r)
    return pair


def _fig1_run(p: dict, ctx: Context) -> Result:
    stats = ctx.result(STATS)
    name = p["surface"]
    sp = p["statistics"]
    surface = fs.SURFACES[name]
    uv = stats.arrays[f"{name}_uv"]
    q06, s = stats.arrays[f"{name}_q"], stats.arrays[f"{name}_s"]

    def compute():
        r = fs.evaluate_triples(
            surface,
            sp["count"],
            seed=_surface_seed(ctx, name),
            mu=[sp["a"], sp["b"]],
            with_sensitivity=False,
            chunk=sp["chunk"],
            threads=ctx.threads,
            progress=lambda it: ctx.progress(it, desc=f"Fig. 1: Q_0.2 and Q_1 of {name} triples"),
        )
        if not np.array_equal(r.uv, uv):  # same seed, same contacts
            raise RuntimeError("the contacts of Fig. 1 differ from those of Fig. 6")
        return {"q02": r.q[:, 0], "q1": r.q[:, 1]}

    r = ctx.step("q_ends", compute)
    q02, q1 = r["q02"], r["q1"]
    pair = select_pair(q02, q06, q1, s, p["margin"])
    numbers: dict = {
        "stable_at_0.2": int(np.count_nonzero(q02 > 0)),
        "stable_at_0.6_not_0.2": int(np.count_nonzero((q06 > 0) & (q02 == 0))),
        "triples": len(q06),
        "found": pair is not None,
    }
    arrays: dict = {"mus": np.array(p["mus"])}
    if pair is None:
        return Result(numbers, arrays)
    triples = fs.all_triples(len(uv))
    mus = np.array(p["mus"])
    for label, t in zip(("blue", "red"), pair):
        g = uv[triples[t]]
        kw = dict(
            center=surface.center_of_mass, tangents=surface.cone_tangent(g), threads=ctx.threads
        )
        curve = fgrasp.quality(surface.point(g), surface.normal(g), mus, **kw)
        arrays[f"{label}_grasp"], arrays[f"{label}_curve"] = g, curve
        first = int(np.argmax(curve > 0)) if np.any(curve > 0) else -1
        numbers[label] = {
            "triple": [int(i) for i in triples[t]],
            "s": float(s[t]),
            "q_0.2": float(q02[t]),
            "q_0.6": float(q06[t]),
            "q_1": float(q1[t]),
            "first_stable_mu": float(mus[first]) if first >= 0 else None,
        }
    return Result(numbers, arrays)


def _fig1_report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.surfaces import plot_friction_curves

    x = r.numbers
    name = p["surface"]
    if not x["found"]:
        return (
            f"No pair found among the {x['triples']} triples of the {LABEL[name]}: "
            f"{x['stable_at_0.2']} are force-closed at mu = 0.2, and no admissible pair exists "
            f"under the rule "
            "of `select_pair` (see its docstring)."
        )
    mus = r.arrays["mus"]
    b, red = x["blue"], x["red"]
    curves = {
        f"blue, S = {b['s']:.4f}": (r.arrays["blue_curve"], "tab:blue"),
        f"red, S = {red['s']:.4f}": (r.arrays["red_curve"], "tab:red"),
    }
    grasps = {
        "blue": (r.arrays["blue_grasp"], "tab:blue"),
        "red": (r.arrays["red_grasp"], "tab:red"),
    }
    fig = plot_friction_curves(
        mus,
        curves,
        fs.SURFACES[name],
        grasps,
        ctx.figure("fig1_twisted_tube"),
        title=r"Fig. 1: $Q_\mu$ of two grasps on the twisted tube",
    )
    lines = [
        "| | paper, blue | ours, blue | paper, red | ours, red |",
        "|---|---|---|---|---|",
        f"| S^20_{{0.2,1}} | {PAPER_FIG1_S['blue']:.4f} | {b['s']:.4f} | {PAPER_FIG1_S['red']:.4f} "
        f"| {red['s']:.4f} |",
        f"| Q_0.2 | small, > 0 (read off Fig. 1) | {b['q_0.2']:.4f} | 0 | {red['q_0.2']:.4f} |",
        f"| Q_0.6 | about 0.08 (read off) | {b['q_0.6']:.4f} | about 0.085, above blue | "
        f"{red['q_0.6']:.4f} |",
        f"| Q_1 | about 0.14 (read off) | {b['q_1']:.4f} | about 0.15, above blue | "
        f"{red['q_1']:.4f} |",
        f"| first force-closed mu on the grid | 0.2 | {b['first_stable_mu']:.2f} | about 0.35 "
        f"(read off) | "
        f"{red['first_stable_mu']:.2f} |",
    ]
    ratio_paper = PAPER_FIG1_S["red"] / PAPER_FIG1_S["blue"]
    ratio = red["s"] / b["s"] if b["s"] > 0 else math.inf
    return "\n".join(
        [
            f"Two grasps among the {x['triples']} triples of the {LABEL[name]} (the contacts of "
            f"Fig. 6), "
            f"Q_mu at {len(mus)} values of mu in [0.2, 1]. Rule (`select_pair`): blue must be "
            f"force-closed at "
            "mu = 0.2 and red not; red must beat blue at mu = 0.6 and at mu = 1, by at most "
            f"{100 * (p['margin'] - 1):.0f} % (a ranking by Q_0.6 prefers red, yet the two are of "
            f"the same "
            "quality, as in the paper); blue must have at least the median Q_0.6 of the "
            "force-closed triples; of "
            "all such pairs, the one with the largest S(red) / S(blue). "
            f"{x['stable_at_0.2']} triples are force-closed at 0.2, {x['stable_at_0.6_not_0.2']} "
            f"at 0.6 but "
            "not at 0.2.",
            "",
            f"![Fig. 1](figures/{fig.name})",
            "",
            *lines,
            "",
            f"The phenomenon is the paper's: a ranking by Q_0.6 prefers red, a ranking by S "
            f"prefers blue, and "
            f"only blue is force-closed over the whole interval [0.2, 1]. Our S are {b['s']:.4f} "
            f"and "
            f"{red['s']:.4f} (ratio red/blue {ratio:.2f}; the paper's {ratio_paper:.2f}). The "
            f"values differ "
            "because the paper's pair was chosen (it does not say how) on its own twisted tube, "
            "whose radius function is not "
            "published (ours is a closed-form stand-in of a similar size), from its own 100 random "
            "contacts; "
            "S scales with Q, which scales with the torque arms about z, so only the ordering and "
            "the shape of "
            "the curves are comparable, not the digits. The rule does not use the paper's S "
            "values. Our "
            "pair has lower Q than the paper's: the rule only asks blue to reach the median "
            "quality, and the "
            "paper does not say how its pair was chosen.",
        ]
    )


FIG1_TWISTED_TUBE = Experiment(
    name="fig1_twisted_tube",
    title="I, Fig. 1: Q_mu over mu for a low- and a high-sensitivity grasp on the twisted tube",
    params=_fig1_params,
    run=_fig1_run,
    report=_fig1_report,
    requires=(STATS,),
)
