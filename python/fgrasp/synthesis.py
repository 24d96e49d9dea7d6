"""Grasp synthesis by gradient ascent on surface coordinates (paper Sec. III-C, IV-D, IV-E).

A grasp with m contacts on a parametric surface (``fgrasp.surfaces.Surface``) is a point
``uv`` of ``([0, 1] x S^1)^m``: contact i sits at ``surface.point(uv[i])``, with the inward
normal ``surface.normal(uv[i])``, the cone tangent ``surface.cone_tangent(uv[i])`` and the
surface's centre of mass as ``z``.  Two objectives are functions of these ``2m`` numbers:

* ``F_mu(uv) = Q^_mu(g(uv))``, the signed quality of Sec. III-C (negative outside force
  closure, so that it has gradients there), ascended by Algorithm 1 (`algorithm1`) and by the
  plain baseline of Sec. IV-E (`ascend`);
* ``H^n_{a,b,mu}(uv) = Phi^n_{a,b,mu}(g(uv)) = Q_mu / S^n_{a,b}`` of Sec. III-A, ascended in
  Sec. IV-D (`ascend_phi`).

Every objective here is vectorised: ``objective(uv (K, m, 2)) -> (K,)``, one batch call into
the C++ core.  The ascent core `gradient_ascent` takes any such callable.

The ascent step (what "fixed step size" means here)
---------------------------------------------------
Each step moves every grasp by a vector of fixed Euclidean length ``delta`` in coordinate
space along the (projected) finite-difference gradient: ``x <- P(x + delta g / |g|)``
(``rule="normalized"``, the default).  ``P`` clips each ``u`` into ``[0, 1]`` and wraps each
``theta`` into ``[0, 2 pi)``.  Why this reading of the paper's "fixed step-size, delta = 0.05":

* the paper uses the same ``delta`` for Alg. 1 over ``mu`` from 1 to 0.2 and for the plain
  ascent of ``F_0.2``, and ``|grad F_mu|`` varies by a factor of about 50 over these (10th to
  90th percentile 0.15 to 8 on random triples of the bottle and the box), so ``delta g`` would
  mean steps from 0.008 to 0.4, while a fixed step length does not depend on it;
* ``Phi`` jumps where the first stable index ``m`` of Definition 3.1 changes (``S`` is
  discontinuous there), so a difference across a jump is ``O(jump / h)``; a raw step
  ``delta g`` would then throw the grasp across the surface, a normalised one cannot;
* in these coordinates 0.05 is a sensible resolution: along ``u`` it is 1/20 of the height
  (0.08 of the bottle's height 1.6), along ``theta`` 1/126 of a turn; the 2000 steps of
  Alg. 1 (N = 50, M = 40) can cross the domain many times, the 200 of the baseline several
  times;
* measured (one run of the 120 triples of 10 contacts, N = M = 10, 100 baseline steps): on
  the bottle the normalised rule made 71 % of the triples stable at mu = 0.2 with Alg. 1 and
  53 % with the baseline, ``delta g`` 53 % and 31 %; on the box 36 % and 14 % against 35 %
  and 33 %.  So the rule matters, but not always in one direction: it was chosen for the
  reasons above, not by these numbers.

The price: a fixed-length step does not settle on a maximum, it zig-zags within about
``delta`` of it, so the last iterate is not always the best one (the paper returns the last
iterate; so do we).  ``rule="gradient"`` gives the textbook ``x <- P(x + delta g)``,
which is monotone on smooth functions for ``delta < 2 / L`` (L the Lipschitz constant of the
gradient) and is kept for comparison and for the tests.

Finite differences and the domain of ``u``
------------------------------------------
Forward differences (default) with step ``h`` (``FD_STEP = 1e-4``) in each of the ``2m``
coordinates: ``g_k = (F(x + h e_k) - F(x)) / h``; for ``m = 3`` that is 6 points plus the
point itself, 7 evaluations per grasp per step, all of them for all grasps in one core call.
At the upper end of ``u`` the point is ``x - h e_k`` instead (a backward difference).
``scheme="central"`` gives ``g_k = (F(x + h e_k) - F(x - h e_k)) / (2h)``, 13 evaluations:
second-order accurate, but the error of the forward difference, ``O(h |F''|)`` with
``h = 1e-4``, is far below what a step of length ``delta = 0.05`` resolves, and the quality
evaluations are the whole cost of Algorithm 1.  ``theta +- h`` needs no care (the surfaces are
2 pi-periodic).  ``u`` is never evaluated outside ``[0, 1]`` (the box's radius function, for
one, turns negative there): the stencil is clipped into the domain and the difference is
divided by the actual spacing, so within ``h`` of an end the difference becomes one-sided
(first order, step ``h``).  A gradient component that points out of the domain at an end
(``u = 0`` and ``g_u < 0``, ``u = 1`` and ``g_u > 0``) is dropped before the step is
normalised (projected gradient), so a grasp pressed against an end slides along it with the
full step length instead of losing it to the clip.

Plateaus and infinities
-----------------------
Where an objective is flat (``Phi = 0`` wherever ``Q_0.6 = 0``; ``F`` never is) the
difference gradient is exactly 0, and the grasp does not move: ascent cannot leave a plateau,
so `ascend_phi` should start from force-closed grasps (the experiments of Sec. IV-D do).
``Phi = inf`` (force-closed with ``S = 0``, see `fgrasp.phi`) is the best possible value: a
grasp at ``inf`` stays; if stencil points are at ``inf`` the step of length ``delta`` goes
towards them (the limit of ``g / |g|``).  NaN from an objective raises ``ValueError``.
"""

