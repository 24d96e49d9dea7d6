"""Argument normalisation shared by the public functions: numpy in, canonical batch arrays out."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class GraspArgs:
    """Canonical batch form of the grasp arguments of `fgrasp.quality` and friends."""

    contacts: np.ndarray  # (N, m, 3)
    normals: np.ndarray  # (N, m, 3)
    center: np.ndarray | None  # (N, 3) or (1, 3)
    tangents: np.ndarray | None  # (N, m, 3)
    single: bool  # the caller passed one grasp (m, 3)


def _array(x: npt.ArrayLike, name: str) -> np.ndarray:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected an array of numbers ({e})") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains NaN or inf")
    return a


def grasp_args(contacts, normals, center=None, tangents=None) -> GraspArgs:
    """Validate shapes and values; accept one grasp ``(m, 3)`` or a batch ``(N, m, 3)``."""
    c = _array(contacts, "contacts")
    if c.ndim not in (2, 3) or c.shape[-1] != 3:
        raise ValueError(f"contacts: expected shape (m, 3) or (N, m, 3), got {c.shape}")
    single = c.ndim == 2
    if single:
        c = c[None]
    if c.shape[1] == 0:
        raise ValueError("contacts: a grasp needs at least one contact")
    n = _array(normals, "normals")
    if single and n.ndim == 2:
        n = n[None]
    if n.shape != c.shape:
        raise ValueError(f"normals: expected shape {c.shape[1:] if single else c.shape}, got {n.shape}")
    if n.size and np.any(np.all(n == 0, axis=-1)):
        raise ValueError("normals: contains a zero normal")
    t = None
    if tangents is not None:
        t = _array(tangents, "tangents")
        if single and t.ndim == 2:
            t = t[None]
        if t.shape != c.shape:
            raise ValueError(f"tangents: expected the shape of normals {n.shape}, got {t.shape}")
    z = None
    if center is not None:
        z = _array(center, "center")
        if z.shape == (3,):
            z = z[None]
        elif z.ndim != 2 or z.shape[1] != 3 or z.shape[0] != c.shape[0] or single:
            raise ValueError(f"center: expected shape (3,) or (N, 3) with N = {c.shape[0]}, got {z.shape}")
    return GraspArgs(np.ascontiguousarray(c), np.ascontiguousarray(n), z, t, single)


def mu_values(mu) -> tuple[np.ndarray, bool]:
    """Friction values as a 1-D array; the flag says whether the caller passed a scalar."""
    m = _array(mu, "mu")
    if m.ndim > 1:
        raise ValueError(f"mu: expected a float or a 1-D array, got shape {m.shape}")
    if np.any(m < 0):
        raise ValueError(f"mu: friction coefficients must be >= 0, got min {m.min()}")
    return np.atleast_1d(m), m.ndim == 0


def edges_value(edges) -> int:
    if isinstance(edges, bool) or not isinstance(edges, (int, np.integer)):
        raise ValueError(f"edges: expected an integer >= 3, got {edges!r}")
    if edges < 3:
        raise ValueError(f"edges: a linearised cone needs at least 3 edges, got {edges}")
    return int(edges)


def positive_float(x, name: str) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a positive number, got {x!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name}: expected a finite positive number, got {x!r}")
    return v


def threads_value(threads) -> int:
    if threads is None:
        return 0
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads: expected None or an integer >= 1, got {threads!r}")
    return int(threads)


def similar_value(similar) -> int:
    if isinstance(similar, bool) or not isinstance(similar, (int, np.integer)) or similar < 1:
        raise ValueError(f"similar: expected an integer >= 1, got {similar!r}")
    return int(similar)


METHODS = ("auto", "qhull", "fast")


def method_value(method) -> str:
    if method not in METHODS:
        raise ValueError(f"method: expected one of {METHODS}, got {method!r}")
    return method
