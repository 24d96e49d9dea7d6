"""Wrench points and the L1 grasp quality Q_mu of Ferrari and Canny (paper Sec. II-A, III-C)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fgrasp import _core
from fgrasp._args import (GraspArgs, edges_value, grasp_args, method_value, mu_values,
                          positive_float, similar_value, threads_value)

__all__ = ["wrenches", "quality", "force_closure"]


def _batch(g: GraspArgs, mus: np.ndarray, *, want: str, edges, torque_scale, method, threads,
           mu_per_grasp: bool = False, similar=1) -> np.ndarray:
    """One call into the core for a canonical batch: (N, K), or (N, 1) with mu_per_grasp."""
    return _core.quality_batch(g.contacts, g.normals, mus.tolist(), g.center, g.tangents,
                               edges_value(edges), positive_float(torque_scale, "torque_scale"),
                               want, method_value(method), mu_per_grasp, threads_value(threads),
                               similar_value(similar))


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
    edges: int = 8,
    center: npt.ArrayLike | None = None,
    torque_scale: float = 1.0,
    tangents: npt.ArrayLike | None = None,
) -> np.ndarray:
    """Wrench points ``w_ij = (f_ij, torque_scale * (c_i - z) x f_ij)`` of one grasp.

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
        Multiplies the torques (GraspIt divides them by the object's radius); default 1.
    tangents : (m, 3) float, optional
        First edge direction per contact, projected onto the tangent plane. Default: the
        coordinate axis with the smallest ``|n_k|`` projected onto the tangent plane.

    Returns
    -------
    (m * edges, 6) float
        Contact-major: rows ``i*l .. i*l+l-1`` belong to contact ``i``.
    """
    g = grasp_args(contacts, normals, center, tangents)
    if not g.single:
        raise ValueError(f"contacts: wrenches() takes one grasp (m, 3), got {g.contacts.shape}")
    mus, scalar = mu_values(mu)
    if not scalar:
        raise ValueError("mu: wrenches() takes one friction value")
    return _core.wrenches(g.contacts, g.normals, float(mus[0]), g.center, g.tangents,
                          edges_value(edges), positive_float(torque_scale, "torque_scale"))


def quality(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float | npt.ArrayLike,
    *,
    edges: int = 8,
    center: npt.ArrayLike | None = None,
    torque_scale: float = 1.0,
    tangents: npt.ArrayLike | None = None,
    signed: bool = False,
    method: str = "auto",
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
    signed : bool
        Return ``Q^`` instead of ``Q``.
    method : {"auto", "qhull", "fast"}
        ``"qhull"`` always hulls the wrenches with qhull (the reference). ``"auto"`` (default)
        and ``"fast"`` answer from the first certificate that settles the case: the
        contact-pair hyperplane or the minimum-norm point of ``conv W`` prove ``Q = 0``; an
        expanding polytope proves ``Q`` of a force-closed grasp; with the origin outside, a
        facet found by gift wrapping and the certified hull of the few points that could lie on
        a lower facet give ``Q^`` (the full 6-D hull where that cannot certify). What none
        certifies goes to qhull, so all three
        agree to 1e-9 and share the tolerance policy. ``"auto"`` hands signed qualities of large
        wrench sets (over 128 points, origin outside) to qhull, which scales better there.
    threads : int, optional
        OpenMP threads for a batch (default: all cores). Results do not depend on it.
    similar : int
        The batch comes in runs of this many near-identical grasps, e.g. finite-difference
        stencils (a grasp, then its neighbours a step ``h`` away): the fast path then solves
        each grasp of a run starting from the certificates of the run's first. Every answer is
        still certified on its own, so results are the same (to the bit, unless two facets tie
        within ~1e-11); only the time changes, for the better when the runs really are close
        and for the worse when they are not. Default 1: every grasp on its own.

    Returns
    -------
    float, (N,), (K,) or (N, K) float
        A float for one grasp and one ``mu``; the batch and friction axes otherwise.

    Raises
    ------
    ValueError
        On wrong shapes, NaN or inf, ``mu < 0``, ``edges < 3``, a zero normal or a tangent
        parallel to its normal; the message names the argument.
    KeyboardInterrupt
        Long batches run without the GIL and stop on Ctrl-C.
    """
    g = grasp_args(contacts, normals, center, tangents)
    mus, scalar_mu = mu_values(mu)
    q = _batch(g, mus, want="signed" if signed else "quality", edges=edges,
               torque_scale=torque_scale, method=method, threads=threads, similar=similar)
    return _shape_result(q, g.single, scalar_mu)


def force_closure(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float | npt.ArrayLike,
    *,
    edges: int = 8,
    center: npt.ArrayLike | None = None,
    torque_scale: float = 1.0,
    tangents: npt.ArrayLike | None = None,
    method: str = "auto",
    threads: int | None = None,
    similar: int = 1,
) -> bool | np.ndarray:
    """Whether each grasp is force-closed: ``Q^_mu`` above the tolerance band, i.e. ``Q_mu > 0``.

    Takes the arguments of `quality` (without ``signed``) and returns booleans of the same shape.
    The fast path answers this without computing ``Q`` exactly, so it is cheaper than `quality`.
    """
    g = grasp_args(contacts, normals, center, tangents)
    mus, scalar_mu = mu_values(mu)
    fc = _batch(g, mus, want="force_closure", edges=edges, torque_scale=torque_scale,
                method=method, threads=threads, similar=similar) > 0
    out = _shape_result(fc, g.single, scalar_mu)
    return bool(out) if isinstance(out, bool) else out
