"""Probabilities of (Q, S) regions under the fitted Dirichlet model, and Table I (Sec. IV-B)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy import integrate, special

from fgrasp import _validate as v
from fgrasp.constants import TABLE_I_Q_MINS, TABLE_I_S_MAXS

__all__ = ["region_probability", "observed_frequency", "table_one"]


def _clip_polygon(poly: list[tuple[float, float]], normal: tuple[float, float], offset: float):
    # Sutherland-Hodgman against the half-plane <normal, p> <= offset.
    if not poly or offset == np.inf:
        return poly
    if offset == -np.inf:
        return []
    out = []
    nx, ny = normal
    for i in range(len(poly)):
        p, r = poly[i], poly[(i + 1) % len(poly)]
        fp = nx * p[0] + ny * p[1] - offset
        fr = nx * r[0] + ny * r[1] - offset
        if fp <= 0:
            out.append(p)
        if (fp < 0 < fr) or (fr < 0 < fp):
            t = fp / (fp - fr)
            out.append((p[0] + t * (r[0] - p[0]), p[1] + t * (r[1] - p[1])))
    return out


def _polygon_probability(alpha: np.ndarray, poly: np.ndarray) -> float:
    """Dir(alpha) mass of a convex polygon given in (x1, x2) coordinates inside the simplex.

    P = int beta_pdf(x1; a1, a2 + a3) [I_t(a2, a3)]_{t_lo(x1)}^{t_hi(x1)} dx1 with
    t = x2 / (1 - x1) (complete neutrality; I the regularised incomplete beta), integrated in
    w = F(x1) = betainc(a1, a2 + a3, x1) so the integrand is bounded even where a1 < 1 or
    a2 + a3 < 1, and split at the vertices where the integrand has kinks.
    """
    a1, a2, a3 = alpha
    b1 = a2 + a3
    xs = poly[:, 0]
    m = len(poly)
    edges = [(poly[i], poly[(i + 1) % m]) for i in range(m)]
    edges = [(p, r) for p, r in edges if abs(r[0] - p[0]) > 1e-15]

    def span(x1: float) -> float:
        ys = []
        for p, r in edges:
            lo, hi = min(p[0], r[0]), max(p[0], r[0])
            if lo - 1e-15 <= x1 <= hi + 1e-15:
                t = (x1 - p[0]) / (r[0] - p[0])
                ys.append(p[1] + t * (r[1] - p[1]))
        if len(ys) < 2:
            return 0.0
        c = 1.0 - x1
        if c <= 0:
            return 0.0
        t_lo = min(max(min(ys) / c, 0.0), 1.0)
        t_hi = min(max(max(ys) / c, 0.0), 1.0)
        return float(special.betainc(a2, a3, t_hi) - special.betainc(a2, a3, t_lo))

    def integrand(w: float) -> float:
        return span(float(special.betaincinv(a1, b1, w)))

    breaks = np.unique(np.clip(xs, 0.0, 1.0))
    ws = special.betainc(a1, b1, breaks)
    total = 0.0
    for w0, w1 in zip(ws[:-1], ws[1:]):
        if w1 - w0 <= 0:
            continue
        val, _ = integrate.quad(integrand, w0, w1, epsabs=1e-13, epsrel=1e-10, limit=200)
        total += val
    return float(min(max(total, 0.0), 1.0))


def region_probability(
    alpha: npt.ArrayLike,
    e1: npt.ArrayLike,
    e2: npt.ArrayLike,
    q_min: npt.ArrayLike,
    s_max: npt.ArrayLike,
) -> float | np.ndarray:
    """``P(Q >= q_min, S <= s_max)`` under ``Dir(alpha)`` mapped back to ``(Q, S)`` (Table I).

    The region intersected with the triangle ``(0, e1, e2)`` is a convex polygon (exact
    clipping); it is mapped to the simplex by :func:`to_simplex` and the Dirichlet density
    integrated over it: the inner integral exactly by the regularised incomplete beta
    function, the outer one by adaptive quadrature (``scipy.integrate.quad``) in a variable
    that removes the edge singularities of ``alpha_k < 1``. Accuracy about 1e-10 absolute.

    Parameters
    ----------
    alpha : (3,) float
        Dirichlet parameters on the simplex with ``e1 -> x1``, ``e2 -> x2``, origin -> ``x3``.
    e1, e2 : (2,) float
        Triangle edges in ``(Q, S)`` coordinates.
    q_min, s_max : float or array_like
        Thresholds, broadcast against each other; ``-inf``/``inf`` drop a constraint.

    Returns
    -------
    float or ndarray
        A float for scalar thresholds, else an array of the broadcast shape.

    Raises
    ------
    ValueError
        On a bad ``alpha`` (shape not (3,), non-finite, <= 0), bad ``e1``/``e2``, NaN or empty
        thresholds, or thresholds that do not broadcast.
    """
    a = v.concentrations(alpha, 3)
    u, w = v.triangle_edges(e1, e2)
    qb, sb = v.threshold_grid(q_min, s_max)
    minv = np.linalg.inv(np.column_stack([u, w]))
    tri = [(0.0, 0.0), (float(u[0]), float(u[1])), (float(w[0]), float(w[1]))]
    out = np.empty(qb.shape)
    for idx in np.ndindex(qb.shape):
        poly = _clip_polygon(tri, (-1.0, 0.0), -float(qb[idx]))  # Q >= q_min
        poly = _clip_polygon(poly, (0.0, 1.0), float(sb[idx]))  # S <= s_max
        if len(poly) < 3:
            out[idx] = 0.0
            continue
        xy = np.asarray(poly) @ minv.T
        out[idx] = _polygon_probability(a, xy)
    return float(out) if out.ndim == 0 else out


def observed_frequency(
    q: npt.ArrayLike, s: npt.ArrayLike, q_min: npt.ArrayLike, s_max: npt.ArrayLike
) -> float | np.ndarray:
    """Relative frequency of points with ``Q >= q_min`` and ``S <= s_max`` (Table I brackets).

    Parameters
    ----------
    q, s : (n,) float
        The points.
    q_min, s_max : float or array_like
        Thresholds, broadcast against each other.

    Returns
    -------
    float or ndarray
        A float for scalar thresholds, else an array of the broadcast shape.

    Raises
    ------
    ValueError
        On empty, non-1-D, mismatched or non-finite ``q``/``s``, NaN or empty thresholds, or
        thresholds that do not broadcast.
    """
    qa, sa = v.point_pairs(q, s)
    qb, sb = v.threshold_grid(q_min, s_max)
    out = np.empty(qb.shape)
    for idx in np.ndindex(qb.shape):
        out[idx] = np.count_nonzero((qa >= qb[idx]) & (sa <= sb[idx])) / qa.size
    return float(out) if out.ndim == 0 else out


def table_one(
    alpha: npt.ArrayLike,
    e1: npt.ArrayLike,
    e2: npt.ArrayLike,
    q: npt.ArrayLike,
    s: npt.ArrayLike,
    q_mins: npt.ArrayLike = TABLE_I_Q_MINS,
    s_maxs: npt.ArrayLike = TABLE_I_S_MAXS,
) -> tuple[np.ndarray, np.ndarray]:
    """Table I of Sec. IV-B: fitted probabilities and observed frequencies of the regions.

    Parameters
    ----------
    alpha : (3,) float
        Fitted Dirichlet parameters.
    e1, e2 : (2,) float
        Triangle edges.
    q, s : (n,) float
        The observed points.
    q_mins : (r,) float
        Row thresholds ``Q >= q_min`` (default the paper's 0.02, 0.05, 0.10, 0.15).
    s_maxs : (c,) float
        Column thresholds ``S <= s_max`` (default the paper's 0.2, 0.4, 0.6).

    Returns
    -------
    fitted, observed : (r, c) float
        ``fitted[i, j] = region_probability(alpha, e1, e2, q_mins[i], s_maxs[j])`` and
        ``observed[i, j] = observed_frequency(q, s, q_mins[i], s_maxs[j])``.

    Raises
    ------
    ValueError
        As :func:`region_probability` and :func:`observed_frequency`, or if ``q_mins`` or
        ``s_maxs`` is not 1-D.
    """
    qm = v.thresholds(q_mins, "q_mins")
    sm = v.thresholds(s_maxs, "s_maxs")
    if qm.ndim != 1:
        raise v.fail("q_mins", "a 1-D array", qm)
    if sm.ndim != 1:
        raise v.fail("s_maxs", "a 1-D array", sm)
    fitted = region_probability(alpha, e1, e2, qm[:, None], sm[None, :])
    observed = observed_frequency(q, s, qm[:, None], sm[None, :])
    return np.asarray(fitted), np.asarray(observed)
