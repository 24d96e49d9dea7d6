"""The fixed-step gradient ascent engine of Sec. III-C, for any vectorised objective.

Each step moves every grasp by ``delta`` along its gradient in local tangent coordinates:
``x <- canonical(displace(x, delta g / |g|))`` (``rule="normalized"``, the default) or
``x <- canonical(displace(x, delta g))`` (``rule="gradient"``). Why a fixed step length, and how
plateaus, infinities and the ends of the domain are handled: ``docs/algorithms/synthesis.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp._progress import progress_bar
from fgrasp.constants import FD_STEP
from fgrasp.contact_surface import ContactSurface
from fgrasp.surfaces.parametric import PARAMETER_DOMAIN
from fgrasp.synthesis.gradients import (
    GRADIENTS,
    SCHEMES,
    Objective,
    check_coordinates,
    check_step,
    differences,
    evaluate_points,
    stencil,
)

__all__ = ["AscentResult", "RULES", "gradient_ascent"]

RULES = ("normalized", "gradient")


@dataclass(frozen=True)
class AscentResult:
    """What an ascent returns.

    Attributes
    ----------
    coords : (G, m, ...) float
        The last iterate: contact coordinates of every grasp (``(u, theta)`` on a parametric
        surface).
    trajectory : (steps + 1, G, m, ...) float or None
        Every iterate, the start first; only when asked for (``return_trajectory``).
    values : (steps + 1, G) float or None
        The objective at every iterate; only when asked for (``return_values``).
    """

    coords: np.ndarray
    trajectory: np.ndarray | None = None
    values: np.ndarray | None = None


def direction(
    domain: ContactSurface, x: np.ndarray, value: np.ndarray, grad: np.ndarray, rule: str
) -> np.ndarray:
    """The step direction ``(G, m, 2)`` before multiplying by delta.

    Components that point off the surface are dropped first (projected gradient). A grasp at
    ``+inf`` is optimal and stays; towards infinite stencil values the step goes along their
    signs (the limit of ``g / |g|``).
    """
    G = len(x)
    g = domain.constrain(x, grad).reshape(G, -1)
    infinite = ~np.isfinite(g)
    out = np.zeros_like(g)
    moving = value != np.inf
    rows_inf = moving & infinite.any(axis=1)
    if rows_inf.any():
        s = np.where(infinite[rows_inf], np.sign(g[rows_inf]), 0.0)
        out[rows_inf] = s / np.linalg.norm(s, axis=1, keepdims=True)
    rows = moving & ~rows_inf
    if rule == "normalized":
        norm = np.linalg.norm(g[rows], axis=1, keepdims=True)
        out[rows] = np.where(norm > 0.0, g[rows] / np.where(norm > 0.0, norm, 1.0), 0.0)
    else:
        out[rows] = g[rows]
    return out.reshape(grad.shape)


def value_and_gradient(
    domain: ContactSurface, objective: Objective, x: np.ndarray, h: float, scheme: str,
    gradient: str,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The objective ``(G,)`` and its gradient ``(G, m, 2)`` at ``x``: the objective's own exact
    one (``value_and_gradient``) for ``gradient="analytic"`` where it has one, else finite
    differences (one call for all stencil points)."""
    exact = getattr(objective, "value_and_gradient", None)
    if gradient == "analytic" and exact is not None:
        value, grad = exact(x)
        return np.asarray(value, dtype=float), np.asarray(grad, dtype=float)
    points, spacing = stencil(domain, x, h, scheme)
    stencil_values = evaluate_points(objective, points)
    grad = differences(stencil_values, spacing, scheme).reshape(*x.shape[:2], 2)
    return stencil_values[:, 0], grad


def run_ascent(
    domain: ContactSurface,
    objective: Objective,
    x: np.ndarray,
    steps: int,
    delta: float,
    h: float,
    rule: str,
    scheme: str,
    trajectory: list | None,
    values: list | None,
    bar,
    gradient: str = "analytic",
) -> np.ndarray:
    """The loop of `gradient_ascent` on checked arguments; appends iterates and values.

    For an objective that declares itself a function of each grasp alone (``per_grasp``, as
    the built-in ones do), a grasp whose step left it where it was (a zero gradient: the
    ``Q^ = 0`` plateau, about a quarter of Algorithm 1's steps) has the same value and step at
    the next iterate, so it is not evaluated again until it moves."""
    G = len(x)
    value = d = None
    reuse = bool(getattr(objective, "per_grasp", False))
    still = np.zeros(G, dtype=bool)  # grasps at the point of their last evaluation
    for _ in range(steps):
        if G == 0:
            break
        if not still.any():
            value, grad = value_and_gradient(domain, objective, x, h, scheme, gradient)
            d = direction(domain, x, value, grad, rule)
        else:
            rows = np.flatnonzero(~still)
            value, d = value.copy(), d.copy()
            if len(rows):
                xr = x[rows]
                value[rows], grad = value_and_gradient(domain, objective, xr, h, scheme, gradient)
                d[rows] = direction(domain, xr, value[rows], grad, rule)
        if values is not None:
            values.append(value)  # the value at the iterate the step starts from
        moved = domain.canonical(domain.displace(x, delta * d)[0])
        if reuse:
            still = np.all((moved == x).reshape(G, -1), axis=1)
        x = moved
        if trajectory is not None:
            trajectory.append(x)
        bar.update(1)
    if values is not None:
        values.append(evaluate_points(objective, x[:, None])[:, 0] if G else np.zeros(0))
    return x


