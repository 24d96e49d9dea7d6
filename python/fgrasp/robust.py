"""Friction-robust quality: what a grasp is worth when mu is known only as a distribution.

Because ``mu -> Q_mu`` is non-decreasing (nested cones, ``docs/algorithms/sensitivity.md``), the
metrics peers estimate by sampling friction values have closed forms in the friction law's
distribution function F and quantile function F^-1:

- the probability of force closure is ``P(mu >= mu_min) = 1 - F(mu_min)``;
- a quantile of ``Q_mu`` is ``Q`` at ``mu``'s quantile, ``Q(F^-1(alpha))``;
- the expectation ``E[Q_mu] = integral_0^1 Q(F^-1(p)) dp`` integrates a non-decreasing
  function of ``p`` that is 0 below ``p_0 = F(mu_min)``: Gauss nodes on ``[p_0, 1)`` give the
  value (Gauss-Jacobi with the weight ``p - p_0`` where ``Q`` vanishes at ``p_0``), and the same
  nodes, by monotonicity, a certified bracket (``expected_quality_bounds``), refined until it is
  narrower than ``tol``.

Friction values below 0 (a law with support there, like Dex-Net's Gaussian) count as 0: the
grasp's quality without friction. ``docs/algorithms/robust.md`` derives the bracket.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.special import roots_jacobi

from fgrasp import _validate as v
from fgrasp.constants import EDGES, MAX_MAGNITUDE, METHOD, MU_MAX, TORQUE_SCALE
from fgrasp.options import QualityOptions
from fgrasp.quality import evaluate

__all__ = ["RobustQuality", "robust_quality", "robust_quality_on", "check_law", "TAIL", "NODES"]

TAIL = 1e-12
"""The top probability the expectation leaves out: it integrates up to F^-1(1 - TAIL), as F^-1(1)
may be infinite (a Gaussian law), i.e. E[Q_mu] of the law truncated at that quantile."""
_MAX_NODES = 1024
_SEARCH_AFTER = 3
"""Rounds of the minimum-friction search taken in the law's probability before the grasps
left finish in one core call (most are proved by then; the rest would pay a Python round
each for the few steps they take)."""
ROBUST_MIN_FRICTION_TOL = 1e-6
"""Default bisection tolerance of the minimum friction inside `robust_quality`."""
P_TOL = 1e-3
"""Default probability tolerance of `robust_quality` (``p_tol``): the minimum-friction search
stops at the law's ``1 - P_TOL`` quantile and at brackets holding less probability than this, so
``p_force_closure`` is within it of exact (docs/algorithms/robust.md, "The minimum friction")."""
NODES = 5
"""Default Gauss nodes for a grasp closed over the whole law: 16-150x more accurate than
25-sample Monte Carlo in E[Q] on random 3-contact grasps, for the laws of
``bench/bench_score.py`` (bench/RESULTS.md)."""


@dataclass(frozen=True)
class RobustQuality:
    """Friction-robust metrics of N grasps under one friction law.

    Attributes
    ----------
    min_friction : (N,) float
        The least mu at which each grasp is force-closed (`fgrasp.min_friction`), to the
        precision ``p_force_closure`` needs; inf: not closed at the law's ``1 - p_tol``
        quantile (or at ``mu_max``), where ``P < p_tol``.
    p_force_closure : (N,) float
        ``P(mu >= min_friction) = 1 - F(min_friction)``.
    expected_quality : (N,) float
        ``E[Q_mu]`` under the law.
    expected_quality_bounds : (N, 2) float or None
        With a ``tol``: a certified bracket of ``E[Q_mu]`` (up to the bisection tolerance of
        ``min_friction``), the monotone bracket of the nodes used; None without.
    quantiles : (N, K) float
        ``Q`` at the law's quantiles ``levels``: the quantiles of ``Q_mu``.
    levels : (K,) float
    """

    min_friction: np.ndarray
    p_force_closure: np.ndarray
    expected_quality: np.ndarray
    expected_quality_bounds: np.ndarray | None
    quantiles: np.ndarray
    levels: np.ndarray


def check_law(friction, name: str = "friction"):
    """A frozen scipy.stats distribution (anything with ``cdf`` and ``ppf``), or ValueError."""
    if not (callable(getattr(friction, "cdf", None)) and callable(getattr(friction, "ppf", None))):
        raise v.fail(
            name,
            "a frozen scipy.stats distribution, e.g. scipy.stats.norm(0.5, 0.1)",
            type(friction).__name__,
        )
    return friction


def _mu_at(law, p: np.ndarray) -> np.ndarray:
    """F^-1(p), clipped below at 0 and above at MAX_MAGNITUDE."""
    with np.errstate(invalid="ignore"):
        mu = np.asarray(law.ppf(p), dtype=float)
    if np.any(np.isnan(mu)):
        raise v.fail("friction", "a distribution with a quantile function on (0, 1)", "NaN")
    return np.clip(mu, 0.0, MAX_MAGNITUDE)


def robust_quality(
    contacts: npt.ArrayLike,
    normals: npt.ArrayLike,
    friction,
    *,
    levels: npt.ArrayLike = (0.05, 0.5),
    tol: float | None = None,
    nodes: int = NODES,
    min_friction: npt.ArrayLike | None = None,
    min_friction_tol: float = ROBUST_MIN_FRICTION_TOL,
    p_tol: float = P_TOL,
    mu_max: float = MU_MAX,
    edges: int = EDGES,
    center: npt.ArrayLike | None = None,
    torque_scale: float = TORQUE_SCALE,
    tangents: npt.ArrayLike | None = None,
    method: str = METHOD,
    threads: int | None = None,
    **contact_model,
) -> RobustQuality:
    """Exact friction-robust metrics of grasps under a friction law (see the module docstring).

    Parameters
    ----------
    contacts, normals : (m, 3) or (N, m, 3) float
    friction : frozen scipy.stats distribution
        The law of the friction coefficient, e.g. ``scipy.stats.norm(0.5, 0.1)`` or
        ``scipy.stats.uniform(0.2, 0.8)``.
    levels : (K,) float in (0, 1)
        The quantile levels of ``Q_mu`` to report (may be empty).
    tol : float, optional
        Refine the expectation (doubling the Gauss nodes, at most 1024) until its certified
        bracket (``expected_quality_bounds``) is at most ``2 tol`` wide. By default the nodes
        are used once and no bracket is computed: the Gauss value is far more accurate than the
        bracket of the same nodes.
    nodes : int
        Gauss nodes (>= 2) on ``[F(min_friction), 1 - TAIL]`` for a grasp closed over the whole
        law, fewer as ``p_force_closure`` is smaller (down to 1 where ``Q`` vanishes at the
        interval's start, 2 otherwise); for a law unbounded above they are crowded towards the
        top to cancel its steep quantile (``docs/algorithms/robust.md``).
    min_friction : (N,) float, optional
        The grasps' minimum friction if already known (`fgrasp.min_friction` with the same
        options and an ``mu_max`` at least the law's ``1 - TAIL`` quantile); saves its bisection.
    min_friction_tol : float
        Tolerance of the minimum-friction bisection otherwise; a bracket also stops when it
        holds less than ``p_tol`` of the law's probability. ``p_force_closure`` is then
        a lower bound within ``p_tol`` of the exact value;
        ``E[Q_mu]`` moves far less, as ``Q`` is 0 at the threshold. ``min_friction`` is then
        only as precise as ``p_force_closure`` needs; pass `fgrasp.min_friction` in for more.
    p_tol : float in (0, 0.5)
        The probability tolerance of the search (default ``P_TOL`` = 1e-3): it stops at the
        law's ``1 - p_tol`` quantile, and a grasp not force-closed there has
        ``min_friction = inf``, ``p_force_closure = 0`` and ``E[Q_mu] = 0``, within ``p_tol``
        (times ``Q`` at the law's top) of exact.
    mu_max : float
        Upper end of the minimum-friction search (it also stops at the law's ``1 - p_tol``
        quantile); grasps not force-closed there have ``min_friction = inf`` and
        ``p_force_closure = 0``.
    edges, center, torque_scale, tangents, method, threads
        As in `fgrasp.quality`.
    **contact_model
        Contact-model keywords of `fgrasp.quality` (e.g. ``contact=``), passed through.

    Returns
    -------
    RobustQuality
        Arrays for a batch; for one grasp, each field keeps a leading axis of length 1.
    """
    law = check_law(friction)
    lv = v.real_array(levels, "levels", finite=True)
    if lv.ndim != 1 or np.any((lv <= 0) | (lv >= 1)):
        raise v.fail("levels", "a 1-D array of levels in (0, 1)", lv)
    tol = None if tol is None else v.positive(tol, "tol", None)
    nodes = v.integer(nodes, "nodes", 2, _MAX_NODES)
    mu_max = v.positive(mu_max, "mu_max", MAX_MAGNITUDE)
    p_tol = v.positive(p_tol, "p_tol", None)
    if not p_tol < 0.5:
        raise v.fail("p_tol", "a probability tolerance in (0, 0.5)", p_tol)
    options = _options(edges, torque_scale, method, contact_model)
    g = v.grasp_batch(contacts, normals, center, tangents)
    count = len(g)

    # A grasp not closed at the law's 1 - p_tol quantile has P < p_tol and E[Q] below p_tol
    # times Q at the top: 0 within the tolerance, so the search stops there.
    top_mu = float(_mu_at(law, np.array([1.0 - p_tol]))[0])
    if min_friction is not None:
        mu_min = v.real_array(min_friction, "min_friction").reshape(-1)
        if mu_min.shape != (count,) or np.any(np.isnan(mu_min) | (mu_min < 0)):
            raise v.fail("min_friction", f"{count} values >= 0 (inf: never closed)", mu_min)
    elif min(mu_max, top_mu) > 0:
        tol_mu = v.positive(min_friction_tol, "min_friction_tol", None)
        mu_min = _min_friction(g, law, min(mu_max, top_mu), tol_mu, p_tol, options, threads)
    else:
        mu_min = np.full(count, np.inf)
    # P(max(mu, 0) < mu_min): draws below 0 count as 0, closed when mu_min is 0.
    p0 = np.ones(count)
    finite = np.isfinite(mu_min)
    p0[finite] = np.where(mu_min[finite] > 0, law.cdf(mu_min[finite]), 0.0)
    p_fc = 1.0 - p0
    quantiles = np.zeros((count, len(lv)))
    expected = np.zeros(count)
    bounds = np.zeros((count, 2))
    mu_levels = _mu_at(law, lv)
    todo = np.flatnonzero(p_fc > 0)
    n_nodes = _nodes_for(nodes, p_fc[todo], p0[todo] > 0)
    first = True
    while len(todo):
        extra = mu_levels if first else np.zeros(0)
        value, low, high, at_levels = _expectation(
            g.subset(todo), law, p0[todo], n_nodes, extra, tol is not None, options, threads
        )
        expected[todo] = value
        if first:
            # Q is 0 below the threshold by itself: the quantiles need no case split.
            quantiles[todo] = at_levels
            first = False
        if tol is None:
            break
        bounds[todo, 0], bounds[todo, 1] = low, high
        wide = ((high - low) > 2 * tol) & (2 * n_nodes <= _MAX_NODES)
        todo, n_nodes = todo[wide], 2 * n_nodes[wide]
    return RobustQuality(mu_min, p_fc, expected, None if tol is None else bounds, quantiles, lv)


def robust_quality_on(surface, coords: npt.ArrayLike, friction, **kwargs) -> RobustQuality:
    """`robust_quality` of grasps given as contact coordinates on a surface or mesh.

    ``coords`` is ``(m, *coordinate_shape)`` or ``(N, m, *coordinate_shape)`` on ``surface`` (a
    `fgrasp.surfaces.Surface` or `fgrasp.Mesh`); the contact points, inward normals and cone
    tangents come from its ``contact_frame`` and the centre of mass from the surface. Other
    keywords are those of `robust_quality` (except ``center`` and ``tangents``).
    """
    from fgrasp.contact_surface import check_surface

    surface = check_surface(surface)
    for key in ("center", "tangents"):
        if key in kwargs:
            raise v.fail(key, "no value (the surface gives it)", kwargs[key])
    x = surface.check_coordinates(coords, "coords")
    if x.ndim not in (1 + len(surface.coordinate_shape), 2 + len(surface.coordinate_shape)):
        raise v.fail("coords", "shape (m, ...) or (N, m, ...) of contact coordinates", x)
    points, normals, tangents = surface.contact_frame(x)
    center = np.asarray(surface.center_of_mass, dtype=float)
    return robust_quality(points, normals, friction, center=center, tangents=tangents, **kwargs)


def _min_friction(g, law, mu_max: float, tol: float, p_tol: float, options, threads):
    """`fgrasp.min_friction` by bisection in the law's probability: each test is at the law's
    quantile halfway (in probability) through the bracket, and a bracket stops when it holds
    less than ``p_tol`` of the probability or is ``tol`` wide. ``p_force_closure`` is then
    within ``p_tol`` of exact, and the tests land where the law has its mass: on a wide or
    heavy-tailed law they avoid the large friction values where force closure costs most. Open
    tests also predict and prove the threshold, as in `fgrasp.min_friction`."""
    from fgrasp.sensitivity import (
        _closure_search,
        _closure_step,
        _per_grasp,
        closed_without_friction,
    )

    count = len(g)
    out = np.full(count, np.inf)
    closed_max = _per_grasp(g, np.full(count, mu_max), "force_closure", options, threads) > 0
    closed_zero = closed_without_friction(g, options, threads)
    out[closed_zero] = 0.0
    idx = np.flatnonzero(closed_max & ~closed_zero)
    lo, hi = np.zeros(len(idx)), np.full(len(idx), mu_max)
    f_lo = np.full(len(idx), float(law.cdf(0.0)))
    f_hi = np.full(len(idx), float(law.cdf(mu_max)))
    for rounds in itertools.count():
        mid = _mu_at(law, 0.5 * (f_lo + f_hi))
        # Where the law's quantile does not split the bracket (no mass left in it, or at the
        # ends of its support), halve it in friction instead.
        mid = np.where((mid > lo) & (mid < hi), mid, 0.5 * (lo + hi))
        active = np.flatnonzero((hi - lo > tol) & (f_hi - f_lo > p_tol) & (mid > lo) & (mid < hi))
        if len(active) == 0:
            break
        lo_was, hi_was = lo[active], hi[active]
        if rounds == _SEARCH_AFTER:
            # The grasps no prediction has proved yet finish in one core call, halving in
            # friction down to the width that holds p_tol / 2 at the bracket's mean density (a
            # bracket the law is steeper in goes on in probability below).
            width = np.maximum(tol, 0.5 * p_tol * (hi_was - lo_was) / (f_hi - f_lo)[active])
            lo[active], hi[active] = _closure_search(
                g.subset(idx[active]), lo_was, hi_was, width, tol, options, threads
            )
        else:
            proven_open, proven_closed = _closure_step(
                g.subset(idx[active]), mid[active], hi_was, tol, options, threads
            )
            lo[active] = np.fmax(lo_was, proven_open)
            hi[active] = np.fmin(hi_was, proven_closed)
        # One call of the law for both ends: on small rounds its overhead is most of the cost.
        low, high = active[lo[active] != lo_was], active[hi[active] != hi_was]
        f_moved = np.asarray(law.cdf(np.concatenate([lo[low], hi[high]])), dtype=float)
        f_lo[low], f_hi[high] = f_moved[: len(low)], f_moved[len(low) :]
    out[idx] = hi
    return out


def _options(edges, torque_scale, method, contact_model: dict) -> QualityOptions:
    """QualityOptions with the contact-model keywords of `fgrasp.quality` passed through."""
    try:
        return QualityOptions(
            edges=edges, torque_scale=torque_scale, method=method, **contact_model
        )
    except TypeError:
        unknown = ", ".join(sorted(contact_model))
        raise v.fail("contact_model", "keywords of fgrasp.quality", unknown) from None


def _nodes_for(nodes: int, width: np.ndarray, zero_start: np.ndarray) -> np.ndarray:
    """Gauss nodes per grasp: ``nodes`` scaled by ``width^(2/3)`` (the probability left above
    ``F(mu_min)``), rounded up to ``nodes`` over a power of two, at least 1 where ``Q``
    vanishes at the interval's start (``zero_start``: one Gauss-Jacobi node is exact for
    quadratics through that zero) and 2 elsewhere. The rule's error falls like ``n^-1.5`` on
    these piecewise smooth integrands and grows with the width, so every grasp gets about the
    absolute accuracy of ``nodes`` nodes over the whole law, and a grasp closed only in the
    law's tail costs few evaluations."""
    scaled = nodes * np.cbrt(np.asarray(width, dtype=float) ** 2)
    steps = np.floor(np.log2(np.maximum(nodes / np.maximum(scaled, 1e-300), 1.0)))
    least = np.where(zero_start, 1, 2)
    return np.maximum(least, nodes // (2 ** np.minimum(steps, 30)).astype(int))


@functools.lru_cache(maxsize=64)
def _rule(k: int, zero_start: bool) -> tuple[np.ndarray, np.ndarray]:
    """``k`` nodes and weights on [-1, 1] for ``integral f``: Gauss-Legendre, or, where
    ``f(-1) = 0`` (``zero_start``), Gauss-Jacobi for the weight ``1 + x`` applied to
    ``f / (1 + x)``, exact for polynomials ``f`` of degree ``2k`` vanishing at -1 (one degree
    more than Gauss-Legendre, from a value known for free)."""
    if zero_start:
        x, w = roots_jacobi(k, 0.0, 1.0)
        w = w / (1.0 + x)
    else:
        x, w = np.polynomial.legendre.leggauss(k)
    x.setflags(write=False)  # cached: shared by every call
    w.setflags(write=False)
    return x, w


def _expectation(g, law, p0, n, extra, with_bounds: bool, options, threads):
    """E[Q] over [p0, 1 - TAIL] with ``n[i]`` Gauss nodes for grasp i (`_rule`: Gauss-Jacobi
    where ``p0 > 0``, as Q is 0 at the threshold there; at ``p0 = 0`` the interval starts at
    the law's lowest friction, where Q need not vanish), Q at the friction values ``extra``
    shared by all grasps and, ``with_bounds``, the monotone bracket of the same nodes (Q is
    non-decreasing in p, so over each cell between nodes it lies between its values at the
    cell's ends; at p0 it is taken as 0, at the top it costs one more value), all in one core
    call."""
    top = 1.0 - TAIL
    count = len(p0)
    n = np.asarray(n, dtype=int)
    unbounded = not np.isfinite(law.support()[1])
    per = n + len(extra) + (1 if with_bounds else 0)
    offsets = np.concatenate([[0], np.cumsum(per)])
    mus = np.empty(offsets[-1])
    weights = []
    zero_start = p0 > 0
    for k, zero in itertools.product(np.unique(n), (False, True)):
        rows = np.flatnonzero((n == k) & (zero_start == zero))
        if len(rows) == 0:
            continue
        x, w = _rule(int(k), zero)
        span = (top - p0[rows])[:, None]
        t = 0.5 * (x[None, :] + 1.0)
        if unbounded:
            # 1 - p = span (1 - t)^2: dp/dt vanishes at the top, where dmu/dp = 1 / f(mu) of an
            # unbounded law blows up, so the integrand is smooth in t.
            p = p0[rows, None] + span * (1.0 - (1.0 - t) ** 2)  # increasing in each row
            dp = span * 2.0 * (1.0 - t) * 0.5 * w[None, :]
        else:
            p = p0[rows, None] + span * t
            dp = 0.5 * span * w[None, :]
        block = [_mu_at(law, p), np.tile(extra, (len(rows), 1))]
        if with_bounds:
            block.append(_mu_at(law, np.full((len(rows), 1), top)))
        mus[(offsets[rows, None] + np.arange(per[rows[0]])).ravel()] = np.concatenate(
            block, axis=1
        ).ravel()
        weights.append((rows, p, dp))
    owner = np.repeat(np.arange(count), per)
    # One call per node count, so that each grasp's values form a run that warm-starts from its
    # first (docs/algorithms/fast-quality.md, "Warm starts"): about a tenth of the time.
    q = np.empty(len(mus))
    for k in np.unique(per):
        at = (offsets[:-1][per == k, None] + np.arange(k)).ravel()
        q[at] = evaluate(
            g.subset(owner[at]), mus[at], "quality", options, threads, mu_per_grasp=True, similar=k
        )[:, 0]
    value, low, high = np.zeros(count), np.zeros(count), np.zeros(count)
    at_extra = np.zeros((count, len(extra)))
    for rows, p, weight in weights:
        k = p.shape[1]
        local = q[offsets[rows, None] + np.arange(per[rows[0]])]
        q_nodes = local[:, :k]
        at_extra[rows] = local[:, k : k + len(extra)]
        value[rows] = (q_nodes * weight).sum(axis=1)
        if with_bounds:
            ends = np.concatenate([p0[rows, None], p, np.full((len(rows), 1), top)], axis=1)
            cells = np.diff(ends, axis=1)  # k + 1 cells between p0, the nodes and the top
            q_ends = np.concatenate([np.zeros((len(rows), 1)), q_nodes, local[:, -1:]], axis=1)
            low[rows] = (q_ends[:, :-1] * cells).sum(axis=1)
            high[rows] = (q_ends[:, 1:] * cells).sum(axis=1)
            value[rows] = np.clip(value[rows], low[rows], high[rows])
    return value, low, high, at_extra
