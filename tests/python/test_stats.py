"""Tests of fgrasp.stats: the Dirichlet model of (Q, S) of Sec. IV-B."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, optimize, special
from scipy import stats as sps

from fgrasp import stats
from fgrasp.constants import TABLE_I_Q_MINS, TABLE_I_S_MAXS
from fgrasp.experiments import dirichlet as paper

ALPHA = np.array([1.0, 2.2, 9.9])


def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(seed)


def _cone_points(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    # (Q, S) points like Sec. IV-B's: Dirichlet on the paper's triangle.
    x = _rng(seed).dirichlet(ALPHA, n)
    return stats.from_simplex(x, paper.PAPER_E1, paper.PAPER_E2)


def _angle(p: np.ndarray) -> np.ndarray:
    return np.arctan2(p[..., 1], p[..., 0])


# ----------------------------------------------------------------------------- triangle
def test_envelope_triangle_hand_built():
    # Rays at 0 and 45 degrees; the farthest point along the bisector is (1, 1).
    e1, e2 = stats.envelope_triangle([1.0, 1.0, 0.5], [0.0, 1.0, 0.5])
    np.testing.assert_allclose(e1, [math.sqrt(2.0), 0.0], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(e2, [1.0, 1.0], rtol=1e-14)


def test_envelope_triangle_holds_isosceles_smallest():
    q, s = _cone_points(5000, seed=1)
    e1, e2 = stats.envelope_triangle(q, s)
    assert e1.shape == (2,) and e2.shape == (2,)
    p = np.column_stack([q, s])
    theta = _angle(p)
    # e1 on the least polar angle, e2 on the greatest.
    assert _angle(e1) == pytest.approx(theta.min(), abs=1e-12)
    assert _angle(e2) == pytest.approx(theta.max(), abs=1e-12)
    assert _angle(e1) < _angle(e2)
    # Isosceles: |e1| = |e2| and <e1 - e2, d> = 0.
    d = e1 / np.linalg.norm(e1) + e2 / np.linalg.norm(e2)
    d /= np.linalg.norm(d)
    assert np.linalg.norm(e1) == pytest.approx(np.linalg.norm(e2), rel=1e-13)
    assert abs(np.dot(e1 - e2, d)) < 1e-13
    # Holds every point.
    x = stats.to_simplex(q, s, e1, e2)
    assert x.min() > -1e-12
    # The extreme-ray points lie on the edges, the farthest point on the third side.
    for i, e in ((np.argmin(theta), e1), (np.argmax(theta), e2)):
        cross = e[0] * p[i, 1] - e[1] * p[i, 0]
        assert abs(cross) < 1e-13 * np.linalg.norm(e) * np.linalg.norm(p[i])
    assert x[:, 2].min() == pytest.approx(0.0, abs=1e-12)
    # Smallest: shrinking the length by 1e-6 relative leaves a point outside.
    shrunk = stats.to_simplex(q, s, e1 * (1 - 1e-6), e2 * (1 - 1e-6))
    assert shrunk[:, 2].min() < -1e-7


def test_envelope_triangle_permutation_and_scale():
    q, s = _cone_points(500, seed=2)
    e1, e2 = stats.envelope_triangle(q, s)
    perm = _rng(3).permutation(q.size)
    f1, f2 = stats.envelope_triangle(q[perm], s[perm])
    np.testing.assert_allclose(f1, e1, rtol=1e-14)
    np.testing.assert_allclose(f2, e2, rtol=1e-14)
    g1, g2 = stats.envelope_triangle(3.0 * q, 3.0 * s)
    np.testing.assert_allclose(g1, 3.0 * e1, rtol=1e-13)
    np.testing.assert_allclose(g2, 3.0 * e2, rtol=1e-13)


# ----------------------------------------------------------------------------- simplex map
def test_simplex_map_vertices():
    e1, e2 = paper.PAPER_E1, paper.PAPER_E2
    x = stats.to_simplex([0.0, e1[0], e2[0]], [0.0, e1[1], e2[1]], e1, e2)
    np.testing.assert_allclose(x, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-15)


def test_simplex_map_round_trip():
    rng = _rng(4)
    e1, e2 = paper.PAPER_E1, paper.PAPER_E2
    q, s = rng.uniform(-1, 1, 100), rng.uniform(-1, 1, 100)
    x = stats.to_simplex(q, s, e1, e2)
    assert x.shape == (100, 3)
    np.testing.assert_allclose(x.sum(axis=1), 1.0, atol=1e-14)
    q2, s2 = stats.from_simplex(x, e1, e2)
    np.testing.assert_allclose(q2, q, atol=1e-14)
    np.testing.assert_allclose(s2, s, atol=1e-14)
    y = rng.dirichlet([1, 1, 1], 50)
    np.testing.assert_allclose(
        stats.to_simplex(*stats.from_simplex(y, e1, e2), e1, e2), y, atol=1e-14
    )


# ----------------------------------------------------------------------------- fitting
def test_fit_recovers_known_alpha():
    n = 30000
    x = _rng(5).dirichlet(ALPHA, n)
    se = np.sqrt(np.diag(stats.dirichlet_covariance(ALPHA, n)))
    for method in ("newton", "fixed-point"):
        a = stats.fit_dirichlet(x, method=method)
        assert a.shape == (3,)
        assert np.all(np.abs(a - ALPHA) < 4 * se), (method, a, se)
    np.testing.assert_allclose(
        stats.fit_dirichlet(x, method="fixed-point"), stats.fit_dirichlet(x), rtol=1e-8
    )


def test_fit_is_the_likelihood_maximum():
    x = _rng(6).dirichlet([0.6, 1.7, 4.0], 200)
    a = stats.fit_dirichlet(x)
    # Score equations: psi(A) - psi(a_k) + mean log x_k = 0.
    g = special.digamma(a.sum()) - special.digamma(a) + np.log(x).mean(axis=0)
    assert np.max(np.abs(g)) < 1e-8
    nll = lambda la: -np.sum(sps.dirichlet.logpdf(x.T, np.exp(la)))  # noqa: E731
    ref = optimize.minimize(nll, np.zeros(3), method="BFGS", options={"gtol": 1e-9}).x
    np.testing.assert_allclose(a, np.exp(ref), rtol=1e-5)


def test_fit_two_columns_is_beta_mle():
    v = _rng(7).beta(2.5, 0.8, 500)
    a = stats.fit_dirichlet(np.column_stack([v, 1 - v]))
    ref = sps.beta.fit(v, floc=0, fscale=1)[:2]
    np.testing.assert_allclose(a, ref, rtol=1e-4)


def test_fit_boundary_points_clipped():
    x = _rng(8).dirichlet(ALPHA, 30000)
    a_in = stats.fit_dirichlet(x)
    se = np.sqrt(np.diag(stats.dirichlet_covariance(a_in, x.shape[0])))
    # Move the most extreme point of each column onto the boundary, as the envelope does.
    xb = x.copy()
    idx = np.argmin(x, axis=0)
    for k, i in enumerate(idx):
        xb[i, k] = 0.0
        xb[i] /= xb[i].sum()
    a_b = stats.fit_dirichlet(xb)
    assert np.all(np.abs(a_b - a_in) < 0.5 * se)
    # A fixed tiny eps distorts the fit far more (why the default is data-driven).
    a_tiny = stats.fit_dirichlet(xb, eps=stats.BOUNDARY_TOL)
    assert np.max(np.abs(a_tiny - a_in) / se) > 1.0
    # The default clip equals replacing each zero by its column's smallest genuine value.
    xc = xb.copy()
    for k, i in enumerate(idx):
        xc[i, k] = np.min(np.delete(xb[:, k], i))
    xc /= xc.sum(axis=1, keepdims=True)
    np.testing.assert_allclose(stats.fit_dirichlet(xc), a_b, rtol=1e-10)
    # Dropping them lands close too.
    a_d = stats.fit_dirichlet(xb, boundary="drop")
    assert np.all(np.abs(a_d - a_in) < 0.5 * se)
    with pytest.raises(ValueError, match="x: row .* boundary"):
        stats.fit_dirichlet(xb, boundary="raise")
    # Rounding noise just below zero counts as boundary, not outside.
    xb[idx[0]] = [-1e-16, 0.3, 0.7 + 1e-16]
    assert np.all(np.isfinite(stats.fit_dirichlet(xb)))


def test_fit_pipeline_with_envelope_boundary_points():
    # Sec. IV-B pipeline: the envelope triangle touches its extreme points, so the simplex
    # data have x1 = 0, x2 = 0 and x3 = 0 to rounding.
    q, s = _cone_points(20000, seed=9)
    e1, e2 = stats.envelope_triangle(q, s)
    x = stats.to_simplex(q, s, e1, e2)
    assert np.all(np.abs(x.min(axis=0)) < 1e-12)
    a = stats.fit_dirichlet(x)
    interior = np.all(x > 1e-9, axis=1)
    assert np.count_nonzero(~interior) >= 3
    a_int = stats.fit_dirichlet(x, boundary="drop")
    np.testing.assert_allclose(a_int, stats.fit_dirichlet(x[interior]), rtol=1e-12)
    se = np.sqrt(np.diag(stats.dirichlet_covariance(a_int, x.shape[0])))
    assert np.all(np.abs(a - a_int) < 0.5 * se)


def test_fit_not_converged_raises():
    x = _rng(10).dirichlet(ALPHA, 1000)
    with pytest.raises(RuntimeError, match="no convergence"):
        stats.fit_dirichlet(x, max_iter=1, method="fixed-point")


def test_fit_identical_points_raise():
    with pytest.raises(ValueError, match="x: all points are identical"):
        stats.fit_dirichlet(np.tile([0.2, 0.3, 0.5], (10, 1)))


# ----------------------------------------------------------------------------- chi-square
def test_chi2_statistic_matches_independent_binning():
    x = _rng(11).dirichlet(ALPHA, 4000)
    a = stats.fit_dirichlet(x)
    res = stats.chi2_test(x, a, bins=(6, 5), n_sim=50, seed=0)
    # Independent binning: cell = floor(bins * Beta CDF) of the stick-breaking ratios.
    v1 = x[:, 0]
    v2 = x[:, 1] / (x[:, 1] + x[:, 2])
    i1 = np.minimum((6 * sps.beta.cdf(v1, a[0], a[1] + a[2])).astype(int), 5)
    i2 = np.minimum((5 * sps.beta.cdf(v2, a[1], a[2])).astype(int), 4)
    counts = np.bincount(i1 * 5 + i2, minlength=30)
    ref = sps.chisquare(counts).statistic
    assert res.statistic == pytest.approx(ref, rel=1e-9)
    assert res.bins == (6, 5) and res.dof == 29 and res.n_sim == 50 and not res.refit
    assert 1 / 51 <= res.p_value <= 1


def test_chi2_same_dirichlet_p_values_roughly_uniform():
    rng = _rng(12)
    p = [
        stats.chi2_test(rng.dirichlet(ALPHA, 2000), ALPHA, bins=8, n_sim=400, seed=i).p_value
        for i in range(40)
    ]
    assert sps.kstest(p, "uniform").pvalue > 1e-3
    assert np.mean(np.asarray(p) < 0.05) < 0.2


def test_chi2_different_dirichlet_p_value_tiny():
    x = _rng(13).dirichlet([1.3, 2.2, 9.9], 5000)
    res = stats.chi2_test(x, ALPHA, n_sim=999, seed=0)
    assert res.p_value == pytest.approx(1 / 1000)


def test_chi2_refit():
    rng = _rng(14)
    x = rng.dirichlet(ALPHA, 2000)
    good = stats.chi2_test(x, stats.fit_dirichlet(x), bins=6, n_sim=100, seed=1, refit=True)
    assert good.refit and good.dof == 35 - 3
    assert good.p_value > 0.01
    # Logistic-normal data: no Dirichlet fits them.
    z = rng.normal([0.0, 1.0, 2.5], [1.5, 0.3, 0.3], size=(2000, 3))
    y = np.exp(z) / np.exp(z).sum(axis=1, keepdims=True)
    bad = stats.chi2_test(y, stats.fit_dirichlet(y), bins=6, n_sim=100, seed=1, refit=True)
    assert bad.p_value == pytest.approx(1 / 101)


def test_chi2_seeded_reproducible():
    x = _rng(15).dirichlet(ALPHA, 1000)
    r1 = stats.chi2_test(x, ALPHA, n_sim=200, seed=3)
    r2 = stats.chi2_test(x, ALPHA, n_sim=200, seed=3)
    assert r1 == r2


# ----------------------------------------------------------------------------- regions
@pytest.mark.parametrize("alpha", [(1.0001, 2.2273, 9.8739), (0.5, 0.7, 3.0)])
def test_region_probability_matches_monte_carlo(alpha):
    n = 400_000
    e1, e2 = paper.PAPER_E1, paper.PAPER_E2
    x = _rng(16).dirichlet(alpha, n)
    q, s = stats.from_simplex(x, e1, e2)
    qm = np.array(TABLE_I_Q_MINS)[:, None]
    sm = np.array(TABLE_I_S_MAXS)[None, :]
    p = stats.region_probability(alpha, e1, e2, qm, sm)
    f = stats.observed_frequency(q, s, qm, sm)
    assert p.shape == (4, 3)
    se = np.sqrt(np.maximum(p * (1 - p), 1e-12) / n)
    assert np.all(np.abs(p - f) < 4 * se + 1e-6), (p, f)


def test_region_probability_against_dblquad():
    alpha = np.array([1.5, 2.2, 4.0])
    e1, e2 = paper.PAPER_E1, paper.PAPER_E2
    q_min, s_max = 0.05, 0.4
    minv = np.linalg.inv(np.column_stack([e1, e2]))

    def dens(s, q):  # density in (Q, S): Dirichlet density / |det|
        x1, x2 = minv @ [q, s]
        if x1 <= 0 or x2 <= 0 or x1 + x2 >= 1:
            return 0.0
        return sps.dirichlet.pdf([x1, x2, 1 - x1 - x2], alpha) * abs(np.linalg.det(minv))

    ref, _ = integrate.dblquad(dens, q_min, e1[0], 0.0, s_max, epsabs=1e-10, epsrel=1e-8)
    assert stats.region_probability(alpha, e1, e2, q_min, s_max) == pytest.approx(ref, abs=1e-6)


def test_region_probability_limits():
    e1, e2 = paper.PAPER_E1, paper.PAPER_E2
    for alpha in (ALPHA, (0.4, 0.6, 0.8)):
        assert stats.region_probability(alpha, e1, e2, -np.inf, np.inf) == pytest.approx(
            1.0, abs=1e-9
        )
        assert stats.region_probability(alpha, e1, e2, 0.0, 10.0) == pytest.approx(1.0, abs=1e-9)
        assert stats.region_probability(alpha, e1, e2, 1.0, 10.0) == 0.0
        assert stats.region_probability(alpha, e1, e2, 0.0, -0.1) == 0.0
    # Monotone: larger q_min or smaller s_max give less.
    p = stats.region_probability(
        ALPHA, e1, e2, np.linspace(0, 0.3, 7)[:, None], np.linspace(0.05, 1.0, 6)
    )
    assert np.all(np.diff(p, axis=0) <= 1e-12) and np.all(np.diff(p, axis=1) >= -1e-12)
    assert isinstance(stats.region_probability(ALPHA, e1, e2, 0.02, 0.2), float)


def test_observed_frequency_hand_built():
    q = [0.01, 0.03, 0.06, 0.2]
    s = [0.1, 0.5, 0.3, 0.7]
    assert stats.observed_frequency(q, s, 0.02, 0.6) == 0.5
    assert stats.observed_frequency(q, s, 0.0, 1.0) == 1.0
    np.testing.assert_array_equal(stats.observed_frequency(q, s, [0.02, 0.05], 0.4), [0.25, 0.25])


def test_table_one():
    q, s = _cone_points(3000, seed=17)
    fitted, observed = stats.table_one(paper.PAPER_ALPHA, paper.PAPER_E1, paper.PAPER_E2, q, s)
    assert fitted.shape == observed.shape == paper.PAPER_TABLE_ONE.shape == (4, 3)
    assert fitted[1, 2] == pytest.approx(
        stats.region_probability(paper.PAPER_ALPHA, paper.PAPER_E1, paper.PAPER_E2, 0.05, 0.6),
        abs=0,
    )
    assert observed[2, 1] == stats.observed_frequency(q, s, 0.10, 0.4)


# ----------------------------------------------------------------------------- bad input
GOOD_X = np.random.default_rng(0).dirichlet([1.0, 2.0, 3.0], 100)
E1, E2 = paper.PAPER_E1, paper.PAPER_E2

BAD_CALLS = [
    ("q", lambda: stats.envelope_triangle([], [])),
    ("q", lambda: stats.envelope_triangle([[1.0, 2.0]], [[1.0, 2.0]])),
    ("q, s", lambda: stats.envelope_triangle([1.0, 2.0], [1.0])),
    ("q", lambda: stats.envelope_triangle([1.0, np.nan], [1.0, 2.0])),
    ("s", lambda: stats.envelope_triangle([1.0, 2.0], [1.0, np.inf])),
    ("q", lambda: stats.envelope_triangle([0.0, 1.0], [1.0, 1.0])),
    ("s", lambda: stats.envelope_triangle([1.0, 1.0], [-1.0, 1.0])),
    ("q, s", lambda: stats.envelope_triangle([1.0, 2.0], [1.0, 2.0])),
    ("e1", lambda: stats.to_simplex([1.0], [1.0], [1.0, 2.0, 3.0], E2)),
    ("e2", lambda: stats.to_simplex([1.0], [1.0], E1, [np.nan, 1.0])),
    ("e1, e2", lambda: stats.to_simplex([1.0], [1.0], [1.0, 1.0], [2.0, 2.0])),
    ("q", lambda: stats.to_simplex([np.nan], [1.0], E1, E2)),
    ("x", lambda: stats.from_simplex(GOOD_X[:, :2], E1, E2)),
    ("x", lambda: stats.from_simplex(GOOD_X * 2, E1, E2)),
    ("x", lambda: stats.from_simplex(np.empty((0, 3)), E1, E2)),
    ("x", lambda: stats.fit_dirichlet(np.empty((0, 3)))),
    ("x", lambda: stats.fit_dirichlet(GOOD_X[:, 0])),
    ("x", lambda: stats.fit_dirichlet(GOOD_X[:1])),
    ("x", lambda: stats.fit_dirichlet(np.where(GOOD_X == GOOD_X[0, 0], np.nan, GOOD_X))),
    ("x", lambda: stats.fit_dirichlet(GOOD_X * 1.01)),
    ("x", lambda: stats.fit_dirichlet(np.vstack([GOOD_X, [[-0.1, 0.5, 0.6]]]))),
    ("tol", lambda: stats.fit_dirichlet(GOOD_X, tol=0)),
    ("max_iter", lambda: stats.fit_dirichlet(GOOD_X, max_iter=0)),
    ("method", lambda: stats.fit_dirichlet(GOOD_X, method="em")),
    ("boundary", lambda: stats.fit_dirichlet(GOOD_X, boundary="ignore")),
    ("eps", lambda: stats.fit_dirichlet(GOOD_X, eps=0.5)),
    ("eps", lambda: stats.fit_dirichlet(GOOD_X, eps=1e-20)),
    (
        "x",
        lambda: stats.fit_dirichlet(np.array([[0.0, 0.5, 0.5], [0.5, 0.5, 0.0]]), boundary="drop"),
    ),
    ("alpha", lambda: stats.dirichlet_covariance([1.0, -2.0], 10)),
    ("n", lambda: stats.dirichlet_covariance([1.0, 2.0], 0)),
    ("alpha", lambda: stats.chi2_test(GOOD_X, [1.0, 2.0])),
    ("alpha", lambda: stats.chi2_test(GOOD_X, [1.0, 0.0, 2.0])),
    ("alpha", lambda: stats.chi2_test(GOOD_X, [1.0, np.nan, 2.0])),
    ("x", lambda: stats.chi2_test(GOOD_X - 0.1, [1.0, 2.0, 3.0])),
    ("bins", lambda: stats.chi2_test(GOOD_X, [1.0, 2.0, 3.0], bins=1)),
    ("bins", lambda: stats.chi2_test(GOOD_X, [1.0, 2.0, 3.0], bins=(2, 2, 2))),
    ("bins", lambda: stats.chi2_test(GOOD_X, [1.0, 2.0, 3.0], bins=10)),
    ("n_sim", lambda: stats.chi2_test(GOOD_X, [1.0, 2.0, 3.0], n_sim=0)),
    ("alpha", lambda: stats.region_probability([1.0, 2.0], E1, E2, 0.1, 0.2)),
    ("alpha", lambda: stats.region_probability([1.0, -2.0, 3.0], E1, E2, 0.1, 0.2)),
    ("e1", lambda: stats.region_probability([1.0, 2.0, 3.0], [np.inf, 0.0], E2, 0.1, 0.2)),
    ("q_min", lambda: stats.region_probability([1.0, 2.0, 3.0], E1, E2, np.nan, 0.2)),
    ("s_max", lambda: stats.region_probability([1.0, 2.0, 3.0], E1, E2, 0.1, [])),
    (
        "q_min, s_max",
        lambda: stats.region_probability([1.0, 2.0, 3.0], E1, E2, [0.1, 0.2], [0.1, 0.2, 0.3]),
    ),
    ("q", lambda: stats.observed_frequency([], [], 0.1, 0.2)),
    ("s_max", lambda: stats.observed_frequency([1.0], [1.0], 0.1, np.nan)),
    ("q_mins", lambda: stats.table_one([1.0, 2.0, 3.0], E1, E2, [0.1], [0.1], q_mins=[[0.1]])),
]


@pytest.mark.parametrize(
    "name, call", BAD_CALLS, ids=[f"{i}-{n}" for i, (n, _) in enumerate(BAD_CALLS)]
)
def test_bad_input_raises_value_error_naming_argument(name, call):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value).startswith(name + ":"), str(info.value)


# ----------------------------------------------------------------------------- plotting
def test_plots_write_files(tmp_path):
    pytest.importorskip("matplotlib")
    from fgrasp.plotting import stats as pstats

    x = _rng(18).dirichlet(ALPHA, 2000)
    for path in (
        pstats.plot_simplex_points(x, tmp_path / "fig3_right.png"),
        pstats.plot_density_vs_histogram(x, ALPHA, tmp_path / "fig4.png"),
    ):
        assert path.exists() and path.stat().st_size > 1000
