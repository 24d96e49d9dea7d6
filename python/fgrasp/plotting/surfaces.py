"""Renderings of parametric surfaces, sampled contacts and friction cones (friction paper
Fig. 5).  matplotlib is imported lazily, with the Agg backend, inside each function."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["plot_surface", "plot_surfaces_grid"]

_SURFACE_COLOR = "#e9a6d2"  # the pink of the paper's renders
_CONTACT_COLOR = "#1a1a80"
_GRASP_COLOR = "#d00000"
_MESH = (90, 160)  # (u, theta) mesh resolution


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _contact_points(surface, contacts: npt.ArrayLike) -> np.ndarray:
    arr = np.asarray(contacts, dtype=float)
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise ValueError(f"contacts must have shape (n, 2) of (u, theta) or (n, 3) of points, got {arr.shape}")
    return surface.point(arr) if arr.shape[1] == 2 else arr


def _draw(ax, surface, contacts, grasp, mu: float) -> None:
    from matplotlib.colors import LightSource

    u = np.linspace(0.0, 1.0, _MESH[0])
    th = np.linspace(0.0, 2.0 * np.pi, _MESH[1])
    uv = np.stack(np.meshgrid(u, th, indexing="ij"), axis=-1)
    p = surface.point(uv)
    ax.plot_surface(
        p[..., 0], p[..., 1], p[..., 2], color=_SURFACE_COLOR, shade=True,
        lightsource=LightSource(azdeg=315, altdeg=35), linewidth=0, edgecolor="none", antialiased=True, alpha=0.75,
        rcount=_MESH[0], ccount=_MESH[1],
    )
    if contacts is not None:
        c = _contact_points(surface, contacts)
        ax.scatter(c[:, 0], c[:, 1], c[:, 2], s=3, color=_CONTACT_COLOR, depthshade=False)
    if grasp is not None:
        g = np.asarray(grasp, dtype=float)
        if g.ndim != 2 or g.shape[1] != 2:
            raise ValueError(f"grasp must have shape (m, 2) of (u, theta), got {g.shape}")
        points, normals, tangents = surface.point(g), surface.normal(g), surface.cone_tangent(g)
        length = 0.18
        half = math.atan(mu)
        phi = np.linspace(0.0, 2.0 * np.pi, 25)
        rho = np.linspace(0.0, 1.0, 2)
        for c, n, t in zip(points, normals, tangents):
            # Cone of forces within atan(mu) of the inward normal, apex at the contact.
            b = np.cross(n, t)
            ring = np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * b
            axis = length * math.cos(half) * n
            side = length * math.sin(half) * ring
            cone = c + rho[None, :, None] * (axis[None, None, :] + side[:, None, :])
            ax.plot_surface(cone[..., 0], cone[..., 1], cone[..., 2], color=_GRASP_COLOR, alpha=0.9, linewidth=0, edgecolor="none")
            # The approach direction (the paper's red sticks), outside the surface.
            stick = np.stack([c, c - 0.3 * n])
            ax.plot(stick[:, 0], stick[:, 1], stick[:, 2], color=_GRASP_COLOR, linewidth=2.5)
            ax.scatter(*c, color=_GRASP_COLOR, s=18, depthshade=False)
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_zlim(-1, 1)
    ax.set_box_aspect((1, 1, 1), zoom=1.35)  # the unit ball fills the panel
    ax.view_init(elev=28, azim=-60)
    ax.set_axis_off()


def plot_surface(
    surface,
    path: str | os.PathLike[str] | None,
    *,
    contacts: npt.ArrayLike | None = None,
    grasp: npt.ArrayLike | None = None,
    mu: float = 0.6,
    ax: Any = None,
) -> str | os.PathLike[str] | None:
    """Render a surface with sampled contacts and an example grasp's friction cones (Fig. 5).

    Parameters
    ----------
    surface : fgrasp.surfaces.Surface
    path : str or path-like or None
        Output image; None with ``ax`` given only draws.
    contacts : (n, 2) or (n, 3) float, optional
        Contacts as (u, theta) parameters or as points, drawn as dots.
    grasp : (m, 2) float, optional
        Parameters of an example grasp's contacts; each gets a cone of half-angle atan(mu)
        around its inward normal and a stick along the outward normal.
    mu : float
        Friction coefficient, > 0.
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        Axes to draw into; a new figure otherwise.

    Returns
    -------
    The path, as given.
    """
    if not (isinstance(mu, (int, float)) and mu > 0 and math.isfinite(mu)):
        raise ValueError(f"mu must be a positive finite number, got {mu!r}")
    plt = _pyplot()
    own = ax is None
    if own:
        fig = plt.figure(figsize=(5, 5))
        ax = fig.add_subplot(projection="3d")
    _draw(ax, surface, contacts, grasp, mu)
    if path is not None:
        ax.figure.savefig(path, dpi=120, bbox_inches="tight")
    if own:
        plt.close(ax.figure)
    return path


def plot_surfaces_grid(
    surfaces_dict: Mapping[str, Any],
    path: str | os.PathLike[str],
    *,
    contacts: Mapping[str, npt.ArrayLike] | None = None,
    grasps: Mapping[str, npt.ArrayLike] | None = None,
    mu: float = 0.6,
) -> str | os.PathLike[str]:
    """Render surfaces side by side, two per row, like the friction paper's Fig. 5.

    Parameters
    ----------
    surfaces_dict : mapping of name to Surface
        E.g. ``fgrasp.surfaces.SURFACES`` (bottle, jar / box, twisted tube).
    path : str or path-like
        Output image.
    contacts, grasps : mapping of name to array, optional
        Per-surface ``contacts`` and ``grasp`` as in ``plot_surface``.
    mu : float
        Friction coefficient of the drawn cones.

    Returns
    -------
    The path, as given.
    """
    if not surfaces_dict:
        raise ValueError("surfaces_dict must contain at least one surface")
    plt = _pyplot()
    n = len(surfaces_dict)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig = plt.figure(figsize=(5 * cols, 5 * rows))
    for i, (name, surface) in enumerate(surfaces_dict.items()):
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        plot_surface(
            surface, None, contacts=(contacts or {}).get(name), grasp=(grasps or {}).get(name), mu=mu, ax=ax
        )
        ax.set_title(name)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.95, wspace=0, hspace=0.05)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