def check_ascent(
    steps, delta, h, rule, scheme, steps_name="steps", gradient="analytic"
) -> tuple[int, float, float]:
    v.choice(gradient, "gradient", GRADIENTS)
    steps = v.count(steps, steps_name, 0)
    delta = v.positive(delta, "delta")
    h = check_step(h)
    v.choice(rule, "rule", RULES)
    v.choice(scheme, "scheme", SCHEMES)
    return steps, delta, h


def pack(x: np.ndarray, trajectory: list | None, values: list | None) -> AscentResult:
    return AscentResult(
        x,
        None if trajectory is None else np.stack(trajectory),
        None if values is None else np.stack(values),
    )


def gradient_ascent(
    objective: Objective,
    coords: npt.ArrayLike,
    *,
    steps: int,
    delta: float,
    h: float = FD_STEP,
    rule: str = "normalized",
    scheme: str = "forward",
    surface: ContactSurface | None = None,
    return_trajectory: bool = False,
    return_values: bool = False,
    progress: bool | str = False,
    gradient: str = "analytic",
) -> AscentResult:
    """Fixed-step gradient ascent of any vectorised objective on contact coordinates.

    ``steps`` times: ``x <- canonical(displace(x, delta d))`` with ``d = g / |g|``
    (``rule="normalized"``) or ``d = g`` (``rule="gradient"``), ``g`` the finite-difference
    gradient of `fd_gradient` without its components pointing off the surface. One objective
    call per step for all grasps and all stencil points.

    Parameters
    ----------
    objective : callable
        ``objective(coords (K, m, ...)) -> (K,)``.
    coords : (G, m, ...) float
        Starting coordinates.
    steps : int
        Number of steps, >= 0.
    delta : float
        Step size, > 0: the step's length in local coordinates for ``"normalized"``, the
        gradient's multiplier for ``"gradient"``.
    h : float
        Difference step, 0 < h < 0.5.
    rule : {"normalized", "gradient"}
    scheme : {"forward", "central"}
        Finite differences: forward, ``1 + 2m`` points per grasp and step (default), or
        central, ``1 + 4m``.
    surface : ContactSurface, optional
        Whose coordinates these are; default the ``(u, theta)`` domain of parametric surfaces.
    return_trajectory, return_values : bool
        Keep every iterate / the objective at every iterate in the result (the values are free:
        the centre of each stencil; the last costs one extra call of G points).
    progress : bool or str
        Show a progress bar (tqdm, when installed); a string is its label.
    gradient : {"analytic", "fd"}
        ``"analytic"`` (default): an objective with a method ``value_and_gradient(coords) ->
        (values (K,), gradients (K, m, 2))`` (the signed quality of `fgrasp.synthesis.F_mu`)
        gives its exact gradient, one evaluation per grasp and step; other objectives, and
        ``"fd"``, use the finite differences of ``h`` and ``scheme``.

    Returns
    -------
    AscentResult
    """
    return ascend_objective(
        objective, coords, surface, steps, delta, h, rule, scheme, return_trajectory,
        return_values, progress, gradient,
    )  # fmt: skip


def ascend_objective(
    objective, coords, surface, steps, delta, h, rule, scheme, return_trajectory, return_values,
    progress, gradient="analytic",
) -> AscentResult:  # fmt: skip
    """`gradient_ascent` with positional arguments, for the procedures built on it."""
    domain = surface if surface is not None else PARAMETER_DOMAIN
    x = check_coordinates(domain, coords)
    steps, delta, h = check_ascent(steps, delta, h, rule, scheme, gradient=gradient)
    v.function(objective, "objective")
    trajectory = [x] if v.flag(return_trajectory, "return_trajectory") else None
    values = [] if v.flag(return_values, "return_values") else None
    label = progress if isinstance(progress, str) else "gradient ascent"
    bar = progress_bar(total=steps, desc=label, enabled=bool(progress))
    try:
        x = run_ascent(
            domain, objective, x, steps, delta, h, rule, scheme, trajectory, values, bar, gradient
        )
    finally:
        bar.close()
    return pack(x, trajectory, values)
