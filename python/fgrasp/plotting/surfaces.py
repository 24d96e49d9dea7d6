"""Renderings of parametric surfaces, sampled contacts and friction cones (friction paper
Fig. 5). matplotlib is imported lazily (`fgrasp.plotting._canvas`)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp.plotting._canvas import figure

__all__ = ["plot_surface", "plot_surfaces_grid", "plot_surface_statistics", "plot_friction_curves"]

_SURFACE_COLOR = "#e9a6d2"  # the pink of the paper's renders
_CONTACT_COLOR = "#1a1a80"
_GRASP_COLOR = "#d00000"
_MESH = (90, 160)  # (u, theta) mesh resolution


def _contact_points(surface, contacts: npt.ArrayLike) -> np.ndarray:
    """Points of contacts given as coordinates of ``surface`` or as points ``(n, 3)``."""
    arr = np.asarray(contacts, dtype=float)
    shape = tuple(surface.coordinate_shape)
    if arr.ndim != 2 or arr.shape[1] not in (3, *shape):
        raise v.fail("contacts", f"shape (n, {shape[0]}) of coordinates or (n, 3) of points", arr)
    return surface.contact_frame(arr)[0] if arr.shape[1:] == shape else arr


def _draw_grasp(ax, surface, grasp, mu: float, color: str, length: float) -> None:
    g = np.asarray(grasp, dtype=float)
    if g.ndim != 2 or g.shape[1:] != tuple(surface.coordinate_shape):
        raise v.fail("grasp", f"shape (m, {surface.coordinate_shape[0]}) of coordinates", g)
    points, normals, tangents = surface.contact_frame(g)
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
        ax.plot_surface(
            cone[..., 0],
            cone[..., 1],
            cone[..., 2],
            color=color,
            alpha=0.9,
            linewidth=0,
            edgecolor="none",
        )
        # The approach direction (the paper's red sticks), outside the surface.
        stick = np.stack([c, c - (0.3 / 0.18) * length * n])
        ax.plot(stick[:, 0], stick[:, 1], stick[:, 2], color=color, linewidth=2.5)
        ax.scatter(*c, color=color, s=18, depthshade=False)


def _draw_body(ax, surface) -> tuple[np.ndarray, float]:
    """Draws the surface; returns the centre and radius of the ball to frame."""
    from matplotlib.colors import LightSource

    light = dict(
        color=_SURFACE_COLOR,
        shade=True,
        lightsource=LightSource(azdeg=315, altdeg=35),
        linewidth=0,
        edgecolor="none",
        antialiased=True,
        alpha=0.75,
    )
    if hasattr(surface, "faces"):  # a mesh
        p = surface.vertices
        ax.plot_trisurf(p[:, 0], p[:, 1], p[:, 2], triangles=surface.faces, **light)
        return surface.center_of_mass, surface.max_radius
    u = np.linspace(0.0, 1.0, _MESH[0])
    th = np.linspace(0.0, 2.0 * np.pi, _MESH[1])
    p = surface.point(np.stack(np.meshgrid(u, th, indexing="ij"), axis=-1))
    ax.plot_surface(p[..., 0], p[..., 1], p[..., 2], rcount=_MESH[0], ccount=_MESH[1], **light)
    return np.zeros(3), 1.0  # the paper's surfaces fit in the unit ball


def _draw(ax, surface, contacts, grasp, mu: float, extra=(), azim: float = -60.0) -> None:
    center, radius = _draw_body(ax, surface)
    if contacts is not None:
        c = _contact_points(surface, contacts)
        ax.scatter(c[:, 0], c[:, 1], c[:, 2], s=3, color=_CONTACT_COLOR, depthshade=False)
    length = 0.18 * radius
    if grasp is not None:
        _draw_grasp(ax, surface, grasp, mu, _GRASP_COLOR, length)
    for g, color in extra:
        _draw_grasp(ax, surface, g, mu, color, length)
    for k, set_lim in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        set_lim(center[k] - radius, center[k] + radius)
    ax.set_box_aspect((1, 1, 1), zoom=1.35)  # the ball fills the panel
    ax.view_init(elev=28, azim=azim)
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
    surface : ContactSurface
        A parametric `fgrasp.surfaces.Surface` or an `fgrasp.Mesh`.
    path : str or path-like or None
        Output image; None with ``ax`` given only draws.
    contacts : (n, 2) or (n, 3) float, optional
        Contacts as surface coordinates or as points, drawn as dots.
    grasp : (m, ...) float, optional
        Coordinates of an example grasp's contacts; each gets a cone of half-angle atan(mu)
        around its inward normal and a stick along the outward normal.
    mu : float
        Friction coefficient, > 0.
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        Axes to draw into; a new figure otherwise.

    Returns
    -------
    The path, as given.
    """
    mu = v.positive(mu, "mu")
    own = ax is None
    if own:
        fig = figure(figsize=(5, 5))
        ax = fig.add_subplot(projection="3d")
    _draw(ax, surface, contacts, grasp, mu)
    if path is not None:
        ax.figure.savefig(path, dpi=120, bbox_inches="tight")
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
    surfaces_dict : mapping of name to ContactSurface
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
        raise v.fail("surfaces_dict", "at least one surface", surfaces_dict)
    n = len(surfaces_dict)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig = figure(figsize=(5 * cols, 5 * rows))
    for i, (name, surface) in enumerate(surfaces_dict.items()):
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        plot_surface(
            surface,
            None,
            contacts=(contacts or {}).get(name),
            grasp=(grasps or {}).get(name),
            mu=mu,
            ax=ax,
        )
        ax.set_title(name)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.95, wspace=0, hspace=0.05)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return path


