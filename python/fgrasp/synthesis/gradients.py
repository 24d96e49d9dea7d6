"""Finite-difference gradients of vectorised objectives on contact coordinates.

An objective maps a batch of grasps, ``(K, m, *coordinate_shape)`` coordinates, to ``(K,)``
values. The gradient of grasp ``x`` is taken in the local tangent coordinates of its contacts
(``(m, 2)`` per grasp), with the stencil points built by the surface's `displace`, so that the
same code serves parametric surfaces and meshes. ``docs/algorithms/synthesis.md`` explains the
schemes and the handling of the domain's ends.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp.constants import FD_STEP, FRAME_STEP
from fgrasp.contact_surface import ContactSurface
from fgrasp.surfaces.parametric import PARAMETER_DOMAIN

__all__ = [
    "Objective",
    "SCHEMES",
    "GRADIENTS",
    "fd_gradient",
    "stencil",
    "check_coordinates",
    "frame_derivatives",
    "frame_with_derivatives",
    "to_local",
]

Objective = Callable[..., np.ndarray]
SCHEMES = ("forward", "central")
GRADIENTS = ("analytic", "fd")


def check_coordinates(domain: ContactSurface, x: npt.ArrayLike, name: str = "coords") -> np.ndarray:
    """A batch of grasps ``(G, m, *coordinate_shape)`` on ``domain``, canonical, or ValueError."""
    shape = tuple(domain.coordinate_shape)
    arr = v.real_array(x, name, finite=True)
    if arr.ndim != 2 + len(shape) or arr.shape[2:] != shape or arr.shape[1] == 0:
        spelled = ", ".join(["G", "m", *map(str, shape)])
        raise v.fail(name, f"shape ({spelled})", arr)
    return domain.check_coordinates(arr, name)


def check_step(h) -> float:
    h = v.positive(h, "h")
    if h >= 0.5:
        raise v.fail("h", "a difference step < 0.5", h)
    return h


def _unit_steps(m: int, h: float) -> np.ndarray:
    """(2m, m, 2): step k moves local coordinate k % 2 of contact k // 2 by h."""
    steps = np.zeros((2 * m, m, 2))
    k = np.arange(2 * m)
    steps[k, k // 2, k % 2] = h
    return steps


def stencil(
    domain: ContactSurface, x: np.ndarray, h: float, scheme: str
) -> tuple[np.ndarray, np.ndarray]:
    """The stencil points per grasp and the spacing of each difference.

    Returns points ``(G, P, m, *coordinate_shape)``: the grasp first, then for each local
    coordinate k = 0..2m-1 the pair (x + h e_k, x - h e_k) ("central", P = 1 + 4m) or the point
    x + h e_k ("forward", P = 1 + 2m; x - h e_k where the surface ends before x + h e_k); and
    spacing ``(G, 2m)``, the signed length of the step each difference divides by.
    """
    G, m = x.shape[:2]
    d = 2 * m
    steps = np.broadcast_to(_unit_steps(m, h), (G, d, m, 2))
    base = np.broadcast_to(x[:, None], (G, d, *x.shape[1:]))
    k = np.arange(d)
    plus, taken, stopped = domain.displace(base, steps)
    taken_plus, stopped_plus = taken[:, k, k // 2, k % 2], stopped[:, k, k // 2, k % 2]
    if scheme == "forward":
        spacing = taken_plus
        if stopped_plus.any():
            # Where the surface ends before x + h e_k, step backwards instead.
            minus, taken, _ = domain.displace(base, -steps)
            back = stopped_plus.reshape(G, d, *([1] * (x.ndim - 1)))
            plus = np.where(back, minus, plus)
            spacing = np.where(stopped_plus, taken[:, k, k // 2, k % 2], taken_plus)
        points = np.concatenate([x[:, None], plus], axis=1)
        return points, spacing
    minus, taken, _ = domain.displace(base, -steps)
    spacing = taken_plus - taken[:, k, k // 2, k % 2]
    pairs = np.stack([plus, minus], axis=2).reshape(G, 2 * d, *x.shape[1:])
    return np.concatenate([x[:, None], pairs], axis=1), spacing


def evaluate_points(objective: Objective, points: np.ndarray) -> np.ndarray:
    """The objective at stencil points ``(G, P, ...)`` in one call: values ``(G, P)``.

    Objectives with ``accepts_similar`` (the signed quality) are told that the batch comes in
    runs of P near-identical grasps, which lets the core warm-start each run.
    """
    G, P = points.shape[:2]
    flat = points.reshape(G * P, *points.shape[2:])
    try:
        if getattr(objective, "accepts_similar", False):
            values = objective(flat, similar=P)
        else:
            values = objective(flat)
        values = np.asarray(values, dtype=float)
    except ValueError:
        raise  # fgrasp's own errors (and the objective's) already name what they are about
    except Exception as e:  # a user function: name it, keep the original as the cause
        raise ValueError(f"objective: the function raised {type(e).__name__}: {e}") from e
    if values.shape != (G * P,):
        raise v.fail(
            "objective",
            f"{G * P} values of shape ({G * P},) for a batch of shape {flat.shape}",
            values,
        )
    if np.any(np.isnan(values)):
        raise ValueError("objective: expected values without NaN, got NaN")
    return values.reshape(G, P)


def differences(values: np.ndarray, spacing: np.ndarray, scheme: str) -> np.ndarray:
    """(G, 2m) differences from stencil values (G, P); inf - inf and the like become 0."""
    if scheme == "forward":
        plus, minus = values[:, 1:], values[:, :1]
    else:
        plus, minus = values[:, 1::2], values[:, 2::2]
    with np.errstate(invalid="ignore"):
        grad = (plus - minus) / spacing
    return np.where(np.isnan(grad), 0.0, grad)


def fd_gradient(
    objective: Objective,
    coords: npt.ArrayLike,
    *,
    h: float = FD_STEP,
    scheme: str = "forward",
    surface: ContactSurface | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Value and finite-difference gradient of a vectorised objective, one batch evaluation.

    ``"forward"`` (default): ``g_k = (F(x + h e_k) - F(x)) / h``, ``1 + 2m`` points per grasp
    (backward where the surface ends). ``"central"``: ``g_k = (F(x + h e_k) - F(x - h e_k)) /
    (spacing)``, ``1 + 4m`` points, one-sided within ``h`` of an end.

    Parameters
    ----------
    objective : callable
        ``objective(coords (K, m, ...)) -> (K,)``, e.g. ``functools.partial(F_mu, surface,
        mu=0.2)``.
    coords : (G, m, ...) float
        Contact coordinates of G grasps.
    h : float
        Difference step, > 0 and < 0.5.
    scheme : {"forward", "central"}
    surface : ContactSurface, optional
        Whose coordinates these are; default the ``(u, theta)`` domain of parametric surfaces.

    Returns
    -------
    value : (G,) float
        The objective at ``coords``.
    grad : (G, m, 2) float
        The derivatives along each contact's two local tangent coordinates (``d/du``,
        ``d/dtheta`` on parametric surfaces); +-inf where a stencil point is at +-inf.
    """
    domain = surface if surface is not None else PARAMETER_DOMAIN
    x = check_coordinates(domain, coords)
    h = check_step(h)
    v.function(objective, "objective")
    v.choice(scheme, "scheme", SCHEMES)
    points, spacing = stencil(domain, x, h, scheme)
    values = evaluate_points(objective, points)
    return values[:, 0], differences(values, spacing, scheme).reshape(*x.shape[:2], 2)


def frame_derivatives(
    surface: ContactSurface, x: np.ndarray, h: float = FRAME_STEP
) -> tuple[np.ndarray, ...]:
    """Derivatives of the contact frame along the two local tangent coordinates.

    Returns ``(dpoints, dnormals, dtangents)``, each ``(..., 2, 3)``: entry ``k`` is the
    derivative of the contact point, inward normal and cone tangent of `contact_frame` along
    local coordinate ``k``. A surface with a method ``frame_derivatives(x)`` answers itself (the
    parametric surfaces do); otherwise central differences of `contact_frame` along `displace`
    (one-sided where the surface ends), which any contact surface supports.
    """
    own = getattr(surface, "frame_derivatives", None)
    if own is not None:
        return own(x)
    return frame_differences(surface, x, h)


def frame_differences(surface: ContactSurface, x: np.ndarray, h: float = FRAME_STEP):
    """`frame_derivatives` by central differences of `contact_frame` along `displace`."""
    lead = x.shape[: x.ndim - len(surface.coordinate_shape)]
    out = [np.empty((*lead, 2, 3)) for _ in range(3)]
    for k in range(2):
        step = np.zeros((*lead, 2))
        step[..., k] = h
        plus, taken_plus, _ = surface.displace(x, step)
        minus, taken_minus, _ = surface.displace(x, -step)
        spacing = (taken_plus[..., k] - taken_minus[..., k])[..., None]
        for part, (a, b) in enumerate(
            zip(surface.contact_frame(plus), surface.contact_frame(minus))
        ):
            out[part][..., k, :] = (a - b) / spacing
    return tuple(out)


def frame_with_derivatives(surface: ContactSurface, x: np.ndarray) -> tuple[tuple, tuple]:
    """``(contact_frame(x), frame_derivatives(x))`` of ``surface``: from its own
    ``frame_and_derivatives(x)`` where it has one (the parametric surfaces: one evaluation of
    the radius function's derivatives for both), else the two calls."""
    both = getattr(surface, "frame_and_derivatives", None)
    if both is not None:
        return both(x)
    return surface.contact_frame(x), frame_derivatives(surface, x)


def to_local(
    surface: ContactSurface, x: np.ndarray, d_points, d_normals, d_tangents, derivatives=None
) -> np.ndarray:
    """The chain rule from the grasp to local tangent coordinates: ``(..., 2)``.

    ``d_points``, ``d_normals``, ``d_tangents`` ``(..., 3)`` are derivatives of an objective with
    respect to the contact points, normals and cone tangents of `contact_frame` at ``x``;
    ``derivatives`` is `frame_derivatives` at ``x`` where the caller has it already.
    """
    dp, dn, dt = frame_derivatives(surface, x) if derivatives is None else derivatives
    return (
        np.einsum("...c,...kc->...k", d_points, dp)
        + np.einsum("...c,...kc->...k", d_normals, dn)
        + np.einsum("...c,...kc->...k", d_tangents, dt)
    )
