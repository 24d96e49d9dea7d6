"""Exact gradients of Q^ against finite differences, kinks, and the unresisted wrench."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import nnls
from scipy.spatial import ConvexHull

import fgrasp
from fgrasp import synthesis as sy
from fgrasp._validate import grasp_batch
from fgrasp.options import QualityOptions
from fgrasp.quality import evaluate
from fgrasp.surfaces import SURFACES, all_triples
from fgrasp.synthesis.objectives import PhiObjective, SignedQuality

EDGES = 4
SCALE = 0.7  # a torque scale other than 1, with a centre away from the origin


def _random_grasps(rng, n, m):
    c = rng.normal(size=(n, m, 3))
    c /= np.linalg.norm(c, axis=2, keepdims=True)
    normals = -c + 0.4 * rng.normal(size=c.shape)
    tangents = rng.normal(size=c.shape)
    center = 0.2 * rng.normal(size=(n, 3))
    mu = rng.uniform(0.2, 1.0, size=n)
    return c, normals, tangents, center, mu


def _hull_facets(w):
    """Distinct hyperplanes of conv W by scipy's qhull: unit outward normals and offsets."""
    hull = ConvexHull(w, qhull_options="Q0")
    a, b = hull.equations[:, :6], -hull.equations[:, 6]
    order = np.argsort(b)
    return a[order], b[order]


def _margin(w):
    """The least offset, the gap to the next hyperplane's, and that least facet's normal."""
    a, b = _hull_facets(w)
    other = np.linalg.norm(a - a[0], axis=1) > 1e-6
    return b[0], (b[other].min() - b[0]) if other.any() else np.inf, a[0]


def _signed(c, n, t, z, mu, s, **contact):
    """Q^ of a batch with one friction value per grasp (`contact`: the contact model)."""
    grasps = grasp_batch(c, n, z, t)
    options = QualityOptions(edges=EDGES, torque_scale=s, **contact)
    return evaluate(grasps, mu, "signed", options, mu_per_grasp=True)[:, 0]


def _central_differences(c, n, t, z, mu, s, h=1e-6, **contact):
    """Central differences of Q^ in every input entry, each (k, entries): contacts, normals,
    tangents, center, mu, torque_scale."""
    out = []
    args = [c, n, t, z, mu]
    for slot in range(5):
        x = args[slot]
        d = np.empty((len(c), x[0].size))
        for e in range(x[0].size):
            sides = []
            for sign in (1, -1):
                y = x.reshape(len(c), -1).copy()
                y[:, e] += sign * h
                moved = list(args)
                moved[slot] = y.reshape(x.shape)
                sides.append(_signed(*moved, s, **contact))
            d[:, e] = (sides[0] - sides[1]) / (2 * h)
        out.append(d)
    up, down = _signed(*args, s + h, **contact), _signed(*args, s - h, **contact)
    out.append(((up - down) / (2 * h))[:, None])
    return out


def _unique_with_margin(g, c, n, t, z, mu, s, margin, **contact):
    """The grasps off the plateau whose least facet leads every other hyperplane by `margin`,
    on scipy's independent hull."""
    chosen = []
    for i in np.flatnonzero(g.value != 0.0):
        w = fgrasp.wrenches(
            c[i], n[i], mu[i], edges=EDGES, center=z[i], tangents=t[i], torque_scale=s, **contact
        )
        least, gap, _ = _margin(w)
        assert abs(least - g.value[i]) < 1e-9
        if gap > margin:
            chosen.append(i)
    return np.array(chosen)


