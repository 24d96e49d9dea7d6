"""Property-based fuzzing of the quality over every method and want (hypothesis, derandomised).

Grasps of 1 to 8 contacts from the families of `grasp_families`, degenerate ones included, at
friction values from 0 to 2.5. The budget is short here (FGRASP_FUZZ_EXAMPLES, default 60 per
property); bench/soak_quality.py runs the same invariants over hundreds of thousands of grasps.
"""

from __future__ import annotations

import os
from dataclasses import replace

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

import fgrasp  # noqa: E402
from grasp_families import FAMILIES, FRICTIONS, draw, reference  # noqa: E402

METHODS = ("auto", "fast", "qhull")
FUZZ = settings(
    max_examples=int(os.environ.get("FGRASP_FUZZ_EXAMPLES", "60")),
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
grasps = st.builds(
    lambda seed, family, m: draw(np.random.default_rng(seed), family, m),
    st.integers(0, 2**32 - 1),
    st.sampled_from(FAMILIES),
    st.integers(1, 8),
)
frictions = st.sampled_from(FRICTIONS)


def _band(case, mu) -> float:
    """How far two correct answers may differ: 1e-9 of the wrench scale, plus the conditioning
    of facets spanned by cone edges only mu apart (rounding eps |w| over a spread mu |w|)."""
    w = fgrasp.wrenches(case.contacts, case.normals, mu, **case.kw)
    scale = max(1.0, float(np.linalg.norm(w, axis=1).max()))
    return 1e-9 * scale + (4 * np.finfo(float).eps * scale / mu if mu > 0 else 0.0)


@FUZZ
@given(grasps, frictions)
def test_every_method_gives_one_answer(case, mu):
    signed = [
        fgrasp.quality(case.contacts, case.normals, mu, signed=True, method=m, **case.kw)
        for m in METHODS
    ]
    unsigned = [
        fgrasp.quality(case.contacts, case.normals, mu, method=m, **case.kw) for m in METHODS
    ]
    closed = [
        fgrasp.force_closure(case.contacts, case.normals, mu, method=m, **case.kw) for m in METHODS
    ]
    tol = _band(case, mu)
    assert max(signed) - min(signed) <= tol, (case.family, signed)
    assert max(unsigned) - min(unsigned) <= tol
    assert all(c == closed[0] for c in closed)
    for q, c in zip(unsigned, closed):
        assert c == (q > 0)  # force closure is Q > 0, for every method
        assert q == max(signed[0], 0.0) or abs(q - max(signed[0], 0.0)) <= tol


@FUZZ
@given(grasps, frictions)
def test_flat_sets_have_minus_the_distance_to_their_affine_hull(case, mu):
    expected = reference(case, mu)
    if expected is None:
        return
    for m in METHODS:
        q = fgrasp.quality(case.contacts, case.normals, mu, signed=True, method=m, **case.kw)
        assert q == pytest.approx(expected, rel=1e-10, abs=1e-11), (case.family, m, mu)


@FUZZ
@given(grasps, st.lists(frictions, min_size=2, max_size=5, unique=True))
def test_quality_is_non_decreasing_in_mu(case, mus):
    mus = sorted(mus)
    for m in METHODS:
        q = fgrasp.quality(case.contacts, case.normals, mus, method=m, **case.kw)
        assert np.all(np.diff(q) >= -_band(case, mus[-1]))
        closed = fgrasp.force_closure(case.contacts, case.normals, mus, method=m, **case.kw)
        assert np.all(np.diff(closed.astype(int)) >= 0)  # once closed, closed for more friction


@FUZZ
@given(grasps, frictions, st.randoms(use_true_random=False))
def test_permuting_and_moving_the_grasp_changes_nothing(case, mu, rnd):
    q0 = fgrasp.quality(case.contacts, case.normals, mu, signed=True, **case.kw)
    perm = list(range(len(case.contacts)))
    rnd.shuffle(perm)
    kw = {**case.kw, "tangents": case.tangents[perm]}
    q1 = fgrasp.quality(case.contacts[perm], case.normals[perm], mu, signed=True, **kw)
    R = Rotation.from_rotvec([rnd.uniform(-3, 3) for _ in range(3)]).as_matrix()
    s = np.array([rnd.uniform(-1, 1) for _ in range(3)])
    moved = {**case.kw, "tangents": case.tangents @ R.T, "center": case.center @ R.T + s}
    q2 = fgrasp.quality(case.contacts @ R.T + s, case.normals @ R.T, mu, signed=True, **moved)
    tol = _band(case, mu)
    assert abs(q1 - q0) <= tol and abs(q2 - q0) <= tol, (case.family, q0, q1, q2)


@FUZZ
@given(st.lists(grasps, min_size=2, max_size=6), frictions)
def test_batches_do_not_depend_on_the_thread_count(cases, mu):
    m = len(cases[0].contacts)
    same = [c for c in cases if len(c.contacts) == m and c.edges == cases[0].edges]
    c = np.stack([x.contacts for x in same])
    n = np.stack([x.normals for x in same])
    kw = dict(
        tangents=np.stack([x.tangents for x in same]),
        center=np.stack([x.center for x in same]),
        edges=cases[0].edges,
    )
    for want in ("quality", "signed"):
        one = fgrasp.quality(c, n, [mu, 2 * mu + 0.1], signed=want == "signed", threads=1, **kw)
        two = fgrasp.quality(c, n, [mu, 2 * mu + 0.1], signed=want == "signed", threads=2, **kw)
        assert np.array_equal(one, two)


soft_models = st.sampled_from(
    [
        dict(contact="soft", torsion=0.2),
        dict(contact="soft", torsion_per_mu=0.5),
        dict(contact="soft", soft_model="elliptic", torsion=0.2),
        dict(contact="soft", soft_model="elliptic", torsion_per_mu=0.5),
    ]
)


@FUZZ
@given(grasps, st.lists(frictions, min_size=2, max_size=4, unique=True), soft_models)
def test_soft_contacts_give_one_answer_that_grows_with_mu(case, mus, model):
    mus = sorted(mus)
    kw = {**case.kw, **model, "edges": min(case.edges, 8)}
    tol = _band(case, mus[-1]) + 1e-9 * max(1.0, kw.get("torsion", 0) + mus[-1])
    signed = [
        fgrasp.quality(case.contacts, case.normals, mus, signed=True, method=m, **kw)
        for m in METHODS
    ]
    closed = [
        fgrasp.force_closure(case.contacts, case.normals, mus, method=m, **kw) for m in METHODS
    ]
    assert np.max(np.ptp(signed, axis=0)) <= tol, (case.family, model, signed)
    assert all(np.array_equal(c, closed[0]) for c in closed)
    q = fgrasp.quality(case.contacts, case.normals, mus, **kw)
    assert np.all(np.diff(q) >= -tol)
    assert np.array_equal(q > 0, closed[0])


def test_repeated_contacts_at_tiny_mu_are_invariant_under_permutations_and_rigid_motions():
    """The soak's finding: six contacts at a few points, mu = 1e-9, where qhull failed on some
    rotated copies with every option set and the near-row merge depended on the rows' order
    (about 3 % of such grasps moved by up to 0.97)."""
    rng = np.random.default_rng(12)
    cases = [draw(rng, "repeated", 6) for _ in range(300)]
    mu, edges = 1e-9, 12
    c = np.stack([x.contacts for x in cases])
    n = np.stack([x.normals for x in cases])
    t = np.stack([x.tangents for x in cases])
    z = np.stack([x.center for x in cases])
    kw = dict(edges=edges, signed=True)
    q0 = fgrasp.quality(c, n, mu, tangents=t, center=z, **kw)
    perm = rng.permutation(6)
    q1 = fgrasp.quality(c[:, perm], n[:, perm], mu, tangents=t[:, perm], center=z, **kw)
    R = Rotation.random(random_state=3).as_matrix()
    s = rng.normal(size=3)
    q2 = fgrasp.quality(c @ R.T + s, n @ R.T, mu, tangents=t @ R.T, center=z @ R.T + s, **kw)
    tol = np.array([_band(replace(x, edges=edges), mu) for x in cases])
    assert np.all(np.abs(q1 - q0) <= tol), np.abs(q1 - q0).max()
    assert np.all(np.abs(q2 - q0) <= tol), np.abs(q2 - q0).max()


@pytest.mark.xfail(
    strict=True,
    reason="known limit: sets thin along some directions (docs/algorithms/fast-quality.md)",
)
def test_a_thin_set_at_tiny_mu_is_invariant_under_a_rigid_motion():
    """The soak's largest rigid-motion finding: five contacts at three points, mu = 1e-9, so the
    set reaches 1.1e-9 along two principal directions and 1.4 along the widest. qhull builds
    the rotated copy's hull without a precision error and its least facet is 4.6 % off
    (-0.81647 against -0.85598; both rows whitened first give -0.8559817)."""
    c = np.array(
        [
            [-0.5078411408442423, 1.2769929948873084, -0.06738414469528978],
            [1.1897759727089185, -0.6575464622783758, -0.4769577496009342],
            [0.8000862933925086, 1.1986051472858192, -1.3297845805105268],
            [-0.5078411408442423, 1.2769929948873084, -0.06738414469528978],
            [-0.5078411408442423, 1.2769929948873084, -0.06738414469528978],
        ]
    )
    n = np.array(
        [
            [-0.9950191782114461, -0.09959919253014995, -0.0041031498583905136],
            [-0.7218790470834838, -0.6588925624331133, -0.21154487124997187],
            [0.07606168097119617, -0.0037400963114314436, -0.9970960998657137],
            [0.07606168097119617, -0.0037400963114314436, -0.9970960998657137],
            [-0.7218790470834838, -0.6588925624331133, -0.21154487124997187],
        ]
    )
    t = np.array(
        [
            [-0.0990103143510667, 0.9826840363587037, 0.15661750329343355],
            [-0.29562779857377675, 0.017227214027928858, 0.9551478565160781],
            [0.9771499675311791, 0.1993304210434479, 0.07379243999528219],
            [0.27876541429890933, 0.9601967751540463, 0.017663430429200266],
            [-0.0352298954826767, 0.3402866019523566, -0.939661578971918],
        ]
    )
    # The same grasp under a rotation and a translation, written out so that no matrix product
    # of another numpy or BLAS can change its last digits.
    c_moved = np.array(
        [
            [-1.6730166735700132, -0.7599912489917804, 0.9669318535134778],
            [-1.4880104977348108, 0.04205802323491259, -1.5058372406840248],
            [-1.018622857194313, 0.8263204424379581, 0.36207018424537707],
            [-1.6730166735700132, -0.7599912489917804, 0.9669318535134778],
            [-1.6730166735700132, -0.7599912489917804, 0.9669318535134778],
        ]
    )
    n_moved = np.array(
        [
            [-0.845553209466218, -0.29330028538397296, 0.44611065057344007],
            [-0.9890337700029116, -0.04044654290889403, -0.14204322919641973],
            [-0.21154561204732744, 0.9741025827032925, 0.0798286439462479],
            [-0.21154561204732744, 0.9741025827032925, 0.0798286439462479],
            [-0.9890337700029116, -0.04044654290889403, -0.14204322919641973],
        ]
    )
    t_moved = np.array(
        [
            [0.49834442312894994, -0.13379191850369584, 0.8565935783552048],
            [0.033144032091326416, -0.9980226666016475, 0.053406273845550856],
            [0.9044805825871208, 0.2260654868765764, -0.3616756438663225],
            [0.7485310872691747, 0.10895523802215956, 0.6540871253121878],
            [-0.09723587019821046, 0.9022376346835065, 0.4201338311865737],
        ]
    )
    z_moved = np.array([-1.9461271982197792, -0.7332275512431733, -0.3813443430018747])
    mu, kw = 1e-9, dict(edges=11, signed=True)
    given_q = fgrasp.quality(c, n, mu, tangents=t, center=np.zeros(3), **kw)
    moved = fgrasp.quality(c_moved, n_moved, mu, tangents=t_moved, center=z_moved, **kw)
    w = fgrasp.wrenches(c, n, mu, tangents=t, center=np.zeros(3), edges=11)
    scale = max(1.0, float(np.linalg.norm(w, axis=1).max()))
    assert abs(moved - given_q) <= 1e-9 * scale + 4 * np.finfo(float).eps * scale / mu
