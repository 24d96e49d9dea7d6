"""Maximum-likelihood fit of a Dirichlet distribution (Sec. IV-B; Minka's fastfit method)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy import special

from fgrasp import _validate as v
from fgrasp.constants import BOUNDARY_TOL

__all__ = ["fit_dirichlet", "dirichlet_covariance"]


def _invpsi(y: np.ndarray, iters: int = 5) -> np.ndarray:
    """Inverse digamma by Newton's method with Minka's starting point (fastfit inv_digamma)."""
    y = np.asarray(y, dtype=float)
    x = np.where(y >= -2.22, np.exp(y) + 0.5, -1.0 / (y - special.digamma(1.0)))
    for _ in range(iters):
        x = x - (special.digamma(x) - y) / special.polygamma(1, x)
    return x


def _loglik(alpha: np.ndarray, mean_log: np.ndarray) -> float:
    # Mean log-likelihood per point.
    return float(
        special.gammaln(alpha.sum()) - special.gammaln(alpha).sum() + np.dot(alpha - 1.0, mean_log)
    )


def _moment_match(x: np.ndarray) -> np.ndarray:
    # fastfit dirichlet_moment_match: alpha = m * s, s = median_k (m_k - m2_k) / (m2_k - m_k^2).
    m = x.mean(axis=0)
    m2 = (x * x).mean(axis=0)
    var = m2 - m * m
    ok = var > 0
    s = float(np.median((m[ok] - m2[ok]) / var[ok]))
    if not np.isfinite(s) or s <= 0:
        s = 1.0
    return np.maximum(m * s, 1e-3)


def fit_dirichlet(
    x: npt.ArrayLike,
    *,
    tol: float = 1e-10,
    max_iter: int = 1000,
    method: str = "newton",
    boundary: str = "clip",
    eps: float | None = None,
) -> np.ndarray:
    """Maximum-likelihood fit of ``Dir(alpha)`` to points on the simplex (Sec. IV-B).

    Minka's fastfit method (the toolbox the paper used): moment matching, then Newton steps
    (``method="newton"``) or fixed-point steps (``"fixed-point"``) on the concave mean
    log-likelihood, until ``max |Δa_k| / a_k < tol``. Points on the simplex boundary (the
    triangle's extreme points; ``log 0`` is undefined) are clipped to the smallest genuine
    coordinate of their column (``boundary="clip"``), dropped or refused;
    ``docs/algorithms/dirichlet.md`` says why.

    Parameters
    ----------
    x : (n, K) float
        Points on the simplex, ``K >= 2``, ``n >= 2``: coordinates ``>= -SIMPLEX_TOL`` and rows
        summing to 1 within ``SIMPLEX_TOL``.
    tol : float
        Relative convergence tolerance on ``alpha``, > 0.
    max_iter : int
        Maximum number of iterations, >= 1.
    method : {"newton", "fixed-point"}
    boundary : {"clip", "drop", "raise"}
        What to do with points on the boundary (see above).
    eps : float, optional
        Fixed clipping level in ``[BOUNDARY_TOL, 1/K)`` for ``boundary="clip"``; default
        data-driven (see above).

    Returns
    -------
    alpha : (K,) float
        The fitted concentration parameters.

    Raises
    ------
    ValueError
        If ``x`` has the wrong shape, is empty, non-finite, lies outside the simplex, has a
        boundary point with ``boundary="raise"``, has fewer than 2 rows (after ``"drop"``) or
        all rows identical (no finite MLE); or on a bad ``tol``, ``max_iter``, ``method``,
        ``boundary``, ``eps``.
    RuntimeError
        If the iteration has not converged after ``max_iter`` iterations, leaves
        ``alpha > 0``, or its Newton line search stalls away from the optimum.
    """
    arr = v.simplex_points(x)
    n, k = arr.shape
    if n < 2:
        raise v.fail("x", "at least 2 points", f"{n}")
    tol = v.positive(tol, "tol")
    max_iter = v.count(max_iter, "max_iter", 1)
    method = v.choice(method, "method", ("newton", "fixed-point"))
    boundary = v.choice(boundary, "boundary", ("clip", "drop", "raise"))
    if eps is not None:
        eps = v.real(eps, "eps", minimum=BOUNDARY_TOL)
        if not eps < 1.0 / k:
            raise v.fail("eps", f"None or a value in [{BOUNDARY_TOL:g}, 1/K = {1.0 / k:g})", eps)

    low = arr < BOUNDARY_TOL
    if np.any(low):
        rows = low.any(axis=1)
        if boundary == "raise":
            i = int(np.argmax(rows))
            raise ValueError(
                f"x: row {i} = {arr[i]} lies on the simplex boundary (coordinate < "
                f"{BOUNDARY_TOL:g})"
            )
        if boundary == "drop":
            arr = arr[~rows]
            if arr.shape[0] < 2:
                raise v.fail("x", "at least 2 points off the boundary", f"{arr.shape[0]}")
        else:
            if eps is None:
                floor = np.where(low, np.inf, arr).min(axis=0)
                floor = np.where(np.isfinite(floor), floor, BOUNDARY_TOL)
            else:
                floor = np.full(k, float(eps))
            arr = np.where(low, floor, arr)
    if np.all(np.ptp(arr, axis=0) == 0):
        raise ValueError("x: all points are identical; the Dirichlet MLE does not exist")
    arr = arr / arr.sum(axis=1, keepdims=True)
    mean_log = np.log(arr).mean(axis=0)

    alpha = _moment_match(arr)
    for _ in range(int(max_iter)):
        if method == "fixed-point":
            new = _invpsi(special.digamma(alpha.sum()) + mean_log)
        else:
            new = _newton_step(alpha, mean_log)
        if not np.all(np.isfinite(new)) or np.any(new <= 0):
            raise RuntimeError(f"fit_dirichlet: iteration left the domain (alpha = {new})")
        done = np.max(np.abs(new - alpha) / new) < tol
        alpha = new
        if done:
            return alpha
    raise RuntimeError(
        f"fit_dirichlet: no convergence after {max_iter} iterations ({method}); last alpha = "
        f"{alpha}"
    )


def _newton_step(alpha: np.ndarray, mean_log: np.ndarray) -> np.ndarray:
    big = alpha.sum()
    g = special.digamma(big) - special.digamma(alpha) + mean_log
    qd = -special.polygamma(1, alpha)
    z = special.polygamma(1, big)
    # H^{-1} g for H = diag(qd) + z 1 1^T (Sherman-Morrison; Minka 2000, eq. (17)-(18)).
    b = np.sum(g / qd) / (1.0 / z + np.sum(1.0 / qd))
    step = (g - b) / qd
    f0 = _loglik(alpha, mean_log)
    t = 1.0
    for _ in range(60):
        new = alpha - t * step
        if np.all(new > 0) and _loglik(new, mean_log) >= f0 - 1e-15 * abs(f0):
            return new
        t *= 0.5
    # No ascent within rounding: converged if the score vanishes, else give up loudly.
    if np.max(np.abs(g) * alpha) > 1e-8:
        raise RuntimeError(f"fit_dirichlet: Newton line search failed at alpha = {alpha}")
    return alpha


def dirichlet_covariance(alpha: npt.ArrayLike, n: int) -> np.ndarray:
    """Asymptotic covariance of the maximum-likelihood ``alpha`` from ``n`` points.

    The inverse Fisher information ``(diag(psi'(a_k)) - psi'(A) 1 1^T)^{-1} / n``; its diagonal
    square roots are the standard errors to set beside the paper's ``alpha`` (Sec. IV-B).

    Parameters
    ----------
    alpha : (K,) float
        Concentration parameters, > 0.
    n : int
        Sample size, >= 1.

    Returns
    -------
    cov : (K, K) float

    Raises
    ------
    ValueError
        On a bad ``alpha`` (shape, non-finite, <= 0) or ``n < 1``.
    """
    a = v.concentrations(alpha)
    n = v.count(n, "n", 1)
    info = np.diag(special.polygamma(1, a)) - special.polygamma(1, a.sum())
    return np.linalg.inv(info) / n