def test_directional_derivatives_match_central_differences_where_the_facet_is_unique():
    rng = np.random.default_rng(3)
    c, n, t, z, mu = _random_grasps(rng, 2000, 4)
    g = fgrasp.quality_gradient(c, n, mu, edges=EDGES, center=z, tangents=t, torque_scale=SCALE)
    assert np.array_equal(g.value, _signed(c, n, t, z, mu, SCALE))
    plateau = g.value == 0.0
    assert plateau.sum() > 10
    for field in (g.contacts, g.normals, g.tangents, g.center):
        assert np.all(field[plateau] == 0.0)
    assert np.all(g.mu[plateau] == 0.0) and np.all(g.torque_scale[plateau] == 0.0)
    # A step of h moves every offset by at most ~|grad| h << margin: the facet stays the least.
    chosen = _unique_with_margin(g, c, n, t, z, mu, SCALE, 1e-4)
    assert len(chosen) > 1500
    assert not g.kink[chosen].any()
    args = [x[chosen] for x in (c, n, t, z, mu)]
    exact = [x[chosen] for x in (g.contacts, g.normals, g.tangents, g.center, g.mu)]
    h = 1e-6
    for _ in range(3):  # random directions in the space of all inputs at once
        d = [rng.normal(size=x.shape) for x in args]
        plus = _signed(*[x + h * e for x, e in zip(args, d)], SCALE)
        minus = _signed(*[x - h * e for x, e in zip(args, d)], SCALE)
        fd = (plus - minus) / (2 * h)
        ex = sum((e * dd).reshape(len(chosen), -1).sum(axis=1) for e, dd in zip(exact, d))
        assert np.abs(ex - fd).max() < 1e-6 * (1 + np.abs(ex).max())


def test_every_derivative_matches_central_differences():
    rng = np.random.default_rng(4)
    c, n, t, z, mu = _random_grasps(rng, 200, 4)
    g = fgrasp.quality_gradient(c, n, mu, edges=EDGES, center=z, tangents=t, torque_scale=SCALE)
    chosen = _unique_with_margin(g, c, n, t, z, mu, SCALE, 1e-4)
    assert len(chosen) > 100
    fd = _central_differences(*[x[chosen] for x in (c, n, t, z, mu)], SCALE)
    exact = [g.contacts, g.normals, g.tangents, g.center, g.mu[:, None], g.torque_scale[:, None]]
    for e, d in zip(exact, fd):
        e = e[chosen].reshape(len(chosen), -1)
        assert np.abs(e - d).max() < 1e-6 * (1 + np.abs(e).max())


def test_default_tangents_and_a_single_grasp():
    rng = np.random.default_rng(5)
    c, n, _, z, mu = _random_grasps(rng, 300, 4)
    g = fgrasp.quality_gradient(c, n, mu, edges=EDGES, center=z, torque_scale=SCALE)
    assert g.tangents is None
    i = next(
        i
        for i in range(300)
        if g.value[i] != 0.0
        and _margin(
            fgrasp.wrenches(c[i], n[i], mu[i], edges=EDGES, center=z[i], torque_scale=SCALE)
        )[1]
        > 1e-3
    )
    one = fgrasp.quality_gradient(c[i], n[i], mu[i], edges=EDGES, center=z[i], torque_scale=SCALE)
    assert isinstance(one.value, float) and one.normals.shape == (4, 3)
    assert one.value == g.value[i] and np.array_equal(one.normals, g.normals[i])
    h = 1e-6
    for k in range(4):
        for j in range(3):
            up, down = n[i].copy(), n[i].copy()
            up[k, j] += h
            down[k, j] -= h
            q = [
                fgrasp.quality(
                    c[i], x, mu[i], edges=EDGES, center=z[i], torque_scale=SCALE, signed=True
                )
                for x in (up, down)
            ]
            assert abs((q[0] - q[1]) / (2 * h) - one.normals[k, j]) < 1e-6


def test_flat_sets_use_the_distance_to_the_affine_hull():
    rng = np.random.default_rng(11)
    c, n, t, z, mu = _random_grasps(rng, 50, 1)  # one contact: a 2-D polygon, Q^ = -dist
    g = fgrasp.quality_gradient(c, n, mu, edges=EDGES, center=z, tangents=t)
    assert np.all(g.value < 0) and not g.kink.any()
    fd = _central_differences(c, n, t, z, mu, 1.0)
    for e, d in zip([g.contacts, g.normals, g.tangents, g.center], fd[:4]):
        assert np.abs(e.reshape(50, -1) - d).max() < 1e-6


def _symmetric_grasps(rng, n):
    """Two contacts and their images under the half-turn about z (centre on the axis)."""
    c, normals, tangents, _, mu = _random_grasps(rng, n, 2)
    half = np.diag([-1.0, -1.0, 1.0])
    join = lambda x: np.concatenate([x, x @ half], axis=1)  # noqa: E731
    center = np.zeros((n, 3))
    center[:, 2] = 0.1 * rng.normal(size=n)
    return join(c), join(normals), join(tangents), center, mu