def plot_surface_statistics(
    panels: Mapping[str, tuple[npt.ArrayLike, npt.ArrayLike]],
    path: str | os.PathLike[str],
    *,
    highlight: Mapping[str, npt.ArrayLike] | None = None,
    xlim: tuple[float, float] = (0.0, 0.2),
    ylim: tuple[float, float] = (0.0, 0.5),
    title: str = r"Fig. 6: $(Q_{0.6}, S^{20}_{0.2,1})$ of all contact triples",
):
    """Fig. 6: the (Q_0.6, S^20_{0.2,1}) scatter of all triples per surface, on the paper's axes.

    Parameters
    ----------
    panels : mapping of name to (q, s) arrays
        One panel per surface, in the order of Fig. 5 (two per row).
    path : str or path-like
    highlight : mapping of name to (k, 2) float, optional
        (Q, S) of the example grasps of Fig. 5, drawn in red.
    xlim, ylim : (float, float)
        Axes; default the paper's Q in [0, 0.2], S in [0, 0.5].

    Returns
    -------
    pathlib.Path
    """
    from fgrasp.plotting.generic import plot_quality_sensitivity

    data = {
        k: (np.asarray(q, dtype=float), np.asarray(s, dtype=float)) for k, (q, s) in panels.items()
    }
    hl = (
        None if highlight is None else {k: np.asarray(v, dtype=float) for k, v in highlight.items()}
    )
    return plot_quality_sensitivity(
        data,
        path,
        xlim=xlim,
        ylim=ylim,
        highlight=hl,
        title=title,
    )


def plot_friction_curves(
    mus: npt.ArrayLike,
    curves: Mapping[str, tuple[npt.ArrayLike, str]],
    surface,
    grasps: Mapping[str, tuple[npt.ArrayLike, str]],
    path: str | os.PathLike[str],
    *,
    mu: float = 0.6,
    title: str = "",
) -> str | os.PathLike[str]:
    """Fig. 1: Q_mu against mu for a few grasps (left) and the grasps on the surface (right).

    Parameters
    ----------
    mus : (K,) float
        Friction values of the curves.
    curves : mapping of label to ((K,) float, color)
        Q_mu of each grasp at ``mus`` and its colour.
    surface : fgrasp.surfaces.Surface
    grasps : mapping of label to ((3, 2) float, color)
        Contact parameters (u, theta) of each grasp; drawn with cones of half-angle atan(mu).
    path : str or path-like
    mu : float
        Friction coefficient of the drawn cones.
    title : str
        Figure title.

    Returns
    -------
    The path, as given.
    """
    x = np.asarray(mus, dtype=float)
    fig = figure(figsize=(10, 4.2))
    ax = fig.add_subplot(1, 2, 1)
    for label, (q, color) in curves.items():
        ax.plot(x, np.asarray(q, dtype=float), color=color, lw=1.5, label=label)
    ax.set(xlabel=r"$\mu$", ylabel=r"$Q_\mu(g)$", xlim=(x.min(), x.max()))
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    extra = [(np.asarray(g, dtype=float), c) for g, c in grasps.values()]
    # Face the camera towards the mean contact direction, so that most contacts are in front.
    mean = (
        np.mean([surface.point(g).mean(axis=0) for g, _ in extra], axis=0) if extra else np.zeros(3)
    )
    azim = (
        math.degrees(math.atan2(mean[1], mean[0])) if np.hypot(mean[0], mean[1]) > 1e-9 else -60.0
    )
    _draw(ax3, surface, None, None, mu, extra=extra, azim=azim)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path
