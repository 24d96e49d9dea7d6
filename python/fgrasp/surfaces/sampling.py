"""Area-uniform stratified sampling of a parametrised surface (Arvo's method, as in "Grasp Moduli
Spaces", Pokorny, Hang, Kragic, RSS 2013).

The density of the parameters (u, θ) ∈ [0, 1] x [0, 2π) is A(u, θ) / area, A the area element:

1. Strata: k = ceil(sqrt(count)); the unit square is cut into k x k cells, one jittered point
   ((i + U1) / k, (j + U2) / k) per cell from ``numpy.random.default_rng(seed)``; ``count`` of the
   k^2 cells are kept, chosen without replacement and returned in random order.
2. Marginal in u: A is tabulated on a (2 grid + 1)^2 node grid (``grid`` Simpson panels per axis);
   m(u) = ∫ A dθ by composite Simpson; F(u) = ∫_0^u m is the exact integral of the piecewise
   quadratic through the m nodes; u = F^{-1}(ξ1 F(1)) by ``BISECTION_STEPS`` bisections.
3. Conditional in θ: at each sampled u, A(u, θ) at the 2 grid + 1 θ nodes gives G(θ | u) the same
   way, and θ = G^{-1}(ξ2 G(2π | u)).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from fgrasp import _validate as v
from fgrasp.constants import BISECTION_STEPS, MAX_GRID, SAMPLING_GRID

__all__ = ["area_uniform_parameters"]

_TWO_PI = 2.0 * np.pi
_SAMPLE_CHUNK = 4096  # samples per block when tabulating conditional CDFs (bounds memory)


def area_uniform_parameters(
    area_element: Callable[[np.ndarray], np.ndarray],
    count: int,
    seed: int | np.random.Generator | None = None,
    grid: int = SAMPLING_GRID,
) -> np.ndarray:
    """``count`` parameters ``(count, 2)`` distributed as ``area_element(uv) du dθ`` (see above).

    ``area_element`` maps ``(..., 2)`` parameters to ``(...)`` areas per unit parameter area.
    """
    count = v.count(count, "count", 1)
    grid = v.integer(grid, "grid", 1, MAX_GRID)
    rng = np.random.default_rng(seed)
    k = math.isqrt(count - 1) + 1  # ceil(sqrt(count))
    cells = rng.choice(k * k, size=count, replace=False)
    xi = (np.stack([cells // k, cells % k], axis=-1) + rng.random((count, 2))) / k

    nodes_u = np.linspace(0.0, 1.0, 2 * grid + 1)
    nodes_t = np.linspace(0.0, _TWO_PI, 2 * grid + 1)
    uu, tt = np.meshgrid(nodes_u, nodes_t, indexing="ij")
    table = area_element(np.stack([uu, tt], axis=-1))
    marginal = _simpson_total(table, _TWO_PI)  # (2 grid + 1,)
    u = _invert_cdf(marginal[None, :], 1.0, xi[None, :, 0])[0]

    theta = np.empty(count)
    for start in range(0, count, _SAMPLE_CHUNK):
        stop = min(start + _SAMPLE_CHUNK, count)
        uu, tt = np.meshgrid(u[start:stop], nodes_t, indexing="ij")
        rows = area_element(np.stack([uu, tt], axis=-1))  # (chunk, 2 grid + 1)
        theta[start:stop] = _invert_cdf(rows, _TWO_PI, xi[start:stop, 1:])[:, 0]
    return np.stack([u, theta], axis=-1)


def _simpson_total(values: np.ndarray, length: float) -> np.ndarray:
    """Composite Simpson over the last axis (2 P + 1 equispaced nodes on [0, length])."""
    panels = (values.shape[-1] - 1) // 2
    w = (length / panels) / 6.0
    return w * (values[..., :-1:2] + 4.0 * values[..., 1::2] + values[..., 2::2]).sum(axis=-1)


def _invert_cdf(density: np.ndarray, length: float, xi: np.ndarray) -> np.ndarray:
    """Invert the CDF of a piecewise-quadratic density by bisection.

    density : (R, 2 P + 1) node values on [0, length]; panel p spans nodes 2p, 2p+1, 2p+2 and the
    density on it is the quadratic through them (its integral over a panel is Simpson).
    xi : (R, n) targets in [0, 1]. Returns (R, n) x with CDF_r(x) = xi CDF_r(length), by
    ``BISECTION_STEPS`` halvings of [0, length].
    """
    panels = (density.shape[-1] - 1) // 2
    width = length / panels
    d0, d1, d2 = density[:, :-1:2], density[:, 1::2], density[:, 2::2]
    cum = np.cumsum(width / 6.0 * (d0 + 4.0 * d1 + d2), axis=-1)
    start = np.concatenate([np.zeros((density.shape[0], 1)), cum[:, :-1]], axis=-1)
    target = xi * cum[:, -1:]

    def cdf(x: np.ndarray) -> np.ndarray:
        p = np.clip(np.floor(x / width).astype(np.intp), 0, panels - 1)
        s = x / width - p
        # Integrals over [0, s] of the quadratic Lagrange basis at s = 0, 1/2, 1.
        i0 = s * (1.0 + s * (-1.5 + s * (2.0 / 3.0)))
        i1 = s * s * (2.0 - s * (4.0 / 3.0))
        i2 = s * s * (-0.5 + s * (2.0 / 3.0))

        def pick(arr: np.ndarray) -> np.ndarray:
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
