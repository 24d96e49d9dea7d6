"""Figures of the experiments on meshes. matplotlib is imported lazily
(`fgrasp.plotting._canvas`)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np

from fgrasp.plotting._canvas import subplots


def plot_convergence(
    panels: Mapping[str, Mapping[str, Sequence[tuple[float, float]]]],
    labels: Sequence[str],
    stat_labels: Mapping[str, str],
    path: str | os.PathLike[str],
):
    """Statistics of the meshes at each resolution against the parametric surface's.

    Parameters
    ----------
    panels : mapping of surface to {statistic: [(mean, spread) per label]}
        The first label is the parametric surface (its mean and sd over seeds, drawn as a
        band), the others the meshes in order of resolution (their mean on the same contacts
        and the sd of the paired differences, drawn as points with error bars).
    labels : the labels of the entries, e.g. ["parametric", "12x24", "24x48"]
    stat_labels : mapping of statistic to its axis label
    path : path-like
    """
    stats = list(stat_labels)
    fig, axes = subplots(
        len(panels), len(stats), figsize=(3.6 * len(stats), 2.4 * len(panels)), squeeze=False
    )
    x = np.arange(1, len(labels))
    for row, (surface, values) in zip(axes, panels.items()):
        for ax, key in zip(row, stats):
            (ref, ref_sd), *meshes = values[key]
            ax.axhspan(
                ref - 2 * ref_sd,
                ref + 2 * ref_sd,
                color="0.85",
                linewidth=0,
                label="parametric ± 2 sd over seeds",
            )
            ax.axhline(ref, color="0.4", linewidth=1)
            m = np.array(meshes)
            ax.errorbar(
                x,
                m[:, 0],
                yerr=2 * m[:, 1],
                fmt="o-",
                color="tab:blue",
                capsize=3,
                label="mesh, same contacts (± 2 sd of the differences)",
            )
            ax.set_xticks(x)
            ax.set_xticklabels(labels[1:], fontsize=8)
            ax.set_title(f"{surface}: {stat_labels[key]}", fontsize=9)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path
