"""Triples of sampled contacts (friction paper Sec. III-B, IV-C, Fig. 6).

Works on any contact surface (`fgrasp.contact_surface`): a parametric `Surface` or a mesh.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

from fgrasp import _validate as v
from fgrasp.constants import (
    MAX_TRIPLE_CONTACTS,
    MU,
    SENSITIVITY_A,
    SENSITIVITY_B,
    SENSITIVITY_N,
)
from fgrasp.contact_surface import ContactSurface, check_surface
from fgrasp.options import QualityOptions
from fgrasp.quality import evaluate
from fgrasp.sensitivity import phi_from, sensitivity_of

__all__ = [
    "all_triples",
    "triple_grasps",
    "TripleEvaluation",
    "evaluate_triples",
    "evaluate_contacts",
]

FloatArray = npt.NDArray[np.float64]


def all_triples(l: int) -> npt.NDArray[np.intp]:  # noqa: E741 (the paper's l)
    """All index triples i < j < k of range(l) in lexicographic order, ``(C(l, 3), 3)``.

    161 700 rows for l = 100 (Sec. III-B).
    """
    l = v.integer(l, "l", 0, MAX_TRIPLE_CONTACTS)  # noqa: E741
    total = math.comb(l, 3)
    flat = np.fromiter(
        itertools.chain.from_iterable(itertools.combinations(range(l), 3)),
        dtype=np.intp,
        count=3 * total,
    )
    return flat.reshape(total, 3)


def triple_grasps(
    points: npt.ArrayLike,
    normals: npt.ArrayLike,
    tangents: npt.ArrayLike | None,
    triples: npt.ArrayLike,
) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """Gather per-contact arrays ``(l, 3)`` into batches of three-contact grasps ``(T, 3, 3)``.

    The outputs are the batch inputs of ``fgrasp.quality(contacts, normals, mu, tangents=...)``
    for the index triples ``triples`` ``(T, 3)``; ``tangents`` stays None when None was given.
    """
    pts = v.real_array(points, "points")
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise v.fail("points", "shape (l, 3)", pts)
    arrays = {"points": pts}
    for label, value in (("normals", normals), ("tangents", tangents)):
        if value is None and label == "tangents":
            continue
        arr = v.real_array(value, label)
        if arr.shape != pts.shape:
            raise v.fail(label, f"the shape of points {pts.shape}", arr)
        arrays[label] = arr
    idx = np.asarray(triples)
    if idx.ndim != 2 or idx.shape[1] != 3:
        raise v.fail("triples", "shape (T, 3)", idx)
    if idx.size and not np.issubdtype(idx.dtype, np.integer):
        raise v.fail("triples", "integers", f"dtype {idx.dtype}")
    if idx.size and (idx.min() < 0 or idx.max() >= pts.shape[0]):
        raise v.fail(
            "triples",
            f"indices into range({pts.shape[0]})",
            f"values in [{idx.min()}, {idx.max()}]",
        )
    idx = idx.astype(np.intp, copy=False)
    out = {label: arr[idx] for label, arr in arrays.items()}
    return out["points"], out["normals"], out.get("tangents")


@dataclasses.dataclass(frozen=True)
class TripleEvaluation:
    """``Q_mu`` and ``S^n_{a,b}`` of all contact triples of a sampled surface (Sec. IV-C).

    Attributes
    ----------
    coords : (l, ...) float
        Coordinates of the l sampled contacts: ``(u, theta)`` on a parametric surface, points on
        a mesh (``uv`` is the same array).
    points, normals, tangents : (l, 3) float
        Contact points, inward unit normals and cone tangents.
    center : (3,) float
        The surface's ``center_of_mass``, used as z.
    triples : (T, 3) int
        ``all_triples(l)``: row t is the grasp of contacts ``triples[t]``.
    mu : float or tuple of float
        The friction value(s) of ``q``, as passed.
    q : (T,) or (T, K) float
        ``Q_mu`` per triple (``(T, K)`` when ``mu`` was a sequence).
    s : (T,) float or None
        ``S^n_{a,b}`` per triple; None when not requested.
    """

    coords: FloatArray
    points: FloatArray
    normals: FloatArray
    tangents: FloatArray
    center: FloatArray
    triples: npt.NDArray[np.intp]
    mu: float | tuple[float, ...]
    q: FloatArray
    s: FloatArray | None

    @property
    def uv(self) -> FloatArray:
        """The contact coordinates (``(u, theta)`` on a parametric surface)."""
        return self.coords

    @property
    def phi(self) -> FloatArray:
        """``Phi = Q_mu / S`` per triple (`fgrasp.phi_from`); needs one ``mu`` and ``s``."""
        if self.s is None or self.q.ndim != 1:
            raise v.fail("phi", "one friction value and the sensitivities", "otherwise")
        return phi_from(self.q, self.s)


def evaluate_triples(
    surface: ContactSurface,
    count: int = 100,
    *,
    seed: int | np.random.Generator | None = 0,
    mu: float | npt.ArrayLike = MU,
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    with_sensitivity: bool = True,
    chunk: int = 20_000,
    options: QualityOptions | None = None,
    threads: int | None = None,
    progress: Callable[[Any], Any] | None = None,
) -> TripleEvaluation:
    """Sample ``count`` contacts and evaluate ``Q_mu`` and ``S`` of all C(count, 3) triples.

    Friction paper Sec. III-B, IV-C, Fig. 6 (161 700 triples for 100 contacts). The contacts are
    ``surface.sample_coordinates(count, seed)``; each grasp takes the points, normals and cone
    tangents of `contact_frame` and ``z = surface.center_of_mass``. The triples are streamed
    through the core in blocks of ``chunk`` (one batch call of `fgrasp.quality` and one of
    `fgrasp.sensitivity` each), so memory stays bounded; results do not depend on ``chunk`` or
    ``threads``.

    Parameters
    ----------
    surface : ContactSurface
    count : int
        Number of sampled contacts l, >= 3.
    seed : int, numpy.random.Generator or None
        Seed of the sampling.
    mu : float or (K,) float
        Friction value(s) of ``Q``; default 0.6 (the paper's Q_0.6).
    a, b, n : float, float, int
        Parameters of ``S^n_{a,b}``; default the paper's 0.2, 1.0, 20.
    with_sensitivity : bool
        Compute ``S`` (the expensive part: about log2(n) + 3 quality evaluations per grasp).
    chunk : int
        Triples per core call, >= 1.
    options : QualityOptions, optional
        Cone edges, torque scale and quality method.
    threads : int, optional
        OpenMP threads.
    progress : callable, optional
        Wraps the iterable of block start indices (e.g. ``tqdm``); it must yield the same items.

    Returns
    -------
    TripleEvaluation
    """
    surface = check_surface(surface)
    count = v.integer(count, "count", 3, MAX_TRIPLE_CONTACTS)
    coords = surface.sample_coordinates(count, seed)
    return evaluate_contacts(
        surface,
        coords,
        mu=mu,
        a=a,
        b=b,
        n=n,
        with_sensitivity=with_sensitivity,
        chunk=chunk,
        options=options,
        threads=threads,
        progress=progress,
    )


def evaluate_contacts(
    surface: ContactSurface,
    coords: npt.ArrayLike,
    *,
    mu: float | npt.ArrayLike = MU,
    a: float = SENSITIVITY_A,
    b: float = SENSITIVITY_B,
    n: int = SENSITIVITY_N,
    with_sensitivity: bool = True,
    chunk: int = 20_000,
    options: QualityOptions | None = None,
    threads: int | None = None,
    progress: Callable[[Any], Any] | None = None,
) -> TripleEvaluation:
    """`evaluate_triples` on given contacts: ``Q_mu`` and ``S`` of all triples of ``coords``
    ``(l, ...)``, contact coordinates on ``surface`` (at least 3)."""
    surface = check_surface(surface)
    coords = surface.check_coordinates(coords, "coords")
    if coords.ndim != 1 + len(surface.coordinate_shape) or len(coords) < 3:
        raise v.fail("coords", "the coordinates of at least 3 contacts", coords)
    chunk = v.count(chunk, "chunk", 1)
    mus, scalar = v.friction_values(mu)
    a, b, n = v.friction_interval(a, b, n)
    with_sensitivity = v.flag(with_sensitivity, "with_sensitivity")
    options = options or QualityOptions()
    mu_out: float | tuple[float, ...] = float(mus[0]) if scalar else tuple(float(x) for x in mus)

    points, normals, tangents = surface.contact_frame(coords)
    center = np.asarray(surface.center_of_mass, dtype=float)
    triples = all_triples(len(coords))
    total = len(triples)
    q = np.empty((total,) if scalar else (total, len(mus)))
    s = np.empty(total) if with_sensitivity else None
    starts: Any = range(0, total, chunk)
    if progress is not None:
        starts = progress(starts)
    for start in starts:
        stop = min(start + chunk, total)
        c, nn, tt = triple_grasps(points, normals, tangents, triples[start:stop])
        g = v.grasp_batch(c, nn, center, tt)
        block = evaluate(g, mus, "quality", options, threads)
        q[start:stop] = block[:, 0] if scalar else block
        if s is not None:
            s[start:stop] = sensitivity_of(g, a, b, n, "bisection", options, threads)
    return TripleEvaluation(coords, points, normals, tangents, center, triples, mu_out, q, s)
