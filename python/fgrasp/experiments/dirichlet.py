"""Sec. IV-B: the Dirichlet model of (Q_0.6, S) over W' (Fig. 3 right, Fig. 4, Table I)."""

from __future__ import annotations

import itertools

import numpy as np

from fgrasp import stats
from fgrasp.constants import TABLE_I_Q_MINS, TABLE_I_S_MAXS
from fgrasp.experiments.base import Context, Experiment, Result
from fgrasp.experiments.generic import LAW_LABEL

# The paper's numbers (Sec. IV-B, Table I), for reports that set ours beside them.
PAPER_ALPHA = np.array([1.0001, 2.2273, 9.8739])
PAPER_E1 = np.array([0.5756, 0.9094])
PAPER_E2 = np.array([0.0017, 1.0762])
PAPER_P_VALUE = 0.833
#: Table I, fitted probabilities: rows ``Q >= q_min``, columns ``S <= s_max``.
PAPER_TABLE_ONE = np.array(
    [
        [0.1003, 0.4317, 0.6002],
        [0.0196, 0.2097, 0.2913],
        [0.0001, 0.0352, 0.0923],
        [0.0, 0.0042, 0.0203],
    ]
)
#: Table I, observed relative frequencies (the bracketed values).
PAPER_TABLE_ONE_OBSERVED = np.array(
    [
        [0.1127, 0.4576, 0.6109],
        [0.0189, 0.1994, 0.3062],
        [0.00007, 0.0379, 0.0902],
        [0.0, 0.0046, 0.0236],
    ]
)


def _params(scale: str) -> dict:
    return {
        "laws": ["uniform", "angles"],
        "tests": 10,  # the paper's p-value is the mean of 10 Monte-Carlo tests
        "n_sim": 2000 if scale == "paper" else 500,
        "n_sim_refit": 200 if scale == "paper" else 40,
        "bins": [8, 8],
        "bins_coarse": [3, 3],
    }


def _run(p: dict, ctx: Context) -> Result:
    data = ctx.result("fig3_sensitivity")
    numbers: dict = {}
    arrays: dict = {}
    for law in ctx.progress(p["laws"], desc="Dirichlet fits"):
        q, s = data.arrays[f"{law}_q"], data.arrays[f"{law}_s"]
        e1, e2 = stats.envelope_triangle(q, s)
        x = stats.to_simplex(q, s, e1, e2)
        alpha = stats.fit_dirichlet(x)
        p_values = [
            stats.chi2_test(
                x, alpha, bins=tuple(p["bins"]), n_sim=p["n_sim"], seed=ctx.subseed("chi2", law, k)
            ).p_value
            for k in range(p["tests"])
        ]
        coarse = stats.chi2_test(
            x,
            alpha,
            bins=tuple(p["bins_coarse"]),
            n_sim=p["n_sim"],
            seed=ctx.subseed("chi2-coarse", law),
        )
        boot = stats.chi2_test(
            x,
            alpha,
            bins=tuple(p["bins"]),
            n_sim=p["n_sim_refit"],
            refit=True,
            seed=ctx.subseed("chi2-refit", law),
        )
        fitted, observed = stats.table_one(alpha, e1, e2, q, s)
        paper_model, _ = stats.table_one(PAPER_ALPHA, PAPER_E1, PAPER_E2, q, s)
        # Can the paper's Table I be derived from its stated parameters under any labelling?
        deviations = []
        for perm in itertools.permutations(range(3)):
            for edges in ((PAPER_E1, PAPER_E2), (PAPER_E2, PAPER_E1)):
                t, _ = stats.table_one(PAPER_ALPHA[list(perm)], *edges, q, s)
                deviations.append(float(np.max(np.abs(t - PAPER_TABLE_ONE))))
        se = np.sqrt(np.diag(stats.dirichlet_covariance(alpha, len(x))))
        numbers[law] = {
            "points": int(len(q)),
            "e1": e1.tolist(),
            "e2": e2.tolist(),
            "alpha": alpha.tolist(),
            "alpha_se": se.tolist(),
            "chi2_statistic": float(boot.statistic),
            "chi2_dof": int(boot.dof),
            "p_values": p_values,
            "p_mean": float(np.mean(p_values)),
            "p_refit": float(boot.p_value),
            "p_coarse": float(coarse.p_value),
            "table_fitted": fitted.tolist(),
            "table_observed": observed.tolist(),
            "table_paper_model": paper_model.tolist(),
            "paper_model_best_max_deviation": min(deviations),
        }
        arrays[f"{law}_x"] = x
    return Result(numbers, arrays)


def _p(value: float, n_sim: int) -> str:
    floor = 1.0 / (n_sim + 1)
    return f"{value:.3f}" if value > 1.5 * floor else f"{value:.4f} (the floor: rejected)"


def _fmt_vec(v, digits=4) -> str:
    return "(" + ", ".join(f"{a:.{digits}f}" for a in v) + ")"


