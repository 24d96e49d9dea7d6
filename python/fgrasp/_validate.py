"""The one validation layer of the Python package.

Every public function checks its arguments here, in one message style, ``name: expected ...,
got ...``, and raises ``ValueError``. Values the C++ core checks itself (the grasp arrays'
entries, friction values, torque scales) are only converted here, so that the core's message,
which names the grasp and the contact, is the one users see.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fgrasp.constants import (
    MAX_CONTACTS,
    MAX_MAGNITUDE,
    MAX_SAMPLES,
    MAX_SENSITIVITY_N,
    MAX_THREADS,
    METHODS,
)


def fail(name: str, expected: str, got: Any) -> ValueError:
    """The error of the one message style; ``raise fail(...)`` at the call site."""
    return ValueError(f"{name}: expected {expected}, got {_show(got)}")


def _show(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# -- arrays -------------------------------------------------------------------------------------
def real_array(x: npt.ArrayLike, name: str, *, finite: bool = False) -> np.ndarray:
    """``x`` as a float64 array; complex, non-numeric or (with ``finite``) NaN/inf input refused."""
    if isinstance(x, (str, bytes)):
        raise fail(name, "an array of real numbers", x)
    if np.iscomplexobj(x):
        raise fail(name, "real numbers", "complex values")
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise fail(name, "an array of real numbers", x) from None
    if finite and not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected finite values, got NaN or inf")
    return a


def core_array(a: npt.ArrayLike, dtype=float) -> np.ndarray:
    """``a`` as the core reads it: C-contiguous and aligned for ``dtype``. Unpickled and
    deserialised buffers (Dask, pickle protocol 5) can start at any byte, and the core's loads of
    a misaligned double are undefined behaviour; such an array is copied."""
    return np.require(a, dtype=dtype, requirements=("C_CONTIGUOUS", "ALIGNED"))


def shaped(a: np.ndarray, name: str, shape: tuple[int | None, ...], text: str) -> np.ndarray:
    """Checks ``a.shape`` against ``shape`` (None: any length); ``text`` spells it for the user."""
    if a.ndim != len(shape) or any(s is not None and s != t for s, t in zip(shape, a.shape)):
        raise fail(name, f"shape {text}", a)
    return a


@dataclass(frozen=True)
class GraspBatch:
    """The canonical batch form of the grasp arguments of `fgrasp.quality` and friends."""

    contacts: np.ndarray  # (N, m, 3), C-contiguous
    normals: np.ndarray  # (N, m, 3)
    center: np.ndarray | None  # (N, 3) or (1, 3)
    tangents: np.ndarray | None  # (N, m, 3)
    single: bool  # the caller passed one grasp (m, 3)

    def __len__(self) -> int:
        return len(self.contacts)

    def subset(self, idx: np.ndarray) -> GraspBatch:
        """The grasps ``idx`` of this batch (a shared centre stays shared)."""
        center = self.center
        if center is not None and len(center) > 1:
            center = center[idx]
        return GraspBatch(
            self.contacts[idx],
            self.normals[idx],
            center,
            None if self.tangents is None else self.tangents[idx],
            self.single,
        )


def grasp_batch(contacts, normals, center=None, tangents=None) -> GraspBatch:
    """One grasp ``(m, 3)`` or a batch ``(N, m, 3)`` with matching normals, tangents and centre.

    Only shapes and types are checked here: the core checks the values (finite, non-zero normals,
    tangents not parallel to their normals, magnitudes) and names the grasp and contact.
    """
    c = real_array(contacts, "contacts")
    if c.ndim not in (2, 3) or c.shape[-1] != 3:
        raise fail("contacts", "shape (m, 3) or (N, m, 3)", c)
    single = c.ndim == 2
    if single:
        c = c[None]
    if not 1 <= c.shape[1] <= MAX_CONTACTS:
        raise fail("contacts", f"1 to {MAX_CONTACTS} contacts per grasp", c)
    n = real_array(normals, "normals")
    if single and n.ndim == 2:
        n = n[None]
    if n.shape != c.shape:
        want = c.shape[1:] if single else c.shape
        raise fail("normals", f"the shape of contacts {want}", n)
    t = None
    if tangents is not None:
        t = real_array(tangents, "tangents")
        if single and t.ndim == 2:
            t = t[None]
        if t.shape != c.shape:
            raise fail("tangents", f"the shape of normals {n.shape}", t)
        t = core_array(t)
    z = None
    if center is not None:
        z = real_array(center, "center")
        if z.shape == (3,):
            z = z[None]
        elif z.ndim != 2 or z.shape[1] != 3 or z.shape[0] != c.shape[0] or single:
            raise fail("center", f"shape (3,) or (N, 3) with N = {c.shape[0]}", z)
        z = core_array(z)
    return GraspBatch(core_array(c), core_array(n), z, t, single)


def friction_values(mu: npt.ArrayLike, name: str = "mu") -> tuple[np.ndarray, bool]:
    """Friction values as a 1-D array and whether the caller passed a scalar.

    The range (finite, ``>= 0``, at most MAX_MAGNITUDE) is checked too, in the core's words.
    """
    m = real_array(mu, name)
    if m.ndim > 1:
        raise fail(name, "a float or a 1-D array", m)
    if m.size and not (np.all(np.isfinite(m)) and m.min() >= 0 and m.max() <= MAX_MAGNITUDE):
        bad = m[~(np.isfinite(m) & (m >= 0) & (m <= MAX_MAGNITUDE))].flat[0]
        raise fail(name, f"friction coefficients in [0, {MAX_MAGNITUDE:g}]", float(bad))
    return np.atleast_1d(m), m.ndim == 0


# -- scalars ------------------------------------------------------------------------------------
def integer(x: Any, name: str, minimum: int | None = None, maximum: int | None = None) -> int:
    """An integer (Python or numpy, not bool) within ``[minimum, maximum]``."""
    bounds = _bounds_text(minimum, maximum)
    if isinstance(x, (bool, np.bool_)):
        raise fail(name, f"an integer{bounds}", x)
    try:
        v = operator.index(x)
    except TypeError:
        raise fail(name, f"an integer{bounds}", x) from None
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum):
        raise fail(name, f"an integer{bounds}", v)
    return int(v)


def real(
    x: Any,
    name: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    exclusive_minimum: bool = False,
    what: str = "a finite number",
) -> float:
    """A finite real number (not bool, not complex) within the bounds."""
    if minimum is not None and exclusive_minimum:
        bounds = f" > {minimum:g}" + (f" and <= {maximum:g}" if maximum is not None else "")
    else:
        bounds = _bounds_text(minimum, maximum)
    if isinstance(x, (bool, np.bool_, str, bytes, complex, np.complexfloating)):
        raise fail(name, f"{what}{bounds}", x)
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise fail(name, f"{what}{bounds}", x) from None
    if not math.isfinite(v):
        raise fail(name, f"{what}{bounds}", v)
    low_ok = minimum is None or (v > minimum if exclusive_minimum else v >= minimum)
    if not low_ok or (maximum is not None and v > maximum):
        raise fail(name, f"{what}{bounds}", v)
    return v


def positive(x: Any, name: str, maximum: float | None = MAX_MAGNITUDE) -> float:
    return real(x, name, minimum=0.0, maximum=maximum, exclusive_minimum=True)


def friction(x: Any, name: str = "mu") -> float:
    return real(x, name, minimum=0.0, maximum=MAX_MAGNITUDE, what="a friction coefficient")


def friction_interval(a: Any, b: Any, n: Any) -> tuple[float, float, int]:
    """The interval ``[a, b]`` (``0 <= a < b``) and sub-intervals ``n >= 1`` of Definition 3.1."""
    a = friction(a, "a")
    b = friction(b, "b")
    if not b > a:
        raise fail("b", f"b > a = {a:g} (the interval [a, b])", b)
    return a, b, integer(n, "n", 1, MAX_SENSITIVITY_N)


def flag(x: Any, name: str) -> bool:
    """A boolean: True or False (or numpy's), nothing that merely converts to one."""
    if not isinstance(x, (bool, np.bool_)):
        raise fail(name, "True or False", x)
    return bool(x)


def choice(x: Any, name: str, choices: tuple[str, ...]) -> str:
    if not isinstance(x, str) or x not in choices:
        raise fail(name, "one of " + ", ".join(repr(c) for c in choices), x)
    return x


def function(x: Any, name: str) -> Callable:
    if not callable(x):
        raise fail(name, "a callable", type(x).__name__)
    return x


def threads(x: Any) -> int:
    """OpenMP threads: None (the core's default, all cores) becomes 0."""
    return 0 if x is None else integer(x, "threads", 1, MAX_THREADS)


def count(x: Any, name: str = "count", minimum: int = 0) -> int:
    """A number of items one call makes, at most MAX_SAMPLES."""
    return integer(x, name, minimum, MAX_SAMPLES)


def method(x: Any) -> str:
    return choice(x, "method", METHODS)


def seed(x: Any, name: str = "seed") -> int:
    return integer(x, name, 0, 2**64 - 1)


def _bounds_text(minimum, maximum) -> str:
    def show(x) -> str:
        return str(x) if isinstance(x, int) else f"{x:g}"

    if minimum is not None and maximum is not None:
        return f" in [{show(minimum)}, {show(maximum)}]"
    if minimum is not None:
        return f" >= {show(minimum)}"
    if maximum is not None:
        return f" <= {show(maximum)}"
    return ""


# -- the statistics of Sec. IV-B ----------------------------------------------------------------
def vector(a: npt.ArrayLike, name: str) -> np.ndarray:
    """A non-empty 1-D array of finite values (a scalar becomes one value)."""
    arr = real_array(a, name)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise fail(name, "a 1-D array", arr)
    if arr.size == 0:
        raise fail(name, "a non-empty array", arr)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite values, got NaN or inf")
    return arr


def point_pairs(q: npt.ArrayLike, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Two vectors of one length: the (Q, S) coordinates of points."""
    qa, sa = vector(q, "q"), vector(s, "s")
    if qa.shape != sa.shape:
        raise ValueError(f"q, s: expected equal lengths, got {qa.shape} and {sa.shape}")
    return qa, sa


def triangle_edges(e1: npt.ArrayLike, e2: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The two edges ``(2,)`` of a non-degenerate triangle with apex at the origin."""
    out = []
    for name, e in (("e1", e1), ("e2", e2)):
        arr = real_array(e, name)
        if arr.shape != (2,):
            raise fail(name, "shape (2,)", arr)
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}: expected finite values, got NaN or inf")
        out.append(arr)
    a, b = out
    det = a[0] * b[1] - a[1] * b[0]
    if abs(det) <= 1e-14 * max(np.dot(a, a), np.dot(b, b), 1e-300):
        raise ValueError("e1, e2: expected two independent edges, got parallel or zero ones")
    return a, b


def concentrations(alpha: npt.ArrayLike, k: int | None = None) -> np.ndarray:
    """Dirichlet parameters: ``(K,)`` with ``K >= 2`` (or exactly ``k``), finite and > 0."""
    arr = real_array(alpha, "alpha")
    if arr.ndim != 1 or arr.size < 2 or (k is not None and arr.size != k):
        raise fail("alpha", f"shape ({k if k is not None else 'K'},) with K >= 2", arr)
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise fail("alpha", "finite entries > 0", arr.tolist())
    return arr


def simplex_points(x: npt.ArrayLike, name: str = "x") -> np.ndarray:
    """Points ``(n, K)``, ``K >= 2``, on the simplex within ``SIMPLEX_TOL``."""
    from fgrasp.constants import SIMPLEX_TOL

    arr = real_array(x, name)
    if arr.ndim != 2 or arr.shape[1] < 2:
        raise fail(name, "shape (n, K) with K >= 2", arr)
    if arr.shape[0] == 0:
        raise fail(name, "at least one point", arr)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite values, got NaN or inf")
    if np.any(arr < -SIMPLEX_TOL):
        i = int(np.argmin(arr.min(axis=1)))
        raise ValueError(
            f"{name}: row {i} = {arr[i]} lies outside the simplex (negative coordinate)"
        )
    dev = np.abs(arr.sum(axis=1) - 1.0)
    if np.any(dev > SIMPLEX_TOL):
        i = int(np.argmax(dev))
        raise ValueError(f"{name}: row {i} = {arr[i]} does not sum to 1")
    return arr


def thresholds(v: npt.ArrayLike, name: str) -> np.ndarray:
    """Region thresholds: a non-empty array without NaN (``-inf``/``inf`` drop a constraint)."""
    arr = real_array(v, name)
    if arr.size == 0:
        raise fail(name, "a non-empty array", arr)
    if np.any(np.isnan(arr)):
        raise ValueError(f"{name}: expected numbers, got NaN")
    return arr


def threshold_grid(q_min: npt.ArrayLike, s_max: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """The thresholds ``q_min`` and ``s_max`` broadcast against each other."""
    qm, sm = thresholds(q_min, "q_min"), thresholds(s_max, "s_max")
    try:
        return np.broadcast_arrays(qm, sm)
    except ValueError:
        raise ValueError(
            f"q_min, s_max: expected shapes that broadcast, got {qm.shape} and {sm.shape}"
        ) from None
