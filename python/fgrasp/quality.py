"""Wrench points and the L1 grasp quality Q_mu of Ferrari and Canny (paper Sec. II-A, III-C)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fgrasp import _core
from fgrasp import _validate as v
from fgrasp.constants import CONTACT, EDGES, METHOD, SOFT_MODEL, TORQUE_SCALE
from fgrasp.options import QualityOptions

__all__ = ["wrenches", "quality", "force_closure", "quality_bounds"]

WANTS = ("quality", "signed", "force_closure")


def evaluate(
    grasps: v.GraspBatch,
    mus: np.ndarray,
    want: str,
    options: QualityOptions,
    threads: int | None = None,
    *,
    mu_per_grasp: bool = False,
    similar: int = 1,
    circumscribed: bool = False,
) -> np.ndarray:
    """One core call for a canonical batch: ``(N, K)``, or ``(N, 1)`` with ``mu_per_grasp``.

    ``want`` is one of ``WANTS``; force closure comes back as 1.0 / 0.0. ``circumscribed``
    takes the outer polytope of the true cones (`quality_bounds`).
    """
    return _core.quality_batch(
        grasps.contacts,
        grasps.normals,
        np.asarray(mus, dtype=float).tolist(),
        grasps.center,
        grasps.tangents,
        options.edges,
        options.torque_scale,
        want,
        options.method,
        mu_per_grasp,
        v.threads(threads),
        v.count(similar, "similar", 1),
        circumscribed=circumscribed,
        **options.core_contact,
    )


def _shape_result(q: np.ndarray, single: bool, scalar_mu: bool):
    if single:
        q = q[0]
        return q[0].item() if scalar_mu else q
    return q[:, 0] if scalar_mu else q


def wrenches(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float,
    *,
    edges: int = EDGES,
    center: npt.ArrayLike | None = None,
    torque_scale: float = TORQUE_SCALE,
    tangents: npt.ArrayLike | None = None,
    contact: str = CONTACT,
    soft_model: str = SOFT_MODEL,
    torsion: float | None = None,
    torsion_per_mu: float | None = None,
) -> np.ndarray:
    """Wrench points ``w_ij = (f_ij, torque_scale * (c_i - z) x f_ij)`` of one grasp (Sec. II-A).

    Point contacts give one point per cone edge; soft contacts add the torsion
    ``torque_scale * tau n_i`` to the torque of each point ``(f, tau)`` of their linearised limit
    surface (``docs/algorithms/contacts.md`` lists the points of each model).

    Parameters
    ----------
    contacts : (m, 3) float
        Contact points ``c_i``.
    normals : (m, 3) float
        Inward normals ``n_i``; normalised here, a zero normal is an error.
    mu : float
        Friction coefficient, ``>= 0``.
    edges : int
        Edges ``l >= 3`` of the linearised cone: ``f_ij = n_i + mu (cos(2 pi j/l) t1_i +
        sin(2 pi j/l) t2_i)``, ``j = 0..l-1``, so ``<f_ij, n_i> = 1``.
    center : (3,) float, optional
        Centre of mass ``z``; default the origin.
    torque_scale : float
        Multiplies the torques (GraspIt! divides them by the object's radius); default 1.
    tangents : (m, 3) float, optional
        First edge direction per contact, projected onto the tangent plane. Default: the
        coordinate axis with the smallest ``|n_k|`` projected onto the tangent plane.
    contact : {"point", "soft"}
        Point contacts (default, the paper's) or soft fingers with torsional friction
        ``|tau_n| <= gamma f_n`` about the normal.
    soft_model : {"decoupled", "elliptic"}
        Soft contacts only. ``"decoupled"`` (default): ``|f_t| <= mu f_n`` and
        ``|tau_n| <= gamma f_n`` apart, the ``2 l`` points ``(f_ij, +-gamma)`` per contact.
        ``"elliptic"``: GraspIt!'s ``|f_t|^2 / mu^2 + tau_n^2 / gamma^2 <= f_n^2``, linearised
        by ``l (2 r - 1) + 2`` points per contact, ``r = ceil(l / 4)`` latitude rings.
    torsion : float, optional
        Soft contacts: ``gamma`` > 0, a length in the units of the contacts, fixed in ``mu``.
    torsion_per_mu : float, optional
        Soft contacts: ``rho`` > 0 with ``gamma = rho mu`` (Dex-Net's convention). Soft contacts
        take exactly one of ``torsion`` and ``torsion_per_mu``, point contacts neither.

    Returns
    -------
    (m * rows, 6) float
        Contact-major: each contact's ``rows`` points are consecutive (``rows = l`` for point
        contacts).
    """
    g = v.grasp_batch(contacts, normals, center, tangents)
    if not g.single:
        raise v.fail("contacts", "one grasp of shape (m, 3)", g.contacts)
    mus, scalar = v.friction_values(mu)
    if not scalar:
        raise v.fail("mu", "one friction value", mus)
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    return _core.wrenches(
        g.contacts,
        g.normals,
        float(mus[0]),
        g.center,
        g.tangents,
        options.edges,
        options.torque_scale,
        **options.core_contact,
    )


def quality(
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
    signed: bool = False,
    method: str = METHOD,
    threads: int | None = None,
    similar: int = 1,
) -> float | np.ndarray:
    """L1 grasp quality ``Q_mu = max(0, min_j lambda_j)`` over the facets of ``conv{w_ij}``.

    With ``signed=True`` returns ``Q^_mu = min_j lambda_j`` (paper Sec. III-C), negative when the
    origin lies outside the hull, which is what gradient ascent on low-friction grasps needs.

    Tolerance: ``|Q^| <= QUALITY_REL_TOL * max(1, max |w_ij|)`` is snapped to 0 (facets through
    the origin), and ``Q > 0`` exactly when the grasp is force-closed. A wrench set that spans
    less than R^6 (one or two contacts, repeated contacts) has ``Q = 0`` and
    ``Q^ = -dist(0, aff W)``.

    Parameters
    ----------
    contacts, normals : (m, 3) or (N, m, 3) float
        One grasp or a batch of N grasps with m contacts each; normals point inward.
    mu : float or (K,) float
        Friction coefficient(s), ``>= 0``.
    edges, center, torque_scale, tangents
        As in `wrenches`; ``center`` may be ``(3,)`` for all grasps or ``(N, 3)``; ``tangents``
        has the shape of ``normals``.
    contact, soft_model, torsion, torsion_per_mu
        The contact model, as in `wrenches`. Two soft contacts can be force-closed; two point
        contacts never are.
    signed : bool
        Return ``Q^`` instead of ``Q``.
    method : {"auto", "qhull", "fast"}
        ``"qhull"`` hulls the wrenches with qhull: the reference. ``"auto"`` (default) and
        ``"fast"`` answer from the first certificate that settles the case (contact-pair test,
        minimum-norm point, expanding polytope, local or full certified hull) and fall back to
        qhull where none does, so all three agree to 1e-9 and share the tolerance policy;
        ``"auto"`` hands signed qualities of large wrench sets (over 128 points, origin outside)
        to qhull. ``docs/algorithms/fast-quality.md`` describes the certificates.
    threads : int, optional
        OpenMP threads for a batch (default: all cores). Results do not depend on it.
    similar : int
        The batch comes in runs of this many near-identical grasps (e.g. finite-difference
        stencils): each grasp of a run starts from the certificates of the run's first. Every
        answer is still certified on its own, so only the time changes. Default 1.

    Returns
    -------
    float, (N,), (K,) or (N, K) float
        A float for one grasp and one ``mu``; the batch and friction axes otherwise.

    Raises
    ------
    ValueError
        On wrong shapes, NaN or inf, ``mu < 0``, ``edges < 3``, a zero normal, a tangent
        parallel to its normal or a contact model without (or with two) torsion values; the
        message names the argument (and the grasp and contact).
    KeyboardInterrupt
        Long batches run without the GIL and stop on Ctrl-C.
    """
    g = v.grasp_batch(contacts, normals, center, tangents)
    mus, scalar_mu = v.friction_values(mu)
    want = "signed" if v.flag(signed, "signed") else "quality"
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    q = evaluate(g, mus, want, options, threads, similar=similar)
    return _shape_result(q, g.single, scalar_mu)


def force_closure(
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
    similar: int = 1,
) -> bool | np.ndarray:
    """Whether each grasp is force-closed: ``Q^_mu`` above the tolerance band, i.e. ``Q_mu > 0``.

    Takes the arguments of `quality` (without ``signed``) and returns booleans of the same shape.
    The fast path answers this without computing ``Q`` exactly, so it is cheaper than `quality`.
    """
    g = v.grasp_batch(contacts, normals, center, tangents)
    mus, scalar_mu = v.friction_values(mu)
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    fc = evaluate(g, mus, "force_closure", options, threads, similar=similar) > 0
    out = _shape_result(fc, g.single, scalar_mu)
    return bool(out) if isinstance(out, bool) else out


def quality_bounds(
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
    signed: bool = False,
    method: str = METHOD,
    threads: int | None = None,
) -> tuple[float, float] | tuple[np.ndarray, np.ndarray]:
    """Certified bounds ``(lower, upper)`` on the quality of the true (circular) friction cones.

    The ``edges``-edge polytope of `quality` is inscribed in each contact's true limit surface,
    so its ``Q`` is the lower bound; the circumscribed polytope (the cone of ``mu / cos(pi / l)``
    for point and decoupled soft contacts, whose torsion segment is exact; the scaled outer
    polytope of the ellipsoid for elliptic ones) gives the upper bound. ``Q`` of the true cones
    lies in ``[lower, upper]``, and both ends converge to it as ``edges`` grows.

    With ``signed=True`` the bounds are on the signed quality of the true cones,
    ``min_{|v| = 1} max_{w in W} <w, v>``: the inradius about the origin when force-closed,
    ``-dist(0, conv W)`` otherwise. Lower end: ``Q^`` of the inscribed polytope where it is
    force-closed, else ``-|x|`` for Wolfe's nearest point ``x`` of its hull; upper end: ``Q^``
    of the circumscribed polytope (``docs/algorithms/contacts.md``).

    Takes the arguments of `quality` (without ``similar``).

    Returns
    -------
    (float, float) or two arrays of the shape `quality` returns
    """
    g = v.grasp_batch(contacts, normals, center, tangents)
    mus, scalar_mu = v.friction_values(mu)
    want = "signed" if v.flag(signed, "signed") else "quality"
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    lower = evaluate(g, mus, want, options, threads)
    upper = evaluate(g, mus, want, options, threads, circumscribed=True)
    if want == "signed":
        outside = ~(evaluate(g, mus, "force_closure", options, threads) > 0)
        if np.any(outside):
            dist = _core.nearest_point(
                g.contacts,
                g.normals,
                np.asarray(mus, dtype=float).tolist(),
                g.center,
                g.tangents,
                options.edges,
                options.torque_scale,
                False,
                v.threads(threads),
                **options.core_contact,
            )
            lower = np.where(outside, np.minimum(-dist, 0.0), lower)
    return _shape_result(lower, g.single, scalar_mu), _shape_result(upper, g.single, scalar_mu)