def test_kinks_are_flagged_and_their_subgradient_is_in_the_hull_of_the_facets_gradients():
    rng = np.random.default_rng(7)
    c, n, t, z, mu = _symmetric_grasps(rng, 60)
    g = fgrasp.quality_gradient(c, n, mu, edges=EDGES, center=z, tangents=t)
    d = fgrasp.unresisted_wrench(c, n, mu, edges=EDGES, center=z, tangents=t)
    half6 = np.diag([-1.0, -1.0, 1.0, -1.0, -1.0, 1.0])
    # The half-turn maps W onto itself: a least facet it does not fix ties with its image.
    tied = (g.value != 0.0) & (np.linalg.norm(d @ half6 - d, axis=1) > 1e-6)
    assert tied.sum() >= 10
    assert g.kink[tied].all()
    for i in np.flatnonzero(tied)[:10]:
        flat = lambda r: np.concatenate([r.contacts.ravel(), r.normals.ravel()])  # noqa: E731
        sides = []
        for _ in range(12):  # one-sided neighbours: each picks one of the tied facets
            dc = 1e-7 * rng.normal(size=c[i].shape)
            r = fgrasp.quality_gradient(
                c[i] + dc, n[i], mu[i], edges=EDGES, center=z[i], tangents=t[i]
            )
            sides.append(flat(r))
        gs = np.array(sides).T
        target = np.concatenate([g.contacts[i].ravel(), g.normals[i].ravel()])
        weight = 1e3
        alpha, residual = nnls(
            np.vstack([gs, weight * np.ones(gs.shape[1])]), np.concatenate([target, [weight]])
        )
        assert residual < 1e-4 * (1 + np.linalg.norm(target))


def test_unresisted_wrench_against_the_hull_facets():
    rng = np.random.default_rng(13)
    c, n, t, z, mu = _random_grasps(rng, 400, 4)
    d = fgrasp.unresisted_wrench(c, n, mu, edges=EDGES, center=z, tangents=t, torque_scale=SCALE)
    q = _signed(c, n, t, z, mu, SCALE)
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    checked = 0
    for i in range(400):
        w = fgrasp.wrenches(
            c[i], n[i], mu[i], edges=EDGES, center=z[i], tangents=t[i], torque_scale=SCALE
        )
        # The contacts apply at most Q^ along -d: -d is a supporting direction at Q^.
        assert abs((w @ -d[i]).max() - q[i]) < 1e-9
        if q[i] != 0.0:
            least, gap, a = _margin(w)
            if gap > 1e-6:
                assert np.allclose(-d[i], a, atol=1e-8)
                checked += 1
    assert checked > 100


def test_plateau_normal_is_a_pair_hyperplane_found_again_by_svd():
    # Grasps on the Q^ = 0 plateau by construction: a pair whose normals face each other (its
    # forces can cancel) and a third cone leaning off the pair's plane. The unresisted wrench
    # there is the pair hyperplane's normal, which the core takes from a QR; the reference is
    # numpy's SVD kernel of each pair's 2 l wrenches.
    rng = np.random.default_rng(23)
    k = 300
    c = rng.normal(size=(k, 3, 3))
    c /= np.linalg.norm(c, axis=2, keepdims=True)
    a = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    n = np.empty_like(c)
    n[:, 0] = c[:, 1] - c[:, 0] + 0.1 * rng.normal(size=(k, 3))
    n[:, 1] = c[:, 0] - c[:, 1] + 0.1 * rng.normal(size=(k, 3))
    n[:, 2] = -c[:, 2] + 2.0 * a
    mu = rng.uniform(0.1, 0.4, size=k)
    z = 0.2 * rng.normal(size=(k, 3))
    t = rng.normal(size=c.shape)
    q = _signed(c, n, t, z, mu, SCALE)
    d = fgrasp.unresisted_wrench(c, n, mu, edges=EDGES, center=z, tangents=t, torque_scale=SCALE)
    plateau = np.flatnonzero(q == 0.0)
    assert len(plateau) > 150
    for i in plateau:
        w = fgrasp.wrenches(
            c[i], n[i], mu[i], edges=EDGES, center=z[i], tangents=t[i], torque_scale=SCALE
        )
        u = -d[i]
        assert (w @ u).max() < 1e-9  # a supporting hyperplane through the origin
        pairs = [(0, 1), (0, 2), (1, 2)]
        along = [
            abs(
                np.linalg.svd(
                    np.vstack([w[p * EDGES : (p + 1) * EDGES], w[r * EDGES : (r + 1) * EDGES]])
                )[2][-1]
                @ u
            )
            for p, r in pairs
        ]
        assert max(along) > 1.0 - 1e-9


