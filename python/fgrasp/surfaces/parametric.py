"""Parametric surfaces with cylindrical coordinates ("Grasp Moduli Spaces", Sec. IV).

    S_{f,a,b} = {(f(u, θ) cos θ, f(u, θ) sin θ, (1 - u) a + u b) : u ∈ [0, 1], θ ∈ S^1}

with a smooth radius function ``f > 0``. Parameters are arrays ``(..., 2)`` of ``(u, theta)``.
The geometry is pure numpy, so that a user defines a surface from a Python ``f(u, theta)``
alone. `Surface` implements the contact-surface protocol (`fgrasp.contact_surface`).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp.constants import FRAME_STEP, RADIUS_FD_STEP, SAMPLING_GRID
from fgrasp.surfaces.sampling import area_uniform_parameters

__all__ = ["Surface", "ParameterDomain", "PARAMETER_DOMAIN"]

RadiusFunction = Callable[[np.ndarray, np.ndarray], Any]
FloatArray = npt.NDArray[np.float64]

_TWO_PI = 2.0 * np.pi
# Quadrature of area and centre of mass: Gauss-Legendre panels in u, trapezoid in theta
# (spectrally accurate for the periodic integrand); within ~1e-8 of a 4x finer rule.
_COM_PANELS = 64
_COM_ORDER = 10
_COM_THETA = 720


def _split_uv(uv: npt.ArrayLike, name: str = "uv") -> tuple[FloatArray, FloatArray]:
    arr = v.real_array(uv, name, finite=True)
    if arr.ndim < 1 or arr.shape[-1] != 2:
        raise v.fail(name, "shape (..., 2) of (u, theta)", arr)
    return arr[..., 0], arr[..., 1]


def _call(fn: RadiusFunction, u: FloatArray, theta: FloatArray, name: str) -> FloatArray:
    try:
        out = np.asarray(fn(u, theta), dtype=float)
    except Exception as e:  # a user function: name it, keep the original as the cause
        raise ValueError(f"{name}: the function raised {type(e).__name__}: {e}") from e
    try:
        return np.broadcast_to(out, u.shape)
    except ValueError:
        raise v.fail(f"{name}(u, theta)", f"an array broadcastable to {u.shape}", out) from None


def _central_difference(fn: RadiusFunction, u, theta, h: float, axis: int, name: str):
    """4th-order central difference (-f(x+2h) + 8f(x+h) - 8f(x-h) + f(x-2h)) / 12h."""

    def at(k: float) -> FloatArray:
        if axis == 0:
            return _call(fn, u + k * h, theta, name)
        return _call(fn, u, theta + k * h, name)

    return (-at(2.0) + 8.0 * at(1.0) - 8.0 * at(-1.0) + at(-2.0)) / (12.0 * h)


class ParameterDomain:
    """The coordinates ``(u, theta)`` of ``[0, 1] x S^1``: the coordinate half of the
    contact-surface protocol (`fgrasp.contact_surface`), shared by every `Surface`.

    Local tangent coordinates are the parameters themselves: a step ``(du, dtheta)`` moves a
    contact to ``(u + du, theta + dtheta)``, u clipped at the ends. `fgrasp.synthesis` uses this
    domain alone when an objective of ``(u, theta)`` comes without a surface.
    """

    coordinate_shape = (2,)

    def check_coordinates(self, uv: npt.ArrayLike, name: str = "uv") -> FloatArray:
        """``uv`` as floats with u in [0, 1] (θ is wrapped), or ValueError naming ``name``."""
        arr = v.real_array(uv, name, finite=True)
        if arr.ndim < 1 or arr.shape[-1] != 2:
            raise v.fail(name, "shape (..., 2) of (u, theta)", arr)
        u = arr[..., 0]
        if u.size and (u.min() < 0.0 or u.max() > 1.0):
            raise v.fail(name, "u in [0, 1]", f"values in [{u.min()}, {u.max()}]")
        return self.canonical(arr)

    @staticmethod
    def wrap(uv: npt.ArrayLike) -> FloatArray:
        """Parameters mapped into the domain: θ modulo 2π into [0, 2π), u clipped to [0, 1].

        θ is periodic, so wrapping does not move the point; a step past an end of u is clipped
        onto that end. Returns a new ``(..., 2)`` array.
        """
        arr = v.real_array(uv, "uv", finite=True)
        if arr.ndim < 1 or arr.shape[-1] != 2:
            raise v.fail("uv", "shape (..., 2) of (u, theta)", arr)
        return ParameterDomain.canonical(arr)

    @staticmethod
    def canonical(uv: np.ndarray) -> FloatArray:
        """`wrap` without the checks: the protocol's canonical coordinates."""
        out = np.empty_like(uv, dtype=float)
        out[..., 0] = np.clip(uv[..., 0], 0.0, 1.0)
        th = np.mod(uv[..., 1], _TWO_PI)
        out[..., 1] = np.where(th >= _TWO_PI, 0.0, th)
        return out

    def displace(
        self, uv: np.ndarray, step: np.ndarray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``uv + step`` with u clipped into [0, 1] (θ is left unwrapped: the surface is periodic).

        Local tangent coordinates are the parameters themselves. Returns the new parameters, the
        step taken (shorter in u at an end) and whether u was clipped.
        """
        moved = uv + step
        stopped = np.zeros(moved.shape, dtype=bool)
        stopped[..., 0] = (moved[..., 0] > 1.0) | (moved[..., 0] < 0.0)
        moved[..., 0] = np.clip(moved[..., 0], 0.0, 1.0)
        return moved, moved - uv, stopped

    def constrain(self, uv: np.ndarray, direction: np.ndarray) -> FloatArray:
        """``direction`` without the u components that push u out of [0, 1] at an end."""
        out = np.array(direction, dtype=float)
        u, du = uv[..., 0], out[..., 0]
        du[((u <= 0.0) & (du < 0.0)) | ((u >= 1.0) & (du > 0.0))] = 0.0
        return out


PARAMETER_DOMAIN = ParameterDomain()


@dataclasses.dataclass(frozen=True, eq=False)
class Surface(ParameterDomain):
    """A surface S_{f,a,b} with cylindrical coordinates ("Grasp Moduli Spaces", Sec. IV).

    c(u, θ) = (f(u, θ) cos θ, f(u, θ) sin θ, (1 - u) a + u b),  u ∈ [0, 1], θ ∈ [0, 2π).

    Parameters
    ----------
    f : callable
        Radius function ``f(u, theta) -> array``, vectorised over numpy arrays of equal shape
        (a result broadcastable to that shape is accepted). Smooth, finite and > 0,
        2π-periodic in theta, defined on a neighbourhood of u ∈ [0, 1] (finite differences
        evaluate it at u ± 2 ``fd_step``).
    a, b : float
        Heights of the ends u = 0 and u = 1; ``a != b``.
    f_u, f_theta : callable, optional
        Partial derivatives of ``f``, same calling convention; by default a 4th-order central
        difference with step ``fd_step``.
    derivatives : callable, optional
        ``derivatives(u, theta) -> (f, f_u, f_theta)`` in one call, for radius functions whose
        derivatives share most of their terms; used instead of ``f_u`` and ``f_theta``.
    second_derivatives : callable, optional
        ``second_derivatives(u, theta) -> (f_uu, f_u_theta, f_theta_theta)``: with it, the
        normals' and cone tangents' derivatives (`frame_derivatives`, used by the exact
        gradients of synthesis) are exact; without it, central differences of the frame.
    name : str
        Label used in plots and ``SURFACES``.
    fd_step : float
        Step of the central difference, default ``RADIUS_FD_STEP`` = 1e-4.

    Notes
    -----
    The radial component of t_u × t_θ is -(b - a) f, so for b > a the normal t_u × t_θ /
    |t_u × t_θ| points inward; for b < a it is flipped, so ``normal`` is always inward.
    """

    f: RadiusFunction
    a: float = -0.5
    b: float = 0.5
    _: dataclasses.KW_ONLY
    f_u: RadiusFunction | None = None
    f_theta: RadiusFunction | None = None
    derivatives: Callable[[FloatArray, FloatArray], tuple] | None = None
    second_derivatives: Callable[[FloatArray, FloatArray], tuple] | None = None
    name: str = "surface"
    fd_step: float = RADIUS_FD_STEP

    def __post_init__(self) -> None:
        v.function(self.f, "f")
        for label in ("f_u", "f_theta", "derivatives", "second_derivatives"):
            if getattr(self, label) is not None:
                v.function(getattr(self, label), label)
        for label in ("a", "b"):
            object.__setattr__(self, label, v.real(getattr(self, label), label))
        object.__setattr__(self, "fd_step", v.positive(self.fd_step, "fd_step"))
        if self.a == self.b:
            raise v.fail("b", f"a height other than a = {self.a:g} (a flat surface)", self.b)
        if not isinstance(self.name, str):
            raise v.fail("name", "a str", type(self.name).__name__)
        # Reject a non-positive or non-finite f early, on a coarse grid of the domain.
        u, th = np.meshgrid(np.linspace(0.0, 1.0, 33), np.linspace(0.0, _TWO_PI, 65), indexing="ij")
        values = _call(self.f, u, th, "f")
        if not np.all(np.isfinite(values)) or not np.all(values > 0.0):
            raise ValueError(
                "f: expected finite values > 0 on [0, 1] x [0, 2 pi] (checked on a 33 x 65 grid)"
            )

    # -- local geometry -------------------------------------------------------------------------
    def radius(self, uv: npt.ArrayLike) -> FloatArray:
        """f(u, θ), ``(...)`` for ``uv`` of shape ``(..., 2)``."""
        u, th = _split_uv(uv)
        return np.array(_call(self.f, u, th, "f"))

    def _derivatives(self, u: FloatArray, th: FloatArray) -> tuple[FloatArray, ...]:
        if self.derivatives is not None:
            try:
                parts = self.derivatives(u, th)
            except Exception as e:
                raise ValueError(f"derivatives: the function raised {type(e).__name__}: {e}") from e
            if not isinstance(parts, tuple) or len(parts) != 3:
                raise v.fail("derivatives", "a tuple (f, f_u, f_theta)", type(parts).__name__)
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
        """Surface point c(u, θ), ``(..., 3)``; ``uv`` is not wrapped (see `wrap`)."""
        u, th = _split_uv(uv)
        f = _call(self.f, u, th, "f")
        return np.stack([f * np.cos(th), f * np.sin(th), self.a + u * (self.b - self.a)], axis=-1)

    def tangents(self, uv: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """The partial derivatives t_u = ∂c/∂u and t_θ = ∂c/∂θ, each ``(..., 3)``."""
        _, t_u, t_th = self._frame(uv)
        return t_u, t_th

    def normal(self, uv: npt.ArrayLike) -> FloatArray:
        """Inward unit normal sign(b - a) t_u × t_θ / |t_u × t_θ|, ``(..., 3)``."""
        _, t_u, t_th = self._frame(uv)
        return self._inward_normal(t_u, t_th)

    def _inward_normal(self, t_u: FloatArray, t_th: FloatArray) -> FloatArray:
        n = np.cross(t_u, t_th)
        n *= np.sign(self.b - self.a) / np.linalg.norm(n, axis=-1, keepdims=True)
        return n

    def contact_frame(self, uv: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``point(uv)``, ``normal(uv)`` and ``cone_tangent(uv)`` from one evaluation of f.

        What a grasp at ``uv`` needs: the contacts, normals and ``tangents=`` of
        ``fgrasp.quality``. Each ``(..., 3)``.
        """
        point, t_u, t_th = self._frame(uv)
        n = self._inward_normal(t_u, t_th)
        return point, n, self._unit_tangent(t_th, n)

    def frame_derivatives(self, uv: npt.ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Derivatives of `contact_frame` along ``(u, θ)``, each ``(..., 2, 3)``.

        The points' are exact, ``(t_u, t_θ)``. With ``second_derivatives`` (the built-in
        surfaces have them) the normals' and cone tangents' are exact too, from the second
        derivatives of c (``docs/algorithms/gradients.md``); otherwise they are central
        differences (step ``FRAME_STEP`` = 1e-5) of the frame built from the radius function's
        first derivatives, off by up to about 1e-6 of the largest derivative where the surface
        bends sharply (the jar's lip) and far less elsewhere.
        """
        uv = np.asarray(uv, dtype=float)
        if self.second_derivatives is not None:
            return self._exact_frame(uv)[1]
        _, t_u, t_th = self._frame(uv)
        d_points = np.stack([t_u, t_th], axis=-2)
        d_normals = np.empty_like(d_points)
        d_tangents = np.empty_like(d_points)
        for k in range(2):
            step = np.zeros(2)
            step[k] = FRAME_STEP
            _, n_plus, t_plus = self.contact_frame(uv + step)
            _, n_minus, t_minus = self.contact_frame(uv - step)
            d_normals[..., k, :] = (n_plus - n_minus) / (2.0 * FRAME_STEP)
            d_tangents[..., k, :] = (t_plus - t_minus) / (2.0 * FRAME_STEP)
        return d_points, d_normals, d_tangents

    def frame_and_derivatives(self, uv: npt.ArrayLike) -> tuple[tuple, tuple]:
        """`contact_frame` and `frame_derivatives` together: ``((points, normals, tangents),
        (d_points, d_normals, d_tangents))``, the same arrays as the two calls, from one
        evaluation of the radius function's derivatives (what the exact gradients of synthesis
        need at every step)."""
        uv = np.asarray(uv, dtype=float)
        if self.second_derivatives is None:
            return self.contact_frame(uv), self.frame_derivatives(uv)
        return self._exact_frame(uv)

    def _exact_frame(self, uv: FloatArray) -> tuple[tuple, tuple]:
        """The frame and its derivatives from the second derivatives of c: with N = t_u × t_θ
        and n = ±N / |N|, dn = ±(dN - N̂ <N̂, dN>) / |N|, dN = dt_u × t_θ + t_u × dt_θ; with
        r = t_θ - <t_θ, n> n and t = r / |r|, dt = (dr - t <t, dr>) / |r|. The frame itself is
        rounded as `contact_frame` rounds it."""
        u, th = _split_uv(uv)
        f, fu, ft = self._derivatives(u, th)
        fuu, fut, ftt = self._second(u, th)
        c, s = np.cos(th), np.sin(th)
        zero = np.zeros_like(f)
        h = self.b - self.a
        point = np.stack([f * c, f * s, self.a + u * h], axis=-1)
        t_u = np.stack([fu * c, fu * s, np.full_like(f, h)], axis=-1)
        t_th = np.stack([ft * c - f * s, ft * s + f * c, zero], axis=-1)
        # d/du and d/dθ of t_u and t_θ (∂_θ t_u = ∂_u t_θ).
        t_uu = np.stack([fuu * c, fuu * s, zero], axis=-1)
        t_ut = np.stack([fut * c - fu * s, fut * s + fu * c, zero], axis=-1)
        t_tt = np.stack([(ftt - f) * c - 2.0 * ft * s, (ftt - f) * s + 2.0 * ft * c, zero], axis=-1)
        big_n = np.cross(t_u, t_th)
        length = np.linalg.norm(big_n, axis=-1, keepdims=True)
        frame_normal = big_n * (np.sign(h) / length)  # as _inward_normal
        frame = (point, frame_normal, self._unit_tangent(t_th, frame_normal))
        unit = big_n / length
        n = unit * np.sign(h)
        r = t_th - np.sum(t_th * n, axis=-1, keepdims=True) * n
        r_len = np.linalg.norm(r, axis=-1, keepdims=True)
        t = r / r_len
        d_normals, d_tangents = [], []
        for dt_u, dt_th in ((t_uu, t_ut), (t_ut, t_tt)):
            d_big = np.cross(dt_u, t_th) + np.cross(t_u, dt_th)
            dn = (d_big - unit * np.sum(unit * d_big, axis=-1, keepdims=True)) / length
            dn *= np.sign(h)
            along = np.sum(t_th * n, axis=-1, keepdims=True)
            d_along = (
                np.sum(dt_th * n, axis=-1, keepdims=True) + np.sum(t_th * dn, axis=-1)[..., None]
            )
            dr = dt_th - d_along * n - along * dn
            d_tangents.append((dr - t * np.sum(t * dr, axis=-1, keepdims=True)) / r_len)
            d_normals.append(dn)
        derivatives = (
            np.stack([t_u, t_th], axis=-2),
            np.stack(d_normals, axis=-2),
            np.stack(d_tangents, axis=-2),
        )
        return frame, derivatives

    def _second(self, u: FloatArray, th: FloatArray) -> tuple[FloatArray, ...]:
        try:
            parts = self.second_derivatives(u, th)
        except Exception as e:
            name = type(e).__name__
            raise ValueError(f"second_derivatives: the function raised {name}: {e}") from e
        if not isinstance(parts, tuple) or len(parts) != 3:
            raise v.fail(
                "second_derivatives",
                "a tuple (f_uu, f_u_theta, f_theta_theta)",
                type(parts).__name__,
            )
        shape = np.broadcast(u, th).shape
        return tuple(np.broadcast_to(np.asarray(p, dtype=float), shape) for p in parts)

    def area_element(self, uv: npt.ArrayLike) -> FloatArray:
        """|t_u × t_θ|, so that dA = area_element du dθ; ``(...)``."""
        _, t_u, t_th = self._frame(uv)
        return np.linalg.norm(np.cross(t_u, t_th), axis=-1)

    def cone_tangent(self, uv: npt.ArrayLike) -> FloatArray:
        """Unit tangent t_θ / |t_θ| from which the friction-cone edges start, ``(..., 3)``.

        Pass it as ``tangents=`` to ``fgrasp.quality``: t_θ is smooth in (u, θ) and never
        vanishes (|t_θ| >= f > 0), so Q varies smoothly along the surface, where a tangent
        chosen from the normal alone would jump (``docs/algorithms/surfaces.md``).
        """
        _, t_u, t_th = self._frame(uv)
        return self._unit_tangent(t_th, self._inward_normal(t_u, t_th))

    @staticmethod
    def _unit_tangent(t_th: FloatArray, n: FloatArray) -> FloatArray:
        # t_θ is tangent by construction; the projection only removes rounding.
        t = t_th - np.sum(t_th * n, axis=-1, keepdims=True) * n
        return t / np.linalg.norm(t, axis=-1, keepdims=True)

    # -- the contact-surface protocol (coordinates: ParameterDomain) ----------------------------
    def sample_coordinates(self, count: int, seed=None) -> FloatArray:
        """``sample(count, seed)[0]``: area-uniform parameters ``(count, 2)``."""
        return self.sample(count, seed)[0]

    # -- global quantities ----------------------------------------------------------------------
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
        """Surface area ∫∫ |t_u × t_θ| du dθ (the quadrature of ``center_of_mass``)."""
        return self._moments[0]

    @property
    def center_of_mass(self) -> FloatArray:
        """The shell's area-weighted centroid ∫ c dA / ∫ dA, ``(3,)`` ("Grasp Moduli Spaces").

        Composite Gauss-Legendre in u (64 panels x 10 nodes) times the trapezoid rule in θ
        (720 nodes); computed once and cached.
        """
        return self._moments[1].copy()

    # -- sampling -------------------------------------------------------------------------------
    def sample(
        self,
        count: int,
        seed: int | np.random.Generator | None = None,
        *,
        grid: int = SAMPLING_GRID,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Area-uniform stratified contact samples (Arvo's method, as in "Grasp Moduli Spaces").

        The density of (u, θ) is ``area_element / area``; `fgrasp.surfaces.sampling` gives the
        construction (strata, marginal and conditional CDFs by Simpson's rule, bisection).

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
        points, normals : (count, 3) float
            Contact points and inward unit normals.
        """
        uv = self.wrap(area_uniform_parameters(self.area_element, count, seed, grid))
        point, t_u, t_th = self._frame(uv)
        return uv, point, self._inward_normal(t_u, t_th)

    def tessellate(self, nu: int = 64, ntheta: int = 128) -> tuple[FloatArray, np.ndarray]:
        """A triangle mesh of the surface: ``(vertices (V, 3), faces (F, 3))``.

        The points of an ``(nu + 1) x ntheta`` grid of equal steps in u and theta, each cell
        cut into two triangles; the ends u = 0 and u = 1 stay open, as the surface is. The faces
        turn counter-clockwise seen from outside, so `fgrasp.Mesh` of them has the surface's
        inward normals. Pass the result to `fgrasp.Mesh`.
        """
        nu = v.integer(nu, "nu", 1, 2**15)
        ntheta = v.integer(ntheta, "ntheta", 3, 2**15)
        u, th = np.meshgrid(
            np.linspace(0.0, 1.0, nu + 1), np.arange(ntheta) * (_TWO_PI / ntheta), indexing="ij"
        )
        vertices = self.point(np.stack([u, th], axis=-1)).reshape(-1, 3)
        i, j = np.meshgrid(np.arange(nu), np.arange(ntheta), indexing="ij")
        a, b = i * ntheta + j, i * ntheta + (j + 1) % ntheta  # (u, theta), (u, theta + dtheta)
        c, d = a + ntheta, b + ntheta  # the same one step up in u
        # (a, c, d) turns like t_u x t_theta, the inward normal for b > a: reverse it.
        lower, upper = np.stack([a, d, c], -1), np.stack([a, b, d], -1)
        faces = np.concatenate([lower.reshape(-1, 3), upper.reshape(-1, 3)])
        if self.b < self.a:
            faces = faces[:, ::-1]
        return vertices, np.ascontiguousarray(faces, dtype=np.int64)

    def __repr__(self) -> str:
        return f"Surface(name={self.name!r}, a={self.a}, b={self.b})"
