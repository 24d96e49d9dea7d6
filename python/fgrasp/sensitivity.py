"""Friction sensitivity S, the score Phi and the minimum friction (paper Sec. III-A).

Why bisection is exact here (nested cones). With ``<f, n> = 1`` the edges at ``mu`` are
``f_j(mu) = n + mu d_j`` with ``d_j`` the unit polygon directions. For ``mu < mu'``,
``f_j(mu) = (1 - mu/mu') n + (mu/mu') f_j(mu')``, and ``n`` is the mean of the ``l`` edges
``f_j(mu')`` (the ``d_j`` of a regular polygon sum to zero). So every wrench at ``mu`` is a convex
combination of wrenches at ``mu'`` (the torque map ``f -> (c - z) x f`` is linear), hence
``conv W(mu) ⊆ conv W(mu')``, the largest ball about the origin can only grow, and
``mu -> Q_mu`` is non-decreasing. Force closure is therefore monotone along the grid
``x_0 < ... < x_n`` of Definition 3.1: the first index ``m`` with ``Q(x_m) != 0`` is found by
bisection with cheap force-closure tests, and the mean of the slopes telescopes,
``S = (1/(n-m)) sum_{i=m}^{n-1} (Q(x_{i+1}) - Q(x_i)) / delta = (Q(x_n) - Q(x_m)) / ((n-m) delta)``.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import numpy.typing as npt

from fgrasp._args import GraspArgs, grasp_args, mu_values
from fgrasp.quality import _batch
from fgrasp.tolerances import MAX_MAGNITUDE

__all__ = ["sensitivity", "phi", "min_friction", "friction_grid", "first_stable_index"]

_QUALITY_KW = ("edges", "center", "torque_scale", "tangents", "method", "threads")


def friction_grid(a: float = 0.2, b: float = 1.0, n: int = 20) -> np.ndarray:
    """The grid ``x_i = a + i (b - a) / n``, ``i = 0..n``, of Definition 3.1 (``n + 1`` values)."""
    a, b, n = _grid_args(a, b, n)
    return a + np.arange(n + 1) * ((b - a) / n)


def _grid_args(a, b, n) -> tuple[float, float, int]:
    for name, v in (("a", a), ("b", b)):
        if (not isinstance(v, (int, float, np.integer, np.floating)) or not np.isfinite(v) or v < 0
                or v > MAX_MAGNITUDE):
            raise ValueError(f"{name}: expected a friction value in [0, {MAX_MAGNITUDE:g}], got {v!r}")
    if not b > a:
        raise ValueError(f"b: the interval [a, b] needs b > a, got a = {a}, b = {b}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: expected an integer >= 1, got {n!r}")
    return float(a), float(b), int(n)


def _split_kw(kw: dict) -> tuple[dict, dict]:
    unknown = set(kw) - set(_QUALITY_KW)
    if unknown:
        raise ValueError(f"{sorted(unknown)[0]}: not an argument of fgrasp.quality "
                         f"(expected some of {', '.join(_QUALITY_KW)})")
    geometry = {k: kw[k] for k in ("center", "tangents") if k in kw}
    options = {"edges": kw.get("edges", 8), "torque_scale": kw.get("torque_scale", 1.0),
               "method": kw.get("method", "auto"), "threads": kw.get("threads")}
    return geometry, options


def _subset(g: GraspArgs, idx: np.ndarray) -> GraspArgs:
    return replace(
        g,
        contacts=g.contacts[idx],
        normals=g.normals[idx],
        center=None if g.center is None else (g.center if len(g.center) == 1 else g.center[idx]),
        tangents=None if g.tangents is None else g.tangents[idx],
    )


def _per_grasp(g: GraspArgs, mus: np.ndarray, want: str, options: dict) -> np.ndarray:
    """Q, Q^ or force closure of grasp i at mus[i], one core call."""
    if len(mus) == 0:
        return np.zeros(0)
    return _batch(g, np.asarray(mus, dtype=float), want=want, mu_per_grasp=True, **options)[:, 0]


def _first_index(g: GraspArgs, grid: np.ndarray, last: int, options: dict,
                 q_min: float | None = None) -> np.ndarray:
    """Per grasp, the first grid index i <= last that is stable, or -1 (bisection, monotone).

    Stable means force-closed, or ``Q > q_min`` when ``q_min`` is given; both are monotone in
    ``mu`` because ``Q`` is.
    """
    def stable(sub: GraspArgs, mus: np.ndarray) -> np.ndarray:
        if q_min is None:
            return _per_grasp(sub, mus, "force_closure", options) > 0
        return _per_grasp(sub, mus, "quality", options) > q_min

    count = len(g.contacts)
    first = np.full(count, -1)
    idx = np.flatnonzero(stable(g, np.full(count, grid[last])))
    lo = np.zeros(len(idx), dtype=int)  # invariant: not stable below lo ...
    hi = np.full(len(idx), last)  # ... and stable at hi
    while np.any(lo < hi):
        active = np.flatnonzero(lo < hi)
        mid = (lo[active] + hi[active]) // 2
        ok = stable(_subset(g, idx[active]), grid[mid])
        hi[active] = np.where(ok, mid, hi[active])
        lo[active] = np.where(ok, lo[active], mid + 1)
    first[idx] = hi
    return first


def first_stable_index(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mus: npt.ArrayLike,
    *,
    q_min: float | None = None,
    **kw,
) -> int | np.ndarray:
    """Index of the first friction value in the increasing ``mus`` at which a grasp is stable.

    Stable: force-closed (``Q > 0`` under the tolerance of `fgrasp.quality`), or ``Q > q_min``.
    Found by bisection, valid because ``Q`` is non-decreasing in ``mu`` (module docstring):
    about ``log2(K) + 1`` evaluations per grasp instead of ``K``. ``len(mus)`` means "never";
    the grasp is stable at ``mus[j]`` exactly for ``j >= index``.

    Parameters
    ----------
    contacts, normals : (m, 3) or (N, m, 3) float
    mus : (K,) float, strictly increasing
    q_min : float, optional
        A quality threshold (e.g. 0.001 for the paper's W'); default: force closure.
    **kw
        The keyword arguments of `fgrasp.quality` (not ``signed``).

    Returns
    -------
    int or (N,) int
    """
    grid, _ = mu_values(mus)
    if len(grid) == 0 or np.any(np.diff(grid) <= 0):
        raise ValueError("mus: expected a non-empty, strictly increasing array")
    if q_min is not None and (not np.isfinite(q_min) or q_min < 0):
        raise ValueError(f"q_min: expected a finite value >= 0, got {q_min!r}")
    geometry, options = _split_kw(kw)
    g = grasp_args(contacts, normals, **geometry)
    first = _first_index(g, grid, len(grid) - 1, options, q_min)
    first = np.where(first < 0, len(grid), first)
    return int(first[0]) if g.single else first


def sensitivity(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    a: float = 0.2,
    b: float = 1.0,
    n: int = 20,
    *,
    algorithm: str = "bisection",
    **kw,
) -> float | np.ndarray:
    """Friction sensitivity ``S^n_{a,b}(g)`` of Definition 3.1 (paper Sec. III-A).

    On the grid ``x_i = a + i delta``, ``delta = (b - a)/n``, with slopes
    ``k_i = (Q(x_{i+1}) - Q(x_i)) / delta``: ``S = mean(k_m, ..., k_{n-1})`` where ``m`` is the
    first index in ``0..n-1`` with ``Q(x_m) != 0`` (``Q > 0``: force-closed under the tolerance
    of `fgrasp.quality`), and ``S = 0`` when there is none.

    Parameters
    ----------
    contacts, normals : (m, 3) or (N, m, 3) float
        One grasp or a batch, as in `fgrasp.quality`.
    a, b : float
        The friction interval, ``0 <= a < b``.
    n : int
        Number of sub-intervals (``n + 1`` grid values).
    algorithm : {"bisection", "literal"}
        ``"literal"`` evaluates ``Q`` at all ``n + 1`` values and averages the slopes: the
        reference. ``"bisection"`` (default) finds ``m`` by bisection with force-closure tests
        and uses the telescoped mean ``(Q(x_n) - Q(x_m)) / ((n - m) delta)``, valid because
        ``Q`` is non-decreasing in ``mu`` (see the module docstring); about ``log2(n) + 3``
        cheap evaluations instead of ``n + 1``.
    **kw
        ``edges``, ``center``, ``torque_scale``, ``tangents``, ``method``, ``threads`` of
        `fgrasp.quality`.

    Returns
    -------
    float or (N,) float
        ``S >= 0``.
    """
    a, b, n = _grid_args(a, b, n)
    geometry, options = _split_kw(kw)
    g = grasp_args(contacts, normals, **geometry)
    s = _sensitivity(g, a, b, n, algorithm, options)
    return float(s[0]) if g.single else s


def _sensitivity(g: GraspArgs, a: float, b: float, n: int, algorithm: str, options: dict) -> np.ndarray:
    grid = friction_grid(a, b, n)
    delta = (b - a) / n
    if algorithm == "literal":
        q = _batch(g, grid, want="quality", **options)  # (N, n + 1)
        nonzero = q[:, :n] != 0
        found = nonzero.any(axis=1)
        m = np.where(found, nonzero.argmax(axis=1), 0)
        slopes = np.diff(q, axis=1) / delta  # k_0 .. k_{n-1}
        from_m = np.arange(n)[None, :] >= m[:, None]
        return np.where(found, (slopes * from_m).sum(axis=1) / (n - m), 0.0)
    if algorithm != "bisection":
        raise ValueError(f"algorithm: expected 'bisection' or 'literal', got {algorithm!r}")
    first = _first_index(g, grid, n - 1, options)
    s = np.zeros(len(first))
    idx = np.flatnonzero(first >= 0)
    if len(idx):
        sub = _subset(g, idx)
        m = first[idx]
        q_end = _per_grasp(sub, np.full(len(idx), grid[n]), "quality", options)
        q_first = _per_grasp(sub, grid[m], "quality", options)
        s[idx] = (q_end - q_first) / ((n - m) * delta)
    return s


def phi(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float = 0.6,
    a: float = 0.2,
    b: float = 1.0,
    n: int = 20,
    **kw,
) -> float | np.ndarray:
    """The score ``Phi^n_{a,b,mu}(g) = Q_mu(g) / S^n_{a,b}(g)`` (paper Sec. III-A).

    Where ``S = 0``: ``Phi = 0`` if ``Q_mu = 0`` (never force-closed on the grid: a useless
    grasp), and ``Phi = inf`` if ``Q_mu > 0`` (stable, with a quality that does not change with
    friction on ``[a, b]``: the best possible score). Never NaN.

    Takes the arguments of `sensitivity` (``algorithm`` included) and of `fgrasp.quality`.

    Returns
    -------
    float or (N,) float
    """
    mus, scalar = mu_values(mu)
    if not scalar:
        raise ValueError("mu: phi() takes one friction value")
    algorithm = kw.pop("algorithm", "bisection")
    a, b, n = _grid_args(a, b, n)
    geometry, options = _split_kw(kw)
    g = grasp_args(contacts, normals, **geometry)
    q = _batch(g, mus, want="quality", **options)[:, 0]
    s = _sensitivity(g, a, b, n, algorithm, options)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(s > 0, q / np.where(s > 0, s, 1.0), np.where(q > 0, np.inf, 0.0))
    return float(out[0]) if g.single else out


def min_friction(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    mu_max: float = 5.0,
    tol: float = 1e-6,
    **kw,
) -> float | np.ndarray:
    """The smallest friction coefficient at which a grasp is force-closed.

    By bisection on the non-decreasing ``mu -> Q_mu`` (nested cones, see the module docstring)
    over ``[0, mu_max]`` with force-closure tests, to an absolute tolerance ``tol``. The value
    returned is the upper end of the final bracket, so the grasp is force-closed there; the
    true threshold lies within ``tol`` below it. The cone is the linearised one with ``edges``
    edges, as everywhere in fgrasp.

    Returns
    -------
    float or (N,) float
        ``0.0`` if force-closed without friction, ``inf`` if not force-closed at ``mu_max``.
    """
    mu_max = float(mu_max) if isinstance(mu_max, (int, float, np.integer, np.floating)) else np.nan
    if not np.isfinite(mu_max) or mu_max <= 0 or mu_max > MAX_MAGNITUDE:
        raise ValueError(f"mu_max: expected a value in (0, {MAX_MAGNITUDE:g}], got {mu_max!r}")
    if not isinstance(tol, (int, float, np.floating)) or not np.isfinite(tol) or tol <= 0:
        raise ValueError(f"tol: expected a finite value > 0, got {tol!r}")
    geometry, options = _split_kw(kw)
    g = grasp_args(contacts, normals, **geometry)
    count = len(g.contacts)
    out = np.full(count, np.inf)
    closed_max = _per_grasp(g, np.full(count, mu_max), "force_closure", options) > 0
    closed_zero = _per_grasp(g, np.zeros(count), "force_closure", options) > 0
    out[closed_zero] = 0.0
    idx = np.flatnonzero(closed_max & ~closed_zero)
    lo, hi = np.zeros(len(idx)), np.full(len(idx), mu_max)
    while len(idx) and np.max(hi - lo) > tol:
        active = np.flatnonzero(hi - lo > tol)
        mid = 0.5 * (lo[active] + hi[active])
        closed = _per_grasp(_subset(g, idx[active]), mid, "force_closure", options) > 0
        hi[active] = np.where(closed, mid, hi[active])
        lo[active] = np.where(closed, lo[active], mid)
    out[idx] = hi
    return float(out[0]) if g.single else out
