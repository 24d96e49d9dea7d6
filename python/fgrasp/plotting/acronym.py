"""Figures of the ACRONYM experiment. matplotlib is imported lazily (`fgrasp.plotting._canvas`)."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np

from fgrasp.plotting._canvas import subplots


def plot_roc(
    curves: Mapping[str, tuple[np.ndarray, np.ndarray]],
    path: str | os.PathLike[str],
    *,
    title: str = "",
):
    """ROC curves ``{label: (false positive rate, true positive rate)}`` with the chance
    diagonal; saved to ``path``."""
    fig, ax = subplots(figsize=(5.0, 4.6))
    ax.plot([0, 1], [0, 1], color="0.7", lw=1, ls="--", label="chance")
    for label, (fpr, tpr) in curves.items():
        ax.plot(fpr, tpr, lw=1.5, label=label)  # a tie group is a straight segment
    ax.set_xlabel("false positive rate")
    ax.set_ylabel("true positive rate")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path