from __future__ import annotations

import functools
import math
import operator
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

import fgrasp
from fgrasp.surfaces import Surface

__all__ = [
    "FD_STEP",
    "F_mu",
    "H",
    "friction_schedule",
    "fd_gradient",
    "gradient_ascent",
    "ascend",
    "ascend_phi",
    "algorithm1",
]

FD_STEP = 1e-4
"""Default central-difference step h in coordinate units.  Q^ changes by about |g| 2h ~ 2e-5
across the stencil, far above the core's rounding (~1e-14), and small enough that a stencil
seldom straddles a kink of the min over facets or a jump of S."""

RULES = ("normalized", "gradient")
_TWO_PI = 2.0 * np.pi

Objective = Callable[[np.ndarray], np.ndarray]


# -- argument checks -------------------------------------------------------------------------
def _check_uv(uv: npt.ArrayLike, name: str = "uv") -> np.ndarray:
    try:
        arr = np.array(uv, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an array of numbers of shape (G, m, 2)") from None
    if arr.ndim != 3 or arr.shape[-1] != 2 or arr.shape[1] == 0:
        raise ValueError(f"{name}: expected shape (G, m, 2) of (u, theta), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or inf")
    u = arr[..., 0]
    if u.size and (u.min() < 0.0 or u.max() > 1.0):
        raise ValueError(f"{name}: u must lie in [0, 1], got values in [{u.min()}, {u.max()}]")
    return _wrap(arr)


def _count(value, name: str, minimum: int) -> int:
    try:
        out = operator.index(value)
    except TypeError:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}") from None
    if isinstance(value, bool) or out < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return out


