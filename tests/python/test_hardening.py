"""Unusual and bad input: every public function answers with a clear ValueError or a bounded run."""

from __future__ import annotations

import numpy as np
import pytest

import fgrasp
from fgrasp import synthesis as sy
from fgrasp.surfaces import SURFACES, Surface, evaluate_triples

C = np.array([[0.0, 0, 1], [0, 1, 0], [1, 0, 0]])
N = -C


@pytest.mark.parametrize("tol", [1e-17, 1e-300, 5e-324])
def test_min_friction_returns_for_tolerances_below_one_ulp(tol):
    c, n = fgrasp.sample_generic(40, seed=3)
    mu = fgrasp.min_friction(c, n, tol=tol)
    coarse = fgrasp.min_friction(c, n, tol=1e-9)
    finite = np.isfinite(mu) & (mu > 0)
    assert finite.any()
    np.testing.assert_allclose(mu[finite], coarse[finite], atol=1e-9)
    # The bracket ends one ulp wide: closed at mu, open just below it.
    for i in np.flatnonzero(finite):
        assert fgrasp.force_closure(c[i], n[i], mu[i])
        assert not fgrasp.force_closure(c[i], n[i], np.nextafter(mu[i], 0.0))


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: fgrasp.quality(C + 0j, N, 0.5), "contacts"),
        (lambda: fgrasp.quality(C, N * (1 + 1j), 0.5), "normals"),
        (lambda: fgrasp.quality(C, N, 0.5 + 0j), "mu"),
        (lambda: fgrasp.quality(C, N, 0.5, center=np.zeros(3) + 0j), "center"),
        (lambda: fgrasp.quality(C, N, 0.5, signed="yes"), "signed"),
        (lambda: fgrasp.quality(C, N, 0.5, signed=1), "signed"),
        (lambda: fgrasp.quality(C, N, 0.5, edges=True), "edges"),
        (lambda: fgrasp.quality(C, N, 0.5, edges=3.0), "edges"),
        (lambda: fgrasp.quality(C, N, 0.5, torque_scale=1 + 0j), "torque_scale"),
        (lambda: fgrasp.quality(C, N, 0.5, method=None), "method"),
        (lambda: fgrasp.sample_generic(3, radius=1e300), "radius"),
        (lambda: fgrasp.sample_generic(3, seed=-1), "seed"),
        (lambda: fgrasp.sample_generic(3, seed=2**64), "seed"),
        (lambda: fgrasp.sample_generic(True), "count"),
        (lambda: fgrasp.min_friction(C, N, tol=float("nan")), "tol"),
        (lambda: fgrasp.min_friction(C, N, mu_max=float("inf")), "mu_max"),
        (lambda: fgrasp.first_stable_index(C, N, [0.5, 0.2]), "mus"),
        (lambda: fgrasp.first_stable_index(C, N, [0.2, 0.5], q_min=-1.0), "q_min"),
        (lambda: fgrasp.phi(C, N, mu=-0.1), "mu"),
        (lambda: evaluate_triples(SURFACES["box"], 5, with_sensitivity="no"), "with_sensitivity"),
        (
            lambda: sy.ascend(
                SURFACES["box"], np.zeros((1, 3, 2)), 0.5, steps=1, delta=0.1, return_values=1
            ),
            "return_values",
        ),
    ],
)
def test_unusual_input_names_the_argument(call, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        call()


def _raising_surface() -> Surface:
    state = {"calls": 0}

    def f(u, t):  # fine while the surface is built, then fails
        state["calls"] += 1
        if state["calls"] > 1:
            raise ZeroDivisionError("the user's function failed")
        return 0.3 + 0.0 * u

    return Surface(f, -0.5, 0.5, name="raising")


def test_a_user_function_that_raises_is_wrapped_naming_it():
    for run in (
        lambda s: evaluate_triples(s, 5),
        lambda s: sy.algorithm1(s, np.full((1, 3, 2), 0.5), N=2, M=1),
        lambda s: s.sample(10),
    ):
        with pytest.raises(ValueError, match="^f: the function raised ZeroDivisionError") as info:
            run(_raising_surface())
        assert isinstance(info.value.__cause__, ZeroDivisionError)


def test_a_user_objective_that_raises_is_wrapped_naming_it():
    def objective(x):
        raise KeyError("oops")

    with pytest.raises(ValueError, match="^objective: the function raised KeyError") as info:
        sy.gradient_ascent(objective, np.full((1, 3, 2), 0.5), steps=1, delta=0.1)
    assert isinstance(info.value.__cause__, KeyError)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: fgrasp.quality(C, N, 0.5, edges=10**5), "edges"),
        (lambda: fgrasp.quality(C, N, 0.5, edges=2**40), "edges"),
        (lambda: fgrasp.quality(C, N, 0.5, threads=2**40), "threads"),
        (lambda: fgrasp.quality(C, N, 0.5, similar=2**70), "similar"),
        (lambda: fgrasp.quality(np.zeros((300, 3)), np.ones((300, 3)), 0.5), "contacts"),
        (lambda: fgrasp.sample_generic(2**62), "count"),
        (lambda: fgrasp.sample_generic(3, contacts=10**6), "contacts"),
        (lambda: fgrasp.sensitivity(C, N, n=2**40), "n"),
        (lambda: SURFACES["box"].sample(2**40), "count"),
        (lambda: SURFACES["box"].sample(10, grid=10**6), "grid"),
        (lambda: evaluate_triples(SURFACES["box"], 10**5), "count"),
        (
            lambda: sy.ascend(
                SURFACES["box"], np.full((1, 3, 2), 0.5), 0.5, steps=2**40, delta=0.1
            ),
            "steps",
        ),
        (lambda: sy.algorithm1(SURFACES["box"], np.full((1, 3, 2), 0.5), N=2**40), "N"),
    ],
)
def test_size_arguments_have_documented_limits(call, name):
    with pytest.raises(ValueError, match=f"^{name}: expected"):
        call()


def test_misaligned_buffers_are_read_as_aligned_copies():
    # Deserialised buffers (Dask, pickle protocol 5) can start at any byte; the core must get
    # an aligned copy (a misaligned double load is undefined behaviour, which UBSan reports).
    c, n = fgrasp.sample_generic(20, seed=4)

    def misaligned(a):
        raw = np.zeros(a.nbytes + 1, np.uint8)
        b = np.frombuffer(raw.data, dtype=a.dtype, count=a.size, offset=1).reshape(a.shape)
        b[...] = a
        assert not b.flags.aligned
        return b

    assert np.array_equal(
        fgrasp.quality(misaligned(c), misaligned(n), 0.6), fgrasp.quality(c, n, 0.6)
    )
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])  # fmt: skip
    mesh = fgrasp.Mesh(misaligned(v), misaligned(f))
    assert mesh.volume == pytest.approx(1.0)
    q = misaligned(np.array([[0.5, 0.5, 2.0], [0.2, 0.3, -1.0]]))
    assert np.allclose(mesh.closest(q)[0], [[0.5, 0.5, 1.0], [0.2, 0.3, 0.0]])
