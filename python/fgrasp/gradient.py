"""Exact derivatives of the signed quality ``Q^_mu`` and the wrench a grasp resists least.

The derivative comes from the facet the quality's certificate names (paper Sec. III-C;
``docs/algorithms/gradients.md``), by the chain rule through the wrench points in the C++ core.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from fgrasp import _core
from fgrasp import _validate as v
from fgrasp.constants import (
    CONTACT,
    EDGES,
    METHOD,
    MU,
    SENSITIVITY_A,
    SENSITIVITY_B,
    SENSITIVITY_N,
    SOFT_MODEL,
    TORQUE_SCALE,
)
from fgrasp.options import QualityOptions
from fgrasp.sensitivity import _first_index, phi_from, sensitivity_of

__all__ = [
    "QualityGradient",
    "quality_gradient",
    "unresisted_wrench",
    "sensitivity_gradient",
    "phi_gradient",
]

_FIELDS = ("contacts", "normals", "tangents", "center", "mu", "torque_scale")


@dataclass(frozen=True)
class QualityGradient:
    """``Q^_mu`` of each grasp and its derivatives with respect to every input.

    The derivative arrays have the shapes of the inputs: ``(N, m, 3)`` for a batch (``(m, 3)``
    for one grasp), ``center`` ``(N, 3)`` (each grasp's own derivative, also for a shared
    centre), ``mu`` and ``torque_scale`` ``(N,)``; ``tangents`` is None where the tangents were
    the default ones (their dependence on the normal is then part of ``normals``).

    Attributes
    ----------
    value : float or (N,) float
        ``Q^_mu``, as ``fgrasp.quality(..., signed=True)``.
    contacts, normals, tangents, center, mu, torque_scale
        ``dQ^ / d(input)``. On the ``Q^ = 0`` plateau every derivative is 0.
    kink : bool or (N,) bool
        The minimum over facets is attained more than once there (within ``1e-9`` relative):
        the derivatives are then those of the canonical answering facet, a subgradient.
    """

    value: float | np.ndarray
    contacts: np.ndarray
    normals: np.ndarray
    tangents: np.ndarray | None
    center: np.ndarray
    mu: float | np.ndarray
    torque_scale: float | np.ndarray
    kink: bool | np.ndarray


def _batch_gradient(g: v.GraspBatch, mus: np.ndarray, options: QualityOptions, threads) -> dict:
    """One core call: Q^ and its derivatives for a canonical batch at one or per-grasp mus."""
    return _core.gradient_batch(
        g.contacts,
        g.normals,
        np.asarray(mus, dtype=float).tolist(),
        g.center,
        g.tangents,
        options.edges,
        options.torque_scale,
        options.method,
        v.threads(threads),
        **options.core_contact,
    )


def _core_gradient(contacts, normals, mu, center, tangents, options, threads):
    g = v.grasp_batch(contacts, normals, center, tangents)
    mus, scalar = v.friction_values(mu)
    if not scalar and len(mus) != len(g):
        raise v.fail("mu", f"one friction value or one per grasp ({len(g)})", mus)
    return g, _batch_gradient(g, mus, options, threads)


def _result(g: v.GraspBatch, fields: dict) -> QualityGradient:
    """The dataclass of core arrays, single-grasp results unwrapped."""
    fields = dict(fields)
    if g.tangents is None:
        fields["tangents"] = None
    if g.single:
        fields = {
            k: (None if a is None else (a[0].item() if a.ndim == 1 else a[0]))
            for k, a in fields.items()
        }
    return QualityGradient(**fields)


def quality_gradient(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float | npt.ArrayLike,
    *,
    edges: int = EDGES,
    center: npt.ArrayLike | None = None,
    torque_scale: float = TORQUE_SCALE,
    tangents: npt.ArrayLike | None = None,
    contact: str = CONTACT,
    soft_model: str = SOFT_MODEL,
    torsion: float | None = None,
    torsion_per_mu: float | None = None,
    method: str = METHOD,
    threads: int | None = None,
) -> QualityGradient:
    """The signed quality ``Q^_mu`` and its exact derivatives (paper Sec. III-C).

    Where ``Q^ = lambda`` is attained by the facet ``<a, x> = lambda`` (``|a| = 1``) with points
    ``w_k`` and ``lambda a = sum_k beta_k w_k``, ``sum_k beta_k = 1``, ``dQ^/dw_k = beta_k a``;
    for a wrench set spanning less than R^6, ``Q^ = -dist(0, aff W)`` has its closed form; on
    the ``Q^ = 0`` plateau the derivative is 0. The chain rule through
    ``w_ij = (f_ij, torque_scale (c_i - z) x f_ij)`` (see `fgrasp.wrenches`; soft contacts add
    their torsion) gives the derivatives
    with respect to each input. One evaluation per grasp, in parallel without the GIL.

    Parameters
    ----------
    contacts, normals, edges, center, torque_scale, tangents, method, threads
        As in `fgrasp.quality`.
    contact, soft_model, torsion, torsion_per_mu
        The contact model, as in `fgrasp.quality`. For soft contacts the rows gain the torsion
        term ``torque_scale * gamma * c_k * n_i``; with ``torsion_per_mu`` (``gamma = rho mu``)
        the derivative with respect to ``mu`` includes that of ``gamma``, with ``torsion`` it
        does not.
    mu : float or (N,) float
        One friction coefficient for all grasps, or one per grasp.

    Returns
    -------
    QualityGradient
        Floats and ``(m, 3)`` arrays for one grasp, a batch axis first otherwise.

    Raises
    ------
    ValueError
        As `fgrasp.quality`, and for a ``mu`` array whose length is not the number of grasps.
    """
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    g, out = _core_gradient(contacts, normals, mu, center, tangents, options, threads)
    return _result(g, {k: out[k] for k in ("value", *_FIELDS, "kink")})


def unresisted_wrench(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float | npt.ArrayLike,
    *,
    edges: int = EDGES,
    center: npt.ArrayLike | None = None,
    torque_scale: float = TORQUE_SCALE,
    tangents: npt.ArrayLike | None = None,
    contact: str = CONTACT,
    soft_model: str = SOFT_MODEL,
    torsion: float | None = None,
    torsion_per_mu: float | None = None,
    method: str = METHOD,
    threads: int | None = None,
) -> np.ndarray:
    """The unit disturbance wrench each grasp resists least, ``(N, 6)`` (``(6,)`` for one grasp).

    Frame and signs: a wrench ``d = (force, torque_scale * torque)`` applied to the object by the
    outside world, force first, the torque about the centre ``center`` multiplied by
    ``torque_scale`` (the coordinates of `fgrasp.wrenches`); ``|d| = 1`` in these coordinates.
    With ``a`` the outward unit normal of the hyperplane that gives ``Q^`` (the facet nearest the
    origin; for a grasp that is not force-closed, the facet furthest below it, whose normal
    points from the wrench hull towards the origin side), the contacts can apply at most
    ``Q^`` along ``a`` per unit of total normal force, so ``d = -a``: balancing ``d`` takes a
    contact wrench along ``a``. A force-closed grasp resists ``d`` with the least margin, ``Q``;
    a grasp with ``Q^ < 0`` cannot resist it at all; on the ``Q^ = 0`` plateau ``a`` is the
    normal of a supporting hyperplane through the origin. To apply it in world units: force
    ``d[:3]``, torque ``d[3:] / torque_scale`` about ``center``.

    Parameters are those of `quality_gradient`.
    """
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    g, out = _core_gradient(contacts, normals, mu, center, tangents, options, threads)
    d = -out["normal"]
    return d[0] if g.single else d


def _sensitivity_parts(g: v.GraspBatch, a, b, n, options, threads):
    """S of Definition 3.1 with its derivatives, as core-shaped arrays."""
    a, b, n = v.friction_interval(a, b, n)
    grid = a + np.arange(n + 1) * ((b - a) / n)
    delta = (b - a) / n
    value = sensitivity_of(g, a, b, n, "bisection", options, threads)
    first = _first_index(g, grid, n - 1, options, threads)
    count = len(g)
    m = np.where(first >= 0, first, n)
    # S = (Q(x_n) - Q(x_m)) / ((n - m) delta) between jumps of m: both Q are force-closed, Q = Q^.
    end = _batch_gradient(g, np.full(count, grid[n]), options, threads)
    start = _batch_gradient(g, grid[np.minimum(m, n)], options, threads)
    weight = np.where(first >= 0, 1.0 / (np.maximum(n - m, 1) * delta), 0.0)
    parts = {}
    for k in _FIELDS:
        w = weight.reshape(-1, *([1] * (end[k].ndim - 1)))
        parts[k] = w * (end[k] - start[k])
    parts["mu"] = np.zeros(count)  # S does not depend on the friction of Q_mu or Phi
    parts["kink"] = (end["kink"] | start["kink"]) & (first >= 0)
    return value, parts


def sensitivity_gradient(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    *,
    edges: int = EDGES,
    center: npt.ArrayLike | None = None,
    torque_scale: float = TORQUE_SCALE,
    tangents: npt.ArrayLike | None = None,
    contact: str = CONTACT,
    soft_model: str = SOFT_MODEL,
    torsion: float | None = None,
    torsion_per_mu: float | None = None,
    method: str = METHOD,
    threads: int | None = None,
) -> QualityGradient:
    """The friction sensitivity ``S^n_{a,b}`` (paper Definition 3.1) and its derivatives.

    ``S = (Q(x_n) - Q(x_m)) / ((n - m) delta)`` with ``m`` the first stable grid index, which is
    constant between its jumps, so the derivative is that of the two quality values. At a jump
    of ``m`` (a grid friction value where the grasp enters force closure) S is discontinuous and
    the derivative is that of the side the grasp is on; ``S = 0`` (never stable on the grid)
    has derivative 0. ``value`` is `fgrasp.sensitivity`; ``mu`` is 0 (S does not depend on it);
    ``kink`` flags a kink of either quality value. Arguments as `fgrasp.sensitivity`.
    """
    g = v.grasp_batch(contacts, normals, center, tangents)
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    value, parts = _sensitivity_parts(g, a, b, n, options, threads)
    return _result(g, {"value": value, **parts})


def phi_gradient(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float = MU,
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    *,
    edges: int = EDGES,
    center: npt.ArrayLike | None = None,
    torque_scale: float = TORQUE_SCALE,
    tangents: npt.ArrayLike | None = None,
    contact: str = CONTACT,
    soft_model: str = SOFT_MODEL,
    torsion: float | None = None,
    torsion_per_mu: float | None = None,
    method: str = METHOD,
    threads: int | None = None,
) -> QualityGradient:
    """``Phi = Q_mu / S`` (paper Sec. III-A) and its derivatives, ``dQ/S - Q dS/S^2``.

    Where ``Q_mu = 0`` (the ``Phi = 0`` plateau) and where ``S = 0`` (``Phi`` is 0 or ``inf``)
    the derivatives are 0; at the jumps of ``S`` they are those of the side the grasp is on (see
    `sensitivity_gradient`). ``value`` is `fgrasp.phi`. Arguments as `fgrasp.phi`.
    """
    mu = v.friction(mu)
    g = v.grasp_batch(contacts, normals, center, tangents)
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    s, ds = _sensitivity_parts(g, a, b, n, options, threads)
    q = _batch_gradient(g, np.array([mu]), options, threads)
    quality = np.maximum(q["value"], 0.0)
    value = phi_from(quality, s)
    smooth = (quality > 0) & (s > 0)
    inv = np.where(smooth, 1.0 / np.where(smooth, s, 1.0), 0.0)
    ratio = np.where(smooth, quality * inv * inv, 0.0)
    fields = {"value": value}
    for k in _FIELDS:
        shape = (-1, *([1] * (q[k].ndim - 1)))
        fields[k] = inv.reshape(shape) * q[k] - ratio.reshape(shape) * ds[k]
    fields["kink"] = smooth & (q["kink"] | ds["kink"])
    return _result(g, fields)
