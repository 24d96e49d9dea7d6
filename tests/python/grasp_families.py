"""Families of grasps for the fuzz tests and the soak benchmark: generic ones and the degenerate
ones that break wrench-space code (repeated and coincident contacts, coplanar and collinear
contacts, no or almost no friction, clusters of contacts at one point).

Each family draws from a numpy Generator, so a seed names a grasp; `reference` gives the value
a flat wrench set must have, computed independently of fgrasp's rank decisions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import fgrasp

FAMILIES = ("generic", "repeated", "coincident", "coplanar", "collinear", "cluster", "single")
FRICTIONS = (0.0, 1e-12, 1e-9, 1e-6, 0.05, 0.3, 0.6, 1.0, 2.5)


@dataclass(frozen=True)
class Case:
    """One grasp with everything fgrasp.quality takes."""

    family: str
    contacts: np.ndarray  # (m, 3)
    normals: np.ndarray  # (m, 3) unit
    tangents: np.ndarray  # (m, 3) unit, orthogonal to the normals
    center: np.ndarray  # (3,)
    torque_scale: float
    edges: int

    @property
    def kw(self) -> dict:
        return dict(
            center=self.center,
            tangents=self.tangents,
            torque_scale=self.torque_scale,
            edges=self.edges,
        )


def _unit(rng: np.random.Generator, count: int) -> np.ndarray:
    v = rng.normal(size=(count, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _in_ball(rng: np.random.Generator, count: int, radius: float = 2.0) -> np.ndarray:
    return _unit(rng, count) * radius * rng.random((count, 1)) ** (1 / 3)


def draw(rng: np.random.Generator, family: str, m: int) -> Case:
    """A grasp of ``m`` contacts from ``family`` (``single`` ignores ``m``: one contact)."""
    c, n = _in_ball(rng, m), _unit(rng, m)
    if family == "single":
        c, n = c[:1], n[:1]
    elif family == "repeated" and m > 1:  # some contacts copied, normals and all
        k = rng.integers(1, m)
        c[k:], n[k:] = c[rng.integers(0, k, m - k)], n[rng.integers(0, k, m - k)]
    elif family == "coincident":  # one point, different normals
        c[:] = c[0]
    elif family == "coplanar":  # contacts in a plane through a random point
        p = _unit(rng, 1)[0]
        c -= np.outer(c @ p, p)
    elif family == "collinear":
        d = _unit(rng, 1)[0]
        c = np.outer(rng.uniform(-2, 2, m), d) + c[0]
    elif family == "cluster" and m >= 5:  # four contacts at one point, the rest generic
        c[1:4] = c[0]
    t = np.cross(n, _unit(rng, len(n)))
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    center = rng.normal(scale=0.3, size=3) if rng.random() < 0.5 else np.zeros(3)
    torque = float(np.exp(rng.uniform(np.log(0.25), np.log(4.0))))
    return Case(family, c, n, t, center, torque, int(rng.integers(3, 13)))


def distance_to_affine_hull(w: np.ndarray, rank: int) -> float:
    """dist(0, aff W) for a set whose affine hull is known to have dimension ``rank``."""
    mean = w.mean(axis=0)
    if rank == 0:
        return float(np.linalg.norm(mean))
    _, _, vt = np.linalg.svd(w - mean)
    basis = vt[:rank]
    return float(np.linalg.norm(mean - basis.T @ (basis @ mean)))


def distinct_contacts(case: Case) -> tuple[int, int]:
    """How many distinct (contact, normal) pairs and distinct contact points the grasp has."""
    pairs = len(np.unique(np.hstack([case.contacts, case.normals]), axis=0))
    return pairs, len(np.unique(case.contacts, axis=0))


def reference(case: Case, mu: float) -> float | None:
    """Q^ of a flat wrench set, from its known affine dimension; None where the set is not flat
    or its dimension is not known by construction.

    One contact (or one contact repeated) spans a point without friction and the plane of its
    cone with it; m <= 6 distinct contacts without friction span m - 1 dimensions; two distinct
    contacts with friction span a 5-D affine hull through the origin (Q^ = 0).
    """
    distinct, positions = distinct_contacts(case)
    if mu <= 1e-12:
        # The points (n_i, (c_i - z) x n_i) are affinely independent for generic contacts; at one
        # point they lie in a 3-D subspace, so more than four of them are dependent.
        dependent = case.family == "cluster" or (case.family == "coincident" and distinct > 4)
        if distinct > 6 or dependent:
            return None
        points = np.unique(np.hstack([case.contacts, case.normals]), axis=0)
        w = fgrasp.wrenches(
            points[:, :3],
            points[:, 3:],
            0.0,
            center=case.center,
            torque_scale=case.torque_scale,
            edges=3,
        )
        return -distance_to_affine_hull(np.unique(w, axis=0), distinct - 1)
    if mu < 1e-6:
        return None  # near the band: the switch between point and plane is the core's to place
    if distinct == 1:
        first = case.contacts[:1], case.normals[:1]
        w = fgrasp.wrenches(
            *first,
            mu,
            center=case.center,
            tangents=case.tangents[:1],
            torque_scale=case.torque_scale,
            edges=case.edges,
        )
        return -distance_to_affine_hull(w, 2)
    if distinct == 2 and positions == 2:
        return 0.0
    return None
