"""Generic random grasps from D(r) (paper Sec. III-B)."""

from __future__ import annotations

import numpy as np

from fgrasp import _core
from fgrasp._args import positive_float, threads_value

__all__ = ["sample_generic"]


def _int_at_least(x, name: str, low: int) -> int:
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or x < low:
        raise ValueError(f"{name}: expected an integer >= {low}, got {x!r}")
    return int(x)


def sample_generic(
    count: int,
    *,
    contacts: int = 3,
    radius: float = 2.0,
    normals: str = "uniform",
    seed: int = 0,
    threads: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Uniform random grasps from ``D(r) = B(r)^m x (S^2)^m x {0}``.

    Parameters
    ----------
    count : int
        Number of grasps.
    contacts : int
        Contacts per grasp ``m`` (the paper uses 3).
    radius : float
        Radius ``r`` of the ball the contacts are drawn from (the paper uses 2).
    normals : {"uniform", "angles"}
        ``"uniform"``: area-uniform on the sphere. ``"angles"``: uniform spherical angles
        ``theta ~ U[0, pi]``, ``phi ~ U[0, 2 pi)``, which crowds the poles. The paper does not
        say which it used; its Fig. 2 fractions fit ``"angles"`` best and its ``|W'|`` fits
        ``"uniform"`` (see the reproduction report).
    seed : int
        Seed; grasp ``g`` comes from its own generator seeded by ``(seed, g)``, so the result
        does not depend on ``threads`` and a prefix of a larger sample is the smaller sample.
    threads : int, optional
        OpenMP threads.

    Returns
    -------
    contacts, normals : (count, contacts, 3) float
        Contact points and unit inward normals; the centre of mass is the origin.
    """
    count = _int_at_least(count, "count", 0)
    contacts = _int_at_least(contacts, "contacts", 1)
    seed = _int_at_least(seed, "seed", 0)
    if seed >= 2**64:
        raise ValueError(f"seed: must be < 2**64, got {seed}")
    if normals not in ("uniform", "angles"):
        raise ValueError(f"normals: expected 'uniform' or 'angles', got {normals!r}")
    return _core.sample_generic(count, contacts, positive_float(radius, "radius"), normals, seed,
                                threads_value(threads))
