"""The four objects of the friction paper's Fig. 5 (S1, S3, S5, S7 of the moduli paper's Fig. 2).

Neither paper publishes the radius functions f, so these closed forms were chosen to look like
the renderings; each carries exact first and second derivatives. The report's Fig. 5 section
sets them beside the original renders.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from fgrasp.surfaces.parametric import Surface

__all__ = ["SURFACES", "bottle", "jar", "box", "twisted_tube"]

FloatArray = npt.NDArray[np.float64]

# Building blocks, each with its first and second derivatives, so that the four surfaces carry
# exact f_u, f_theta and the second derivatives the frame's derivatives need.


def _logistic(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """σ(x) = 1 / (1 + e^-x), σ' = σ (1 - σ) and σ'' = σ' (1 - 2 σ)."""
    s = 0.5 * (1.0 + np.tanh(0.5 * x))
    ds = s * (1.0 - s)
    return s, ds, ds * (1.0 - 2.0 * s)


def _bump(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """exp(-x^2) and its first two derivatives."""
    g = np.exp(-x * x)
    return g, -2.0 * x * g, (4.0 * x * x - 2.0) * g


def _superellipse(
    phi: FloatArray, p: int, ax: float, ay: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Polar radius ρ(φ) = ((cos φ / ax)^p + (sin φ / ay)^p)^(-1/p) of |x/ax|^p + |y/ay|^p = 1,
    with ρ' and ρ''.

    p is even, so no absolute values appear and ρ is analytic (the sum is >= 2^(1 - p/2) /
    max(ax, ay)^p > 0): a rounded rectangle without kinks. With q the sum, ρ = q^(-1/p) gives
    ρ' = -ρ q' / (p q) and ρ'' = -(ρ' q' + ρ q'' - ρ q'^2 / q) / (p q).
    """
    cos, sin = np.cos(phi), np.sin(phi)
    c, s = cos / ax, sin / ay
    c_p2, s_p2 = _ipow(c, p - 2), _ipow(s, p - 2)
    c_p1, s_p1 = c_p2 * c, s_p2 * s
    q = c_p1 * c + s_p1 * s
    dq = p * (s_p1 * cos / ay - c_p1 * sin / ax)
    ddq = p * ((p - 1) * (c_p2 * (sin / ax) ** 2 + s_p2 * (cos / ay) ** 2) - c_p1 * c - s_p1 * s)
    r = q ** (-1.0 / p)
    dr = -r * dq / (p * q)
    return r, dr, -(dr * dq + r * ddq - r * dq * dq / q) / (p * q)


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
    """A surface of revolution from ``parts(u) -> (f, f_u, f_uu)``, independent of theta."""

    def derivatives(u, t):
        r, dr, _ = parts(u)
        return r + 0.0 * t, dr + 0.0 * t, np.zeros(np.broadcast(u, t).shape)

    def second_derivatives(u, t):
        zero = np.zeros(np.broadcast(u, t).shape)
        return parts(u)[2] + zero, zero, zero

    return Surface(
        lambda u, t: parts(u)[0] + 0.0 * t,
        a,
        b,
        f_u=lambda u, t: parts(u)[1] + 0.0 * t,
        f_theta=lambda u, t: np.zeros(np.broadcast(u, t).shape),
        derivatives=derivatives,
        second_derivatives=second_derivatives,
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
        s, ds, dds = _logistic((us - u) / w)
        g, dg, ddg = _bump((1.0 - u) / wl)
        f = rn + (rb - rn) * s + lip * g
        return f, -(rb - rn) * ds / w - lip * dg / wl, (rb - rn) * dds / w**2 + lip * ddg / wl**2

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
        s, ds, dds = _logistic((us - u) / w)
        body, dbody, ddbody = rn + (rb - rn) * s, -(rb - rn) * ds / w, (rb - rn) * dds / w**2
        th = np.tanh(u / w0)
        cap, dcap = h + (1.0 - h) * th, (1.0 - h) * (1.0 - th * th) / w0
        ddcap = -2.0 * th * dcap / w0
        g, dg, ddg = _bump((u - ul) / wl)
        return (
            cap * body + lip * g,
            dcap * body + cap * dbody + lip * dg / wl,
            ddcap * body + 2.0 * dcap * dbody + cap * ddbody + lip * ddg / wl**2,
        )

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
        t_even = _ipow(t, 2 * k - 2)
        t_odd = t_even * t
        return (
            h + (1.0 - h) * (1.0 - t_odd * t),
            -(1.0 - h) * 4 * k * t_odd,
            -(1.0 - h) * 8 * k * (2 * k - 1) * t_even,
        )

    return Surface(
        lambda u, t: _superellipse(t, p, ax, ay)[0] * profile(u)[0],
        -0.17,
        0.17,
        f_u=lambda u, t: _superellipse(t, p, ax, ay)[0] * profile(u)[1],
        f_theta=lambda u, t: _superellipse(t, p, ax, ay)[1] * profile(u)[0],
        derivatives=lambda u, t: _products(_superellipse(t, p, ax, ay), profile(u)),
        second_derivatives=lambda u, t: _second_products(_superellipse(t, p, ax, ay), profile(u)),
        name="box",
    )


def _products(radial, profile):
    """(f, f_u, f_theta) of f = rho(theta) g(u) from (rho, rho', rho'') and (g, g', g'')."""
    (r, dr, _), (g, dg, _) = radial, profile
    return r * g, r * dg, dr * g


def _second_products(radial, profile):
    """(f_uu, f_u theta, f_theta theta) of f = rho(theta) g(u)."""
    (r, dr, ddr), (g, dg, ddg) = radial, profile
    return r * ddg, dr * dg, ddr * g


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
        r, dr, _ = _superellipse(t - tau * u, p, 1.0, 1.0)
        return (s1 - s0) * r - tau * (s0 + (s1 - s0) * u) * dr

    def f_theta(u, t):
        return (s0 + (s1 - s0) * u) * _superellipse(t - tau * u, p, 1.0, 1.0)[1]

    def derivatives(u, t):
        r, dr, _ = _superellipse(t - tau * u, p, 1.0, 1.0)
        scale = s0 + (s1 - s0) * u
        return scale * r, (s1 - s0) * r - tau * scale * dr, scale * dr

    def second_derivatives(u, t):
        # phi = theta - tau u: d/du = -tau d/dphi on rho, and s(u) is linear.
        _, dr, ddr = _superellipse(t - tau * u, p, 1.0, 1.0)
        scale, slope = s0 + (s1 - s0) * u, s1 - s0
        return (
            tau * tau * scale * ddr - 2.0 * tau * slope * dr,
            slope * dr - tau * scale * ddr,
            scale * ddr,
        )

    return Surface(
        f,
        -0.6,
        0.6,
        f_u=f_u,
        f_theta=f_theta,
        derivatives=derivatives,
        second_derivatives=second_derivatives,
        name="twisted_tube",
    )


SURFACES: dict[str, Surface] = {
    "bottle": bottle(),
    "jar": jar(),
    "box": box(),
    "twisted_tube": twisted_tube(),
}
"""The four objects of the friction paper's Fig. 5 by name (S1, S3, S5, S7 of the moduli
paper's Fig. 2), in the figure's order: top left, top right, bottom left, bottom right."""