def _positive(value, name: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a finite number > 0, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(out) or out <= 0.0:
        raise ValueError(f"{name}: expected a finite number > 0, got {value!r}")
    return out


def _friction(value, name: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a finite friction coefficient >= 0, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(out) or out < 0.0:
        raise ValueError(f"{name}: expected a finite friction coefficient >= 0, got {value!r}")
    return out


def _check_surface(surface) -> Surface:
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected an fgrasp.surfaces.Surface, got {type(surface).__name__}")
    return surface


def _wrap(uv: np.ndarray) -> np.ndarray:
    """u clipped into [0, 1], theta modulo 2 pi into [0, 2 pi) (Surface.wrap, shape-preserving)."""
    out = np.empty_like(uv)
    out[..., 0] = np.clip(uv[..., 0], 0.0, 1.0)
    th = np.mod(uv[..., 1], _TWO_PI)
    out[..., 1] = np.where(th >= _TWO_PI, 0.0, th)  # mod can round up to exactly 2 pi
    return out


# -- objectives ------------------------------------------------------------------------------
def _grasp(surface: Surface, uv: np.ndarray) -> dict:
    """The (K, m, 3) batch arguments of fgrasp.quality for grasps at coordinates uv."""
    contacts, normals, tangents = surface.contact_frame(uv)
    return {"contacts": contacts, "normals": normals, "tangents": tangents,
            "center": surface.center_of_mass}


def F_mu(surface: Surface, uv: npt.ArrayLike, mu: float, **kw) -> np.ndarray:
    """``F_mu``: the signed quality ``Q^_mu`` as a function of surface coordinates (Sec. III-C).

    ``F_mu(uv) = min_j lambda_j`` over the facets of the wrench hull of the grasp with contacts
    ``surface.point(uv)``, normals ``surface.normal(uv)``, cone tangents
    ``surface.cone_tangent(uv)`` and centre of mass ``surface.center_of_mass``; negative when
    the grasp is not force-closed.  One `fgrasp.quality` call for the whole batch.

    Parameters
    ----------
    surface : fgrasp.surfaces.Surface
    uv : (K, m, 2) float
        Coordinates (u, theta) of the m contacts of K grasps, u in [0, 1].
    mu : float
        Friction coefficient, >= 0.
    **kw
        ``edges``, ``torque_scale``, ``method``, ``threads`` of `fgrasp.quality`.

    Returns
    -------
    (K,) float
    """
    surface = _check_surface(surface)
    uv = _check_uv(uv)
    mu = _friction(mu, "mu")
    if len(uv) == 0:
        return np.zeros(0)
    return np.asarray(fgrasp.quality(**_grasp(surface, uv), mu=mu, signed=True, **kw), dtype=float)


def H(surface: Surface, uv: npt.ArrayLike, mu: float = 0.6, a: float = 0.2, b: float = 1.0,
      n: int = 20, **kw) -> np.ndarray:
    """``H^n_{a,b,mu}``: ``Phi^n_{a,b,mu} = Q_mu / S^n_{a,b}`` of surface coordinates (Sec. IV-D).

    ``Phi = 0`` where ``Q_mu = 0`` and ``inf`` where ``Q_mu > 0`` and ``S = 0`` (as
    `fgrasp.phi` defines it).  One `fgrasp.phi` call for the whole batch.

    Parameters
    ----------
    surface : fgrasp.surfaces.Surface
    uv : (K, m, 2) float
        Coordinates (u, theta), u in [0, 1].
    mu, a, b, n
        As in `fgrasp.phi`; the paper's defaults 0.6, 0.2, 1.0, 20.
    **kw
        ``edges``, ``torque_scale``, ``method``, ``threads`` (and ``algorithm``) of `fgrasp.phi`.

    Returns
    -------
    (K,) float
    """
    surface = _check_surface(surface)
    uv = _check_uv(uv)
    mu = _friction(mu, "mu")
    if len(uv) == 0:
        return np.zeros(0)
    g = _grasp(surface, uv)
    return np.asarray(fgrasp.phi(g["contacts"], g["normals"], mu, a, b, n, center=g["center"],
                                 tangents=g["tangents"], **kw), dtype=float)


# -- finite differences ----------------------------------------------------------------------
def _stencil(uv: np.ndarray, h: float, scheme: str) -> tuple[np.ndarray, np.ndarray]:
    """The stencil points per grasp and the spacing of each difference.

    Returns points (G, P, m, 2): the grasp first, then for each coordinate k = 0..2m-1 the pair
    (x + h e_k, x - h e_k) ("central", P = 1 + 4m) or the one point x + h e_k ("forward",
    P = 1 + 2m; x - h e_k where x + h e_k would leave [0, 1] in u), u clipped into [0, 1]; and
    spacing (G, 2m), the signed distance each difference divides by.
    """
    G, m, _ = uv.shape
    d = 2 * m
    flat = uv.reshape(G, d)
    step = np.eye(d) * h  # (d, d)
    is_u = np.zeros(d, dtype=bool)
    is_u[0::2] = True
    idx = np.arange(d)
    plus = flat[:, None, :] + step[None]
    if scheme == "forward":
        # At the upper end of u the forward point would leave the domain: step backwards.
        back = np.zeros_like(plus, dtype=bool)
        back[:, idx[is_u], idx[is_u]] = plus[:, idx[is_u], idx[is_u]] > 1.0
        plus = np.where(back, flat[:, None, :] - step[None], plus)
        plus[..., is_u] = np.clip(plus[..., is_u], 0.0, 1.0)
        spacing = plus[:, idx, idx] - flat
        points = np.concatenate([flat[:, None, :], plus], axis=1)
        return points.reshape(G, 1 + d, m, 2), spacing
    minus = flat[:, None, :] - step[None]
    # Never leave [0, 1] in u: clipping turns the difference one-sided at an end.
    plus[..., is_u] = np.clip(plus[..., is_u], 0.0, 1.0)
    minus[..., is_u] = np.clip(minus[..., is_u], 0.0, 1.0)
    spacing = plus[:, idx, idx] - minus[:, idx, idx]
    pairs = np.stack([plus, minus], axis=2).reshape(G, 2 * d, d)
    points = np.concatenate([flat[:, None, :], pairs], axis=1)
    return points.reshape(G, 1 + 2 * d, m, 2), spacing


def _signed_objective(surface: Surface, mu: float, kw: dict) -> Objective:
    """``F_mu`` as an objective whose stencil batches warm-start in the core.

    `_evaluate` passes ``similar=P`` (the stencil size) to objectives marked so: each stencil's
    neighbours are then solved from the certificates of its centre (``fgrasp.quality``'s
    ``similar``), which gives the same values in less time.
    """
    def objective(uv: np.ndarray, similar: int = 1) -> np.ndarray:
        return F_mu(surface, uv, mu, similar=similar, **kw)

    objective.stencil_groups = True  # type: ignore[attr-defined]
    return objective


def _evaluate(objective: Objective, points: np.ndarray) -> np.ndarray:
    G, P, m, _ = points.shape
    flat = points.reshape(G * P, m, 2)
    if getattr(objective, "stencil_groups", False):
        values = np.asarray(objective(flat, similar=P), dtype=float)
    else:
        values = np.asarray(objective(flat), dtype=float)
    if values.shape != (G * P,):
        raise ValueError(f"objective: expected {G * P} values of shape ({G * P},) for a batch of "
                         f"shape {(G * P, m, 2)}, got shape {values.shape}")
    if np.any(np.isnan(values)):
        raise ValueError("objective: returned NaN")
    return values.reshape(G, P)


def _differences(values: np.ndarray, spacing: np.ndarray, scheme: str) -> np.ndarray:
    """(G, 2m) differences from stencil values (G, P); inf - inf and the like become 0."""
    if scheme == "forward":
        plus, minus = values[:, 1:], values[:, :1]
    else:
        plus, minus = values[:, 1::2], values[:, 2::2]
    with np.errstate(invalid="ignore"):
        grad = (plus - minus) / spacing
    return np.where(np.isnan(grad), 0.0, grad)


def fd_gradient(objective: Objective, uv: npt.ArrayLike, *, h: float = FD_STEP,
                scheme: str = "forward") -> tuple[np.ndarray, np.ndarray]:
    """Value and finite-difference gradient of a vectorised objective, one batch evaluation.

    ``"forward"`` (default): ``g_k = (F(x + h e_k) - F(x)) / h``, ``1 + 2m`` points per grasp
    (backward at the upper end of ``u``). ``"central"``:
    ``g_k = (F(x + h e_k) - F(x - h e_k)) / (x_k^+ - x_k^-)``, ``1 + 4m`` points, with
    ``u +- h`` clipped into ``[0, 1]`` (one-sided within ``h`` of an end; module docstring).
    All points of all grasps go to ``objective`` in one call.

    Parameters
    ----------
    objective : callable
        ``objective(uv (K, m, 2)) -> (K,)``, e.g. ``functools.partial(F_mu, surface, mu=0.2)``.
    uv : (G, m, 2) float
        Coordinates, u in [0, 1].
    h : float
        Difference step, > 0 and < 0.5.
    scheme : {"forward", "central"}

    Returns
    -------
    value : (G,) float
        The objective at ``uv``.
    grad : (G, m, 2) float
        d/du and d/dtheta per contact; +-inf where a stencil point is at +-inf and the other
        finite.
    """
    uv = _check_uv(uv)
    h = _positive(h, "h")
    if h >= 0.5:
        raise ValueError(f"h: expected a step < 0.5 (u lives in [0, 1]), got {h}")
    if not callable(objective):
        raise ValueError(f"objective: expected a callable, got {type(objective).__name__}")
    _check_scheme(scheme)
    points, spacing = _stencil(uv, h, scheme)
    values = _evaluate(objective, points)
    return values[:, 0], _differences(values, spacing, scheme).reshape(uv.shape)


def _direction(flat: np.ndarray, value: np.ndarray, grad: np.ndarray, rule: str) -> np.ndarray:
    """The step direction (G, 2m) before multiplying by delta (module docstring)."""
    g = grad.copy()
    u = flat[:, 0::2]
    gu = g[:, 0::2]
    # Projected gradient: drop components pushing u out of [0, 1] at an end.
    gu[((u <= 0.0) & (gu < 0.0)) | ((u >= 1.0) & (gu > 0.0))] = 0.0
    g[:, 0::2] = gu
    infinite = ~np.isfinite(g)
    out = np.zeros_like(g)
    # At +inf (Phi with S = 0) the grasp is optimal and stays.
    moving = value != np.inf
    rows_inf = moving & infinite.any(axis=1)
    if rows_inf.any():
        # Towards the infinite stencil points: the limit of g / |g|, a step of length delta.
        s = np.where(infinite[rows_inf], np.sign(g[rows_inf]), 0.0)
        out[rows_inf] = s / np.linalg.norm(s, axis=1, keepdims=True)
    rows = moving & ~rows_inf
    if rule == "normalized":
        norm = np.linalg.norm(g[rows], axis=1, keepdims=True)
        out[rows] = np.where(norm > 0.0, g[rows] / np.where(norm > 0.0, norm, 1.0), 0.0)
    else:
        out[rows] = g[rows]
    return out


def _progress_bar(progress, total: int, desc: str):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=progress if isinstance(progress, str) else desc, disable=None,
                leave=False, dynamic_ncols=True)


def _ascent(objective: Objective, uv: np.ndarray, steps: int, delta: float, h: float, rule: str,
            trajectory: list | None, values: list | None, bar, scheme: str = "forward") -> np.ndarray:
    """The loop of `gradient_ascent` on checked arguments; appends iterates and values."""
    G, m, _ = uv.shape
    for _ in range(steps):
        if G == 0:
            break
        points, spacing = _stencil(uv, h, scheme)
        stencil_values = _evaluate(objective, points)
        flat = uv.reshape(G, 2 * m)
        d = _direction(flat, stencil_values[:, 0], _differences(stencil_values, spacing, scheme), rule)
        if values is not None:
            values.append(stencil_values[:, 0])  # the value at the iterate the step starts from
        uv = _wrap((flat + delta * d).reshape(G, m, 2))
        if trajectory is not None:
            trajectory.append(uv)
        if bar is not None:
            bar.update(1)
    if values is not None:
        values.append(_evaluate(objective, uv[:, None])[:, 0] if G else np.zeros(0))
    return uv


SCHEMES = ("forward", "central")


def _check_scheme(scheme) -> str:
    if scheme not in SCHEMES:
        raise ValueError(f"scheme: expected one of {SCHEMES}, got {scheme!r}")
    return scheme


def _check_ascent(steps, delta, h, rule) -> tuple[int, float, float]:
    steps = _count(steps, "steps", 0)
    delta = _positive(delta, "delta")
    h = _positive(h, "h")
    if h >= 0.5:
        raise ValueError(f"h: expected a step < 0.5 (u lives in [0, 1]), got {h}")
    if rule not in RULES:
        raise ValueError(f"rule: expected one of {RULES}, got {rule!r}")
    return steps, delta, h


def gradient_ascent(
    objective: Objective,
    uv: npt.ArrayLike,
    *,
    steps: int,
    delta: float,
    h: float = FD_STEP,
    rule: str = "normalized",
    scheme: str = "forward",
    return_trajectory: bool = False,
    return_values: bool = False,
    progress: bool | str = False,
):
    """Fixed-step gradient ascent of any vectorised objective on surface coordinates.

    ``steps`` times: ``x <- P(x + delta d)`` with ``d = g / |g|`` (``rule="normalized"``) or
    ``d = g`` (``rule="gradient"``), ``g`` the central-difference gradient of `fd_gradient`
    projected at the ends of ``u``, and ``P`` clipping ``u`` into ``[0, 1]`` and wrapping
    ``theta`` into ``[0, 2 pi)`` (see the module docstring).  One objective call per step for
    all grasps and all stencil points.

    Parameters
    ----------
    objective : callable
        ``objective(uv (K, m, 2)) -> (K,)``.
    uv : (G, m, 2) float
        Starting coordinates, u in [0, 1]; theta is wrapped.
    steps : int
        Number of steps, >= 0.
    delta : float
        Step size, > 0: the step's length in coordinate space for ``"normalized"``, the
        gradient's multiplier for ``"gradient"``.
    h : float
        Difference step (default ``FD_STEP``), 0 < h < 0.5.
    rule : {"normalized", "gradient"}
    scheme : {"forward", "central"}
        Finite differences (`fd_gradient`): forward, ``1 + 2m`` points per grasp and step
        (default), or central, ``1 + 4m``.
    return_trajectory : bool
        Also return the iterates, ``(steps + 1, G, m, 2)`` with the start first.
    return_values : bool
        Also return the objective at each iterate, ``(steps + 1, G)`` (free: the centre of each
        stencil; the last row costs one extra call of G points).
    progress : bool or str
        Show a tqdm bar (hidden when stderr is no terminal); a string is its label.

    Returns
    -------
    uv : (G, m, 2) float
        The last iterate.
    trajectory : (steps + 1, G, m, 2) float
        Only with ``return_trajectory``.
    values : (steps + 1, G) float
        Only with ``return_values``.
    """
    uv = _check_uv(uv)
    steps, delta, h = _check_ascent(steps, delta, h, rule)
    _check_scheme(scheme)
    if not callable(objective):
        raise ValueError(f"objective: expected a callable, got {type(objective).__name__}")
    trajectory = [uv] if return_trajectory else None
    values = [] if return_values else None
    bar = _progress_bar(progress, steps, "gradient ascent")
    try:
        uv = _ascent(objective, uv, steps, delta, h, rule, trajectory, values, bar, scheme)
    finally:
        if bar is not None:
            bar.close()
    return _pack(uv, trajectory, values)


def _pack(uv, trajectory, values):
    out = [uv]
    if trajectory is not None:
        out.append(np.stack(trajectory))
    if values is not None:
        out.append(np.stack(values))
    return out[0] if len(out) == 1 else tuple(out)


# -- the paper's procedures ------------------------------------------------------------------
def ascend(surface: Surface, uv: npt.ArrayLike, mu: float, *, steps: int, delta: float,
           h: float = FD_STEP, rule: str = "normalized", scheme: str = "forward",
           return_trajectory: bool = False, return_values: bool = False,
           progress: bool | str = False, **kw):
    """Plain gradient ascent of ``F_mu`` (the baseline of Sec. IV-E: ``F_0.2``, 200 steps, 0.05).

    Parameters
    ----------
    surface : fgrasp.surfaces.Surface
    uv : (G, m, 2) float
        Starting grasps (u, theta), u in [0, 1].
    mu : float
        Friction coefficient of ``F_mu``.
    steps, delta, h, rule, scheme, return_trajectory, return_values, progress
        As in `gradient_ascent`.
    **kw
        ``edges``, ``torque_scale``, ``method``, ``threads`` of `fgrasp.quality`.

    Returns
    -------
    As `gradient_ascent`.
    """
    surface = _check_surface(surface)
    mu = _friction(mu, "mu")
    objective = _signed_objective(surface, mu, kw)
    return gradient_ascent(objective, uv, steps=steps, delta=delta, h=h, rule=rule, scheme=scheme,
                           return_trajectory=return_trajectory, return_values=return_values,
                           progress=progress)


def ascend_phi(surface: Surface, uv: npt.ArrayLike, *, mu: float = 0.6, a: float = 0.2,
               b: float = 1.0, n: int = 20, steps: int = 200, delta: float = 0.002,
               h: float = FD_STEP, rule: str = "normalized", scheme: str = "forward",
               return_trajectory: bool = False, return_values: bool = False,
               progress: bool | str = False, **kw):
    """Fixed-step gradient ascent of ``H^n_{a,b,mu}`` = ``Phi`` (Sec. IV-D, Figs. 7-9).

    The paper gives no step size for this experiment.  Default ``delta = 0.002``: ``Phi`` has
    jumps (``S`` changes discontinuously with the first stable index) and drops to its ``Q = 0``
    plateau at the edge of force closure, where ascent stops for good.  On the box, whose rims
    are narrow bands in ``u``, 200 steps of 0.005 and 60 of 0.01 each sent 1 of 12 seed grasps
    onto that plateau, 60 of 0.05 sent 8 of 12; 200 of 0.002 lost none and raised ``Phi`` to
    0.33-0.57 (seeds from the triples of 30 contacts).

    Parameters
    ----------
    surface : fgrasp.surfaces.Surface
    uv : (G, m, 2) float
        Starting grasps; they should be force-closed at ``mu`` (``Phi = 0`` is a plateau on
        which ascent does not move).
    mu, a, b, n
        Of ``Phi``; the paper's 0.6, 0.2, 1.0, 20.
    steps, delta, h, rule, scheme, return_trajectory, return_values, progress
        As in `gradient_ascent`.
    **kw
        ``edges``, ``torque_scale``, ``method``, ``threads`` of `fgrasp.quality`.

    Returns
    -------
    As `gradient_ascent`.
    """
    surface = _check_surface(surface)
    mu = _friction(mu, "mu")
    fgrasp.friction_grid(a, b, n)  # validates a, b, n (ValueError naming them)
    objective = functools.partial(H, surface, mu=mu, a=a, b=b, n=n, **kw)
    return gradient_ascent(objective, uv, steps=steps, delta=delta, h=h, rule=rule, scheme=scheme,
                           return_trajectory=return_trajectory, return_values=return_values,
                           progress=progress)


def friction_schedule(mu_start: float = 1.0, mu_end: float = 0.2, N: int = 50) -> np.ndarray:
    """The friction values of Algorithm 1: ``mu_i = mu_start - i/(N-1) (mu_start - mu_end)``.

    ``i = 0..N-1``, so the first is ``mu_start`` and the last ``mu_end``; ``N = 1`` gives
    ``[mu_end]`` (the formula's 0/0, resolved towards the target).

    Returns
    -------
    (N,) float
    """
    mu_start = _friction(mu_start, "mu_start")
    mu_end = _friction(mu_end, "mu_end")
    if not 0.0 < mu_end < mu_start:
        raise ValueError(f"mu_end: Algorithm 1 requires 0 < mu_end < mu_start, got mu_start = "
                         f"{mu_start}, mu_end = {mu_end}")
    N = _count(N, "N", 1)
    if N == 1:
        return np.array([mu_end])
    return mu_start - np.arange(N) / (N - 1) * (mu_start - mu_end)


def algorithm1(surface: Surface, uv: npt.ArrayLike, *, mu_start: float = 1.0, mu_end: float = 0.2,
               N: int = 50, M: int = 40, delta: float = 0.05, h: float = FD_STEP,
               rule: str = "normalized", scheme: str = "forward", levels: range | None = None,
               return_trajectory: bool = False, return_values: bool = False,
               progress: bool | str = False, **kw):
    """Algorithm 1 (Sec. III-C): ascent of ``F_mu`` while ``mu`` descends to ``mu_end``.

    For ``i = 0..N-1``: ``mu = mu_start - i/(N-1) (mu_start - mu_end)`` (`friction_schedule`)
    and ``M`` steps of `gradient_ascent` on ``F_mu`` with step ``delta``, continuing from the
    previous iterate.  ``SampleGrasp`` is the caller's: pass the starting grasps as ``uv``.

    Parameters
    ----------
    surface : fgrasp.surfaces.Surface
    uv : (G, m, 2) float
        Starting grasps (u, theta), u in [0, 1].
    mu_start, mu_end : float
        ``0 < mu_end < mu_start``; the paper's 1.0 and 0.2.
    N : int
        Friction values, >= 1 (the paper's 50).
    M : int
        Ascent steps per friction value, >= 0 (the paper's 40).
    delta, h, rule, scheme, progress
        As in `gradient_ascent` (the paper's delta = 0.05).
    levels : range, optional
        Run only these friction values of the schedule (a ``range`` of indices in ``0..N-1``
        with step 1; default all N). Consecutive ranges, each started from the previous one's
        result, give exactly one full call: that is how a long run is checkpointed.  The
        trajectory and values then cover these levels only.
    return_trajectory : bool
        Also return the ``N M + 1`` iterates, ``(N M + 1, G, m, 2)``.
    return_values : bool
        Also return ``F_mu`` at each iterate, ``(N M + 1, G)``, with the ``mu`` of the step
        that starts there (the last row: ``F_mu_end`` of the result).
    **kw
        ``edges``, ``torque_scale``, ``method``, ``threads`` of `fgrasp.quality`.

    Returns
    -------
    uv : (G, m, 2) float
    trajectory : (N M + 1, G, m, 2) float
        Only with ``return_trajectory``.
    values : (N M + 1, G) float
        Only with ``return_values``.
    """
    surface = _check_surface(surface)
    mus = friction_schedule(mu_start, mu_end, N)
    M = _count(M, "M", 0)
    _, delta, h = _check_ascent(M, delta, h, rule)
    _check_scheme(scheme)
    uv = _check_uv(uv)
    if levels is None:
        levels = range(len(mus))
    if not isinstance(levels, range) or levels.step != 1 or not (
            0 <= levels.start <= levels.stop <= len(mus)):
        raise ValueError(f"levels: expected a range of step 1 within range({len(mus)}), got {levels!r}")
    last = levels.stop - 1
    trajectory = [uv] if return_trajectory else None
    values = [] if return_values else None
    bar = _progress_bar(progress, len(levels) * M, "Algorithm 1")
    try:
        for i in levels:
            objective = _signed_objective(surface, float(mus[i]), kw)
            stage = [] if values is not None else None
            uv = _ascent(objective, uv, M, delta, h, rule, trajectory, stage, bar, scheme)
            if values is not None:
                # Rows at the iterates of this stage, under its mu; the stage's last row (its
                # end point) is the next stage's first, so only the final stage keeps it.
                values.extend(stage if i == last else stage[:-1])
    finally:
        if bar is not None:
            bar.close()
    return _pack(uv, trajectory, values)
