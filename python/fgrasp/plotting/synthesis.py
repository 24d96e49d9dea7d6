"""Figures of Sec. IV-D and IV-E: ascent on Phi (Figs. 7-9) and Algorithm 1 (Fig. 10).

matplotlib is imported lazily (`fgrasp.plotting._canvas`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from fgrasp.plotting._canvas import figure, subplots

__all__ = ["plot_phi_scatter", "plot_phi_bars", "plot_ascent_trajectories", "plot_stable_runs"]

_BEFORE, _AFTER, _PICK = "#1f3fd0", "#22b022", "#e01010"
_GREY = "0.6"


def plot_phi_scatter(
    panels: Mapping[str, dict],
    path: str | os.PathLike[str],
    *,
    xlim: tuple[float, float] = (0.0, 0.25),
    ylim: tuple[float, float] = (0.0, 0.41),
):
    """Fig. 7: (Q_0.6, S) of the surface's triples (grey), seed grasps (blue) joined to their
    ascended grasps (green); the pairs in ``picked`` in red (the grasps of Fig. 9).

    Parameters
    ----------
    panels : mapping of title to dict
        Keys ``cloud_q, cloud_s`` (all triples), ``q0, s0`` (seeds), ``q1, s1`` (after ascent),
        optional ``picked`` (indices into the seeds).
    path : path-like
        Output PNG.
    """
    fig, axes = subplots(1, len(panels), figsize=(4.2 * len(panels), 4.4), squeeze=False)
    for ax, (title, d) in zip(axes[0], panels.items()):
        ax.scatter(
            d["cloud_q"],
            d["cloud_s"],
            s=0.3,
            color=_GREY,
            alpha=0.35,
            rasterized=True,
            linewidths=0,
        )
        for a, b, c, e in zip(d["q0"], d["s0"], d["q1"], d["s1"]):
            ax.plot([a, c], [b, e], color="k", linewidth=0.7, zorder=2)
        ax.scatter(d["q0"], d["s0"], s=22, color=_BEFORE, zorder=3, label="seed grasps")
        ax.scatter(d["q1"], d["s1"], s=22, color=_AFTER, zorder=3, label="after ascent")
        for i in d.get("picked", ()):
            ax.scatter(
                [d["q0"][i], d["q1"][i]], [d["s0"][i], d["s1"][i]], s=30, color=_PICK, zorder=4
            )
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_xlabel(r"$Q_{0.6}$")
        ax.set_ylabel(r"$S^{20}_{0.2,1}$")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes[0][0].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def plot_phi_bars(
    panels: Mapping[str, tuple[npt.ArrayLike, npt.ArrayLike]],
    path: str | os.PathLike[str],
    *,
    paper_band: tuple[float, float] | None = None,
):
    """Fig. 8: Phi of each seed grasp before (black) and after ascent (light blue), sorted by
    the final value.  ``inf`` (S = 0 < Q) is drawn at the top of the axis and marked.

    Parameters
    ----------
    panels : mapping of title to (phi_before, phi_after)
    path : path-like
    paper_band : (low, high), optional
        The paper's range of final values, drawn as dashed lines.
    """
    fig, axes = subplots(len(panels), 1, figsize=(7.0, 2.6 * len(panels)), squeeze=False)
    finite_max = max(
        [
            float(np.max(np.where(np.isfinite(v), v, 0.0), initial=0.0))
            for pair in panels.values()
            for v in map(np.asarray, pair)
        ]
        + [0.7]
    )
    top = 1.25 * finite_max  # room for the legend above the short bars on the left
    for ax, (title, (before, after)) in zip(axes[:, 0], panels.items()):
        before, after = np.asarray(before, dtype=float), np.asarray(after, dtype=float)
        order = np.argsort(np.where(np.isfinite(after), after, np.inf), kind="stable")
        x = np.arange(len(order))
        a, b = np.minimum(after[order], top), np.minimum(before[order], top)
        ax.bar(x, a, width=1.0, color="#a8b4f0", label=r"$\Phi$ after ascent")
        ax.bar(x, b, width=0.6, color="k", label=r"$\Phi$ of the seed grasp")
        inf = np.flatnonzero(~np.isfinite(after[order]))
        if len(inf):
            ax.scatter(
                x[inf],
                np.full(len(inf), top * 0.97),
                marker="^",
                color=_PICK,
                s=14,
                label=r"$\Phi = \infty$",
            )
        if paper_band is not None:
            for y in paper_band:
                ax.axhline(y, color=_PICK, linestyle="--", linewidth=0.8)
        ax.set_xlim(-0.5, len(order) - 0.5)
        ax.set_ylim(0, top)
        ax.set_ylabel(r"$\Phi^{20}_{0.2,1,0.6}$")
        ax.set_title(title, fontsize=10)
    axes[-1, 0].set_xlabel("seed grasp (sorted by final $\\Phi$)")
    axes[0, 0].legend(loc="upper left", fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def _sticks(ax, surface, g, color, length=0.3):
    c, n = surface.point(g), surface.normal(g)
    for p, v in zip(c, n):
        s = np.stack([p, p - length * v])
        ax.plot(s[:, 0], s[:, 1], s[:, 2], color=color, linewidth=2.2, zorder=10)
    ax.scatter(c[:, 0], c[:, 1], c[:, 2], color=color, s=14, depthshade=False, zorder=11)


def plot_ascent_trajectories(rows: Sequence[dict], path: str | os.PathLike[str]):
    """Fig. 9: per row, ``Q_mu`` over ``mu`` of a grasp before (red) and after (blue) ascent on
    Phi, and the surface with the contacts' trajectories (faint lines).

    Parameters
    ----------
    rows : sequence of dict
        Keys ``surface`` (Surface), ``trajectory`` ((T, m, 2) coordinates), ``mus`` (K,),
        ``q_before``, ``q_after`` (K,), ``title``.
    path : path-like
    """
    from fgrasp.plotting.surfaces import plot_surface

    fig = figure(figsize=(10.0, 4.4 * len(rows)))
    grid = fig.add_gridspec(len(rows), 2, width_ratios=[1.0, 1.25])
    for r, row in enumerate(rows):
        ax = fig.add_subplot(grid[r, 0])
        ax.plot(row["mus"], row["q_before"], color=_PICK, label="seed grasp")
        ax.plot(row["mus"], row["q_after"], color=_BEFORE, label="after ascent on $\\Phi$")
        ax.set_xlabel(r"$\mu$")
        ax.set_ylabel(r"$Q_\mu$")
        ax.set_xlim(row["mus"][0], row["mus"][-1])
        ax.set_ylim(bottom=0)
        ax.set_title(row["title"], fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
        ax3 = fig.add_subplot(grid[r, 1], projection="3d")
        surface, traj = row["surface"], np.asarray(row["trajectory"], dtype=float)
        plot_surface(surface, None, ax=ax3)
        pts = surface.point(traj)  # (T, m, 3)
        for i in range(pts.shape[1]):
            ax3.plot(
                pts[:, i, 0],
                pts[:, i, 1],
                pts[:, i, 2],
                color="k",
                linewidth=1.6,
                alpha=0.85,
                zorder=9,
            )
        _sticks(ax3, surface, traj[0], _PICK)
        _sticks(ax3, surface, traj[-1], _BEFORE)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def plot_stable_runs(panels: Mapping[str, dict], path: str | os.PathLike[str]):
    """Fig. 10: % stable at mu_end per run: random triples (red), plain ascent of F_mu_end
    (green), Algorithm 1 (blue), as stems like the paper's; the paper's ranges as shaded bands.

    Parameters
    ----------
    panels : mapping of title to dict
        Keys ``random``, ``plain``, ``alg1`` (per-run percentages) and optional ``paper``
        mapping the same keys to (low, high).
    path : path-like
    """
    fig, axes = subplots(len(panels), 1, figsize=(6.4, 2.9 * len(panels)), squeeze=False)
    colors = {"alg1": _BEFORE, "plain": _AFTER, "random": _PICK}
    labels = {
        "alg1": "Algorithm 1",
        "plain": "plain ascent of $F_{\\mu_{end}}$",
        "random": "random triples",
    }
    for ax, (title, d) in zip(axes[:, 0], panels.items()):
        runs = np.arange(1, len(d["alg1"]) + 1)
        for key, (lo, hi) in d.get("paper", {}).items():
            ax.axhspan(lo, hi, color=colors[key], alpha=0.1, linewidth=0)
        for key in ("alg1", "plain", "random"):  # drawn tallest first, as in the paper
            v = np.asarray(d[key], dtype=float)
            ax.vlines(runs, 0, v, color=colors[key], linewidth=3)
            ax.scatter(runs, v, color=colors[key], s=36, zorder=3, label=labels[key])
        ax.set_xlim(0.3, len(runs) + 0.7)
        ax.set_xticks(runs)
        ax.set_ylim(0, 100)
        ax.set_ylabel("% stable")
        ax.set_title(title, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    handles, names = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, names, fontsize=8, loc="upper center", ncol=3, frameon=False)
    axes[-1, 0].set_xlabel("run (shaded: the paper's range)")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(path, dpi=120)
    return path
