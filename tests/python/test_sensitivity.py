"""Sensitivity (Definition 3.1), Phi and the minimum friction; the fast path against the
literal one."""

import numpy as np
import pytest

import fgrasp
from conftest import random_grasps


@pytest.fixture(scope="module")
def grasps():
    # A mix: random grasps (mostly S = 0) plus grasps force-closed somewhere on [0.2, 1].
    c, n = fgrasp.sample_generic(13000, seed=7)
    closed = fgrasp.force_closure(c, n, 1.0)
    keep = np.concatenate([np.flatnonzero(closed), np.arange(500)])
    return c[keep], n[keep]


def test_bisection_matches_the_literal_definition(grasps):
    c, n = grasps
    assert len(c) > 2000
    for a, b, k, count in [(0.2, 1.0, 20, len(c)), (0.1, 0.7, 7, 600), (0.0, 2.0, 5, 600)]:
        literal = fgrasp.sensitivity(c[:count], n[:count], a, b, k, algorithm="literal")
        fast = fgrasp.sensitivity(c[:count], n[:count], a, b, k)
        np.testing.assert_allclose(fast, literal, rtol=1e-12, atol=1e-14)
        assert np.array_equal(fast == 0, literal == 0)
        assert np.count_nonzero(literal) > count // 4  # the comparison is not vacuous


def test_literal_path_follows_the_definition_by_hand(rng):
    c, n = random_grasps(rng, 4000, 3)
    closed = fgrasp.force_closure(c, n, 0.95)
    c, n = c[closed][:40], n[closed][:40]
    x = 0.2 + np.arange(21) * 0.04
    for ci, ni in zip(c, n):
        q = np.array([fgrasp.quality(ci, ni, xi) for xi in x])
        m = next(i for i in range(20) if q[i] != 0)
        k = [(q[i + 1] - q[i]) / 0.04 for i in range(m, 20)]
        assert fgrasp.sensitivity(ci, ni, algorithm="literal") == pytest.approx(
            np.mean(k), rel=1e-12
        )


def test_sensitivity_is_zero_without_a_force_closed_grid_value():
    # Closed only at the very last grid value x_n = b: m must lie in 0..n-1, so S = 0.
    c, n = fgrasp.sample_generic(6000, seed=8)
    mu_min = fgrasp.min_friction(c, n, mu_max=1.2, tol=1e-7)
    pick = np.flatnonzero((mu_min > 0.96) & (mu_min < 1.0))
    assert len(pick) > 0
    for alg in ("literal", "bisection"):
        assert np.all(fgrasp.sensitivity(c[pick], n[pick], algorithm=alg) == 0)
    never = np.flatnonzero(np.isinf(mu_min))[:50]
    assert np.all(fgrasp.sensitivity(c[never], n[never]) == 0)


def test_sensitivity_is_non_negative_and_single_grasp_is_a_float(grasps):
    c, n = grasps
    s = fgrasp.sensitivity(c[:500], n[:500])
    assert np.all(s >= 0)
    assert isinstance(fgrasp.sensitivity(c[0], n[0]), float)


def test_phi_is_q_over_s_with_documented_zero_cases(grasps):
    c, n = grasps
    c, n = c[:800], n[:800]
    p = fgrasp.phi(c, n)
    q = fgrasp.quality(c, n, 0.6)
    s = fgrasp.sensitivity(c, n)
    pos = s > 0
    np.testing.assert_allclose(p[pos], q[pos] / s[pos], rtol=1e-14)
    assert np.all(p[~pos & (q == 0)] == 0)
    assert not np.any(np.isnan(p))


def test_min_friction_brackets_the_force_closure_threshold(rng):
    c, n = random_grasps(rng, 1500, 3)
    mu = fgrasp.min_friction(c, n, mu_max=3.0, tol=1e-6)
    finite = np.isfinite(mu) & (mu > 0)
    assert finite.sum() > 100
    assert np.all(fgrasp.force_closure(c[finite], n[finite], 0)[...] == False)  # noqa: E712
    closed_at = np.array(
        [fgrasp.force_closure(ci, ni, m) for ci, ni, m in zip(c[finite], n[finite], mu[finite])]
    )
    below = np.array(
        [
            fgrasp.force_closure(ci, ni, m - 1e-6)
            for ci, ni, m in zip(c[finite], n[finite], mu[finite])
        ]
    )
    assert closed_at.all() and not below.any()
    assert not fgrasp.force_closure(c[np.isinf(mu)], n[np.isinf(mu)], 3.0).any()


