"""The figure of the physics check. matplotlib is imported lazily (`fgrasp.plotting._canvas`)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence

import numpy as np

from fgrasp.plotting._canvas import subplots


def plot_slip_friction(
    x: Mapping[str, np.ndarray],
    objects: Sequence[str],
    contacts: Sequence[str],
    disturbances: Sequence[float],
    well_loaded: float,
    path: str | os.PathLike[str],
    edges: int = 8,
    bracket_factors: Sequence[float] | None = None,
):
    """Simulated slip friction against fgrasp's minimum friction, one panel per contact model
    and disturbance size; the horizontal bars span the true cone's bracket [f mu, mu], with
    ``f`` of ``bracket_factors`` per contact model (default cos(pi / edges), the circular
    cone's); hollow markers are grasps with a nearly unloaded finger."""
    fig, axes = subplots(
        len(contacts),
        len(disturbances),
        figsize=(4.2 * len(disturbances), 4.0 * len(contacts)),
        squeeze=False,
    )
    if bracket_factors is None:
        bracket_factors = [math.cos(math.pi / edges)] * len(contacts)
    top = 0.0
    for row, (ci, contact) in zip(axes, enumerate(contacts)):
        factor = bracket_factors[ci]
        for ax, disturbance in zip(row, disturbances):
            sel = (x["contact"] == ci) & (x["disturbance"] == disturbance)
            for oi, name in enumerate(objects):
                m = sel & (x["object"] == oi) & np.isfinite(x["slip"])
                mf, slip, well = (
                    x["min_friction"][m],
                    x["slip"][m],
                    x["load_share"][m] >= well_loaded,
                )
                color = f"C{oi}"
                ax.errorbar(
                    mf * (1 + factor) / 2,
                    slip,
                    xerr=mf * (1 - factor) / 2,
                    fmt="none",
                    ecolor=color,
                    alpha=0.4,
                    lw=0.8,
                )
                ax.scatter(mf[well], slip[well], s=12, color=color, label=name)
                ax.scatter(mf[~well], slip[~well], s=12, facecolors="none", edgecolors=color)
                if len(slip):
                    top = max(top, float(slip.max()), float(mf.max()))
            ax.set_title(f"{contact} contacts, disturbance {disturbance:g}")
            ax.set_xlabel(f"fgrasp min friction (l = {edges})")
            ax.set_ylabel("simulated slip friction")
    for ax in axes.ravel():
        ax.plot([0, top * 1.05], [0, top * 1.05], color="0.5", lw=0.8, ls="--")
        ax.set_xlim(0, top * 1.05)
        ax.set_ylim(0, top * 1.05)
        ax.set_aspect("equal")
    axes[0, 0].legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path
