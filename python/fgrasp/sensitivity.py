"""Friction sensitivity S, the score Phi and the minimum friction (paper Sec. III-A).

All of them rest on one fact: ``Q_mu`` is non-decreasing in ``mu`` (the cones are nested; the
proof is in ``docs/algorithms/sensitivity.md``, for soft contacts in
``docs/algorithms/contacts.md``). So force closure is monotone along any friction
grid, its first stable index is found by bisection with cheap force-closure tests, and the mean
of slopes of Definition 3.1 telescopes to two quality values.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fgrasp import _core
from fgrasp import _validate as v
from fgrasp.constants import (
    CONTACT,
    EDGES,
    MAX_MAGNITUDE,
    METHOD,
    MIN_FRICTION_TOL,
    MU,
    MU_MAX,
    QUALITY_REL_TOL,
    SENSITIVITY_A,
    SENSITIVITY_B,
    SENSITIVITY_N,
    SOFT_MODEL,
    TORQUE_SCALE,
)
from fgrasp.options import QualityOptions
from fgrasp.quality import evaluate

__all__ = [
    "sensitivity",
    "phi",
    "phi_from",
    "min_friction",
    "friction_grid",
    "first_stable_index",
]

ALGORITHMS = ("bisection", "literal")


def friction_grid(
    a: float = SENSITIVITY_A, b: float = SENSITIVITY_B, n: int = SENSITIVITY_N
) -> np.ndarray:
    """The grid ``x_i = a + i (b - a) / n``, ``i = 0..n``, of Definition 3.1 (``n + 1`` values)."""
    a, b, n = v.friction_interval(a, b, n)
    return a + np.arange(n + 1) * ((b - a) / n)


def phi_from(q: npt.ArrayLike, s: npt.ArrayLike) -> np.ndarray:
    """``Phi = Q / S`` elementwise, with the conventions of `phi` where ``S = 0``.

    ``Phi = 0`` where ``Q = S = 0`` (never force-closed on the grid) and ``inf`` where
    ``S = 0 < Q`` (stable with a quality that does not change with friction). Never NaN.
    """
    q, s = np.asarray(q, dtype=float), np.asarray(s, dtype=float)
    positive = s > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = q / np.where(positive, s, 1.0)
    return np.where(positive, ratio, np.where(q > 0, np.inf, 0.0))


def _per_grasp(g: v.GraspBatch, mus, want: str, options: QualityOptions, threads) -> np.ndarray:
    """Q, Q^ or force closure of grasp i at mus[i], one core call."""
    if len(mus) == 0:
        return np.zeros(0)
    return evaluate(g, np.asarray(mus, dtype=float), want, options, threads, mu_per_grasp=True)[
        :, 0
    ]


def closed_without_friction(g: v.GraspBatch, options: QualityOptions, threads) -> np.ndarray:
    """Force closure at ``mu = 0``, ``(N,)`` booleans. Without friction each contact's wrenches
    collapse to at most two points (its normal wrench, or a soft contact's segment of torsion),
    so up to three contacts give at most six points, which hold no interior of R^6: no test is
    needed there."""
    if g.contacts.shape[1] <= 3:
        return np.zeros(len(g), dtype=bool)
    return _per_grasp(g, np.zeros(len(g)), "force_closure", options, threads) > 0


def _closure_step(
    g: v.GraspBatch, mus, closed_at, tol: float, options: QualityOptions, threads
) -> tuple[np.ndarray, np.ndarray]:
    """One round of a minimum-friction search (``docs/algorithms/min-friction.md``): grasp i
    tested at mus[i] and, where open, its threshold below closed_at[i] predicted and proved in a
    bracket narrower than ``tol``. Returns the largest friction proven open and the least proven
    force-closed per grasp, NaN where none is."""
    return _search_call(_core.min_friction_step, g, (mus, closed_at), tol, options, threads)


def _closure_search(
    g: v.GraspBatch, lower, upper, width, tol: float, options: QualityOptions, threads
) -> tuple[np.ndarray, np.ndarray]:
    """Rounds of `_closure_step` at each bracket's midpoint until grasp i's bracket, open at
    lower[i] (or lower[i] = 0) and force-closed at upper[i], is at most width[i] wide; all in
    one core call. Returns the final brackets."""
    return _search_call(_core.min_friction_search, g, (lower, upper, width), tol, options, threads)


def _search_call(core, g: v.GraspBatch, per_grasp, tol: float, options: QualityOptions, threads):
    """A minimum-friction core call: the per-grasp arrays, predictions proved at +-0.4 tol."""
    if len(g) == 0:
        return np.zeros(0), np.zeros(0)
    out = core(
        g.contacts,
        g.normals,
        *(np.asarray(a, dtype=float).tolist() for a in per_grasp),
        0.4 * tol,
        g.center,
        g.tangents,
        options.edges,
        options.torque_scale,
        options.method,
        v.threads(threads),
        **options.core_contact,
    )
    return out[:, 0], out[:, 1]


def _first_index(
    g: v.GraspBatch,
    grid: np.ndarray,
    last: int,
    options: QualityOptions,
    threads,
    q_min: float | None = None,
) -> np.ndarray:
    """Per grasp, the first grid index i <= last that is stable, or -1 (bisection, monotone).

    Stable means force-closed, or ``Q > q_min`` when ``q_min`` is given; both are monotone in
    ``mu`` because ``Q`` is.
    """

    def stable(sub: v.GraspBatch, mus: np.ndarray) -> np.ndarray:
        if q_min is None:
            return _per_grasp(sub, mus, "force_closure", options, threads) > 0
        return _per_grasp(sub, mus, "quality", options, threads) > q_min

    count = len(g)
    first = np.full(count, -1)
    idx = np.flatnonzero(stable(g, np.full(count, grid[last])))
    lo = np.zeros(len(idx), dtype=int)  # invariant: not stable below lo ...
    hi = np.full(len(idx), last)  # ... and stable at hi
    while np.any(lo < hi):  # halves every bracket: at most log2(last) + 1 rounds
        active = np.flatnonzero(lo < hi)
        mid = (lo[active] + hi[active]) // 2
        ok = stable(g.subset(idx[active]), grid[mid])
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
) -> int | np.ndarray:
    """Index of the first friction value in the increasing ``mus`` at which a grasp is stable.

    Stable: force-closed (``Q > 0`` under the tolerance of `fgrasp.quality`), or ``Q > q_min``.
    Found by bisection (``Q`` is non-decreasing in ``mu``): about ``log2(K) + 1`` evaluations per
    grasp instead of ``K``. ``len(mus)`` means "never"; the grasp is stable at ``mus[j]``
    exactly for ``j >= index``. Soft contacts: ``gamma`` follows ``mus`` only for
    ``torsion_per_mu``.

    Parameters
    ----------
    contacts, normals : (m, 3) or (N, m, 3) float
    mus : (K,) float, strictly increasing
    q_min : float, optional
        A quality threshold (e.g. 0.001 for the paper's W'); default: force closure.
    edges, center, torque_scale, tangents, method, threads
        As in `fgrasp.quality`.
    contact, soft_model, torsion, torsion_per_mu
        The contact model, as in `fgrasp.quality`.

    Returns
    -------
    int or (N,) int
    """
    grid, _ = v.friction_values(mus, "mus")
    if len(grid) == 0 or np.any(np.diff(grid) <= 0):
        raise v.fail("mus", "a non-empty, strictly increasing array", grid)
    if q_min is not None:
        q_min = v.real(q_min, "q_min", minimum=0.0)
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    g = v.grasp_batch(contacts, normals, center, tangents)
    first = _first_index(g, grid, len(grid) - 1, options, threads, q_min)
    first = np.where(first < 0, len(grid), first)
    return int(first[0]) if g.single else first


def sensitivity(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    *,
    algorithm: str = "bisection",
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
) -> float | np.ndarray:
    """Friction sensitivity ``S^n_{a,b}(g)`` of Definition 3.1 (paper Sec. III-A).

    On the grid ``x_i = a + i delta``, ``delta = (b - a)/n``, with slopes
    ``k_i = (Q(x_{i+1}) - Q(x_i)) / delta``: ``S = mean(k_m, ..., k_{n-1})`` where ``m`` is the
    first index in ``0..n-1`` with ``Q(x_m) != 0`` (force-closed under the tolerance of
    `fgrasp.quality`), and ``S = 0`` when there is none.

    Soft contacts: the grid varies ``mu``, and ``gamma`` with it only when given as
    ``torsion_per_mu`` (``gamma = rho mu``); a ``torsion`` stays fixed along the grid.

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
        and uses the telescoped mean ``(Q(x_n) - Q(x_m)) / ((n - m) delta)``: about
        ``log2(n) + 3`` cheap evaluations instead of ``n + 1``, the same value.
    edges, center, torque_scale, tangents, method, threads
        As in `fgrasp.quality`.
    contact, soft_model, torsion, torsion_per_mu
        The contact model, as in `fgrasp.quality`.

    Returns
    -------
    float or (N,) float
        ``S >= 0``.
    """
    a, b, n = v.friction_interval(a, b, n)
    algorithm = v.choice(algorithm, "algorithm", ALGORITHMS)
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    g = v.grasp_batch(contacts, normals, center, tangents)
    s = sensitivity_of(g, a, b, n, algorithm, options, threads)
    return float(s[0]) if g.single else s


def sensitivity_of(
    g: v.GraspBatch,
    a: float,
    b: float,
    n: int,
    algorithm: str,
    options: QualityOptions,
    threads: int | None,
) -> np.ndarray:
    """`sensitivity` of a canonical batch with checked arguments, ``(N,)``."""
    grid = friction_grid(a, b, n)
    delta = (b - a) / n
    if algorithm == "literal":
        q = evaluate(g, grid, "quality", options, threads)  # (N, n + 1)
        nonzero = q[:, :n] != 0
        found = nonzero.any(axis=1)
        m = np.where(found, nonzero.argmax(axis=1), 0)
        slopes = np.diff(q, axis=1) / delta  # k_0 .. k_{n-1}
        from_m = np.arange(n)[None, :] >= m[:, None]
        s = np.where(found, (slopes * from_m).sum(axis=1) / (n - m), 0.0)
        q_first = np.take_along_axis(q, m[:, None], axis=1)[:, 0]
        return np.where(_flat(q_first, q[:, n]), 0.0, s)
    first = _first_index(g, grid, n - 1, options, threads)
    s = np.zeros(len(first))
    idx = np.flatnonzero(first >= 0)
    if len(idx):
        sub = g.subset(idx)
        m = first[idx]
        q_end = _per_grasp(sub, np.full(len(idx), grid[n]), "quality", options, threads)
        q_first = _per_grasp(sub, grid[m], "quality", options, threads)
        s[idx] = np.where(_flat(q_first, q_end), 0.0, (q_end - q_first) / ((n - m) * delta))
    return s


def _flat(q_first: np.ndarray, q_end: np.ndarray) -> np.ndarray:
    """Where ``Q`` does not change over the grid beyond its rounding (a soft contact's fixed
    torsion can bound ``Q`` at every ``mu``): ``S`` is then exactly 0, never a tiny signed
    rounding residue that would make ``Phi`` arbitrary."""
    band = QUALITY_REL_TOL * np.maximum(1.0, np.abs(q_end))
    return np.abs(q_end - q_first) <= band


def phi(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    mu: float = MU,
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    *,
    algorithm: str = "bisection",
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
) -> float | np.ndarray:
    """The score ``Phi^n_{a,b,mu}(g) = Q_mu(g) / S^n_{a,b}(g)`` (paper Sec. III-A).

    Where ``S = 0``: ``Phi = 0`` if ``Q_mu = 0`` (never force-closed on the grid: a useless
    grasp), and ``Phi = inf`` if ``Q_mu > 0`` (stable, with a quality that does not change with
    friction on ``[a, b]``: the best possible score). Never NaN (see `phi_from`).
    With soft contacts ``S`` varies ``gamma`` along with ``mu`` only for ``torsion_per_mu``
    (see `sensitivity`).

    Takes the arguments of `sensitivity` and one friction value ``mu``.

    Returns
    -------
    float or (N,) float
    """
    mus, scalar = v.friction_values(mu)
    if not scalar:
        raise v.fail("mu", "one friction value", mus)
    a, b, n = v.friction_interval(a, b, n)
    algorithm = v.choice(algorithm, "algorithm", ALGORITHMS)
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    g = v.grasp_batch(contacts, normals, center, tangents)
    out = phi_of(g, float(mus[0]), a, b, n, algorithm, options, threads)
    return float(out[0]) if g.single else out


def phi_of(
    g: v.GraspBatch,
    mu: float,
    a: float,
    b: float,
    n: int,
    algorithm: str,
    options: QualityOptions,
    threads: int | None,
) -> np.ndarray:
    """`phi` of a canonical batch with checked arguments, ``(N,)``."""
    q = evaluate(g, np.array([mu]), "quality", options, threads)[:, 0]
    return phi_from(q, sensitivity_of(g, a, b, n, algorithm, options, threads))


def min_friction(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    mu_max: float = MU_MAX,
    tol: float = MIN_FRICTION_TOL,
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
) -> float | np.ndarray:
    """The smallest friction coefficient at which a grasp is force-closed.

    By bisection on the non-decreasing ``mu -> Q_mu`` over ``[0, mu_max]`` with force-closure
    tests, to an absolute tolerance ``tol`` (or until the bracket is one ulp wide, whichever
    comes first); where a test is open, the threshold is also predicted and proved on both
    sides, which usually ends the search early (``docs/algorithms/min-friction.md``). The value
    returned is the upper end of the final bracket, so the grasp is force-closed there; the
    true threshold lies within ``tol`` below it. The cone is the
    linearised one with ``edges`` edges, as everywhere in fgrasp. Soft contacts: the search
    varies ``mu``, and ``gamma = rho mu`` with it for ``torsion_per_mu``; a ``torsion`` stays
    fixed (and two soft contacts with a fixed ``gamma`` may need very little ``mu``).

    Parameters
    ----------
    contacts, normals : (m, 3) or (N, m, 3) float
    mu_max : float
        Upper end of the search, in ``(0, MAX_MAGNITUDE]``.
    tol : float
        Absolute tolerance, > 0.
    edges, center, torque_scale, tangents, method, threads
        As in `fgrasp.quality`.
    contact, soft_model, torsion, torsion_per_mu
        The contact model, as in `fgrasp.quality`.

    Returns
    -------
    float or (N,) float
        ``0.0`` if force-closed without friction, ``inf`` if not force-closed at ``mu_max``.
    """
    mu_max = v.positive(mu_max, "mu_max", MAX_MAGNITUDE)
    tol = v.positive(tol, "tol", None)
    options = QualityOptions(
        edges=edges,
        torque_scale=torque_scale,
        method=method,
        contact=contact,
        soft_model=soft_model,
        torsion=torsion,
        torsion_per_mu=torsion_per_mu,
    )
    g = v.grasp_batch(contacts, normals, center, tangents)
    out = min_friction_of(g, mu_max, tol, options, threads)
    return float(out[0]) if g.single else out


def min_friction_of(
    g: v.GraspBatch, mu_max: float, tol: float, options: QualityOptions, threads: int | None
) -> np.ndarray:
    """`min_friction` of a canonical batch with checked arguments, ``(N,)``."""
    count = len(g)
    out = np.full(count, np.inf)
    closed_max = _per_grasp(g, np.full(count, mu_max), "force_closure", options, threads) > 0
    closed_zero = closed_without_friction(g, options, threads)
    out[closed_zero] = 0.0
    idx = np.flatnonzero(closed_max & ~closed_zero)
    # The whole search in one core call: a bracket stops when it meets the tolerance or can no
    # longer be halved in doubles.
    _, out[idx] = _closure_search(
        g.subset(idx),
        np.zeros(len(idx)),
        np.full(len(idx), mu_max),
        np.full(len(idx), tol),
        tol,
        options,
        threads,
    )
    return out