def _table(rows, cols, values, paper, paper_obs, observed) -> list[str]:
    head = "| Q_0.6 | " + " | ".join(f"S <= {c:g}" for c in cols) + " |"
    out = [head, "|---|" + "---|" * len(cols)]
    for i, r in enumerate(rows):
        cells = [
            f"{values[i][j]:.4f} ({observed[i][j]:.4f}); paper {paper[i][j]:.4f} "
            f"({paper_obs[i][j]:.5g})"
            for j in range(len(cols))
        ]
        out.append(f"| >= {r:g} | " + " | ".join(cells) + " |")
    return out


def _report(p: dict, r: Result, ctx: Context) -> str:
    from fgrasp.plotting.stats import plot_density_vs_histogram, plot_simplex_points

    lines = []
    for law in p["laws"]:
        x = r.numbers[law]
        pts = r.arrays[f"{law}_x"]
        f3 = plot_simplex_points(pts, ctx.figure(f"fig3_right_simplex_{law}"))
        f4 = plot_density_vs_histogram(pts, np.array(x["alpha"]), ctx.figure(f"fig4_density_{law}"))
        a, se = np.array(x["alpha"]), np.array(x["alpha_se"])
        off = (a - PAPER_ALPHA) / se
        lines += [
            f"### {LAW_LABEL[law]} ({x['points']} points of W')",
            "",
            f"![Fig. 3 right](figures/{f3.name}) ![Fig. 4](figures/{f4.name})",
            "",
            "| | paper | ours |",
            "|---|---|---|",
            f"| e1 | {_fmt_vec(PAPER_E1)} | {_fmt_vec(x['e1'])} |",
            f"| e2 | {_fmt_vec(PAPER_E2)} | {_fmt_vec(x['e2'])} |",
            f"| alpha | {_fmt_vec(PAPER_ALPHA)} | {_fmt_vec(a)} ± {_fmt_vec(se)} (ML s.e.) |",
            f"| mean p-value of {p['tests']} Pearson tests, {p['bins'][0]} x {p['bins'][1]} cells "
            f"(alpha as known) | {PAPER_P_VALUE} | {_p(x['p_mean'], p['n_sim'])} (range "
            f"{min(x['p_values']):.3f}-{max(x['p_values']):.3f}) |",
            f"| p-value, {p['bins_coarse'][0]} x {p['bins_coarse'][1]} cells | - | "
            f"{_p(x['p_coarse'], p['n_sim'])} |",
            f"| p-value, bootstrap with refit ({p['n_sim_refit']} sets) | - | "
            f"{_p(x['p_refit'], p['n_sim_refit'])} |",
            "",
            f"Our alpha differs from the paper's by ({', '.join(f'{v:+.1f}' for v in off)}) "
            f"standard errors. "
            "The triangle is set by the extreme points of the sample (its far edge by the single "
            "point "
            "farthest along the bisector), so e1, e2 and with them alpha depend on the sample's "
            "tail and "
            "on the normal convention. Chi-square cells are equiprobable under the fit (a grid in "
            "stick-breaking coordinates); the paper used Mathematica's test, whose binning it does "
            "not "
            "give, and the p-value depends strongly on the binning and on the sample size (a "
            "p-value "
            "at its floor 1/(n_sim + 1) means no simulated set was as far from the model as the "
            "data).",
            "",
            "Table I: fitted probability (observed frequency); the paper's beside.",
            "",
            *_table(
                TABLE_I_Q_MINS,
                TABLE_I_S_MAXS,
                x["table_fitted"],
                PAPER_TABLE_ONE,
                PAPER_TABLE_ONE_OBSERVED,
                x["table_observed"],
            ),
            "",
        ]
    paper_model = np.array(r.numbers[p["laws"][0]]["table_paper_model"])
    lines += [
        "A check on the paper's own Table I: integrating the paper's Dir(1.0001, 2.2273, 9.8739) "
        "over "
        "the paper's triangle (the map of Sec. IV-B: e1 -> x1, e2 -> x2, origin -> x3) gives, for "
        "Q >= 0.02, "
        + ", ".join(f"{v:.4f}" for v in paper_model[0])
        + " where the paper prints "
        + ", ".join(f"{v:.4f}" for v in PAPER_TABLE_ONE[0])
        + f". Over all 6 orderings of alpha and both orderings of the edges, the closest table "
        f"still "
        f"differs from the printed one by "
        f"{r.numbers[p['laws'][0]]['paper_model_best_max_deviation']:.3f} "
        "in its worst cell (the integration itself is held to Monte-Carlo estimates in the tests), "
        "so "
        "the paper's fitted column cannot be derived from its stated parameters; our fitted and "
        "observed columns are computed consistently from our own fit.",
    ]
    return "\n".join(lines)


DIRICHLET_MODEL = Experiment(
    name="dirichlet_model",
    title="IV-B, Figs. 3 (right) and 4, Table I: the Dirichlet model of (Q, S)",
    params=_params,
    run=_run,
    report=_report,
    requires=("fig3_sensitivity",),
)
