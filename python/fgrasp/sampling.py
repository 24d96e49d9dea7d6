"""Generic random grasps from D(r) (paper Sec. III-B)."""

from __future__ import annotations

import numpy as np

from fgrasp import _core
from fgrasp import _validate as v
from fgrasp.constants import MAX_CONTACTS

__all__ = ["sample_generic", "NORMAL_LAWS"]

NORMAL_LAWS = ("uniform", "angles")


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
    return _core.sample_generic(
        v.count(count),
        v.integer(contacts, "contacts", 1, MAX_CONTACTS),
        v.positive(radius, "radius"),
        v.choice(normals, "normals", NORMAL_LAWS),
        v.seed(seed),
        v.threads(threads),
    )
