"""Tests of fgrasp.surfaces: the parametric surfaces of Sec. IV-C (from "Grasp Moduli Spaces"),
their area-uniform sampling and the enumeration of contact triples."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fgrasp import surfaces as fs
from fgrasp.surfaces import SURFACES, Surface, all_triples, triple_grasps

NAMES = ["bottle", "jar", "box", "twisted_tube"]


def _grid(nu: int, nt: int, margin: float = 0.0) -> np.ndarray:
    u = np.linspace(margin, 1.0 - margin, nu)
    t = np.linspace(0.0, 2.0 * np.pi, nt, endpoint=False)
    return np.stack(np.meshgrid(u, t, indexing="ij"), axis=-1)


def _random_uv(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.stack([rng.random(n), rng.random(n) * 2.0 * np.pi], axis=-1)


def _cone(*, derivatives: bool) -> Surface:
    """A wavy cone whose derivatives are known in closed form."""

    def f(u, t):
        return 0.5 - 0.3 * u + 0.05 * np.cos(3.0 * t) * (1.0 + u * u)

    kw = {}
    if derivatives:
        kw = dict(
            f_u=lambda u, t: -0.3 + 0.1 * u * np.cos(3.0 * t),
            f_theta=lambda u, t: -0.15 * np.sin(3.0 * t) * (1.0 + u * u),
        )
    return Surface(f, -0.4, 0.6, name="cone", **kw)


def _chi2_pvalue(stat: float, dof: int) -> float:
    """Upper tail of chi^2_dof (Wilson-Hilferty; accurate to ~1e-3 for dof > 30)."""
    z = ((stat / dof) ** (1.0 / 3.0) - (1.0 - 2.0 / (9.0 * dof))) / math.sqrt(2.0 / (9.0 * dof))
    return 0.5 * math.erfc(z / math.sqrt(2.0))


def _cell_probabilities(surface: Surface, u_edges: np.ndarray, t_edges: np.ndarray) -> np.ndarray:
    """Area fractions of the (u, theta) cells, by Gauss-Legendre inside each cell."""
    x, w = np.polynomial.legendre.leggauss(12)

    def nodes(edges):
        half = 0.5 * np.diff(edges)
        pts = edges[:-1, None] + half[:, None] * (x + 1.0)
        return pts, half[:, None] * w

    (uq, uw), (tq, tw) = nodes(u_edges), nodes(t_edges)
    uv = np.stack(np.meshgrid(uq.ravel(), tq.ravel(), indexing="ij"), axis=-1)
    dA = surface.area_element(uv) * np.outer(uw.ravel(), tw.ravel())
    cells = dA.reshape(len(u_edges) - 1, 12, len(t_edges) - 1, 12).sum(axis=(1, 3))
    return cells / cells.sum()


def _chi2(surface: Surface, uv: np.ndarray, nu: int = 10, nt: int = 12) -> tuple[float, int]:
    u_edges = np.linspace(0.0, 1.0, nu + 1)
    t_edges = np.linspace(0.0, 2.0 * np.pi, nt + 1)
    counts, _, _ = np.histogram2d(uv[:, 0], uv[:, 1], bins=[u_edges, t_edges])
    expected = _cell_probabilities(surface, u_edges, t_edges) * len(uv)
    assert expected.min() > 5.0  # chi-square needs populated cells
    return float(((counts - expected) ** 2 / expected).sum()), nu * nt - 1


# -- local geometry ----------------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_normals_unit_and_inward(name):
    s = SURFACES[name]
    uv = _random_uv(np.random.default_rng(1), 2000)
    c, n = s.point(uv), s.normal(uv)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-12)
    # Star-shaped about the axis: the axis point at the same height lies on the inner side.
    axis_point = np.zeros_like(c)
    axis_point[:, 2] = c[:, 2]
    assert np.all(np.sum(n * (axis_point - c), axis=-1) > 0.0)


def test_normal_inward_when_ends_are_swapped():
    # b < a reverses t_u, hence t_u x t_theta; normal() must still point inward.
    up = _cone(derivatives=True)
    down = Surface(lambda u, t: up.f(1.0 - u, t), up.b, up.a)  # the same surface, reversed
    uv = _random_uv(np.random.default_rng(2), 500)
    flipped = np.stack([1.0 - uv[:, 0], uv[:, 1]], axis=-1)
    np.testing.assert_allclose(down.point(flipped), up.point(uv), atol=1e-15)
    np.testing.assert_allclose(down.normal(flipped), up.normal(uv), atol=1e-9)
    c, n = up.point(uv), up.normal(uv)
    assert np.all(np.sum(n[:, :2] * -c[:, :2], axis=-1) > 0.0)


@pytest.mark.parametrize("name", NAMES)
def test_tangents_area_normal_match_finite_differences_of_point(name):
    s = SURFACES[name]
    uv = _random_uv(np.random.default_rng(3), 400)
    uv[:, 0] = 0.02 + 0.96 * uv[:, 0]
    h = 1e-5
    du, dt = np.array([h, 0.0]), np.array([0.0, h])
    fd_u = (s.point(uv + du) - s.point(uv - du)) / (2 * h)
    fd_t = (s.point(uv + dt) - s.point(uv - dt)) / (2 * h)
    t_u, t_t = s.tangents(uv)
    np.testing.assert_allclose(t_u, fd_u, atol=1e-5 * np.abs(fd_u).max())
    np.testing.assert_allclose(t_t, fd_t, atol=1e-6)
    cross = np.cross(fd_u, fd_t)
    np.testing.assert_allclose(s.area_element(uv), np.linalg.norm(cross, axis=-1), rtol=1e-5)
    n = s.normal(uv)
    unit_t = fd_t / np.linalg.norm(fd_t, axis=-1, keepdims=True)
    assert np.abs(np.sum(n * unit_t, axis=-1)).max() < 1e-6
    np.testing.assert_allclose(s.point(uv)[:, 2], s.a + uv[:, 0] * (s.b - s.a), atol=1e-15)


@pytest.mark.parametrize("name", NAMES)
def test_analytic_derivatives_of_the_four_surfaces_match_numerical(name):
    s = SURFACES[name]
    numeric = Surface(s.f, s.a, s.b, name="numeric")
    uv = _random_uv(np.random.default_rng(4), 1000)
    for exact, approx in zip(s.tangents(uv), numeric.tangents(uv)):
        np.testing.assert_allclose(approx, exact, atol=1e-7 * max(1.0, np.abs(exact).max()))


def test_user_surface_without_derivatives_matches_analytic():
    exact, numeric = _cone(derivatives=True), _cone(derivatives=False)
    uv = _random_uv(np.random.default_rng(5), 1000)
    for a, b in zip(exact.tangents(uv), numeric.tangents(uv)):
        np.testing.assert_allclose(b, a, atol=1e-10)
    np.testing.assert_allclose(numeric.normal(uv), exact.normal(uv), atol=1e-10)
    np.testing.assert_allclose(numeric.area_element(uv), exact.area_element(uv), rtol=1e-10)
    np.testing.assert_allclose(numeric.center_of_mass, exact.center_of_mass, atol=1e-10)
    uv_s, points, normals = numeric.sample(50, seed=0)
    np.testing.assert_allclose(points, exact.point(uv_s), atol=1e-15)
    np.testing.assert_allclose(normals, exact.normal(uv_s), atol=1e-10)


def test_scalar_valued_f_broadcasts():
    cyl = Surface(lambda u, t: 0.25, -0.5, 0.5)
    uv = _grid(5, 7)
    np.testing.assert_allclose(np.linalg.norm(cyl.point(uv)[..., :2], axis=-1), 0.25)
    np.testing.assert_allclose(cyl.area_element(uv), 0.25, rtol=1e-12)
    np.testing.assert_allclose(cyl.area, 2 * np.pi * 0.25, rtol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_cone_tangent_unit_orthogonal_and_continuous(name):
    s = SURFACES[name]
    uv = _grid(40, 2000)
    t, n = s.cone_tangent(uv), s.normal(uv)
    np.testing.assert_allclose(np.linalg.norm(t, axis=-1), 1.0, atol=1e-12)
    assert np.abs(np.sum(t * n, axis=-1)).max() < 1e-12
    # No jumps along theta (step 2pi/2000, periodic) or along u (step 1/39).
    jump_theta = np.linalg.norm(np.diff(t, axis=1, append=t[:, :1]), axis=-1).max()
    assert jump_theta < 0.05
    fine_u = s.cone_tangent(np.swapaxes(_grid(2000, 40), 0, 1))
    assert np.linalg.norm(np.diff(fine_u, axis=1), axis=-1).max() < 0.05


def test_wrap():
    s = SURFACES["twisted_tube"]
    uv = np.array([[0.3, -0.5], [0.7, 7.0], [-0.2, 2 * np.pi], [1.4, -4 * np.pi]])
    w = s.wrap(uv)
    np.testing.assert_allclose(w[:, 0], [0.3, 0.7, 0.0, 1.0])
    assert np.all((w[:, 1] >= 0.0) & (w[:, 1] < 2 * np.pi))
    np.testing.assert_allclose(s.point(w[:2]), s.point(uv[:2]), atol=1e-14)  # θ is periodic
    np.testing.assert_allclose(w[2:, 1], 0.0, atol=1e-12)


# -- global quantities -------------------------------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_surfaces_fit_in_unit_ball_and_are_positive(name):
    s = SURFACES[name]
    uv = _grid(801, 1441)
    assert np.linalg.norm(s.point(uv), axis=-1).max() <= 1.0
    assert s.radius(uv).min() > 0.0


@pytest.mark.parametrize("name", NAMES)
def test_center_of_mass_matches_fine_triangle_mesh(name):
    s = SURFACES[name]
    # Finer in u near the ends, where the caps and lips change fast.
    u = np.linspace(0.0, 1.0, 801)
    u = np.unique(np.concatenate([u, np.linspace(0.0, 0.06, 401), np.linspace(0.94, 1.0, 401)]))
    t = np.linspace(0.0, 2.0 * np.pi, 801)
    p = s.point(np.stack(np.meshgrid(u, t, indexing="ij"), axis=-1))
    a, b, c, d = p[:-1, :-1], p[1:, :-1], p[1:, 1:], p[:-1, 1:]
    total, moment = 0.0, np.zeros(3)
    for x0, x1, x2 in ((a, b, c), (a, c, d)):
        area = 0.5 * np.linalg.norm(np.cross(x1 - x0, x2 - x0), axis=-1)
        total += area.sum()
        moment += np.einsum("ij,ijk->k", area, (x0 + x1 + x2) / 3.0)
    np.testing.assert_allclose(s.center_of_mass, moment / total, atol=1e-5)
    np.testing.assert_allclose(s.area, total, rtol=1e-4)


def test_center_of_mass_of_a_frustum_is_known():
    # Lateral surface of a frustum, radii r0 -> r1 over height H: centroid height
    # H (r0 + 2 r1) / (3 (r0 + r1)) above the r0 end.
    r0, r1, a, b = 0.5, 0.2, -0.3, 0.7
    s = Surface(lambda u, t: r0 + (r1 - r0) * u + 0 * t, a, b)
    expect = a + (b - a) * (r0 + 2 * r1) / (3 * (r0 + r1))
    np.testing.assert_allclose(s.center_of_mass, [0.0, 0.0, expect], atol=1e-12)


# -- sampling ----------------------------------------------------------------------------
def test_sample_shapes_reproducible_and_consistent():
    s = SURFACES["jar"]
    uv, points, normals = s.sample(1000, seed=7)
    assert uv.shape == (1000, 2) and points.shape == (1000, 3) and normals.shape == (1000, 3)
    assert np.all((uv[:, 0] >= 0) & (uv[:, 0] <= 1) & (uv[:, 1] >= 0) & (uv[:, 1] < 2 * np.pi))
    np.testing.assert_allclose(points, s.point(uv), atol=1e-15)
    np.testing.assert_allclose(normals, s.normal(uv), atol=1e-15)
    again = s.sample(1000, seed=7)
    np.testing.assert_array_equal(again[0], uv)
    other = s.sample(1000, seed=8)
    assert not np.allclose(other[0], uv)
    assert len(np.unique(uv, axis=0)) == 1000


def test_sample_is_stratified():
    # 100 = 10 x 10 strata of the unit square map to 10 marginal-probability bands in u,
    # each holding exactly 10 samples.
    s = SURFACES["bottle"]
    uv, _, _ = s.sample(100, seed=3)
    cdf = np.concatenate(
        [
            [0.0],
            np.cumsum(
                _cell_probabilities(s, np.linspace(0, 1, 2001), np.array([0, 2 * np.pi]))[:, 0]
            ),
        ]
    )
    band = np.floor(np.interp(uv[:, 0], np.linspace(0, 1, 2001), cdf) * 10 + 1e-9).astype(int)
    np.testing.assert_array_equal(np.bincount(np.clip(band, 0, 9), minlength=10), 10)


@pytest.mark.parametrize("name", NAMES)
def test_sample_is_area_uniform(name):
    s = SURFACES[name]
    uv, _, _ = s.sample(20000, seed=11)
    stat, dof = _chi2(s, uv)
    assert _chi2_pvalue(stat, dof) > 1e-3, (stat, dof)


def test_chi_square_rejects_naive_parameter_sampling():
    # The box's caps hold much more area per (u, theta) cell than its sides.
    s = SURFACES["box"]
    rng = np.random.default_rng(11)
    k = 142  # jittered 142 x 142 strata, uniform in (u, theta): as stratified as sample()
    cells = rng.choice(k * k, 20000, replace=False)
    xi = (np.stack([cells // k, cells % k], axis=-1) + rng.random((20000, 2))) / k
    naive = xi * [1.0, 2.0 * np.pi]
    stat, dof = _chi2(s, naive)
    assert _chi2_pvalue(stat, dof) < 1e-12, (stat, dof)


# -- triples -----------------------------------------------------------------------------
def test_all_triples_visits_each_triple_once():
    t = all_triples(100)
    assert t.shape == (161700, 3) and t.shape[0] == math.comb(100, 3)
    assert np.issubdtype(t.dtype, np.integer)
    assert np.all((t[:, 0] < t[:, 1]) & (t[:, 1] < t[:, 2])) and t.min() == 0 and t.max() == 99
    assert len(np.unique(t, axis=0)) == len(t)
    code = (t[:, 0] * 100 + t[:, 1]) * 100 + t[:, 2]
    assert np.all(np.diff(code) > 0)  # lexicographic
    np.testing.assert_array_equal(all_triples(3), [[0, 1, 2]])
    assert all_triples(2).shape == (0, 3) and all_triples(0).shape == (0, 3)


def test_triple_grasps_gathers_rows():
    rng = np.random.default_rng(6)
    p, n, t = rng.normal(size=(3, 6, 3))
    tri = all_triples(6)
    c, nn, tt = triple_grasps(p, n, t, tri)
    assert c.shape == nn.shape == tt.shape == (20, 3, 3)
    np.testing.assert_array_equal(c[7], p[tri[7]])
    np.testing.assert_array_equal(nn[19], n[[3, 4, 5]])
    np.testing.assert_array_equal(tt[0], t[[0, 1, 2]])
    assert triple_grasps(p, n, None, tri)[2] is None


# -- bad input ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: Surface(0.3, -0.5, 0.5), "^f: expected a callable"),
        (lambda: Surface(lambda u, t: 0.3, 0.5, 0.5), "^b: expected a height other than a"),
        (lambda: Surface(lambda u, t: 0.3, float("nan"), 0.5), "^a: expected a finite number"),
        (lambda: Surface(lambda u, t: 0.3, -0.5, "top"), "^b: expected a finite number"),
        (lambda: Surface(lambda u, t: np.cos(t), -0.5, 0.5), "^f: expected finite values > 0"),
        (
            lambda: Surface(lambda u, t: np.ones(3), -0.5, 0.5),
            r"^f\(u, theta\): expected an array broadcastable",
        ),
        (lambda: Surface(lambda u, t: 0.3, -0.5, 0.5, f_u=1.0), "^f_u: expected a callable"),
        (
            lambda: Surface(lambda u, t: 0.3, -0.5, 0.5, fd_step=0.0),
            "^fd_step: expected a finite number > 0",
        ),
        (lambda: SURFACES["jar"].point(np.zeros((4, 3))), r"^uv: expected shape \(\.\.\., 2\)"),
        (lambda: SURFACES["jar"].normal([np.nan, 0.0]), "^uv: expected finite values"),
        (lambda: SURFACES["jar"].sample(0), "^count: expected an integer in \\[1, "),
        (lambda: SURFACES["jar"].sample(2.5), "^count: expected an integer"),
        (lambda: SURFACES["jar"].sample(10, grid=0), "^grid: expected an integer in \\[1, "),
        (lambda: all_triples(-1), "^l: expected an integer in \\[0, "),
        (lambda: all_triples(4.0), "^l: expected an integer"),
        (
            lambda: triple_grasps(np.zeros((5, 2)), np.zeros((5, 3)), None, all_triples(5)),
            "^points",
        ),
        (
            lambda: triple_grasps(np.zeros((5, 3)), np.zeros((4, 3)), None, all_triples(5)),
            "^normals",
        ),
        (
            lambda: triple_grasps(np.zeros((5, 3)), np.zeros((5, 3)), np.zeros(3), all_triples(5)),
            "^tangents",
        ),
        (
            lambda: triple_grasps(np.zeros((5, 3)), np.zeros((5, 3)), None, all_triples(6)),
            "^triples",
        ),
        (
            lambda: triple_grasps(np.zeros((5, 3)), np.zeros((5, 3)), None, np.zeros((2, 4), int)),
            "^triples",
        ),
        (
            lambda: triple_grasps(np.zeros((5, 3)), np.zeros((5, 3)), None, np.zeros((2, 3))),
            "^triples",
        ),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_tolerance_constants_are_the_papers():
    assert fs.SAMPLING_GRID == 60 and fs.BISECTION_STEPS == 30


def test_plot_functions_write_pngs(tmp_path):
    pytest.importorskip("matplotlib")
    from fgrasp.plotting.surfaces import plot_surface, plot_surfaces_grid

    s = SURFACES["bottle"]
    uv, points, _ = s.sample(30, seed=0)
    one = plot_surface(s, tmp_path / "bottle.png", contacts=points, grasp=uv[:3])
    grid = plot_surfaces_grid({k: SURFACES[k] for k in ("bottle", "box")}, tmp_path / "grid.png")
    for path in (one, grid):
        with open(path, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="^mu"):
        plot_surface(s, tmp_path / "x.png", mu=-1.0)


# -- evaluation of all triples (Sec. IV-C, Fig. 6) ---------------------------------------------
@pytest.fixture(scope="module")
def tube_eval():
    return fs.evaluate_triples(SURFACES["twisted_tube"], 12, seed=3, chunk=1000)


def test_evaluate_triples_visits_each_triple_once(tube_eval):
    t = tube_eval.triples
    assert t.shape == (math.comb(12, 3), 3) and tube_eval.q.shape == tube_eval.s.shape == (220,)
    assert np.all((t[:, 0] < t[:, 1]) & (t[:, 1] < t[:, 2]))
    assert len({tuple(row) for row in t}) == 220
    assert tube_eval.uv.shape == (12, 2) and tube_eval.tangents.shape == (12, 3)
    np.testing.assert_allclose(tube_eval.center, SURFACES["twisted_tube"].center_of_mass)
    # Seeded: the samples are those of surface.sample(12, seed=3).
    np.testing.assert_array_equal(tube_eval.uv, SURFACES["twisted_tube"].sample(12, seed=3)[0])
    # The tube has force-closed triples at 0.6, and S is >= 0 and 0 where never force-closed.
    assert np.count_nonzero(tube_eval.q > 0) >= 10
    assert np.all(tube_eval.s >= 0) and np.all(tube_eval.s[tube_eval.q > 0] > 0)


@pytest.mark.parametrize("chunk", [7, 64])
def test_evaluate_triples_invariant_to_chunk_size(tube_eval, chunk):
    r = fs.evaluate_triples(SURFACES["twisted_tube"], 12, seed=3, chunk=chunk)
    np.testing.assert_array_equal(r.q, tube_eval.q)  # unchunked (one block of 220) vs chunked
    np.testing.assert_array_equal(r.s, tube_eval.s)


def test_evaluate_triples_invariant_to_threads(tube_eval):
    r = fs.evaluate_triples(SURFACES["twisted_tube"], 12, seed=3, chunk=50, threads=1)
    np.testing.assert_array_equal(r.q, tube_eval.q)
    np.testing.assert_array_equal(r.s, tube_eval.s)


def test_evaluate_triples_agrees_with_direct_quality_and_literal_sensitivity(tube_eval):
    import fgrasp

    s = SURFACES["twisted_tube"]
    r = tube_eval
    pick = np.concatenate([np.flatnonzero(r.q > 0)[:4], np.flatnonzero(r.q == 0)[:2]])
    for t in pick:
        uv = r.uv[r.triples[t]]
        kw = dict(center=s.center_of_mass, tangents=s.cone_tangent(uv), method="qhull")
        q = fgrasp.quality(s.point(uv), s.normal(uv), 0.6, **kw)
        assert q == pytest.approx(r.q[t], abs=1e-12)
        lit = fgrasp.sensitivity(s.point(uv), s.normal(uv), 0.2, 1.0, 20, algorithm="literal", **kw)
        assert lit == pytest.approx(r.s[t], abs=1e-12)
    phi = r.phi
    fc = r.q > 0
    np.testing.assert_allclose(phi[fc], r.q[fc] / r.s[fc])
    assert np.all(phi[~fc & (r.s == 0)] == 0)


def test_evaluate_triples_several_mus_without_sensitivity(tube_eval):
    r = fs.evaluate_triples(
        SURFACES["twisted_tube"], 12, seed=3, mu=[0.2, 0.6, 1.0], with_sensitivity=False
    )
    assert r.q.shape == (220, 3) and r.s is None and r.mu == (0.2, 0.6, 1.0)
    np.testing.assert_array_equal(r.q[:, 1], tube_eval.q)
    assert np.all(np.diff(r.q, axis=1) >= -1e-12)  # nested cones: Q non-decreasing in mu
    with pytest.raises(ValueError, match="phi"):
        _ = r.phi


def test_evaluate_triples_progress_sees_every_block():
    seen = []

    def progress(it):
        for x in it:
            seen.append(x)
            yield x

    fs.evaluate_triples(SURFACES["box"], 6, chunk=6, progress=progress, with_sensitivity=False)
    assert seen == [0, 6, 12, 18]  # C(6, 3) = 20 triples in blocks of 6


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(count=2), "^count: expected an integer in \\[3, "),
        (dict(chunk=0), "^chunk: expected an integer in \\[1, "),
        (dict(mu=[[0.6]]), "^mu: expected a float or a 1-D array"),
    ],
)
def test_evaluate_triples_bad_input(kw, match):
    with pytest.raises(ValueError, match=match):
        fs.evaluate_triples(SURFACES["box"], **{"count": 5, **kw})
    with pytest.raises(ValueError, match="^surface"):
        fs.evaluate_triples("box", 5)


def test_fig1_pair_rule_on_hand_built_values():
    from fgrasp.experiments.surfaces import select_pair

    # Columns: Q_0.2, Q_0.6, Q_1, S.  Triple 0 is stable at 0.2; 1 and 2 beat it narrowly at 0.6
    # and 1 but are not stable at 0.2; 3 beats it by too much; 4 is below the median Q_0.6 (0.08).
    v = np.array(
        [
            [0.010, 0.080, 0.140, 0.16],
            [0.000, 0.084, 0.150, 0.20],
            [0.000, 0.085, 0.145, 0.23],
            [0.000, 0.120, 0.200, 0.30],
            [0.005, 0.010, 0.020, 0.02],
            [0.000, 0.020, 0.040, 0.05],
            [0.000, 0.020, 0.050, 0.06],
        ]
    )
    assert select_pair(*v.T) == (0, 2)  # the admissible rival with the largest S ratio
    v[0, 0] = 0.0  # nothing stable at 0.2 except triple 4
    assert select_pair(*v.T) is None


@pytest.mark.parametrize("name", NAMES)
def test_contact_frame_is_point_normal_and_cone_tangent(name):
    s = SURFACES[name]
    uv = _grid(7, 11)
    point, normal, tangent = s.contact_frame(uv)
    assert np.array_equal(point, s.point(uv))
    assert np.array_equal(normal, s.normal(uv))
    assert np.array_equal(tangent, s.cone_tangent(uv))


@pytest.mark.parametrize("name", NAMES)
def test_joint_derivatives_equal_the_separate_ones(name):
    s = SURFACES[name]
    uv = _grid(9, 13)
    u, th = uv[..., 0], uv[..., 1]
    f, fu, ft = s.derivatives(u, th)
    assert np.array_equal(np.broadcast_to(f, u.shape), np.broadcast_to(s.f(u, th), u.shape))
    assert np.array_equal(np.broadcast_to(fu, u.shape), np.broadcast_to(s.f_u(u, th), u.shape))
    assert np.array_equal(np.broadcast_to(ft, u.shape), np.broadcast_to(s.f_theta(u, th), u.shape))
    separate = dataclasses.replace(s, derivatives=None)
    assert np.array_equal(s.normal(uv), separate.normal(uv))
    assert np.array_equal(s.cone_tangent(uv), separate.cone_tangent(uv))


def test_derivatives_must_return_three_arrays():
    bad = Surface(lambda u, t: 1.0 + 0.0 * u, -0.5, 0.5, derivatives=lambda u, t: (u, t))
    with pytest.raises(ValueError, match="derivatives"):
        bad.normal(_grid(3, 3))
    with pytest.raises(ValueError, match="derivatives"):
        Surface(lambda u, t: 1.0 + 0.0 * u, -0.5, 0.5, derivatives=3)


@pytest.mark.parametrize("name", NAMES)
def test_second_derivatives_of_the_four_surfaces_match_differences_of_the_first(name):
    s = SURFACES[name]
    uv = _random_uv(np.random.default_rng(6), 1000)
    u, th = uv[..., 0], uv[..., 1]
    h = 1e-5
    fuu, fut, ftt = (np.broadcast_to(x, u.shape) for x in s.second_derivatives(u, th))
    d_u = (np.asarray(s.f_u(u + h, th)) - s.f_u(u - h, th)) / (2 * h)
    d_t = (np.asarray(s.f_theta(u, th + h)) - s.f_theta(u, th - h)) / (2 * h)
    d_ut = (np.asarray(s.f_u(u, th + h)) - s.f_u(u, th - h)) / (2 * h)
    for exact, approx in ((fuu, d_u), (ftt, d_t), (fut, d_ut)):
        np.testing.assert_allclose(exact, approx, atol=1e-5 * max(1.0, np.abs(exact).max()))


@pytest.mark.parametrize("name", NAMES)
def test_exact_frame_derivatives_are_the_limit_of_fourth_order_differences(name):
    """The frame's derivatives from second derivatives: 4th-order central differences of
    `contact_frame` converge to them at their order (the error falls about 16x per halving
    of the step), so they are the derivatives and not a nearby approximation."""
    s = SURFACES[name]
    uv, _, _ = s.sample(500, seed=3)
    dp, dn, dt = s.frame_derivatives(uv)
    t_u, t_th = s.tangents(uv)
    assert np.array_equal(dp, np.stack([t_u, t_th], axis=-2))

    def error(h):
        out = []
        for exact, which in ((dn, 1), (dt, 2)):
            approx = np.empty_like(exact)
            for k in range(2):
                e = np.zeros(2)
                e[k] = h
                at = [s.contact_frame(uv + j * e)[which] for j in (1, -1, 2, -2)]
                approx[..., k, :] = (8 * (at[0] - at[1]) - (at[2] - at[3])) / (12 * h)
            out.append(np.abs(approx - exact).max() / np.abs(exact).max())
        return np.array(out)

    coarse, fine = error(1e-3), error(5e-4)
    assert np.all((fine < 1e-3) & ((fine < 1e-9) | (coarse / fine > 10))), (coarse, fine)
    # Without second derivatives: the central differences of the frame, close to the same.
    fd = dataclasses.replace(s, second_derivatives=None).frame_derivatives(uv)
    np.testing.assert_allclose(fd[1], dn, atol=1e-5 * np.abs(dn).max())
    np.testing.assert_allclose(fd[2], dt, atol=1e-5 * np.abs(dt).max())


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("second", [True, False])
def test_frame_and_derivatives_are_the_two_calls_bit_for_bit(name, second):
    """The synthesis gradients take the frame and its derivatives from one call; they are the
    arrays of `contact_frame` and `frame_derivatives` to the last bit, with and without second
    derivatives, so ascent trajectories do not depend on which one a caller uses."""
    s = SURFACES[name] if second else dataclasses.replace(SURFACES[name], second_derivatives=None)
    uv = _random_uv(np.random.default_rng(8), 300).reshape(100, 3, 2)
    frame, derivatives = s.frame_and_derivatives(uv)
    for got, want in zip(frame + derivatives, s.contact_frame(uv) + s.frame_derivatives(uv)):
        assert got.shape == want.shape and np.array_equal(got, want)


def test_second_derivatives_errors_name_the_argument():
    shape = dict(derivatives=lambda u, t: (1.0 + 0.0 * u, 0.0 * u, 0.0 * u))
    bad = Surface(
        lambda u, t: 1.0 + 0.0 * u, -0.5, 0.5, second_derivatives=lambda u, t: (u,), **shape
    )
    with pytest.raises(ValueError, match="^second_derivatives: expected a tuple"):
        bad.frame_derivatives(_grid(3, 3))

    def raises(u, t):
        raise ZeroDivisionError("boom")

    failing = Surface(lambda u, t: 1.0 + 0.0 * u, -0.5, 0.5, second_derivatives=raises, **shape)
    with pytest.raises(ValueError, match="^second_derivatives: the function raised") as info:
        failing.frame_derivatives(_grid(3, 3))
    assert isinstance(info.value.__cause__, ZeroDivisionError)
    with pytest.raises(ValueError, match="^second_derivatives: expected a callable"):
        Surface(lambda u, t: 1.0 + 0.0 * u, -0.5, 0.5, second_derivatives=3)