@pytest.mark.parametrize("m", [3, 5])
def test_searches_agree_with_plain_ones_from_single_grasp_tests(rng, m):
    """min_friction and first_stable_index against their brute-force twins: a plain bisection
    with one fgrasp.force_closure call per grasp and step (min_friction's predicted brackets
    hold the same threshold, so the two agree to the tolerance, and exactly where a grasp is
    never or always closed), and the first closed value of the whole grid (equal bit for
    bit)."""
    c, n = random_grasps(rng, 600, m)
    tol = 2.0 / 2**30
    lo, hi = np.zeros(len(c)), np.full(len(c), 2.0)
    open_at_max = ~fgrasp.force_closure(c, n, 2.0)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        closed = np.array([fgrasp.force_closure(ci, ni, x) for ci, ni, x in zip(c, n, mid)])
        hi, lo = np.where(closed, mid, hi), np.where(closed, lo, mid)
    plain = np.where(open_at_max, np.inf, hi)
    plain[fgrasp.force_closure(c, n, 0.0)] = 0.0
    found = fgrasp.min_friction(c, n, mu_max=2.0, tol=tol)
    between = np.isfinite(plain) & (plain > 0)
    assert between.sum() > 50
    np.testing.assert_array_equal(found[~between], plain[~between])
    assert np.all(np.abs(found[between] - plain[between]) <= tol)
    closed = zip(c[between], n[between], found[between])
    assert all(fgrasp.force_closure(ci, ni, x) for ci, ni, x in closed)
    grid = fgrasp.friction_grid()
    literal = np.full(len(c), len(grid))  # len(grid): never stable on the grid
    closed = fgrasp.force_closure(c, n, grid)  # (N, K), monotone in mu
    anywhere = closed.any(axis=1)
    literal[anywhere] = np.argmax(closed[anywhere], axis=1)
    np.testing.assert_array_equal(fgrasp.first_stable_index(c, n, grid), literal)


def test_bad_arguments_raise_value_error_naming_them(grasps):
    c, n = grasps
    with pytest.raises(ValueError, match="^b"):
        fgrasp.sensitivity(c[0], n[0], 0.5, 0.5)
    with pytest.raises(ValueError, match="^n"):
        fgrasp.sensitivity(c[0], n[0], n=0)
    with pytest.raises(ValueError, match="^a"):
        fgrasp.sensitivity(c[0], n[0], a=-1)
    with pytest.raises(ValueError, match="^algorithm"):
        fgrasp.sensitivity(c[0], n[0], algorithm="magic")
    with pytest.raises(TypeError, match="signed"):  # explicit keywords: Python's own error
        fgrasp.sensitivity(c[0], n[0], signed=True)
    with pytest.raises(ValueError, match="^mu_max"):
        fgrasp.min_friction(c[0], n[0], mu_max=-1)
    with pytest.raises(ValueError, match="^mu_max"):
        fgrasp.min_friction(c[0], n[0], mu_max=1e300)
    with pytest.raises(ValueError, match="^b"):
        fgrasp.sensitivity(c[0], n[0], 0.2, 1e300)
    with pytest.raises(ValueError, match="^tol"):
        fgrasp.min_friction(c[0], n[0], tol=0)
    with pytest.raises(ValueError, match="^mu"):
        fgrasp.phi(c[0], n[0], mu=[0.2, 0.3])
    with pytest.raises(ValueError, match="^normals"):
        fgrasp.sensitivity(c[0], np.zeros((3, 3)))


def test_sample_generic_is_seeded_thread_independent_and_uniform():
    c1, n1 = fgrasp.sample_generic(20000, seed=5, threads=1)
    c2, n2 = fgrasp.sample_generic(20000, seed=5, threads=2)
    assert np.array_equal(c1, c2) and np.array_equal(n1, n2)
    c3, _ = fgrasp.sample_generic(100, seed=5)
    assert np.array_equal(c3, c1[:100])  # a prefix of a larger sample is the smaller sample
    assert not np.array_equal(fgrasp.sample_generic(100, seed=6)[0], c3)
    assert c1.shape == (20000, 3, 3)
    np.testing.assert_allclose(np.linalg.norm(n1, axis=-1), 1, atol=1e-14)
    r = np.linalg.norm(c1, axis=-1).ravel()
    assert r.max() <= 2.0
    # Uniform in the ball of radius 2: P(|c| <= r) = (r/2)^3; area-uniform normals: z ~ U[-1, 1].
    from scipy import stats

    assert stats.kstest((r / 2) ** 3, "uniform").pvalue > 1e-3
    assert stats.kstest((n1[..., 2].ravel() + 1) / 2, "uniform").pvalue > 1e-3
    _, na = fgrasp.sample_generic(20000, normals="angles", seed=5)
    assert (
        stats.kstest(np.arccos(np.clip(na[..., 2].ravel(), -1, 1)) / np.pi, "uniform").pvalue > 1e-3
    )
    with pytest.raises(ValueError, match="^normals"):
        fgrasp.sample_generic(3, normals="gaussian")
    with pytest.raises(ValueError, match="^count"):
        fgrasp.sample_generic(-1)
    with pytest.raises(ValueError, match="^radius"):
        fgrasp.sample_generic(3, radius=0)


