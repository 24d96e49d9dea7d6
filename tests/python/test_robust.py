"""Friction-robust metrics against Monte Carlo with 10^6 samples and brute-force quadrature."""

import numpy as np
import pytest
from scipy import stats

import fgrasp
import fgrasp.surfaces
from conftest import random_grasps
from fgrasp.robust import P_TOL, TAIL
from fgrasp.scoring.laws import parse_law

LAWS = [
    stats.norm(0.5, 0.1),
    stats.norm(0.5, 0.1**0.5),  # Dex-Net's 0.1 read as a variance
    stats.uniform(0.2, 0.8),
    stats.lognorm(0.5, scale=0.5),
]


@pytest.fixture(scope="module")
def closed_grasps():
    rng = np.random.default_rng(3)
    c, n = random_grasps(rng, 400, 3)
    keep = np.flatnonzero(fgrasp.force_closure(c, n, 1.5))[:3]
    return c[keep], n[keep]


def _q_on(c, n, mus):
    return np.asarray(fgrasp.quality(c, n, mus))


@pytest.mark.parametrize("law", LAWS, ids=lambda d: d.dist.name + str(d.args))
def test_against_brute_force_quadrature(closed_grasps, law):
    c, n = closed_grasps
    r = fgrasp.robust_quality(c, n, law)
    fine = fgrasp.robust_quality(c, n, law, nodes=64, levels=(), p_tol=1e-6)
    bracketed = fgrasp.robust_quality(c, n, law, tol=1e-3, levels=())
    assert r.expected_quality_bounds is None
    p = (np.arange(2000) + 0.5) / 2000  # midpoint rule in the law's probability
    for i in range(len(c)):
        mu = np.clip(law.ppf(p), 0, None)
        mu = np.minimum(mu, law.ppf(1 - TAIL))
        q = _q_on(c[i], n[i], mu)
        brute = q.mean()  # Q is 0 below mu_min by itself: no case split in the reference
        # The default nodes: within 3 % (heavy tails) or 0.1 % of the largest Q the law
        # reaches (fewer nodes for grasps closed only in the tail); 64 nodes agree with the
        # midpoint rule to its own accuracy.
        assert r.expected_quality[i] == pytest.approx(brute, rel=3e-2, abs=1e-3 * q.max())
        assert fine.expected_quality[i] == pytest.approx(brute, rel=1e-3, abs=1e-6)
        low, high = bracketed.expected_quality_bounds[i]
        assert low - 1e-4 <= brute <= high + 1e-4 and high - low <= 2e-3 + 1e-15
        assert low <= bracketed.expected_quality[i] <= high
        for level, value in zip(r.levels, r.quantiles[i]):
            assert value == pytest.approx(_q_on(c[i], n[i], max(law.ppf(level), 0.0)), abs=1e-12)
        fc = fgrasp.force_closure(c[i], n[i], mu)
        assert r.p_force_closure[i] == pytest.approx(fc.mean(), abs=1e-3)


def test_against_monte_carlo_with_a_million_samples(closed_grasps):
    """10^6 friction draws per grasp; Q at each draw is bracketed by Q on a fine grid of mu
    (Q is non-decreasing in mu), so the Monte Carlo mean is known within the bracket without
    10^6 hull computations."""
    c, n = closed_grasps
    law = stats.norm(0.5, 0.1**0.5)
    r = fgrasp.robust_quality(c, n, law)
    refined = fgrasp.robust_quality(c, n, law, tol=1e-4, levels=())
    draws = np.clip(law.rvs(size=10**6, random_state=np.random.default_rng(5)), 0, None)
    grid = np.linspace(0, draws.max(), 2001)
    slot = np.searchsorted(grid, draws)
    for i in range(len(c)):
        q = _q_on(c[i], n[i], grid)
        below, above = q[np.maximum(slot - 1, 0)], q[slot]
        sigma = above.std() / 1e3
        e = refined.expected_quality[i]
        assert below.mean() - 5 * sigma - 1e-4 <= e <= above.mean() + 5 * sigma + 1e-4
        assert r.expected_quality[i] == pytest.approx(above.mean(), rel=3e-2)
        assert abs(r.p_force_closure[i] - (draws >= r.min_friction[i]).mean()) < 2.5e-3
        for level, value in zip(r.levels, r.quantiles[i]):
            k = int(level * len(draws))
            assert np.sort(below)[k] - 1e-3 <= value <= np.sort(above)[k] + 1e-3


