"""The Dirichlet model of (quality, sensitivity) pairs (paper Sec. IV-B, Fig. 3-4, Table I).

Pipeline of Sec. IV-B: the ``(Q_0.6, S)`` pairs of the stable grasps are enclosed in the
smallest isosceles triangle with apex at the origin (:func:`envelope_triangle`), mapped
affinely onto the standard 2-simplex (:func:`to_simplex`), fitted by a Dirichlet distribution
by maximum likelihood (:func:`fit_dirichlet`, Minka's fastfit method), checked with a Pearson
chi-square test with a Monte-Carlo p-value (:func:`chi2_test`), and used to predict region
probabilities ``P(Q >= q_min, S <= s_max)`` (:func:`region_probability`, :func:`table_one`).

Pure numpy/scipy; no compiled code. Every function validates its input and raises
``ValueError`` naming the offending argument.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import integrate, special, stats

__all__ = [
    "BOUNDARY_TOL",
    "SIMPLEX_TOL",
    "PAPER_ALPHA",
    "PAPER_E1",
    "PAPER_E2",
    "PAPER_P_VALUE",
    "PAPER_Q_MINS",
    "PAPER_S_MAXS",
    "PAPER_TABLE_ONE",
    "PAPER_TABLE_ONE_OBSERVED",
    "Chi2Result",
    "envelope_triangle",
    "to_simplex",
    "from_simplex",
    "fit_dirichlet",
    "dirichlet_covariance",
    "chi2_test",
    "region_probability",
    "observed_frequency",
    "table_one",
]

# Tolerances in one place.
#: Points with a coordinate below ``-SIMPLEX_TOL`` or a row sum off by more than it are
#: outside the simplex. Loose enough for the rounding of :func:`to_simplex` (~1e-16 per unit).
SIMPLEX_TOL = 1e-9
#: Coordinates below this count as on the simplex boundary in :func:`fit_dirichlet`: well above
#: the rounding of :func:`to_simplex` (~1e-16), far below any coordinate of a genuine point.
BOUNDARY_TOL = 1e-12

# The paper's numbers (Sec. IV-B, Table I), for reports that set ours beside them.
PAPER_ALPHA = np.array([1.0001, 2.2273, 9.8739])
PAPER_E1 = np.array([0.5756, 0.9094])
PAPER_E2 = np.array([0.0017, 1.0762])
PAPER_P_VALUE = 0.833
PAPER_Q_MINS = (0.02, 0.05, 0.10, 0.15)
PAPER_S_MAXS = (0.2, 0.4, 0.6)
#: Table I, fitted probabilities: rows ``Q >= q_min``, columns ``S <= s_max``.
PAPER_TABLE_ONE = np.array(
    [
        [0.1003, 0.4317, 0.6002],
        [0.0196, 0.2097, 0.2913],
        [0.0001, 0.0352, 0.0923],
        [0.0, 0.0042, 0.0203],
    ]
)
#: Table I, observed relative frequencies (the bracketed values).
PAPER_TABLE_ONE_OBSERVED = np.array(
    [
        [0.1127, 0.4576, 0.6109],
        [0.0189, 0.1994, 0.3062],
        [0.00007, 0.0379, 0.0902],
        [0.0, 0.0046, 0.0236],
    ]
)


# ----------------------------------------------------------------------------- validation
def _finite_1d(name: str, a: npt.ArrayLike, *, allow_empty: bool = False) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array, got shape {arr.shape}")
    if arr.size == 0 and not allow_empty:
        raise ValueError(f"{name}: empty input")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or inf")
    return arr


def _pairs(q: npt.ArrayLike, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    qa = _finite_1d("q", q)
    sa = _finite_1d("s", s)
    if qa.shape != sa.shape:
        raise ValueError(f"q, s: shapes differ, got {qa.shape} and {sa.shape}")
    return qa, sa


def _edges(e1: npt.ArrayLike, e2: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    out = []
    for name, e in (("e1", e1), ("e2", e2)):
        arr = np.asarray(e, dtype=float)
        if arr.shape != (2,):
            raise ValueError(f"{name}: expected shape (2,), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}: contains NaN or inf")
        out.append(arr)
    a, b = out
    det = a[0] * b[1] - a[1] * b[0]
    if abs(det) <= 1e-14 * max(np.dot(a, a), np.dot(b, b), 1e-300):
        raise ValueError("e1, e2: parallel or zero edges, the triangle is degenerate")
    return a, b


def _alpha(alpha: npt.ArrayLike, k: int | None = None) -> np.ndarray:
    arr = np.asarray(alpha, dtype=float)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(f"alpha: expected shape (K,) with K >= 2, got {arr.shape}")
    if k is not None and arr.size != k:
        raise ValueError(f"alpha: expected shape ({k},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("alpha: contains NaN or inf")
    if np.any(arr <= 0):
        raise ValueError(f"alpha: every entry must be > 0, got {arr}")
    return arr


def _simplex_points(x: npt.ArrayLike, name: str = "x") -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 2 or arr.shape[1] < 2:
        raise ValueError(f"{name}: expected shape (n, K) with K >= 2, got {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name}: empty input")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or inf")
    if np.any(arr < -SIMPLEX_TOL):
        i = int(np.argmin(arr.min(axis=1)))
        raise ValueError(f"{name}: row {i} = {arr[i]} lies outside the simplex (negative coordinate)")
    dev = np.abs(arr.sum(axis=1) - 1.0)
    if np.any(dev > SIMPLEX_TOL):
        i = int(np.argmax(dev))
        raise ValueError(f"{name}: row {i} = {arr[i]} does not sum to 1")
    return arr


def _threshold(name: str, v: npt.ArrayLike) -> np.ndarray:
    arr = np.asarray(v, dtype=float)
    if arr.size == 0:
        raise ValueError(f"{name}: empty input")
    if np.any(np.isnan(arr)):
        raise ValueError(f"{name}: contains NaN")
    return arr


# ----------------------------------------------------------------------------- triangle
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
    qa, sa = _pairs(q, s)
    if np.any(qa <= 0):
        raise ValueError("q: every entry must be > 0 (points in the first quadrant)")
    if np.any(sa < 0):
        raise ValueError("s: every entry must be >= 0 (points in the first quadrant)")
    theta = np.arctan2(sa, qa)
    i_lo, i_hi = int(np.argmin(theta)), int(np.argmax(theta))
    if theta[i_hi] - theta[i_lo] <= 1e-12:
        raise ValueError("q, s: all points lie on one ray from the origin; the triangle is degenerate")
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


# ----------------------------------------------------------------------------- simplex map
def to_simplex(q: npt.ArrayLike, s: npt.ArrayLike, e1: npt.ArrayLike, e2: npt.ArrayLike) -> np.ndarray:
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
    qa, sa = _pairs(q, s)
    a, b = _edges(e1, e2)
    m = np.column_stack([a, b])
    x12 = np.linalg.solve(m, np.vstack([qa, sa])).T
    return np.column_stack([x12, 1.0 - x12[:, 0] - x12[:, 1]])


def from_simplex(x: npt.ArrayLike, e1: npt.ArrayLike, e2: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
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
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"x: expected shape (n, 3), got {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError("x: empty input")
    if not np.all(np.isfinite(arr)):
        raise ValueError("x: contains NaN or inf")
    if np.any(np.abs(arr.sum(axis=1) - 1.0) > SIMPLEX_TOL):
        raise ValueError("x: every row must sum to 1")
    a, b = _edges(e1, e2)
    p = arr[:, :1] * a + arr[:, 1:2] * b
    return p[:, 0].copy(), p[:, 1].copy()


# ----------------------------------------------------------------------------- fitting
def _invpsi(y: np.ndarray, iters: int = 5) -> np.ndarray:
    """Inverse digamma by Newton's method with Minka's starting point (fastfit inv_digamma)."""
    y = np.asarray(y, dtype=float)
    x = np.where(y >= -2.22, np.exp(y) + 0.5, -1.0 / (y - special.digamma(1.0)))
    for _ in range(iters):
        x = x - (special.digamma(x) - y) / special.polygamma(1, x)
    return x


def _loglik(alpha: np.ndarray, mean_log: np.ndarray) -> float:
    # Mean log-likelihood per point.
    return float(special.gammaln(alpha.sum()) - special.gammaln(alpha).sum() + np.dot(alpha - 1.0, mean_log))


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

    Minka's method as in the fastfit toolbox the paper used ("Estimating a Dirichlet
    distribution", 2000): start from moment matching, then iterate on the mean
    log-likelihood ``log G(A) - sum log G(a_k) + sum (a_k - 1) mean(log x_k)``, ``A = sum a_k``,
    which is strictly concave in ``alpha``:

    * ``method="newton"`` (default): Newton steps with the diagonal-plus-rank-one Hessian
      ``diag(-psi'(a_k)) + psi'(A) 1 1^T``, inverted in O(K); a step that leaves
      ``alpha > 0`` or lowers the likelihood is halved (monotone ascent).
    * ``method="fixed-point"``: ``a_k <- invpsi(psi(A) + mean(log x_k))`` with the digamma
      inverted by Newton's method; slower (linear) but monotone.

    Converged when ``max |Δa_k| / a_k < tol``.

    Boundary treatment: Dirichlet samples never lie on the boundary, but the data of
    Sec. IV-B do (the triangle touches its extreme points, so ``x1 = 0``, ``x2 = 0`` or
    ``x3 = 0`` there, to rounding) and ``log 0`` is undefined. A coordinate below
    ``BOUNDARY_TOL = 1e-12`` counts as on the boundary (above the ~1e-16 rounding of
    :func:`to_simplex`, far below any genuine coordinate). Options:

    * ``boundary="clip"`` (default): raise each boundary coordinate to ``eps`` and renormalise
      the row. By default (``eps=None``) ``eps`` is, per column, the smallest coordinate
      ``>= BOUNDARY_TOL`` in the data: the point that defined the triangle is treated as
      the most extreme genuine point, so it weighs no more than that point does. A fixed
      tiny ``eps`` would not do: ``log 1e-12 = -27.6`` against ``E log x3 ≈ -0.3`` moves
      ``alpha_3`` of Sec. IV-B by about 2 standard errors for a single clipped point
      per column among 30 000.
    * ``boundary="drop"``: leave out the rows with a boundary coordinate.
    * ``boundary="raise"``: refuse them with ``ValueError``.

    All three assume genuine coordinates stay above ``BOUNDARY_TOL``, true unless some
    ``alpha_k`` is far below 1 (``P(x_k < 1e-12) ≈ 1e-12 ** alpha_k``: 25 % at 0.05).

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
    arr = _simplex_points(x)
    n, k = arr.shape
    if n < 2:
        raise ValueError(f"x: need at least 2 points, got {n}")
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol: must be finite and > 0, got {tol}")
    if int(max_iter) != max_iter or max_iter < 1:
        raise ValueError(f"max_iter: must be an integer >= 1, got {max_iter}")
    if method not in ("newton", "fixed-point"):
        raise ValueError(f"method: must be 'newton' or 'fixed-point', got {method!r}")
    if boundary not in ("clip", "drop", "raise"):
        raise ValueError(f"boundary: must be 'clip', 'drop' or 'raise', got {boundary!r}")
    if eps is not None and not (np.isfinite(eps) and BOUNDARY_TOL <= eps < 1.0 / k):
        raise ValueError(f"eps: must be None or lie in [{BOUNDARY_TOL:g}, 1/K = {1.0 / k:g}), got {eps}")

    low = arr < BOUNDARY_TOL
    if np.any(low):
        rows = low.any(axis=1)
        if boundary == "raise":
            i = int(np.argmax(rows))
            raise ValueError(
                f"x: row {i} = {arr[i]} lies on the simplex boundary (coordinate < {BOUNDARY_TOL:g})"
            )
        if boundary == "drop":
            arr = arr[~rows]
            if arr.shape[0] < 2:
                raise ValueError("x: fewer than 2 points left after dropping the boundary points")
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
        f"fit_dirichlet: no convergence after {max_iter} iterations ({method}); last alpha = {alpha}"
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
    a = _alpha(alpha)
    if int(n) != n or n < 1:
        raise ValueError(f"n: must be an integer >= 1, got {n}")
    info = np.diag(special.polygamma(1, a)) - special.polygamma(1, a.sum())
    return np.linalg.inv(info) / n


# ----------------------------------------------------------------------------- chi-square
@dataclass(frozen=True)
class Chi2Result:
    """Result of :func:`chi2_test`.

    Attributes
    ----------
    statistic : float
        Pearson's ``sum (O - E)^2 / E`` over the cells.
    p_value : float
        Monte-Carlo p-value ``(1 + #{T_sim >= T_obs}) / (1 + n_sim)``.
    dof : int
        Asymptotic degrees of freedom, for reference only: ``cells - 1``, less ``K`` when
        ``refit``. The p-value does not use it.
    bins : tuple of int
        Number of cells along each stick-breaking coordinate; ``prod(bins)`` cells in all.
    n_sim : int
        Number of simulated datasets.
    refit : bool
        Whether each simulated dataset was refitted.
    """

    statistic: float
    p_value: float
    dof: int
    bins: tuple[int, ...]
    n_sim: int
    refit: bool


def _stick(x: np.ndarray) -> np.ndarray:
    # Stick-breaking ratios v_j = x_j / (x_j + ... + x_K), j < K; under Dir(alpha) they are
    # independent Beta(a_j, a_{j+1} + ... + a_K) (complete neutrality).
    tail = np.cumsum(x[:, ::-1], axis=1)[:, ::-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        v = x[:, :-1] / tail[:, :-1]
    return np.where(np.isfinite(v), v, 0.5)


def _cell_edges(alpha: np.ndarray, bins: tuple[int, ...]) -> list[np.ndarray]:
    tails = np.cumsum(alpha[::-1])[::-1]
    return [
        stats.beta.ppf(np.linspace(0.0, 1.0, b + 1)[1:-1], alpha[j], tails[j + 1])
        for j, b in enumerate(bins)
    ]


def _pearson(x: np.ndarray, alpha: np.ndarray, bins: tuple[int, ...]) -> float:
    v = _stick(x)
    idx = np.zeros(x.shape[0], dtype=np.int64)
    for j, edges in enumerate(_cell_edges(alpha, bins)):
        idx = idx * bins[j] + np.searchsorted(edges, v[:, j], side="right")
    cells = math.prod(bins)
    counts = np.bincount(idx, minlength=cells)
    n = x.shape[0]
    return float(cells / n * np.sum(counts.astype(float) ** 2) - n)


def chi2_test(
    x: npt.ArrayLike,
    alpha: npt.ArrayLike,
    *,
    bins: int | tuple[int, ...] | None = None,
    n_sim: int = 1000,
    seed: int | np.random.Generator | None = None,
    refit: bool = False,
    progress: bool = False,
) -> Chi2Result:
    """Pearson chi-square goodness of fit of ``x`` against ``Dir(alpha)``, Monte-Carlo p-value.

    Sec. IV-B (the paper used Mathematica's Monte-Carlo Pearson test and reports p = 0.833,
    the mean of 10 runs).

    Binning: cells equiprobable under ``Dir(alpha)``, a product grid in the stick-breaking
    coordinates ``v_1 = x_1``, ``v_2 = x_2 / (x_2 + x_3)``, ... which are independent
    ``Beta(a_j, a_{j+1} + ... + a_K)`` under the null; the cell edges are their quantiles, so
    each cell has exact probability ``1 / prod(bins)`` (no numerical integration, no cells
    with small expected counts to merge). On the triangle of Sec. IV-B the cells are strips
    ``x_1 in [a, b]`` parallel to the edge ``(0, e2)``, cut by rays from the vertex ``e1``.

    p-value: ``(1 + #{T_sim >= T_obs}) / (1 + n_sim)`` over ``n_sim`` datasets of ``n``
    points simulated from ``Dir(alpha)``.

    * ``refit=False`` (default; what Mathematica does when handed a fully specified
      distribution, as in the paper): ``alpha`` is taken as known. The binned counts of an
      i.i.d. ``Dir(alpha)`` sample are exactly Multinomial(n, 1/cells), so the counts are
      simulated directly. If ``alpha`` was fitted to ``x`` this p-value is conservative
      (too large), because the fit adapts to the data.
    * ``refit=True``: parametric bootstrap for a fitted ``alpha`` (pass
      ``alpha = fit_dirichlet(x)``): each simulated dataset is refitted with
      :func:`fit_dirichlet` and binned on the cells of its own fit, which calibrates the
      test for the estimation. Slower (one fit per dataset).

    Parameters
    ----------
    x : (n, K) float
        Points on the simplex (as in :func:`fit_dirichlet`; boundary points are binned
        as they are).
    alpha : (K,) float
        Null parameters, > 0.
    bins : int or tuple of int, optional
        Cells per stick-breaking coordinate (an int applies to each of the ``K - 1``). Default:
        ``floor((n / 5) ** (1 / (K - 1)))`` clipped to [2, 10]. Each must be >= 2 (>= 1 for a
        tuple entry) and the expected count per cell ``n / prod(bins)`` at least 5.
    n_sim : int
        Number of simulated datasets, >= 1.
    seed : int or numpy.random.Generator, optional
        Seed of the simulation.
    refit : bool
        See above.
    progress : bool
        Show a tqdm progress bar over the simulated datasets.

    Returns
    -------
    Chi2Result

    Raises
    ------
    ValueError
        On bad ``x`` (as in :func:`fit_dirichlet`), ``alpha`` (shape not (K,), non-finite,
        <= 0), ``bins`` (too few, or fewer than 5 expected points per cell), or ``n_sim``.
    RuntimeError
        With ``refit=True``, if a refit does not converge.
    """
    arr = _simplex_points(x)
    n, k = arr.shape
    a = _alpha(alpha, k)
    if bins is None:
        per = int(np.clip(math.floor((n / 5.0) ** (1.0 / (k - 1))), 2, 10))
        bins_t = (per,) * (k - 1)
    elif np.ndim(bins) == 0:
        if int(bins) != bins or bins < 2:
            raise ValueError(f"bins: must be an integer >= 2, got {bins}")
        bins_t = (int(bins),) * (k - 1)
    else:
        bins_t = tuple(int(b) for b in bins)
        if len(bins_t) != k - 1 or any(b < 1 for b in bins_t) or math.prod(bins_t) < 2:
            raise ValueError(f"bins: expected {k - 1} integers >= 1 with at least 2 cells, got {bins}")
    cells = math.prod(bins_t)
    if n / cells < 5:
        raise ValueError(
            f"bins: {cells} cells leave {n / cells:.2g} < 5 expected points per cell for n = {n}"
        )
    if int(n_sim) != n_sim or n_sim < 1:
        raise ValueError(f"n_sim: must be an integer >= 1, got {n_sim}")
    n_sim = int(n_sim)
    rng = np.random.default_rng(seed)

    t_obs = _pearson(arr, a, bins_t)
    if not refit:
        counts = rng.multinomial(n, np.full(cells, 1.0 / cells), size=n_sim).astype(float)
        t_sim = cells / n * np.sum(counts**2, axis=1) - n
    else:
        it = range(n_sim)
        if progress:
            from tqdm import tqdm

            it = tqdm(it, desc="chi2_test", unit="dataset")
        t_sim = np.empty(n_sim)
        for i in it:
            y = rng.dirichlet(a, size=n)
            t_sim[i] = _pearson(y, fit_dirichlet(y), bins_t)
    # Round-off guard so that ties (equal counts) count as >=.
    exceed = int(np.sum(t_sim >= t_obs - 1e-9 * max(1.0, abs(t_obs))))
    return Chi2Result(
        statistic=t_obs,
        p_value=(1.0 + exceed) / (1.0 + n_sim),
        dof=cells - 1 - (k if refit else 0),
        bins=bins_t,
        n_sim=n_sim,
        refit=bool(refit),
    )


# ----------------------------------------------------------------------------- regions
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
    a = _alpha(alpha, 3)
    u, v = _edges(e1, e2)
    qm = _threshold("q_min", q_min)
    sm = _threshold("s_max", s_max)
    try:
        qb, sb = np.broadcast_arrays(qm, sm)
    except ValueError:
        raise ValueError(f"q_min, s_max: shapes {qm.shape} and {sm.shape} do not broadcast") from None
    minv = np.linalg.inv(np.column_stack([u, v]))
    tri = [(0.0, 0.0), (float(u[0]), float(u[1])), (float(v[0]), float(v[1]))]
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
    qa, sa = _pairs(q, s)
    qm = _threshold("q_min", q_min)
    sm = _threshold("s_max", s_max)
    try:
        qb, sb = np.broadcast_arrays(qm, sm)
    except ValueError:
        raise ValueError(f"q_min, s_max: shapes {qm.shape} and {sm.shape} do not broadcast") from None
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
    q_mins: npt.ArrayLike = PAPER_Q_MINS,
    s_maxs: npt.ArrayLike = PAPER_S_MAXS,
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
    qm = _threshold("q_mins", q_mins)
    sm = _threshold("s_maxs", s_maxs)
    if qm.ndim != 1:
        raise ValueError(f"q_mins: expected a 1-D array, got shape {qm.shape}")
    if sm.ndim != 1:
        raise ValueError(f"s_maxs: expected a 1-D array, got shape {sm.shape}")
    fitted = region_probability(alpha, e1, e2, qm[:, None], sm[None, :])
    observed = observed_frequency(q, s, qm[:, None], sm[None, :])
    return np.asarray(fitted), np.asarray(observed)
