"""Figures of the Dirichlet model of Sec. IV-B: Fig. 3 (right) and Fig. 4.

matplotlib is imported lazily (`fgrasp.plotting._canvas`).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import numpy.typing as npt
from scipy import special

from fgrasp import _validate as v
from fgrasp.plotting._canvas import figure


def _simplex_points(x: npt.ArrayLike) -> np.ndarray:
    arr = v.simplex_points(x)  # the same checks as the statistics, then 3 columns
    if arr.shape[1] != 3:
        raise v.fail("x", "shape (n, 3)", arr)
    return arr


def plot_simplex_points(
    x: npt.ArrayLike, path: str | os.PathLike, *, max_points: int = 30000, seed: int = 0
) -> Path:
    """Fig. 3 (right): the points on the standard 2-simplex in R^3.

    Parameters
    ----------
    x : (n, 3) float
        Points on the simplex, e.g. from :func:`fgrasp.stats.to_simplex`.
    path : str or path-like
        Output image; the format follows the suffix.
    max_points : int
        At most this many points are drawn (a seeded random subset), >= 1.
    seed : int
        Seed of the subset.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        If ``x`` is not (n, 3), empty or non-finite, or ``max_points < 1``.
    """
    arr = _simplex_points(x)
    max_points = v.count(max_points, "max_points", 1)
    if arr.shape[0] > max_points:
        arr = arr[np.random.default_rng(seed).choice(arr.shape[0], max_points, replace=False)]
    fig = figure((5.0, 4.5))
    ax = fig.add_subplot(projection="3d")
    tri = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0]], dtype=float)
    ax.plot(tri[:, 0], tri[:, 1], tri[:, 2], color="k", lw=0.8)
    ax.scatter(arr[:, 0], arr[:, 1], arr[:, 2], s=1, c="0.45", depthshade=False)
    ax.set(xlabel="$x_1$", ylabel="$x_2$", zlabel="$x_3$", xlim=(0, 1), ylim=(0, 1), zlim=(0, 1))
    ax.view_init(elev=25, azim=45)
    out = Path(path)
    fig.savefig(out, dpi=150)
    return out


def plot_density_vs_histogram(
    x: npt.ArrayLike,
    alpha: npt.ArrayLike,
    path: str | os.PathLike,
    *,
    bins: int = 25,
    grid: int = 120,
) -> Path:
    """Fig. 4: the fitted Dirichlet density against a histogram density estimate.

    Both over the projection of the simplex onto the ``x1``-``x2`` plane (where the density
    of ``(x1, x2)`` is the Dirichlet density): the density as a wireframe, the histogram
    (counts / (n * cell area), cells of side ``1 / bins``) as bars, cells outside the
    simplex left out.

    Parameters
    ----------
    x : (n, 3) float
        Points on the simplex.
    alpha : (3,) float
        Dirichlet parameters, > 0.
    path : str or path-like
        Output image.
    bins : int
        Histogram cells per axis on [0, 1], >= 2.
    grid : int
        Surface grid points per axis, >= 10.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        On bad ``x``, ``alpha`` (shape not (3,), non-finite, <= 0), ``bins`` or ``grid``.
    """
    arr = _simplex_points(x)
    a = v.concentrations(alpha, 3)
    bins = v.integer(bins, "bins", 2, 1000)
    grid = v.integer(grid, "grid", 10, 4000)

    log_norm = special.gammaln(a.sum()) - special.gammaln(a).sum()
    # Grid inside the open simplex so density singularities of alpha < 1 stay finite.
    t = np.linspace(0.0, 1.0, grid)[1:-1]
    g1, g2 = np.meshgrid(t, t, indexing="ij")
    g3 = 1.0 - g1 - g2
    inside = g3 > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        g3 = np.where(inside, g3, 1.0)
        dens = np.exp(
            log_norm + (a[0] - 1) * np.log(g1) + (a[1] - 1) * np.log(g2) + (a[2] - 1) * np.log(g3)
        )
    dens = np.where(inside, dens, np.nan)

    h, xe, ye = np.histogram2d(arr[:, 0], arr[:, 1], bins=bins, range=[[0, 1], [0, 1]])
    width = 1.0 / bins
    h = h / (arr.shape[0] * width * width)
    cx, cy = np.meshgrid(xe[:-1], ye[:-1], indexing="ij")
    keep = (cx + cy + width <= 1.0 + 1e-12) & (h > 0)  # cells wholly inside the simplex

    fig = figure((6.0, 5.0))
    ax = fig.add_subplot(projection="3d")
    ax.bar3d(
        cx[keep], cy[keep], 0.0, width, width, h[keep], color="tab:orange", alpha=0.5, shade=True
    )
    # A wireframe, so the bars below it stay visible.
    step = max(1, grid // 30)
    ax.plot_wireframe(g1, g2, dens, rstride=step, cstride=step, color="tab:blue", linewidth=0.5)
    ax.set(xlabel="$x_1$", ylabel="$x_2$", zlabel="density", xlim=(0, 1), ylim=(0, 1))
    ax.set_title(f"Dir({a[0]:.4g}, {a[1]:.4g}, {a[2]:.4g}) vs histogram", fontsize=9)
    ax.view_init(elev=30, azim=-60)
    out = Path(path)
    fig.savefig(out, dpi=150)
    return out