def test_tolerance_refines_until_the_bracket_is_narrow(closed_grasps):
    c, n = closed_grasps
    r = fgrasp.robust_quality(c, n, stats.uniform(0.2, 0.8), tol=2e-4)
    width = r.expected_quality_bounds[:, 1] - r.expected_quality_bounds[:, 0]
    assert np.all(width <= 4e-4 + 1e-15)
    coarse = fgrasp.robust_quality(c, n, stats.uniform(0.2, 0.8), nodes=4, tol=1.0)
    assert np.all(np.diff(coarse.expected_quality_bounds, axis=1)[:, 0] > width)


def test_grasps_never_closed_and_closed_without_friction(rng):
    c, n = random_grasps(rng, 300, 3)
    mf = fgrasp.min_friction(c, n)
    never = np.flatnonzero(~np.isfinite(mf))[:3]
    r = fgrasp.robust_quality(c[never], n[never], stats.norm(0.5, 0.1))
    assert np.all(r.p_force_closure == 0) and np.all(r.expected_quality == 0)
    assert np.all(r.quantiles == 0)
    # Two contacts on each face of a cube: force-closed without friction, so P = 1.
    faces = np.concatenate([np.eye(3), -np.eye(3)])
    cube_c, cube_n = [], []
    for a in faces:
        t, s = np.roll(np.abs(a), 1), np.roll(np.abs(a), 2)
        cube_c += [0.5 * a + 0.2 * t, 0.5 * a - 0.2 * t + 0.1 * s]
        cube_n += [-a, -a]
    cube_c, cube_n = np.array(cube_c), np.array(cube_n)
    r = fgrasp.robust_quality(cube_c, cube_n, stats.norm(0.5, 0.1))
    assert r.min_friction[0] == 0 and r.p_force_closure[0] == 1.0
    assert r.expected_quality[0] > 0


def test_precomputed_min_friction_gives_the_same_metrics(closed_grasps):
    c, n = closed_grasps
    law = stats.norm(0.5, 0.1)
    mf = fgrasp.min_friction(c, n)
    a = fgrasp.robust_quality(c, n, law, min_friction=mf)
    b = fgrasp.robust_quality(c, n, law, p_tol=1e-5)
    np.testing.assert_allclose(a.expected_quality, b.expected_quality, atol=1e-6)
    np.testing.assert_allclose(a.p_force_closure, b.p_force_closure, atol=1e-5)
    assert np.all(b.p_force_closure <= a.p_force_closure + 1e-12)  # a certified lower bound
    # The default tolerance: P within P_TOL, and E[Q] within P_TOL times Q at the law's top
    # (a grasp closed only above the law's 1 - P_TOL quantile counts as never closed).
    d = fgrasp.robust_quality(c, n, law)
    q_top = np.asarray(fgrasp.quality(c, n, law.ppf(1 - TAIL)))
    assert np.all(np.abs(d.p_force_closure - a.p_force_closure) <= P_TOL)
    assert np.all(np.abs(d.expected_quality - a.expected_quality) <= P_TOL * q_top + 1e-6)
    assert np.all(d.p_force_closure <= a.p_force_closure + 1e-12)


