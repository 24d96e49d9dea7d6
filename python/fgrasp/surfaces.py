"""Parametric surfaces with cylindrical coordinates, area-uniform contact sampling and
triple enumeration (friction paper Sec. III-B and IV-C; "Grasp Moduli Spaces", Pokorny, Hang
and Kragic, RSS 2013, Sec. on surfaces with cylindrical coordinates).

The family is

    S_{f,a,b} = {(f(u, θ) cos θ, f(u, θ) sin θ, (1 - u) a + u b) : u ∈ [0, 1], θ ∈ S^1}

with a smooth radius function ``f > 0``.  Parameters are passed as arrays ``(..., 2)`` of
``(u, theta)``.  The geometry is pure numpy, so that users can define their own surfaces from
a Python ``f(u, theta)`` alone; only ``evaluate_triples`` calls the compiled core (through
``fgrasp.quality`` and ``fgrasp.sensitivity``, imported when it runs).

``SURFACES`` holds closed-form stand-ins for the four objects of the friction paper's Fig. 5
(S1, S3, S5 and S7 of the moduli paper's Fig. 2); neither paper publishes the functions, so
the forms below were chosen to look like the renderings.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import operator
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "FD_STEP",
    "SAMPLING_GRID",
    "BISECTION_STEPS",
    "Surface",
    "SURFACES",
    "bottle",
    "jar",
    "box",
    "twisted_tube",
    "all_triples",
    "triple_grasps",
    "TripleEvaluation",
    "evaluate_triples",
]

RadiusFunction = Callable[[np.ndarray, np.ndarray], Any]

# Tolerances and discretisations in one place.
FD_STEP = 1e-4
"""Step h of the 4th-order central difference used when ``f_u``/``f_theta`` are not given.
Truncation error ~ h^4 |f^(5)| / 30, rounding ~ 1.5 eps |f| / h ~ 3e-12.  For features of
width w in u (a lip, a cap edge) |f^(5)| grows like w^-5: h = 1e-4 keeps the error ~1e-9 down
to w ~ 0.02 (the jar's bottom edge), where h = 1e-3 would give ~3e-5."""
SAMPLING_GRID = 60
"""Simpson panels per axis of the sampling tables (the moduli paper's 60 x 60 grid)."""
BISECTION_STEPS = 30
"""Bisection steps inverting each CDF (the moduli paper's 30 steps; 2^-30 ~ 1e-9 of the range)."""
_COM_PANELS = 64  # Gauss-Legendre panels in u for center_of_mass / area
_COM_ORDER = 10  # nodes per panel
_COM_THETA = 720  # trapezoid nodes in theta (spectrally accurate for periodic integrands)
_SAMPLE_CHUNK = 4096  # samples per block when tabulating conditional CDFs (bounds memory)

_TWO_PI = 2.0 * np.pi

FloatArray = npt.NDArray[np.float64]


def _split_uv(uv: npt.ArrayLike, name: str = "uv") -> tuple[FloatArray, FloatArray]:
    arr = np.asarray(uv, dtype=float)
    if arr.ndim < 1 or arr.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (..., 2) of (u, theta), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr[..., 0], arr[..., 1]


def _call(fn: RadiusFunction, u: FloatArray, theta: FloatArray, name: str) -> FloatArray:
    out = np.asarray(fn(u, theta), dtype=float)
    try:
        return np.broadcast_to(out, u.shape)
    except ValueError:
        raise ValueError(
            f"{name}(u, theta) must return an array broadcastable to {u.shape}, got shape {out.shape}"
        ) from None


def _central_difference(fn: RadiusFunction, u, theta, h: float, axis: int, name: str):
    """4th-order central difference (-f(x+2h) + 8f(x+h) - 8f(x-h) + f(x-2h)) / 12h."""

    def at(k: float) -> FloatArray:
        if axis == 0:
            return _call(fn, u + k * h, theta, name)
        return _call(fn, u, theta + k * h, name)

    return (-at(2.0) + 8.0 * at(1.0) - 8.0 * at(-1.0) + at(-2.0)) / (12.0 * h)


@dataclasses.dataclass(frozen=True, eq=False)
class Surface:
    """A surface S_{f,a,b} with cylindrical coordinates ("Grasp Moduli Spaces", Sec. IV).

    c(u, θ) = (f(u, θ) cos θ, f(u, θ) sin θ, (1 - u) a + u b),  u ∈ [0, 1], θ ∈ [0, 2π).

    Parameters
    ----------
    f : callable
        Radius function ``f(u, theta) -> array``, vectorised over numpy arrays of equal shape
        (a result broadcastable to that shape, e.g. a scalar, is accepted).  Must be smooth,
        finite and > 0, 2π-periodic in theta, and defined on a neighbourhood of u ∈ [0, 1]
        (finite differences evaluate it at u ± 2 ``fd_step``).
    a, b : float
        Heights of the ends u = 0 and u = 1; ``a != b``.
    f_u, f_theta : callable, optional
        Partial derivatives of ``f``, same calling convention.  When omitted, a 4th-order
        central difference with step ``fd_step`` is used (complex-step is unavailable for an
        arbitrary Python ``f``).
    derivatives : callable, optional
        ``derivatives(u, theta) -> (f, f_u, f_theta)`` in one call, for radius functions whose
        partial derivatives share most of their terms (the built-in surfaces); used instead of
        ``f_u`` and ``f_theta`` for normals and tangents, and must agree with ``f``.
    name : str
        Label used in plots and ``SURFACES``.
    fd_step : float
        Step of the central difference, default ``FD_STEP`` = 1e-4.

    Notes
    -----
    With h = b - a, t_u = ∂c/∂u and t_θ = ∂c/∂θ, the radial component of t_u × t_θ is
    -h f(u, θ) (exactly, for any f), so for b > a the normal t_u × t_θ / |t_u × t_θ| points
    towards the axis, i.e. inward; for b < a it is flipped so that ``normal`` is always
    inward.  |t_u × t_θ| >= |h| f > 0, so the normal is defined everywhere.
    """

    f: RadiusFunction
    a: float = -0.5
    b: float = 0.5
    _: dataclasses.KW_ONLY
    f_u: RadiusFunction | None = None
    f_theta: RadiusFunction | None = None
    derivatives: Callable[[FloatArray, FloatArray], tuple] | None = None
    name: str = "surface"
    fd_step: float = FD_STEP

    def __post_init__(self) -> None:
        if not callable(self.f):
            raise ValueError(f"f must be callable, got {type(self.f).__name__}")
        for label in ("f_u", "f_theta", "derivatives"):
            fn = getattr(self, label)
            if fn is not None and not callable(fn):
                raise ValueError(f"{label} must be callable or None, got {type(fn).__name__}")
        for label in ("a", "b", "fd_step"):
            value = getattr(self, label)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"{label} must be a real number, got {value!r}") from None
            if not math.isfinite(value):
                raise ValueError(f"{label} must be finite, got {value}")
            object.__setattr__(self, label, value)
        if self.a == self.b:
            raise ValueError(f"a and b must differ (got a = b = {self.a}): the surface would be flat")
        if not self.fd_step > 0.0:
            raise ValueError(f"fd_step must be > 0, got {self.fd_step}")
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a str, got {type(self.name).__name__}")
        # Reject a non-positive or non-finite f early, on a coarse grid of the domain.
        u, th = np.meshgrid(np.linspace(0.0, 1.0, 33), np.linspace(0.0, _TWO_PI, 65), indexing="ij")
        values = _call(self.f, u, th, "f")
        if not np.all(np.isfinite(values)) or not np.all(values > 0.0):
            raise ValueError("f must be finite and > 0 (checked on a 33 x 65 grid of [0, 1] x [0, 2pi])")

    # -- local geometry ------------------------------------------------------------------
    def radius(self, uv: npt.ArrayLike) -> FloatArray:
        """f(u, θ).

        Parameters
        ----------
        uv : (..., 2) float
            Parameters (u, theta).

        Returns
        -------
        (...) float
        """
        u, th = _split_uv(uv)
        return np.array(_call(self.f, u, th, "f"))

    def _derivatives(self, u: FloatArray, th: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        if self.derivatives is not None:
            parts = self.derivatives(u, th)
            if not isinstance(parts, tuple) or len(parts) != 3:
                raise ValueError("derivatives must return a tuple (f, f_u, f_theta)")
            shape = np.broadcast(u, th).shape
            return tuple(np.broadcast_to(np.asarray(p, dtype=float), shape) for p in parts)
        f = _call(self.f, u, th, "f")
        if self.f_u is not None:
            fu = _call(self.f_u, u, th, "f_u")
        else:
            fu = _central_difference(self.f, u, th, self.fd_step, 0, "f")
        if self.f_theta is not None:
            ft = _call(self.f_theta, u, th, "f_theta")
        else:
            ft = _central_difference(self.f, u, th, self.fd_step, 1, "f")
        return f, fu, ft

    def _frame(self, uv: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        u, th = _split_uv(uv)
        f, fu, ft = self._derivatives(u, th)
        c, s = np.cos(th), np.sin(th)
        h = self.b - self.a
        point = np.stack([f * c, f * s, self.a + u * h], axis=-1)
        t_u = np.stack([fu * c, fu * s, np.full_like(f, h)], axis=-1)
        t_th = np.stack([ft * c - f * s, ft * s + f * c, np.zeros_like(f)], axis=-1)
        return point, t_u, t_th

    def point(self, uv: npt.ArrayLike) -> FloatArray:
        """Surface point c(u, θ).

        Parameters
        ----------
        uv : (..., 2) float
            Parameters (u, theta); not wrapped (see ``wrap``).

        Returns
        -------
        (..., 3) float
        """
        u, th = _split_uv(uv)
        f = _call(self.f, u, th, "f")
        return np.stack([f * np.cos(th), f * np.sin(th), self.a + u * (self.b - self.a)], axis=-1)

    def tangents(self, uv: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Partial derivatives t_u = ∂c/∂u and t_θ = ∂c/∂θ.

        Parameters
        ----------
        uv : (..., 2) float

        Returns
        -------
        t_u, t_theta : (..., 3) float
        """
        _, t_u, t_th = self._frame(uv)
        return t_u, t_th

    def normal(self, uv: npt.ArrayLike) -> FloatArray:
        """Inward unit normal sign(b - a) t_u × t_θ / |t_u × t_θ| (see class Notes).

        Parameters
        ----------
        uv : (..., 2) float

        Returns
        -------
        (..., 3) float
        """
        _, t_u, t_th = self._frame(uv)
        return self._inward_normal(t_u, t_th)

    def _inward_normal(self, t_u: FloatArray, t_th: FloatArray) -> FloatArray:
        n = np.cross(t_u, t_th)
        n *= np.sign(self.b - self.a) / np.linalg.norm(n, axis=-1, keepdims=True)
        return n

    def contact_frame(self, uv: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``point(uv)``, ``normal(uv)`` and ``cone_tangent(uv)`` from one evaluation of f.

        What a grasp at ``uv`` needs (the contacts, normals and ``tangents=`` of
        ``fgrasp.quality``), at the cost of one of the three calls.

        Parameters
        ----------
        uv : (..., 2) float

        Returns
        -------
        point, normal, tangent : (..., 3) float
        """
        point, t_u, t_th = self._frame(uv)
        n = self._inward_normal(t_u, t_th)
        return point, n, self._unit_tangent(t_th, n)

    def area_element(self, uv: npt.ArrayLike) -> FloatArray:
        """|t_u × t_θ|, so that dA = area_element du dθ.

        Parameters
        ----------
        uv : (..., 2) float

        Returns
        -------
        (...) float
        """
        _, t_u, t_th = self._frame(uv)
        return np.linalg.norm(np.cross(t_u, t_th), axis=-1)

    def cone_tangent(self, uv: npt.ArrayLike) -> FloatArray:
        """Unit tangent from which the friction-cone edges start: t_θ / |t_θ|.

        Pass it as ``tangents=`` to ``fgrasp.quality`` / ``fgrasp.sensitivity``.  The linearised
        friction cone (friction paper Sec. II) is a pyramid whose edges are rotated about the
        normal by a starting tangent.  A default tangent computed from the normal alone
        (e.g. "cross n with the coordinate axis least aligned with it") jumps wherever that rule
        switches axes (by the hairy-ball theorem every rule of the normal alone is discontinuous
        for some normal); the pyramid then rotates discontinuously, so Q_mu, which depends on the
        edge directions, jumps too.  Gradient ascent on the contact parameters (Sec. III-C,
        IV-D) uses finite differences of Q, and a jump inside a difference stencil yields a
        meaningless gradient.  t_θ is smooth in (u, θ) and never vanishes (|t_θ| >= f > 0),
        so Q varies smoothly along the surface.

        Parameters
        ----------
        uv : (..., 2) float

        Returns
        -------
        (..., 3) float
            Unit vectors orthogonal to ``normal(uv)``.
        """
        _, t_u, t_th = self._frame(uv)
        return self._unit_tangent(t_th, self._inward_normal(t_u, t_th))

    @staticmethod
    def _unit_tangent(t_th: FloatArray, n: FloatArray) -> FloatArray:
        # t_θ is tangent by construction; the projection only removes rounding (n is a unit
        # vector, so its sign does not matter).
        t = t_th - np.sum(t_th * n, axis=-1, keepdims=True) * n
        return t / np.linalg.norm(t, axis=-1, keepdims=True)

    @staticmethod
    def wrap(uv: npt.ArrayLike) -> FloatArray:
        """Map parameters into the domain: θ modulo 2π into [0, 2π), u clipped to [0, 1].

        θ is periodic, so wrapping does not move the point; u is a boundary coordinate (the
        surface ends at u = 0 and u = 1), so a step past an end is clipped onto that end.
        Use after a gradient step on contact parameters.

        Parameters
        ----------
        uv : (..., 2) float

        Returns
        -------
        (..., 2) float
            A new array.
        """
        u, th = _split_uv(uv)
        th = np.mod(th, _TWO_PI)
        th = np.where(th >= _TWO_PI, 0.0, th)  # mod can round up to exactly 2π
        return np.stack([np.clip(u, 0.0, 1.0), th], axis=-1)

    # -- global quantities ---------------------------------------------------------------
    def _quadrature(self) -> tuple[FloatArray, FloatArray]:
        """Nodes (N, 2) and weights (N,) of a tensor rule on [0, 1] x [0, 2π)."""
        x, w = np.polynomial.legendre.leggauss(_COM_ORDER)
        edges = np.linspace(0.0, 1.0, _COM_PANELS + 1)
        half = 0.5 * np.diff(edges)
        u = (edges[:-1, None] + half[:, None] * (x[None, :] + 1.0)).ravel()
        wu = (half[:, None] * w[None, :]).ravel()
        th = np.arange(_COM_THETA) * (_TWO_PI / _COM_THETA)
        wt = np.full(_COM_THETA, _TWO_PI / _COM_THETA)
        uu, tt = np.meshgrid(u, th, indexing="ij")
        return np.stack([uu.ravel(), tt.ravel()], axis=-1), np.outer(wu, wt).ravel()

    @functools.cached_property
    def _moments(self) -> tuple[float, FloatArray]:
        nodes, weights = self._quadrature()
        point, t_u, t_th = self._frame(nodes)
        dA = weights * np.linalg.norm(np.cross(t_u, t_th), axis=-1)
        area = float(dA.sum())
        return area, (dA @ point) / area

    @property
    def area(self) -> float:
        """Surface area ∫∫ |t_u × t_θ| du dθ (same quadrature as ``center_of_mass``)."""
        return self._moments[0]

    @property
    def center_of_mass(self) -> FloatArray:
        """Area-weighted centroid of the shell, z = ∫ c |t_u × t_θ| / ∫ |t_u × t_θ|, shape (3,).

        As "Grasp Moduli Spaces" defines it.  Quadrature: composite Gauss-Legendre in u
        (64 panels x 10 nodes) times the trapezoid rule in θ (720 nodes, spectrally accurate
        for the periodic integrand); within ~1e-8 of a 4x finer rule for the surfaces in
        ``SURFACES``.
        Computed once and cached.
        """
        return self._moments[1].copy()

    # -- sampling ------------------------------------------------------------------------
    def sample(
        self, count: int, seed: int | np.random.Generator | None = None, *, grid: int = SAMPLING_GRID
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Area-uniform stratified contact samples (Arvo's method, as in "Grasp Moduli Spaces").

        The density of (u, θ) is A(u, θ) / area with A = ``area_element``.  Exactly:

        1. Strata: k = ceil(sqrt(count)); the unit square is cut into k x k cells, one jittered
           point (ξ1, ξ2) = ((i + U1) / k, (j + U2) / k) per cell, U ~ uniform[0, 1) from
           ``numpy.random.default_rng(seed)``; ``count`` of the k^2 cells are kept, chosen
           without replacement and returned in random order (all of them when count = k^2).
        2. Marginal in u: A is tabulated on a (2 grid + 1) x (2 grid + 1) node grid (``grid``
           Simpson panels per axis, each with its midpoint); m(u) = ∫ A(u, θ) dθ by composite
           Simpson in θ at each u node; F(u) = ∫_0^u m is the exact integral of the piecewise
           quadratic through the m nodes (so F equals composite Simpson at panel ends).
           u = F^{-1}(ξ1 F(1)) by ``BISECTION_STEPS`` (30) bisection steps on [0, 1].
        3. Conditional in θ: at each sampled u, A(u, θ) is evaluated at the 2 grid + 1 θ nodes
           and G(θ | u) is built the same way; θ = G^{-1}(ξ2 G(2π | u)) by 30 bisection steps
           on [0, 2π].

        Parameters
        ----------
        count : int
            Number of samples, >= 1.
        seed : int, numpy.random.Generator or None
            Passed to ``numpy.random.default_rng``.
        grid : int
            Simpson panels per axis, default 60 (the moduli paper's grid), >= 1.

        Returns
        -------
        uv : (count, 2) float
            Parameters, u ∈ [0, 1], θ ∈ [0, 2π).
        points : (count, 3) float
        normals : (count, 3) float
            Inward unit normals.
        """
        count = _positive_int(count, "count")
        grid = _positive_int(grid, "grid")
        rng = np.random.default_rng(seed)
        k = math.isqrt(count - 1) + 1  # ceil(sqrt(count))
        cells = rng.choice(k * k, size=count, replace=False)
        xi = (np.stack([cells // k, cells % k], axis=-1) + rng.random((count, 2))) / k

        nodes_u = np.linspace(0.0, 1.0, 2 * grid + 1)
        nodes_t = np.linspace(0.0, _TWO_PI, 2 * grid + 1)
        uu, tt = np.meshgrid(nodes_u, nodes_t, indexing="ij")
        table = self.area_element(np.stack([uu, tt], axis=-1))
        marginal = _simpson_total(table, _TWO_PI)  # (2 grid + 1,)
        u = _invert_cdf(marginal[None, :], 1.0, xi[None, :, 0])[0]

        theta = np.empty(count)
        for start in range(0, count, _SAMPLE_CHUNK):
            stop = min(start + _SAMPLE_CHUNK, count)
            uu, tt = np.meshgrid(u[start:stop], nodes_t, indexing="ij")
            rows = self.area_element(np.stack([uu, tt], axis=-1))  # (chunk, 2 grid + 1)
            theta[start:stop] = _invert_cdf(rows, _TWO_PI, xi[start:stop, 1:])[:, 0]
        uv = self.wrap(np.stack([u, theta], axis=-1))
        point, t_u, t_th = self._frame(uv)
        n = np.cross(t_u, t_th)
        n *= np.sign(self.b - self.a) / np.linalg.norm(n, axis=-1, keepdims=True)
        return uv, point, n

    def __repr__(self) -> str:
        return f"Surface(name={self.name!r}, a={self.a}, b={self.b})"


def _positive_int(value: Any, name: str) -> int:
    try:
        out = operator.index(value)
    except TypeError:
        raise ValueError(f"{name} must be an integer, got {value!r}") from None
    if out < 1:
        raise ValueError(f"{name} must be >= 1, got {out}")
    return out


def _simpson_total(values: FloatArray, length: float) -> FloatArray:
    """Composite Simpson over the last axis (2 P + 1 equispaced nodes on [0, length])."""
    panels = (values.shape[-1] - 1) // 2
    w = (length / panels) / 6.0
    return w * (values[..., :-1:2] + 4.0 * values[..., 1::2] + values[..., 2::2]).sum(axis=-1)


def _invert_cdf(density: FloatArray, length: float, xi: FloatArray) -> FloatArray:
    """Invert the CDF of a piecewise-quadratic density by bisection.

    density : (R, 2 P + 1) node values on [0, length]; panel p spans nodes 2p, 2p+1, 2p+2 and
    the density on it is the quadratic through them (its integral over a panel is Simpson).
    xi : (R, n) targets in [0, 1].  Returns (R, n) x with CDF_r(x) = xi CDF_r(length), by
    ``BISECTION_STEPS`` halvings of [0, length].
    """
    panels = (density.shape[-1] - 1) // 2
    width = length / panels
    d0, d1, d2 = density[:, :-1:2], density[:, 1::2], density[:, 2::2]
    cum = np.cumsum(width / 6.0 * (d0 + 4.0 * d1 + d2), axis=-1)
    start = np.concatenate([np.zeros((density.shape[0], 1)), cum[:, :-1]], axis=-1)
    target = xi * cum[:, -1:]

    def cdf(x: FloatArray) -> FloatArray:
        p = np.clip(np.floor(x / width).astype(np.intp), 0, panels - 1)
        s = x / width - p
        # Integrals over [0, s] of the quadratic Lagrange basis at s = 0, 1/2, 1.
        i0 = s * (1.0 + s * (-1.5 + s * (2.0 / 3.0)))
        i1 = s * s * (2.0 - s * (4.0 / 3.0))
        i2 = s * s * (-0.5 + s * (2.0 / 3.0))

        def pick(arr: FloatArray) -> FloatArray:
            return np.take_along_axis(arr, p, axis=-1)

        return pick(start) + width * (pick(d0) * i0 + pick(d1) * i1 + pick(d2) * i2)

    lo = np.zeros(target.shape)
    hi = np.full(target.shape, float(length))
    for _ in range(BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        below = cdf(mid) < target
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return 0.5 * (lo + hi)


# -- the four surfaces of the friction paper's Fig. 5 ---------------------------------------
# Building blocks, each with its derivative, so that the four surfaces carry exact f_u, f_theta.


def _logistic(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """σ(x) = 1 / (1 + e^-x) and σ'(x) = σ (1 - σ)."""
    s = 0.5 * (1.0 + np.tanh(0.5 * x))
    return s, s * (1.0 - s)


def _bump(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    """exp(-x^2) and its derivative."""
    g = np.exp(-x * x)
    return g, -2.0 * x * g


def _superellipse(phi: FloatArray, p: int, ax: float, ay: float) -> tuple[FloatArray, FloatArray]:
    """Polar radius ρ(φ) = ((cos φ / ax)^p + (sin φ / ay)^p)^(-1/p) of |x/ax|^p + |y/ay|^p = 1.

    p is even, so no absolute values appear and ρ is analytic (the sum is >= 2^(1 - p/2) /
    max(ax, ay)^p > 0): a rounded rectangle without kinks.
    """
    cos, sin = np.cos(phi), np.sin(phi)
    c, s = cos / ax, sin / ay
    c_p1, s_p1 = _ipow(c, p - 1), _ipow(s, p - 1)
    q = c_p1 * c + s_p1 * s
    dq = p * (s_p1 * cos / ay - c_p1 * sin / ax)
    r = q ** (-1.0 / p)
    return r, -r * dq / (p * q)


def _ipow(x: FloatArray, n: int) -> FloatArray:
    """x**n for an integer n >= 1 by repeated squaring (numpy's float pow is ~10x slower)."""
    result, base = None, x
    while n:
        if n & 1:
            result = base if result is None else result * base
        n >>= 1
        if n:
            base = base * base
    return result


def _revolution(parts, a: float, b: float, name: str) -> Surface:
    """A surface of revolution from ``parts(u) -> (f, f_u)``, independent of theta."""
    def derivatives(u, t):
        r, dr = parts(u)
        return r + 0.0 * t, dr + 0.0 * t, np.zeros(np.broadcast(u, t).shape)

    return Surface(
        lambda u, t: parts(u)[0] + 0.0 * t,
        a,
        b,
        f_u=lambda u, t: parts(u)[1] + 0.0 * t,
        f_theta=lambda u, t: np.zeros(np.broadcast(u, t).shape),
        derivatives=derivatives,
        name=name,
    )


def bottle() -> Surface:
    """S1, the wine bottle of Fig. 5 (top left): a surface of revolution, open at both ends.

    f(u) = r_n + (r_b - r_n) σ((u_s - u) / w) + L exp(-((1 - u) / w_l)^2),  a = -0.8, b = 0.8,

    with σ the logistic function, body radius r_b = 0.4, neck radius r_n = 0.085, shoulder at
    u_s = 0.55 of width w = 0.045, and a lip L = 0.022, w_l = 0.03 at the mouth u = 1.
    """
    rb, rn, us, w, lip, wl = 0.4, 0.085, 0.55, 0.045, 0.022, 0.03

    def parts(u):
        s, ds = _logistic((us - u) / w)
        g, dg = _bump((1.0 - u) / wl)
        return rn + (rb - rn) * s + lip * g, -(rb - rn) * ds / w - lip * dg / wl

    return _revolution(parts, -0.8, 0.8, "bottle")


def jar() -> Surface:
    """S3, the jar with a lip of Fig. 5 (top right): a surface of revolution with a bottom cap.

    f(u) = (h + (1 - h) tanh(u / w_0)) (r_n + (r_b - r_n) σ((u_s - u) / w))
           + L exp(-((u - u_l) / w_l)^2),  a = -0.75, b = 0.78,

    with body radius r_b = 0.42, neck radius r_n = 0.3, shoulder u_s = 0.86, w = 0.025, lip
    L = 0.05 at u_l = 0.975, w_l = 0.018.  The tanh factor closes the bottom (u = 0) to the
    radius h r_b = 0.05 (h = 0.12, w_0 = 0.03): the small hole at the bottom centre of the
    render; the top stays open.
    """
    rb, rn, us, w, lip, ul, wl, h, w0 = 0.42, 0.3, 0.86, 0.025, 0.05, 0.975, 0.018, 0.12, 0.03

    def parts(u):
        s, ds = _logistic((us - u) / w)
        body, dbody = rn + (rb - rn) * s, -(rb - rn) * ds / w
        th = np.tanh(u / w0)
        cap, dcap = h + (1.0 - h) * th, (1.0 - h) * (1.0 - th * th) / w0
        g, dg = _bump((u - ul) / wl)
        return cap * body + lip * g, dcap * body + cap * dbody + lip * dg / wl

    return _revolution(parts, -0.75, 0.78, "jar")


def box() -> Surface:
    """S5, the flat rounded box of Fig. 5 (bottom left), closed by caps with a small hole.

    f(u, θ) = ρ(θ) (h + (1 - h)(1 - (2u - 1)^(2k))),  a = -0.17, b = 0.17,
    ρ(θ) = ((cos θ / 0.78)^8 + (sin θ / 0.55)^8)^(-1/8),

    a rounded rectangle (superellipse, exponent 8) of half-sides 0.78 x 0.55.  The profile
    factor (k = 8, h = 0.06) is ~1 along the sides and falls steeply to h at both ends: nearly
    flat caps with rounded edges and a hole of radius 0.06 ρ at each cap centre.
    """
    p, ax, ay, k, h = 8, 0.78, 0.55, 8, 0.06

    def profile(u):
        t = 2.0 * u - 1.0
        t_odd = _ipow(t, 2 * k - 1)
        return h + (1.0 - h) * (1.0 - t_odd * t), -(1.0 - h) * 4 * k * t_odd

    return Surface(
        lambda u, t: _superellipse(t, p, ax, ay)[0] * profile(u)[0],
        -0.17,
        0.17,
        f_u=lambda u, t: _superellipse(t, p, ax, ay)[0] * profile(u)[1],
        f_theta=lambda u, t: _superellipse(t, p, ax, ay)[1] * profile(u)[0],
        derivatives=lambda u, t: _products(_superellipse(t, p, ax, ay), profile(u)),
        name="box",
    )


def _products(radial, profile):
    """(f, f_u, f_theta) of f = rho(theta) g(u) from (rho, rho') and (g, g')."""
    (r, dr), (g, dg) = radial, profile
    return r * g, r * dg, dr * g


def twisted_tube() -> Surface:
    """S7, the tapered twisted square tube of Fig. 5 (bottom right), open at both ends.

    f(u, θ) = s(u) ρ(θ - τ u),  s(u) = s_0 + (s_1 - s_0) u,  a = -0.6, b = 0.6,
    ρ(φ) = (cos^8 φ + sin^8 φ)^(-1/8),

    a rounded square (superellipse, exponent 8) of half-side s(u) tapering from s_0 = 0.5 at
    the bottom to s_1 = 0.33 at the top, twisted by τ = π/3 along its height.
    """
    p, s0, s1, tau = 8, 0.5, 0.33, np.pi / 3.0

    def f(u, t):
        return (s0 + (s1 - s0) * u) * _superellipse(t - tau * u, p, 1.0, 1.0)[0]

    def f_u(u, t):
        r, dr = _superellipse(t - tau * u, p, 1.0, 1.0)
        return (s1 - s0) * r - tau * (s0 + (s1 - s0) * u) * dr

    def f_theta(u, t):
        return (s0 + (s1 - s0) * u) * _superellipse(t - tau * u, p, 1.0, 1.0)[1]

    def derivatives(u, t):
        r, dr = _superellipse(t - tau * u, p, 1.0, 1.0)
        scale = s0 + (s1 - s0) * u
        return scale * r, (s1 - s0) * r - tau * scale * dr, scale * dr

    return Surface(f, -0.6, 0.6, f_u=f_u, f_theta=f_theta, derivatives=derivatives,
                   name="twisted_tube")


SURFACES: dict[str, Surface] = {
    "bottle": bottle(),
    "jar": jar(),
    "box": box(),
    "twisted_tube": twisted_tube(),
}
"""The four objects of the friction paper's Fig. 5 by name (S1, S3, S5, S7 of the moduli
paper's Fig. 2), in the figure's order: top left, top right, bottom left, bottom right."""


# -- triples of sampled contacts (Sec. III-B, IV-C) -----------------------------------------
def all_triples(l: int) -> npt.NDArray[np.intp]:
    """All index triples i < j < k of range(l) in lexicographic order (Sec. III-B).

    Parameters
    ----------
    l : int
        Number of contacts, >= 0.

    Returns
    -------
    (C(l, 3), 3) int
        161 700 rows for l = 100.
    """
    try:
        l = operator.index(l)
    except TypeError:
        raise ValueError(f"l must be an integer, got {l!r}") from None
    if l < 0:
        raise ValueError(f"l must be >= 0, got {l}")
    total = math.comb(l, 3)
    flat = np.fromiter(
        itertools.chain.from_iterable(itertools.combinations(range(l), 3)), dtype=np.intp, count=3 * total
    )
    return flat.reshape(total, 3)


def triple_grasps(
    points: npt.ArrayLike,
    normals: npt.ArrayLike,
    tangents: npt.ArrayLike | None,
    triples: npt.ArrayLike,
) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """Gather per-contact arrays into batches of three-contact grasps.

    The outputs are the ``(N, m, 3)`` batch inputs of ``fgrasp.quality(contacts, normals, mu,
    center=surface.center_of_mass, tangents=tangents)``.

    Parameters
    ----------
    points : (l, 3) float
        Contact points.
    normals : (l, 3) float
        Inward unit normals.
    tangents : (l, 3) float or None
        Cone starting tangents (``Surface.cone_tangent``), or None.
    triples : (T, 3) int
        Indices into the l contacts, e.g. ``all_triples(l)``.

    Returns
    -------
    contacts, normals, tangents : (T, 3, 3) float
        ``tangents`` is None when None was given.
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must have shape (l, 3), got shape {pts.shape}")
    arrays = {"points": pts}
    for label, value in (("normals", normals), ("tangents", tangents)):
        if value is None and label == "tangents":
            continue
        arr = np.asarray(value, dtype=float)
        if arr.shape != pts.shape:
            raise ValueError(f"{label} must have shape {pts.shape} like points, got shape {arr.shape}")
        arrays[label] = arr
    idx = np.asarray(triples)
    if idx.ndim != 2 or idx.shape[1] != 3:
        raise ValueError(f"triples must have shape (T, 3), got shape {idx.shape}")
    if idx.size and not np.issubdtype(idx.dtype, np.integer):
        raise ValueError(f"triples must be integers, got dtype {idx.dtype}")
    if idx.size and (idx.min() < 0 or idx.max() >= pts.shape[0]):
        raise ValueError(f"triples must index range({pts.shape[0]}), got values in [{idx.min()}, {idx.max()}]")
    idx = idx.astype(np.intp, copy=False)
    out = {label: arr[idx] for label, arr in arrays.items()}
    return out["points"], out["normals"], out.get("tangents")


@dataclasses.dataclass(frozen=True)
class TripleEvaluation:
    """``Q_mu`` and ``S^n_{a,b}`` of all contact triples of a sampled surface (Sec. IV-C).

    Attributes
    ----------
    uv : (l, 2) float
        Parameters of the l sampled contacts.
    points, normals, tangents : (l, 3) float
        Contact points, inward unit normals and cone starting tangents (``cone_tangent``).
    center : (3,) float
        The surface's ``center_of_mass``, used as z.
    triples : (T, 3) int
        ``all_triples(l)``: row t is the grasp of contacts ``triples[t]``.
    mu : float or (K,) float
        The friction value(s) of ``q``, as passed.
    q : (T,) or (T, K) float
        ``Q_mu`` per triple (``(T, K)`` when ``mu`` was a sequence).
    s : (T,) float or None
        ``S^n_{a,b}`` per triple; None when not requested.
    """

    uv: FloatArray
    points: FloatArray
    normals: FloatArray
    tangents: FloatArray
    center: FloatArray
    triples: npt.NDArray[np.intp]
    mu: float | tuple[float, ...]
    q: FloatArray
    s: FloatArray | None

    @property
    def phi(self) -> FloatArray:
        """``Phi = Q_mu / S`` per triple with the convention of ``fgrasp.phi`` (0 where Q = S = 0,
        inf where S = 0 < Q); needs a scalar ``mu`` and ``s``."""
        if self.s is None or self.q.ndim != 1:
            raise ValueError("phi needs one friction value and the sensitivities (with_sensitivity=True)")
        s_pos = self.s > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(s_pos, self.q / np.where(s_pos, self.s, 1.0), np.where(self.q > 0, np.inf, 0.0))


def evaluate_triples(
    surface: Surface,
    count: int = 100,
    *,
    seed: int | np.random.Generator | None = 0,
    mu: float | npt.ArrayLike = 0.6,
    a: float = 0.2,
    b: float = 1.0,
    n: int = 20,
    with_sensitivity: bool = True,
    chunk: int = 20_000,
    method: str = "auto",
    threads: int | None = None,
    progress: Callable[[Any], Any] | None = None,
) -> TripleEvaluation:
    """Sample ``count`` contacts on a surface and evaluate ``Q_mu`` and ``S`` of all C(count, 3)
    three-contact grasps (friction paper Sec. III-B, IV-C, Fig. 6: 161 700 triples for 100).

    The contacts come from ``surface.sample(count, seed)``; each grasp is
    ``(c_i, c_j, c_k, n_i, n_j, n_k, z)`` with ``z = surface.center_of_mass`` and cone edges
    starting from ``surface.cone_tangent``.  The triples of ``all_triples(count)`` are streamed
    through the C++ core in blocks of ``chunk``: each block is gathered into ``(chunk, 3, 3)``
    arrays by numpy indexing (``triple_grasps``) and evaluated by one batch call of
    ``fgrasp.quality`` and one of ``fgrasp.sensitivity`` (bisection algorithm), so memory stays
    bounded and no Python code runs per grasp.  Results do not depend on ``chunk`` or
    ``threads``.

    Parameters
    ----------
    surface : Surface
    count : int
        Number of sampled contacts l, >= 3.
    seed : int, numpy.random.Generator or None
        Seed of ``surface.sample``.
    mu : float or (K,) float
        Friction value(s) of ``Q``; default 0.6 (the paper's Q_0.6).
    a, b, n : float, float, int
        Parameters of ``S^n_{a,b}``; default the paper's 0.2, 1.0, 20.
    with_sensitivity : bool
        Compute ``S`` (the expensive part: about log2(n) + 3 quality evaluations per grasp).
    chunk : int
        Triples per core call, >= 1.
    method, threads
        Passed to ``fgrasp.quality`` / ``fgrasp.sensitivity``.
    progress : callable, optional
        Wraps the iterable of block start indices, e.g. ``tqdm`` or
        ``lambda it: ctx.progress(it, desc="...")``; it must yield the same items.

    Returns
    -------
    TripleEvaluation
    """
    import fgrasp  # the compiled core, only here (see the module docstring)

    if not isinstance(surface, Surface):
        raise ValueError(f"surface must be a fgrasp.surfaces.Surface, got {type(surface).__name__}")
    count = _positive_int(count, "count")
    if count < 3:
        raise ValueError(f"count must be >= 3 (a grasp has three contacts), got {count}")
    chunk = _positive_int(chunk, "chunk")
    mus = np.asarray(mu, dtype=float)
    if mus.ndim > 1:
        raise ValueError(f"mu must be a float or a 1-D sequence, got shape {mus.shape}")
    mu_out: float | tuple[float, ...] = float(mus) if mus.ndim == 0 else tuple(float(x) for x in mus)

    uv, points, normals = surface.sample(count, seed)
    tangents = surface.cone_tangent(uv)
    center = surface.center_of_mass
    triples = all_triples(count)
    total = len(triples)
    q = np.empty((total,) if mus.ndim == 0 else (total, len(mus)))
    s = np.empty(total) if with_sensitivity else None
    common = dict(center=center, method=method, threads=threads)
    starts: Any = range(0, total, chunk)
    if progress is not None:
        starts = progress(starts)
    for start in starts:
        stop = min(start + chunk, total)
        c, nn, tt = triple_grasps(points, normals, tangents, triples[start:stop])
        q[start:stop] = fgrasp.quality(c, nn, mu, tangents=tt, **common)
        if s is not None:
            s[start:stop] = fgrasp.sensitivity(c, nn, a, b, n, tangents=tt, **common)
    return TripleEvaluation(uv, points, normals, tangents, center, triples, mu_out, q, s)