def test_a_quality_flat_in_mu_has_zero_sensitivity_and_infinite_phi():
    # Two antipodal soft contacts with a fixed, small torsion: the turn about the line between
    # them bounds Q at every mu of [0.2, 1], so Q is flat there and S is exactly 0 (not a
    # rounding residue of either sign), Phi infinite.
    rng = np.random.default_rng(8)
    d = rng.normal(size=(6, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    c, n = np.stack([0.5 * d, -0.5 * d], 1), np.stack([-d, d], 1)
    soft = dict(contact="soft", torsion=0.002)
    q = fgrasp.quality(c, n, [0.2, 1.0], **soft)
    np.testing.assert_allclose(q[:, 0], q[:, 1], rtol=1e-12)
    assert np.all(q > 0)
    for algorithm in ("bisection", "literal"):
        s = fgrasp.sensitivity(c, n, algorithm=algorithm, **soft)
        np.testing.assert_array_equal(s, 0.0)
    np.testing.assert_array_equal(fgrasp.phi(c, n, 0.6, **soft), np.inf)


@pytest.mark.parametrize(
    "model, m, count, least",
    [
        ({}, 3, 400, 0.6),
        ({}, 4, 400, 0.6),
        ({"contact": "soft", "torsion": 0.1}, 3, 200, 0.5),
        ({"contact": "soft", "soft_model": "elliptic", "torsion_per_mu": 0.2}, 3, 150, 0.5),
    ],
    ids=["point3", "point4", "soft", "elliptic"],
)
def test_threshold_predictions_are_proved_by_qhull(rng, model, m, count, least):
    """One step of the minimum-friction search from an open test 3 % below the threshold: every
    friction value it reports open or closed is so by qhull's force closure (the reference
    oracle, so the bracket holds the threshold), and for most grasps (70-85 % measured) the
    step brackets the threshold to the tolerance at once."""
    from fgrasp import _validate as v
    from fgrasp.options import QualityOptions
    from fgrasp.sensitivity import _closure_step

    c, n = random_grasps(rng, count, m)
    exact = fgrasp.min_friction(c, n, mu_max=3.0, tol=1e-9, **model)
    keep = np.isfinite(exact) & (exact > 0)
    c, n, exact = c[keep], n[keep], exact[keep]
    assert len(c) > 40
    tol = 1e-6
    g = v.grasp_batch(c, n)
    proven_open, proven_closed = _closure_step(
        g, 0.97 * exact, np.full(len(c), 4.0), tol, QualityOptions(**model), 1
    )
    assert np.all(proven_open >= 0.97 * exact)  # the test itself was open
    for values, closed in ((proven_open, False), (proven_closed, True)):
        known = np.flatnonzero(np.isfinite(values))
        by_qhull = [
            fgrasp.force_closure(c[i], n[i], values[i], method="qhull", **model) for i in known
        ]
        assert all(q == closed for q in by_qhull)
    both = np.isfinite(proven_open) & np.isfinite(proven_closed)
    assert both.mean() >= least
    assert np.all(proven_closed[both] - proven_open[both] <= tol)


@pytest.mark.parametrize(
    "model",
    [
        {},
        {"contact": "soft", "torsion": 0.3},
        {"contact": "soft", "soft_model": "elliptic", "torsion": 0.3},
    ],
    ids=["point", "soft", "elliptic"],
)
def test_up_to_three_contacts_are_never_closed_without_friction(rng, model):
    """The shortcut of closed_without_friction against the test it skips: at mu = 0, grasps of
    one to three contacts are open for every contact model, as the force-closure test says;
    with eight contacts the test runs and finds closed grasps."""
    from fgrasp import _validate as v
    from fgrasp.options import QualityOptions
    from fgrasp.sensitivity import closed_without_friction

    options = QualityOptions(**model)
    for m in (1, 2, 3):
        c, n = random_grasps(rng, 300, m)
        assert not fgrasp.force_closure(c, n, 0.0, **model).any()
        assert not closed_without_friction(v.grasp_batch(c, n), options, 1).any()
    c, n = random_grasps(rng, 300, 8)
    tested = closed_without_friction(v.grasp_batch(c, n), options, 1)
    np.testing.assert_array_equal(tested, fgrasp.force_closure(c, n, 0.0, **model))
    assert tested.any()