def test_on_surfaces_and_meshes():
    box = fgrasp.surfaces.box()
    coords = box.sample_coordinates(30, 1).reshape(10, 3, 2)
    r = fgrasp.robust.robust_quality_on(box, coords, stats.uniform(0.3, 0.6))
    p, nn, t = box.contact_frame(coords)
    direct = fgrasp.robust_quality(
        p, nn, stats.uniform(0.3, 0.6), center=box.center_of_mass, tangents=t
    )
    np.testing.assert_array_equal(r.expected_quality, direct.expected_quality)
    assert np.all(
        r.expected_quality
        <= fgrasp.quality(p, nn, 0.9, center=box.center_of_mass, tangents=t) + 1e-12
    )
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    f = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ]
    cube = fgrasp.Mesh(v, f)
    pts = np.array([[[0.0, 0.3, 0.4], [1.0, 0.6, 0.5], [0.5, 0.0, 0.6], [0.4, 1.0, 0.5]]])
    r = fgrasp.robust.robust_quality_on(cube, pts, stats.norm(0.5, 0.1))
    assert r.p_force_closure[0] > 0.9 and r.expected_quality[0] > 0


def test_bad_arguments_name_themselves(closed_grasps):
    c, n = closed_grasps
    with pytest.raises(ValueError, match="friction: expected a frozen scipy.stats"):
        fgrasp.robust_quality(c, n, 0.5)
    with pytest.raises(ValueError, match="levels"):
        fgrasp.robust_quality(c, n, stats.norm(0.5, 0.1), levels=[0.0, 0.5])
    with pytest.raises(ValueError, match="nodes"):
        fgrasp.robust_quality(c, n, stats.norm(0.5, 0.1), nodes=1)
    with pytest.raises(ValueError, match="min_friction"):
        fgrasp.robust_quality(c, n, stats.norm(0.5, 0.1), min_friction=[0.1])
    with pytest.raises(ValueError, match="contact_model"):
        fgrasp.robust_quality(c, n, stats.norm(0.5, 0.1), no_such_option=1)
    for bad in (0.0, -1e-3, 0.5, np.nan):
        with pytest.raises(ValueError, match="p_tol"):
            fgrasp.robust_quality(c, n, stats.norm(0.5, 0.1), p_tol=bad)


@pytest.mark.parametrize("k", [1, 2, 3, 5, 8])
def test_quadrature_rules_are_exact_to_their_degree(k):
    """Gauss-Legendre integrates degree 2k - 1 exactly; the Gauss-Jacobi rule used where Q
    vanishes at the interval's start integrates degree 2k exactly for polynomials with that
    zero, one degree more, and neither is exact one degree beyond (the bound is attained)."""
    from numpy.polynomial import polynomial as P

    def exact(coef):  # integral over [-1, 1]
        anti = P.polyint(coef)
        return P.polyval(1.0, anti) - P.polyval(-1.0, anti)

    rng = np.random.default_rng(k)
    for zero, degree in ((False, 2 * k - 1), (True, 2 * k)):
        x, w = fgrasp.robust._rule(k, zero)
        assert len(x) == k and np.all(np.diff(x) > 0) and np.all(w > 0)
        for d in (degree, degree + 1):
            coef = rng.normal(size=d + 1)
            if zero:  # f(x) = (1 + x) g(x), g of degree d - 1
                coef = P.polymul([1.0, 1.0], coef[:d])
            err = abs(np.dot(w, P.polyval(x, coef)) - exact(coef))
            if d == degree:
                assert err <= 1e-13 * np.abs(coef).sum()
            else:
                assert err > 1e-8


@pytest.mark.parametrize(
    "text, message",
    [
        ("nosuchlaw(1, 2)", "the name of a scipy.stats distribution"),
        ("norm(0.5, -1)", "valid parameters of norm"),
        ("norm(__import__('os'))", "numbers as the parameters"),
        ("0.5", "a scipy.stats distribution and its parameters"),
        ("norm(0.5,", "a scipy.stats distribution and its parameters"),
    ],
)
def test_laws_parse_safely(text, message):
    with pytest.raises(ValueError, match=f"friction: expected {message}"):
        parse_law(text)


def test_laws_parse_positional_and_keyword_parameters():
    law = parse_law("lognorm(0.5, scale=0.5)")
    assert law.mean() == pytest.approx(stats.lognorm(0.5, scale=0.5).mean())
    assert parse_law(" uniform(0.2, 0.8) ").ppf(1) == pytest.approx(1.0)


# -- soft contacts ---------------------------------------------------------------------------
SOFT = {"contact": "soft", "soft_model": "elliptic", "torsion_per_mu": 0.3}


