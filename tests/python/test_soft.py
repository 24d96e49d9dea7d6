"""Soft-finger contacts and the certified bounds of the true cones (docs/algorithms/contacts.md)."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import fgrasp
from conftest import random_grasps

SOFT = [
    dict(contact="soft", torsion=0.3),
    dict(contact="soft", torsion_per_mu=0.4),
    dict(contact="soft", soft_model="elliptic", torsion=0.3),
    dict(contact="soft", soft_model="elliptic", torsion_per_mu=0.4),
]


def frames(normals, tangents):
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    t1 = tangents - np.sum(tangents * n, axis=-1, keepdims=True) * n
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return n, t1, np.cross(n, t1)


def section(model, edges):
    """The unit section points (a, b, c) of a contact, built here from the documented rule."""
    phi = 2 * np.pi * np.arange(edges) / edges
    ring = np.c_[np.cos(phi), np.sin(phi)]
    if model == "decoupled":
        return np.vstack([np.c_[ring, np.ones(edges)], np.c_[ring, -np.ones(edges)]])
    rings = (edges + 3) // 4
    pts = [np.c_[ring, np.zeros(edges)]]
    for k in range(1, rings):
        t = k * np.pi / (2 * rings)
        pts += [np.c_[np.cos(t) * ring, np.full(edges, s * np.sin(t))] for s in (1, -1)]
    pts.append([[0, 0, 1], [0, 0, -1]])
    return np.vstack(pts)


def soft_wrenches(c, n, t, mu, gamma, model, edges, center, scale):
    n, t1, t2 = frames(n, t)
    rows = []
    for ci, ni, ai, bi in zip(c, n, t1, t2):
        for a, b, tau in section(model, edges):
            f = ni + mu * (a * ai + b * bi)
            rows.append(np.r_[f, scale * (np.cross(ci - center, f) + gamma * tau * ni)])
    return np.array(rows)


def scipy_signed(w):
    hull = ConvexHull(w)
    return float(np.min(-hull.equations[:, -1]))


def pinches(rng, count, m=2):
    """Grasps of m contacts near the m-gon on a unit circle with inward normals (random ones
    are seldom closed: two contacts almost never), perturbed and randomly rotated."""
    angle = 2 * np.pi * np.arange(m) / m
    ring = np.c_[np.cos(angle), np.sin(angle), np.zeros(m)]
    c = ring + rng.normal(scale=0.1, size=(count, m, 3))
    n = -ring + rng.normal(scale=0.3, size=(count, m, 3))
    q, _ = np.linalg.qr(rng.normal(size=(count, 3, 3)))
    return c @ q, n @ q


def antipodal():
    c = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
    return c, -c / np.linalg.norm(c, axis=1, keepdims=True)


@pytest.mark.parametrize("model", ["decoupled", "elliptic"])
@pytest.mark.parametrize("m", [2, 3])
def test_soft_quality_matches_an_independent_scipy_hull(rng, model, m):
    count = 15
    c, n = pinches(rng, count, m)
    t = rng.normal(size=c.shape)
    center = rng.normal(scale=0.1, size=(count, 3))
    mu, rho, scale = 0.7, 0.5, 0.8
    kw = dict(edges=6, center=center, tangents=t, torque_scale=scale)
    soft = dict(contact="soft", soft_model=model, torsion_per_mu=rho)
    ref = np.array(
        [
            scipy_signed(soft_wrenches(c[i], n[i], t[i], mu, rho * mu, model, 6, center[i], scale))
            for i in range(count)
        ]
    )
    w = fgrasp.wrenches(
        c[0], n[0], mu, edges=6, center=center[0], tangents=t[0], torque_scale=scale, **soft
    )
    np.testing.assert_allclose(
        w, soft_wrenches(c[0], n[0], t[0], mu, rho * mu, model, 6, center[0], scale), atol=1e-14
    )
    band = 1e-9
    for method in ("qhull", "fast", "auto"):
        q = fgrasp.quality(c, n, mu, method=method, **kw, **soft)
        np.testing.assert_allclose(q, np.where(ref > band, ref, 0.0), rtol=0, atol=1e-9)
        signed = fgrasp.quality(c, n, mu, signed=True, method=method, **kw, **soft)
        np.testing.assert_allclose(signed, np.where(abs(ref) > band, ref, 0.0), atol=1e-9)
    assert np.any(ref > band)


def test_two_antipodal_contacts_are_force_closed_only_with_soft_contacts():
    c, n = antipodal()
    assert not fgrasp.force_closure(c, n, 0.5)
    assert fgrasp.quality(c, n, 0.5) == 0.0
    assert np.isinf(fgrasp.min_friction(c, n))
    for soft in SOFT:
        for method in ("qhull", "fast", "auto"):
            assert fgrasp.force_closure(c, n, 0.5, method=method, **soft)
            assert fgrasp.quality(c, n, 0.5, method=method, **soft) > 0
        # Force-closed at any mu > 0 once gamma > 0 (gamma = rho mu vanishes only at mu = 0).
        assert fgrasp.min_friction(c, n, **soft) < 1e-5


@pytest.mark.parametrize("soft", SOFT)
def test_quality_is_non_decreasing_in_mu_and_gamma(rng, soft):
    c, n = random_grasps(rng, 40, 3, radius=1.0)
    mus = np.linspace(0.0, 1.5, 7)
    q = fgrasp.quality(c, n, mus, edges=6, **soft)
    assert np.all(np.diff(q, axis=1) >= -1e-12)
    key = "torsion" if "torsion" in soft else "torsion_per_mu"
    by_gamma = np.stack(
        [
            fgrasp.quality(c, n, 0.6, edges=6, **{**soft, key: g})
            for g in (0.01, 0.1, 0.3, 1.0, 3.0)
        ],
        axis=1,
    )
    assert np.all(np.diff(by_gamma, axis=1) >= -1e-12)
    assert np.any(np.diff(by_gamma, axis=1) > 1e-6)


def test_elliptic_edges_converge(rng):
    c, n = random_grasps(rng, 300, 3, radius=1.0)
    soft = dict(contact="soft", soft_model="elliptic", torsion=0.2)
    keep = fgrasp.force_closure(c, n, 0.5, edges=4, **soft)
    c, n = c[keep][:6], n[keep][:6]
    assert len(c) == 6
    gaps, lows = [], []
    for edges in (4, 8, 16, 32):
        low, high = fgrasp.quality_bounds(c, n, 0.5, edges=edges, **soft)
        gaps.append(high - low)
        lows.append(low)
    gaps, lows = np.array(gaps), np.array(lows)
    # Doubling the edges nests the polytopes: the inscribed Q grows, the gap shrinks to 0.
    assert np.all(np.diff(lows, axis=0) >= -1e-12)
    # The gap shrinks about fourfold per doubling (O(l^-2)), to under 5 % of Q at l = 32.
    assert np.all(gaps[2:] < 0.5 * gaps[1:-1])
    assert np.all(gaps[-1] < 0.05 * lows[-1])


def test_circumscribed_sections_contain_the_true_ones():
    # One contact at its own centre: the torque is the torsion alone, so the points are the
    # section (a, b, c) scaled by (mu, mu, gamma).
    c, n = np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])
    mu, gamma = 0.6, 0.25
    for model in ("decoupled", "elliptic"):
        for edges in (3, 5, 8, 13):
            for outer in (False, True):
                w = fgrasp._core.wrenches(
                    c[None], n[None], mu, None, None, edges, 1.0, "soft", model, gamma, False, outer
                )
                unit = np.c_[w[:, :2] / mu, w[:, 5] / gamma]
                if model == "elliptic":
                    radius = np.linalg.norm(unit, axis=1)
                    inradius = np.min(-ConvexHull(unit).equations[:, -1])
                    if outer:
                        assert inradius == pytest.approx(1.0, abs=1e-12)
                    else:
                        np.testing.assert_allclose(radius, 1.0, atol=1e-14)
                else:
                    ring = np.linalg.norm(unit[:, :2], axis=1)
                    expect = 1 / np.cos(np.pi / edges) if outer else 1.0
                    np.testing.assert_allclose(ring, expect, atol=1e-14)
                    np.testing.assert_allclose(abs(unit[:, 2]), 1.0, atol=1e-14)


@pytest.mark.parametrize(
    "model, fine_edges",
    [
        (dict(), 512),
        (dict(contact="soft", torsion=0.2), 128),
        (dict(contact="soft", torsion_per_mu=0.3), 128),
    ],
)
def test_bounds_bracket_the_quality_of_finer_edges(rng, model, fine_edges):
    # Soft contacts at 128 edges: beyond it their rings put hundreds of coplanar points on one
    # facet, which qhull cannot hull in doubles (docs/algorithms/contacts.md, "Limits").
    c, n = pinches(rng, 30, 2 if model else 3)
    low, high = fgrasp.quality_bounds(c, n, 0.6, edges=8, **model)
    fine = fgrasp.quality(c, n, 0.6, edges=fine_edges, **model)
    assert np.all(low <= fine + 1e-12) and np.all(fine <= high + 1e-12)
    assert np.any(fine > 0) and np.any(high > low)
    s_low, s_high = fgrasp.quality_bounds(c, n, 0.6, edges=8, signed=True, **model)
    # The signed quality of the fine cones: the inradius, or minus the distance to the hull.
    options = fgrasp.QualityOptions(edges=fine_edges, **model)
    g = dict(centers=None, tangents=None, edges=fine_edges, torque_scale=1.0)
    dist = fgrasp._core.nearest_point(
        c, n, [0.6], **g, mu_per_grasp=False, threads=0, **options.core_contact
    )[:, 0]
    fine_signed = np.where(fine > 0, fine, -dist)
    assert np.all(s_low <= fine_signed + 1e-9) and np.all(fine_signed <= s_high + 1e-9)
    assert np.any(s_low < 0)
    np.testing.assert_allclose(np.maximum(s_low, 0), low, atol=1e-9)


def test_elliptic_bounds_bracket_finer_edges(rng):
    c, n = pinches(rng, 30)
    soft = dict(contact="soft", soft_model="elliptic", torsion=0.2)
    low, high = fgrasp.quality_bounds(c, n, 0.6, edges=8, **soft)
    fine = fgrasp.quality(c, n, 0.6, edges=64, **soft)
    assert np.all(low <= fine + 1e-12) and np.all(fine <= high + 1e-12)
    assert np.any(fine > 0)


def test_sensitivity_and_phi_take_the_contact_model():
    c, n = antipodal()
    for soft in SOFT:
        s = fgrasp.sensitivity(c, n, **soft)
        q = fgrasp.quality(c, n, [0.2, 1.0], **soft)
        assert s == pytest.approx((q[1] - q[0]) / 0.8, abs=1e-12)
        assert fgrasp.phi(c, n, 0.6, **soft) > 0
        assert fgrasp.first_stable_index(c, n, [0.0, 0.1, 0.2], **soft) == 1
        literal = fgrasp.sensitivity(c, n, algorithm="literal", **soft)
        assert literal == pytest.approx(s, abs=1e-12)
    assert fgrasp.sensitivity(c, n) == 0.0
    # With a fixed gamma and mu = 0 the forces lie along the normals: not closed.
    assert fgrasp.first_stable_index(c, n, [0.0, 0.1], contact="soft", torsion=0.1) == 1


BAD = [
    (dict(torsion=0.1), "torsion"),
    (dict(torsion_per_mu=0.1), "torsion_per_mu"),
    (dict(contact="soft"), "torsion, torsion_per_mu"),
    (dict(contact="soft", torsion=0.1, torsion_per_mu=0.1), "torsion, torsion_per_mu"),
    (dict(contact="soft", torsion=-0.1), "torsion"),
    (dict(contact="soft", torsion=0.0), "torsion"),
    (dict(contact="soft", torsion=float("nan")), "torsion"),
    (dict(contact="soft", torsion_per_mu=float("inf")), "torsion_per_mu"),
    (dict(contact="soft", torsion="big"), "torsion"),
    (dict(contact="soft", torsion=1e60), "torsion"),
    (dict(contact="finger"), "contact"),
    (dict(contact="soft", soft_model="ellipse", torsion=0.1), "soft_model"),
]


@pytest.mark.parametrize("kw, name", BAD)
def test_bad_contact_models_are_value_errors_naming_the_argument(kw, name):
    c, n = antipodal()
    calls = [
        lambda: fgrasp.wrenches(c, n, 0.5, **kw),
        lambda: fgrasp.quality(c, n, 0.5, **kw),
        lambda: fgrasp.force_closure(c, n, 0.5, **kw),
        lambda: fgrasp.quality_bounds(c, n, 0.5, **kw),
        lambda: fgrasp.sensitivity(c, n, **kw),
        lambda: fgrasp.phi(c, n, **kw),
        lambda: fgrasp.min_friction(c, n, **kw),
        lambda: fgrasp.first_stable_index(c, n, [0.1, 0.2], **kw),
        lambda: fgrasp.QualityOptions(**kw),
    ]
    for call in calls:
        with pytest.raises(ValueError, match=f"^{name}:"):
            call()


def test_too_many_soft_rows_are_refused():
    c, n = antipodal()
    soft = dict(contact="soft", soft_model="elliptic", torsion=0.1)
    with pytest.raises(ValueError, match="^edges:"):
        fgrasp.quality(c, n, 0.5, edges=1024, **soft)


def test_surfaces_and_synthesis_evaluate_the_soft_model_of_their_options():
    from fgrasp import surfaces as fs
    from fgrasp import synthesis

    s = fs.SURFACES["twisted_tube"]
    soft = dict(contact="soft", soft_model="elliptic", torsion_per_mu=0.05)
    options = fgrasp.QualityOptions(**soft)
    r = fs.evaluate_triples(s, 6, seed=3, with_sensitivity=False, options=options)
    for t in range(len(r.triples)):
        uv = r.uv[r.triples[t]]
        kw = dict(center=s.center_of_mass, tangents=s.cone_tangent(uv), method="qhull")
        assert r.q[t] == pytest.approx(fgrasp.quality(s.point(uv), s.normal(uv), 0.6, **kw, **soft))
    assert np.any(r.q > fs.evaluate_triples(s, 6, seed=3, with_sensitivity=False).q)
    start = r.uv[r.triples[:2]]
    out = synthesis.ascend(s, start, 0.6, steps=2, delta=0.05, return_values=True, options=options)
    uv = out.coords[0]
    kw = dict(center=s.center_of_mass, tangents=s.cone_tangent(uv))
    value = fgrasp.quality(s.point(uv), s.normal(uv), 0.6, signed=True, **kw, **soft)
    assert out.values[-1][0] == pytest.approx(value, abs=1e-12)
