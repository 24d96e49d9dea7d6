"""Figures of Sec. IV-A and IV-B: stable fractions (Fig. 2) and the (Q, S) scatter (Fig. 3 left)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fgrasp.plotting._canvas import subplots


def plot_stable_fractions(
    mus,
    curves: dict[str, tuple[np.ndarray, np.ndarray]],
    path,
    *,
    zoom_max: float = 0.4,
    paper: dict[float, float] | None = None,
) -> Path:
    """Fig. 2: mean +- std of the stable percentage against mu, full range and a zoom near 0.

    ``curves`` maps a label to (mean, std) arrays in percent, one value per ``mus``.
    ``paper`` maps mu to the paper's percentage, drawn as black crosses.
    """
    mus = np.asarray(mus)
    fig, (top, bottom) = subplots(2, 1, figsize=(6.4, 6.4), height_ratios=[3, 2])
    zoom = mus <= zoom_max + 1e-12
    for label, (mean, std) in curves.items():
        top.errorbar(mus, mean, yerr=std, capsize=2, lw=1, label=label)
        bottom.errorbar(
            mus[zoom], mean[zoom], yerr=std[zoom], capsize=2, lw=1, marker=".", label=label
        )
    if paper:
        x, y = zip(*sorted(paper.items()))
        top.plot(x, y, "kx", ms=7, label="paper (text and figure)")
        xz = [(a, b) for a, b in zip(x, y) if a <= zoom_max + 1e-12]
        if xz:
            bottom.plot(*zip(*xz), "kx", ms=7)
    top.set(xlabel=r"$\mu$", ylabel="stable grasps (%)", xlim=(-0.1, mus.max() + 0.1))
    bottom.set(xlabel=r"$\mu$", ylabel="stable grasps (%)", xlim=(-0.02, zoom_max + 0.02))
    top.legend(fontsize=8)
    top.grid(alpha=0.3)
    bottom.grid(alpha=0.3)
    fig.suptitle(r"Fig. 2: stable grasps among uniform samples from $\mathcal{D}(2)$")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return Path(path)


def plot_quality_sensitivity(
    panels: dict[str, tuple[np.ndarray, np.ndarray]],
    path,
    *,
    xlim=(0, 0.4),
    ylim=(0, 1.1),
    title: str = "",
    highlight: dict[str, np.ndarray] | None = None,
) -> Path:
    """Fig. 3 left / Fig. 6: scatter of (Q_0.6, S^20_{0.2,1}), one panel per entry of ``panels``.

    ``highlight`` maps a panel label to (k, 2) points drawn in red (the example grasps).
    """
    k = len(panels)
    cols = min(k, 2)
    rows = (k + cols - 1) // cols
    fig, axes = subplots(rows, cols, figsize=(4.6 * cols, 3.8 * rows), squeeze=False)
    for ax, (label, (q, s)) in zip(axes.flat, panels.items()):
        ax.scatter(q, s, s=1, c="0.45", alpha=0.5, linewidths=0, rasterized=True)
        if highlight and label in highlight:
            h = np.atleast_2d(highlight[label])
            ax.scatter(h[:, 0], h[:, 1], s=25, c="red", zorder=3)
        ax.set(
            xlim=xlim,
            ylim=ylim,
            xlabel=r"$Q_{0.6}$",
            ylabel=r"$S^{20}_{0.2,1}$",
            title=f"{label} ({len(q)} grasps)",
        )
    for ax in list(axes.flat)[k:]:
        ax.axis("off")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return Path(path)
