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
from fgrasp.constants import EDGES, METHOD, TORQUE_SCALE
from fgrasp.options import QualityOptions

__all__ = ["QualityGradient", "quality_gradient", "unresisted_wrench"]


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


def _core_gradient(contacts, normals, mu, edges, center, torque_scale, tangents, method, threads):
    g = v.grasp_batch(contacts, normals, center, tangents)
    mus, scalar = v.friction_values(mu)
    if not scalar and len(mus) != len(g):
        raise v.fail("mu", f"one friction value or one per grasp ({len(g)})", mus)
    options = QualityOptions(edges=edges, torque_scale=torque_scale, method=method)
    out = _core.gradient_batch(
        g.contacts,
        g.normals,
        mus.tolist(),
        g.center,
        g.tangents,
        options.edges,
        options.torque_scale,
        options.method,
        v.threads(threads),
    )
    return g, out


def quality_gradient(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float | npt.ArrayLike,
    *,
    edges: int = EDGES,
    center: npt.ArrayLike | None = None,
    torque_scale: float = TORQUE_SCALE,
    tangents: npt.ArrayLike | None = None,
    method: str = METHOD,
    threads: int | None = None,
) -> QualityGradient:
    """The signed quality ``Q^_mu`` and its exact derivatives (paper Sec. III-C).

    Where ``Q^ = lambda`` is attained by the facet ``<a, x> = lambda`` (``|a| = 1``) with points
    ``w_k`` and ``lambda a = sum_k beta_k w_k``, ``sum_k beta_k = 1``, ``dQ^/dw_k = beta_k a``;
    for a wrench set spanning less than R^6, ``Q^ = -dist(0, aff W)`` has its closed form; on
    the ``Q^ = 0`` plateau the derivative is 0. The chain rule through
    ``w_ij = (f_ij, torque_scale (c_i - z) x f_ij)`` (see `fgrasp.wrenches`) gives the derivatives
    with respect to each input. One evaluation per grasp, in parallel without the GIL.

    Parameters
    ----------
    contacts, normals, edges, center, torque_scale, tangents, method, threads
        As in `fgrasp.quality`.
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
    g, out = _core_gradient(
        contacts, normals, mu, edges, center, torque_scale, tangents, method, threads
    )
    fields = {
        "value": out["value"],
        "contacts": out["contacts"],
        "normals": out["normals"],
        "tangents": out["tangents"] if g.tangents is not None else None,
        "center": out["center"],
        "mu": out["mu"],
        "torque_scale": out["torque_scale"],
        "kink": out["kink"],
    }
    if g.single:
        fields = {
            k: (None if a is None else (a[0].item() if a.ndim == 1 else a[0]))
            for k, a in fields.items()
        }
    return QualityGradient(**fields)


def unresisted_wrench(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float | npt.ArrayLike,
    *,
    edges: int = EDGES,
    center: npt.ArrayLike | None = None,
    torque_scale: float = TORQUE_SCALE,
    tangents: npt.ArrayLike | None = None,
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
    g, out = _core_gradient(
        contacts, normals, mu, edges, center, torque_scale, tangents, method, threads
    )
    d = -out["normal"]
    return d[0] if g.single else d
