"""The triangle of Sec. IV-B and its affine map onto the 2-simplex."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp.constants import SIMPLEX_TOL

__all__ = ["envelope_triangle", "to_simplex", "from_simplex"]


def envelope_triangle(q: npt.ArrayLike, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Smallest isosceles triangle with apex at the origin holding every ``(Q, S)`` point.

    Sec. IV-B: both edges leave the origin along the extreme rays of the points (the least
    and the greatest polar angle), ``<e1 - e2, d> = 0`` with ``d`` the unit bisector (so
    ``|e1| = |e2|``), and the common length is the least that holds every point: the third
    side is perpendicular to ``d``, so ``|e1| = max_p <p, d> / cos(h)`` with ``h`` the half
    angle between the rays.

    Parameters
    ----------
    q, s : (n,) float
        Quality and sensitivity of each point; ``q > 0`` and ``s >= 0`` (first quadrant).

    Returns
    -------
    e1, e2 : (2,) float
        The edges in ``(Q, S)`` coordinates. ``e1`` lies on the ray of *least* polar angle
        (nearer the Q axis), ``e2`` on that of greatest (nearer the S axis); the paper has
        ``e1 = (0.5756, 0.9094)``, ``e2 = (0.0017, 1.0762)``.

    Raises
    ------
    ValueError
        If ``q`` or ``s`` is empty, not 1-D, of different lengths, non-finite, if some
        ``q <= 0`` or ``s < 0``, or if all points lie on one ray (degenerate triangle).
    """
    qa, sa = v.point_pairs(q, s)
    if np.any(qa <= 0):
        raise v.fail("q", "entries > 0 (points in the first quadrant)", float(qa.min()))
    if np.any(sa < 0):
        raise v.fail("s", "entries >= 0 (points in the first quadrant)", float(sa.min()))
    theta = np.arctan2(sa, qa)
    i_lo, i_hi = int(np.argmin(theta)), int(np.argmax(theta))
    if theta[i_hi] - theta[i_lo] <= 1e-12:
        raise v.fail("q, s", "points on more than one ray from the origin", "all on one ray")
    p = np.column_stack([qa, sa])
    # Unit rays taken from the extreme points themselves, not via cos/sin of the angle, so
    # those points lie on the edges to rounding.
    u1 = p[i_lo] / np.linalg.norm(p[i_lo])
    u2 = p[i_hi] / np.linalg.norm(p[i_hi])
    d = u1 + u2
    d /= np.linalg.norm(d)
    cos_h = float(np.dot(u1, d))
    length = float(np.max(p @ d)) / cos_h
    return length * u1, length * u2


def to_simplex(
    q: npt.ArrayLike, s: npt.ArrayLike, e1: npt.ArrayLike, e2: npt.ArrayLike
) -> np.ndarray:
    """Map ``(Q, S)`` points affinely from the triangle ``(0, e1, e2)`` onto the 2-simplex.

    Sec. IV-B: the origin goes to ``(0, 0, 1)``, ``e1`` to ``(1, 0, 0)``, ``e2`` to
    ``(0, 1, 0)``; i.e. ``p = x1 e1 + x2 e2`` and ``x3 = 1 - x1 - x2``. Points outside the
    triangle get coordinates outside ``[0, 1]`` (no clipping here).

    Parameters
    ----------
    q, s : (n,) float
        Point coordinates.
    e1, e2 : (2,) float
        Edges of the triangle, e.g. from :func:`envelope_triangle`.

    Returns
    -------
    x : (n, 3) float
        Barycentric coordinates; each row sums to 1.

    Raises
    ------
    ValueError
        On empty, non-1-D, mismatched or non-finite ``q``/``s``, on ``e1``/``e2`` not of shape
        (2,) or non-finite, or if ``e1`` and ``e2`` are parallel.
    """
    qa, sa = v.point_pairs(q, s)
    a, b = v.triangle_edges(e1, e2)
    m = np.column_stack([a, b])
    x12 = np.linalg.solve(m, np.vstack([qa, sa])).T
    return np.column_stack([x12, 1.0 - x12[:, 0] - x12[:, 1]])


def from_simplex(
    x: npt.ArrayLike, e1: npt.ArrayLike, e2: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`to_simplex`: ``(Q, S) = x1 e1 + x2 e2`` (Sec. IV-B).

    Parameters
    ----------
    x : (n, 3) float
        Points with rows summing to 1 (within ``SIMPLEX_TOL``); coordinates may be negative,
        which maps to points outside the triangle.
    e1, e2 : (2,) float
        Edges of the triangle.

    Returns
    -------
    q, s : (n,) float

    Raises
    ------
    ValueError
        If ``x`` is not (n, 3), empty, non-finite or has a row not summing to 1; or on bad
        ``e1``/``e2`` as in :func:`to_simplex`.
    """
    arr = v.real_array(x, "x", finite=True)
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] == 0:
        raise v.fail("x", "shape (n, 3) with n >= 1", arr)
    if np.any(np.abs(arr.sum(axis=1) - 1.0) > SIMPLEX_TOL):
        raise v.fail("x", "rows summing to 1", "other sums")
    a, b = v.triangle_edges(e1, e2)
    p = arr[:, :1] * a + arr[:, 1:2] * b
    return p[:, 0].copy(), p[:, 1].copy()