def test_bad_input_names_the_argument():
    c = np.eye(3)
    with pytest.raises(ValueError, match="^mu:"):
        fgrasp.quality_gradient(np.stack([c, c]), -np.stack([c, c]), [0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match="^normals:"):
        fgrasp.quality_gradient(c, np.zeros((3, 3)), 0.5)
    with pytest.raises(ValueError, match="^mu:"):
        fgrasp.unresisted_wrench(c, -c, -1.0)


def _chain_rule_error(surface, x, options=None):
    objective = SignedQuality(surface, 0.4, options or QualityOptions(), None)
    value, exact = objective.value_and_gradient(x)
    same, fd = sy.fd_gradient(objective, x, h=1e-6, scheme="central", surface=surface)
    assert np.allclose(value, same, rtol=0, atol=1e-12)  # fd_gradient re-projects mesh points
    return np.abs(exact - fd).reshape(len(x), -1).max(axis=1) / (
        1 + np.abs(fd).reshape(len(x), -1).max(axis=1)
    )


@pytest.mark.parametrize("name", ["bottle", "box"])
def test_chain_rule_to_surface_coordinates_matches_differences_of_the_objective(name):
    surface = SURFACES[name]
    uv, _, _ = surface.sample(8, seed=2)
    x = uv[all_triples(8)]
    error = _chain_rule_error(surface, x)
    # Differences at 1e-6 straddle a kink or a jump of the pair test only by chance.
    assert np.median(error) < 1e-7 and (error < 1e-5).mean() > 0.95


def test_chain_rule_on_a_mesh_matches_differences_of_the_objective():
    vertices, faces = SURFACES["bottle"].tessellate(48, 96)
    with pytest.warns(fgrasp.MeshWarning):
        mesh = fgrasp.Mesh(vertices, faces, name="bottle mesh")
    x = mesh.sample_coordinates(8, seed=3)[all_triples(8)]
    error = _chain_rule_error(mesh, x)
    assert np.median(error) < 1e-7 and (error < 1e-5).mean() > 0.95


def test_analytic_ascent_evaluates_each_grasp_once_per_step():
    surface = SURFACES["bottle"]
    inner = SignedQuality(surface, 0.4, QualityOptions(), None)
    calls = []

    class Counted:
        def __call__(self, coords, similar=1):
            calls.append(("value", len(coords)))
            return inner(coords, similar)

        def value_and_gradient(self, coords):
            calls.append(("gradient", len(coords)))
            return inner.value_and_gradient(coords)

    uv, _, _ = surface.sample(6, seed=4)
    x = uv[all_triples(6)]
    up = sy.gradient_ascent(Counted(), x, steps=5, delta=0.01, return_values=True)
    assert calls == [("gradient", len(x))] * 5 + [("value", len(x))]
    assert np.mean(up.values[-1] - up.values[0]) > 0
    calls.clear()
    sy.gradient_ascent(Counted(), x, steps=2, delta=0.01, gradient="fd")
    assert calls == [("value", len(x) * 7)] * 2
    with pytest.raises(ValueError, match="^gradient:"):
        sy.algorithm1(surface, x, N=2, M=1, gradient="exact")


@pytest.mark.parametrize(
    "contact",
    [
        {},
        dict(contact="soft", torsion_per_mu=0.05),
        dict(contact="soft", soft_model="elliptic", torsion=0.02),
    ],
)
def test_sensitivity_and_phi_gradients_match_differences_between_jumps(contact):
    surface = SURFACES["bottle"]
    uv, _, _ = surface.sample(10, seed=5)
    p, n, t = surface.contact_frame(uv[all_triples(10)])
    kw = dict(center=surface.center_of_mass, tangents=t, **contact)
    s = fgrasp.sensitivity_gradient(p, n, **kw)
    phi = fgrasp.phi_gradient(p, n, 0.6, **kw)
    assert np.array_equal(s.value, fgrasp.sensitivity(p, n, **kw))
    assert np.array_equal(phi.value, fgrasp.phi(p, n, 0.6, **kw))
    assert np.all(s.mu == 0.0)
    flat = (phi.value == 0.0) | ~np.isfinite(phi.value)
    assert np.all(phi.contacts[flat] == 0.0) and np.all(phi.normals[flat] == 0.0)
    rng = np.random.default_rng(0)
    d = [rng.normal(size=p.shape) for _ in range(3)]
    h = 1e-6

    def directional(fn, r):
        fd = (fn(*(x + h * e for x, e in zip((p, n, t), d))) - fn(
            *(x - h * e for x, e in zip((p, n, t), d))
        )) / (2 * h)  # fmt: skip
        exact = sum(
            (g * e).sum(axis=(1, 2)) for g, e in zip((r.contacts, r.normals, r.tangents), d)
        )
        return np.abs(fd - exact)

    def sens(pp, nn, tt):
        return fgrasp.sensitivity(pp, nn, center=surface.center_of_mass, tangents=tt, **contact)

    def score(pp, nn, tt):
        return fgrasp.phi(pp, nn, 0.6, center=surface.center_of_mass, tangents=tt, **contact)

    # A step of 1e-6 crosses a jump of the first stable index (or a kink) only by chance.
    for fn, r, where in ((sens, s, s.value > 0), (score, phi, ~flat)):
        error = directional(fn, r)[where]
        assert where.sum() > 15 and np.median(error) < 1e-8 and (error < 1e-5).mean() > 0.9


def test_phi_ascent_chain_rule_matches_differences():
    surface = SURFACES["bottle"]
    uv, _, _ = surface.sample(9, seed=6)
    x = uv[all_triples(9)]
    objective = PhiObjective(surface, 0.6, 0.2, 1.0, 20, None, None)
    value, exact = objective.value_and_gradient(x)
    same, fd = sy.fd_gradient(objective, x, h=1e-6, scheme="central")
    assert np.array_equal(value, same)
    smooth = (value > 0) & np.isfinite(value)
    error = np.abs(exact - fd).reshape(len(x), -1).max(axis=1)[smooth]
    assert smooth.sum() > 5 and np.median(error) < 1e-6 and (error < 1e-4).mean() > 0.9


SOFT = {
    "decoupled, fixed gamma": dict(contact="soft", torsion=0.15),
    "decoupled, gamma = rho mu": dict(contact="soft", torsion_per_mu=0.3),
    "elliptic, fixed gamma": dict(contact="soft", soft_model="elliptic", torsion=0.15),
    "elliptic, gamma = rho mu": dict(contact="soft", soft_model="elliptic", torsion_per_mu=0.3),
}


@pytest.mark.parametrize("name", list(SOFT))
def test_soft_contact_derivatives_match_central_differences(name):
    contact = SOFT[name]
    rng = np.random.default_rng(7)
    c, n, t, z, mu = _random_grasps(rng, 150, 3)
    kw = dict(edges=EDGES, center=z, tangents=t, torque_scale=SCALE, **contact)
    g = fgrasp.quality_gradient(c, n, mu, **kw)
    assert np.array_equal(g.value, _signed(c, n, t, z, mu, SCALE, **contact))
    plateau = g.value == 0.0
    assert np.all(g.contacts[plateau] == 0.0) and np.all(g.mu[plateau] == 0.0)
    # Three soft contacts can be force-closed (point contacts need torsion from a fourth).
    assert (g.value > 0).sum() > 10 and (g.value < 0).sum() > 10
    chosen = _unique_with_margin(g, c, n, t, z, mu, SCALE, 1e-4, **contact)
    assert len(chosen) > 80
    assert not g.kink[chosen].any()
    fd = _central_differences(*[x[chosen] for x in (c, n, t, z, mu)], SCALE, **contact)
    exact = [g.contacts, g.normals, g.tangents, g.center, g.mu[:, None], g.torque_scale[:, None]]
    for e, d in zip(exact, fd):
        e = e[chosen].reshape(len(chosen), -1)
        assert np.abs(e - d).max() < 1e-6 * (1 + np.abs(e).max())


def test_the_torsion_convention_decides_the_derivative_in_mu():
    # gamma = rho mu and a fixed gamma of the same value give the same Q^ and the same
    # derivatives in everything but mu, which with gamma = rho mu also moves the torsion.
    rng = np.random.default_rng(8)
    c, n, t, z, mu = _random_grasps(rng, 40, 3)
    rho = 0.3
    kw = dict(edges=EDGES, center=z, tangents=t, torque_scale=SCALE, contact="soft")
    per_mu = fgrasp.quality_gradient(c, n, mu, torsion_per_mu=rho, **kw)
    fixed = [fgrasp.quality_gradient(c[i], n[i], mu[i], torsion=rho * mu[i], **{
        **kw, "center": z[i], "tangents": t[i]}) for i in range(len(c))]  # fmt: skip
    assert np.allclose(per_mu.value, [f.value for f in fixed], rtol=0, atol=1e-12)
    assert np.allclose(per_mu.contacts, [f.contacts for f in fixed], rtol=0, atol=1e-9)
    gap = per_mu.mu - np.array([f.mu for f in fixed])
    assert np.abs(gap).max() > 1e-3  # the torsion term of d/dmu
    # d/dmu at gamma = rho mu = d/dmu at fixed gamma + rho d/dgamma; d/dgamma from differences.
    h = 1e-6
    off = per_mu.value != 0.0
    for i in np.flatnonzero(off)[:20]:
        q = [fgrasp.quality(c[i], n[i], mu[i], torsion=rho * mu[i] + e, signed=True, **{
            **kw, "center": z[i], "tangents": t[i]}) for e in (h, -h)]  # fmt: skip
        assert abs(gap[i] - rho * (q[0] - q[1]) / (2 * h)) < 1e-5


def test_soft_unresisted_wrench_is_the_least_facet_normal():
    rng = np.random.default_rng(9)
    c, n, t, z, mu = _random_grasps(rng, 30, 3)
    contact = SOFT["decoupled, fixed gamma"]
    d = fgrasp.unresisted_wrench(
        c, n, mu, edges=EDGES, center=z, tangents=t, torque_scale=SCALE, **contact
    )
    for i in range(len(c)):
        w = fgrasp.wrenches(
            c[i], n[i], mu[i], edges=EDGES, center=z[i], tangents=t[i], torque_scale=SCALE,
            **contact,
        )  # fmt: skip
        least, gap, a = _margin(w)
        if gap > 1e-6 and abs(least) > 1e-6:
            assert np.allclose(d[i], -a, atol=1e-8)


@pytest.mark.parametrize(
    "contact",
    [
        dict(contact="soft", torsion_per_mu=0.05),
        dict(contact="soft", soft_model="elliptic", torsion=0.02),
    ],
)
def test_soft_chain_rule_and_one_evaluation_per_step(contact):
    surface = SURFACES["bottle"]
    options = QualityOptions(**contact)
    uv, _, _ = surface.sample(7, seed=2)
    x = uv[all_triples(7)]
    error = _chain_rule_error(surface, x, options)
    assert np.median(error) < 1e-7 and (error < 1e-5).mean() > 0.95
    inner = SignedQuality(surface, 0.4, options, None)
    value, _ = inner.value_and_gradient(x)
    assert np.array_equal(value, sy.F_mu(surface, x, 0.4, options=options))
    assert not np.array_equal(value, sy.F_mu(surface, x, 0.4))  # the soft objective, not Q^
    calls = []

    class Counted:
        def __call__(self, coords, similar=1):
            calls.append(("value", len(coords)))
            return inner(coords, similar)

        def value_and_gradient(self, coords):
            calls.append(("gradient", len(coords)))
            return inner.value_and_gradient(coords)

    up = sy.gradient_ascent(Counted(), x, steps=3, delta=0.01, return_values=True)
    assert calls == [("gradient", len(x))] * 3 + [("value", len(x))]
    assert np.mean(up.values[-1] - up.values[0]) > 0
    phi = PhiObjective(surface, 0.6, 0.2, 1.0, 20, options, None)
    value, exact = phi.value_and_gradient(x)
    assert np.array_equal(value, sy.H(surface, x, 0.6, options=options))
    same, fd = sy.fd_gradient(phi, x, h=1e-6, scheme="central")
    smooth = (value > 0) & np.isfinite(value)
    error = np.abs(exact - fd).reshape(len(x), -1).max(axis=1)[smooth]
    assert smooth.sum() > 5 and np.median(error) < 1e-6 and (error < 1e-4).mean() > 0.9