def _pinches(count: int, seed: int = 8):
    """Antipodal two-contact grasps through the origin: no point-contact grasp of two contacts
    resists the turn about the line between them, a soft one does by torsion."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(count, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    r = rng.uniform(0.3, 1.0, (count, 1))
    return np.stack([r * d, -r * d], 1), np.stack([-d, d], 1)


def test_soft_pinches_are_robustly_closed_and_point_pinches_never():
    c, n = _pinches(4)
    law = stats.uniform(0.2, 0.8)
    soft = fgrasp.robust_quality(c, n, law, **SOFT)
    point = fgrasp.robust_quality(c, n, law)
    assert np.all(point.p_force_closure == 0) and np.all(point.expected_quality == 0)
    # Closed at every mu > 0 with torsion (docs/algorithms/contacts.md), so on all of [0.2, 1]:
    # P = 1 up to the bisection's P_TOL, and E[Q] is the mean of Q over the law.
    assert np.all(fgrasp.min_friction(c, n, **SOFT) < 1e-5)
    assert np.all(soft.p_force_closure >= 1 - P_TOL) and np.all(soft.min_friction < 0.2 + 1e-3)
    mu = 0.2 + 0.8 * (np.arange(200) + 0.5) / 200
    for i in range(len(c)):
        brute = np.mean(fgrasp.quality(c[i], n[i], mu, **SOFT))
        assert soft.expected_quality[i] == pytest.approx(brute, rel=1e-3)


@pytest.mark.parametrize("soft", [SOFT, {"contact": "soft", "torsion": 0.2}], ids=["ell", "dec"])
def test_soft_contacts_against_brute_force_quadrature(closed_grasps, soft):
    c, n = closed_grasps
    c, n = c[:2], n[:2]
    law = stats.norm(0.5, 0.1)
    r = fgrasp.robust_quality(c, n, law, nodes=64, **soft)
    p = (np.arange(2000) + 0.5) / 2000  # midpoint rule in the law's probability
    mu = np.minimum(np.clip(law.ppf(p), 0, None), law.ppf(1 - TAIL))
    mf = fgrasp.min_friction(c, n, **soft)
    for i in range(len(c)):
        q = np.asarray(fgrasp.quality(c[i], n[i], mu, **soft))
        assert r.expected_quality[i] == pytest.approx(q.mean(), rel=1e-3, abs=1e-6)
        assert r.p_force_closure[i] == pytest.approx(1 - law.cdf(mf[i]), abs=P_TOL)
        assert r.p_force_closure[i] == pytest.approx((q > 0).mean(), abs=3e-3)
        for level, value in zip(r.levels, r.quantiles[i]):
            at = fgrasp.quality(c[i], n[i], max(law.ppf(level), 0.0), **soft)
            assert value == pytest.approx(at, abs=1e-12)
    # Torsion only adds wrenches: never below the point contacts' metrics.
    point = fgrasp.robust_quality(c, n, law, nodes=64)
    assert np.all(r.expected_quality >= point.expected_quality - 1e-9)
    assert np.all(r.p_force_closure >= point.p_force_closure)


def test_soft_contacts_on_surfaces_and_bad_contact_keywords():
    box = fgrasp.surfaces.box()
    coords = box.sample_coordinates(12, 2).reshape(6, 2, 2)
    law = stats.uniform(0.3, 0.6)
    r = fgrasp.robust.robust_quality_on(box, coords, law, contact="soft", torsion=0.1)
    p, nn, t = box.contact_frame(coords)
    direct = fgrasp.robust_quality(
        p, nn, law, center=box.center_of_mass, tangents=t, contact="soft", torsion=0.1
    )
    np.testing.assert_array_equal(r.expected_quality, direct.expected_quality)
    c, n = _pinches(1)
    with pytest.raises(ValueError, match="torsion"):
        fgrasp.robust_quality(c, n, law, contact="soft")
    with pytest.raises(ValueError, match="contact"):
        fgrasp.robust_quality(c, n, law, contact="sticky", torsion=0.1)
