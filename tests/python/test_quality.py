"""fgrasp.quality and fgrasp.wrenches against an independent hull: invariances, degenerate and
bad input."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

import fgrasp
from conftest import random_grasps


def scipy_signed_quality(w: np.ndarray) -> float:
    """Independent reference: min_j lambda_j from scipy's qhull with triangulated output."""
    hull = ConvexHull(w, qhull_options="Qt")
    return float(np.min(-hull.equations[:, -1]))


def snap(q: np.ndarray, w_scale: np.ndarray) -> np.ndarray:
    band = fgrasp.QUALITY_REL_TOL * np.maximum(1.0, w_scale)
    return np.where(np.abs(q) <= band, 0.0, q)


@pytest.mark.parametrize("contacts", [3, 4, 5])
def test_agrees_with_scipy_convex_hull(rng, contacts):
    c, n = random_grasps(rng, 120, contacts)
    center = rng.normal(scale=0.2, size=(120, 3))
    for mu in (0.3, 0.8):
        ours = fgrasp.quality(c, n, mu, signed=True, center=center, torque_scale=0.7)
        ref, scale = [], []
        for i in range(len(c)):
            w = fgrasp.wrenches(c[i], n[i], mu, center=center[i], torque_scale=0.7)
            ref.append(scipy_signed_quality(w))
            scale.append(np.linalg.norm(w, axis=1).max())
        ref = snap(np.array(ref), np.array(scale))
        np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-9)
        unsigned = fgrasp.quality(c, n, mu, center=center, torque_scale=0.7)
        np.testing.assert_allclose(unsigned, np.maximum(ref, 0), rtol=0, atol=1e-9)
        assert np.array_equal(unsigned > 0, ref > 0)


def test_wrenches_follow_the_paper_definition(rng):
    c, n = random_grasps(rng, 1, 3)
    c, n = c[0], 3.0 * n[0]  # non-unit normals are normalised
    z = np.array([0.1, 0.2, -0.1])
    w = fgrasp.wrenches(c, n, 0.5, edges=6, center=z, torque_scale=2.0)
    assert w.shape == (18, 6)
    u = n / np.linalg.norm(n, axis=1, keepdims=True)
    f = w[:, :3].reshape(3, 6, 3)
    np.testing.assert_allclose(np.einsum("ijk,ik->ij", f, u), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(f - u[:, None], axis=-1), 0.5, atol=1e-14)
    torque = 2.0 * np.cross((c - z)[:, None, :], f)
    np.testing.assert_allclose(w[:, 3:].reshape(3, 6, 3), torque, atol=1e-14)


def test_given_tangents_set_the_first_edge(rng):
    c, n = random_grasps(rng, 1, 3)
    t = rng.normal(size=(3, 3))
    w = fgrasp.wrenches(c[0], n[0], 0.4, tangents=t)
    first = (w[::8, :3] - n[0]) / 0.4
    proj = t - np.sum(t * n[0], axis=1, keepdims=True) * n[0]
    np.testing.assert_allclose(
        first, proj / np.linalg.norm(proj, axis=1, keepdims=True), atol=1e-13
    )


def test_rigid_motion_invariance(rng):
    c, n = random_grasps(rng, 150, 3)
    t = np.cross(n, rng.normal(size=n.shape))
    z = rng.normal(scale=0.3, size=(150, 3))
    R = Rotation.from_rotvec([0.4, -1.2, 0.7]).as_matrix()
    s = np.array([1.0, -2.0, 0.5])
    q0 = fgrasp.quality(c, n, 0.7, tangents=t, center=z, signed=True)
    q1 = fgrasp.quality(
        c @ R.T + s, n @ R.T, 0.7, tangents=t @ R.T, center=z @ R.T + s, signed=True
    )
    np.testing.assert_allclose(q0, q1, atol=1e-12)
    assert np.array_equal(q0 > 0, q1 > 0)


def test_permuting_contacts_changes_nothing(rng):
    c, n = random_grasps(rng, 150, 4)
    perm = [2, 0, 3, 1]
    q0 = fgrasp.quality(c, n, [0.4, 0.9], signed=True)
    q1 = fgrasp.quality(c[:, perm], n[:, perm], [0.4, 0.9], signed=True)
    np.testing.assert_allclose(q0, q1, atol=1e-12)
    assert np.array_equal(q0 > 0, q1 > 0)


def test_quality_is_non_decreasing_in_mu(rng):
    c, n = random_grasps(rng, 200, 3)
    mus = np.linspace(0, 2, 21)
    q = fgrasp.quality(c, n, mus)
    assert q.shape == (200, 21)
    assert np.all(np.diff(q, axis=1) >= -1e-12)
    assert np.count_nonzero(q[:, -1]) > 10  # the property is exercised on force-closed grasps


def test_center_is_a_translation(rng):
    c, n = random_grasps(rng, 50, 3)
    z = np.array([0.3, -0.4, 0.2])
    np.testing.assert_allclose(
        fgrasp.quality(c, n, 0.6, center=z, signed=True),
        fgrasp.quality(c - z, n, 0.6, signed=True),
        atol=1e-12,
    )


def test_output_shapes_and_types(rng):
    c, n = random_grasps(rng, 4, 3)
    assert isinstance(fgrasp.quality(c[0], n[0], 0.5), float)
    assert fgrasp.quality(c[0], n[0], [0.2, 0.5, 1.0]).shape == (3,)
    assert fgrasp.quality(c, n, 0.5).shape == (4,)
    assert fgrasp.quality(c, n, [0.2, 0.5]).shape == (4, 2)
    empty = fgrasp.quality(np.zeros((0, 3, 3)), np.zeros((0, 3, 3)), 0.5)
    assert empty.shape == (0,)
    assert fgrasp.quality(np.zeros((0, 3, 3)), np.zeros((0, 3, 3)), [0.2, 0.5]).shape == (0, 2)
    fc = fgrasp.force_closure(c, n, [0.2, 3.0])
    assert fc.dtype == bool and fc.shape == (4, 2)
    assert isinstance(fgrasp.force_closure(c[0], n[0], 0.5), bool)


def test_thread_count_does_not_change_results(rng):
    c, n = random_grasps(rng, 400, 3)
    a = fgrasp.quality(c, n, [0.3, 0.6, 1.0], signed=True, threads=1)
    b = fgrasp.quality(c, n, [0.3, 0.6, 1.0], signed=True, threads=2)
    assert np.array_equal(a, b)


def test_facet_through_origin_is_exactly_zero(capfd):
    # An antipodal pinch plus a contact whose cone lies on one side of the contacts' plane.
    c = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0]])
    n = np.array([[-1.0, 0, 0], [1, 0, 0], [0, 0, 1]])
    for mu in (0.2, 0.6, 1.5):
        assert fgrasp.quality(c, n, mu, signed=True) == 0.0
        assert fgrasp.quality(c, n, mu) == 0.0
        assert not fgrasp.force_closure(c, n, mu)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_degenerate_sets_have_defined_results(rng, capfd):
    c, n = random_grasps(rng, 10, 3)
    cases = {
        "one contact": (c[:, :1], n[:, :1]),
        "two contacts": (c[:, :2], n[:, :2]),
        "repeated contact": (c[:, [0, 1, 1]], n[:, [0, 1, 1]]),
        "all at one point": (np.zeros((10, 3, 3)), n),
    }
    for name, (cc, nn) in cases.items():
        q = fgrasp.quality(cc, nn, 0.8)
        qs = fgrasp.quality(cc, nn, 0.8, signed=True)
        assert np.all(q == 0), name
        assert np.all(np.isfinite(qs)) and np.all(qs <= 0), name
    # Coplanar contacts with in-plane normals and no friction: no force out of the plane.
    a = np.linspace(0, 2 * np.pi, 5)[:4]
    cc = np.stack([np.cos(a), np.sin(a), 0 * a], axis=1)
    assert fgrasp.quality(cc, -cc, 0.0) == 0.0
    assert np.isfinite(fgrasp.quality(cc, -cc, 0.3, signed=True))
    out, err = capfd.readouterr()
    assert out == "" and err == ""


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(contacts=np.zeros((3, 2))), "contacts"),
        (dict(contacts=np.full((3, 3), np.nan)), "contacts"),
        (dict(normals=np.zeros((3, 3))), "normals"),
        (dict(normals=np.ones((2, 3))), "normals"),
        (dict(normals=[[np.inf, 0, 0]] * 3), "normals"),
        (dict(mu=-0.1), "mu"),
        (dict(mu=np.nan), "mu"),
        (dict(mu=[[0.5]]), "mu"),
        (dict(edges=2), "edges"),
        (dict(edges=8.5), "edges"),
        (dict(center=[0.0, 1.0]), "center"),
        (dict(center=[np.nan, 0, 0]), "center"),
        (dict(tangents=[[1.0, 0, 0]] * 3), "tangents"),
        (dict(tangents=np.zeros((3, 3))), "tangents"),
        (dict(torque_scale=0.0), "torque_scale"),
        (dict(threads=0), "threads"),
        (dict(similar=0), "similar"),
        (dict(similar=2.5), "similar"),
        (dict(contacts="abc"), "contacts"),
        (dict(mu=1e200), "mu"),
        (dict(contacts=np.full((3, 3), 1e200)), "contacts"),
        (dict(torque_scale=1e200), "torque_scale"),
        (dict(normals=np.full((3, 3), 1e200)), "normals"),
        (dict(normals=np.full((3, 3), 1e-200)), "normals"),
        (dict(center=[1e200, 0, 0]), "center"),
        (dict(tangents=np.full((3, 3), 1e-300)), "tangents"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(kwargs, name):
    args = dict(
        contacts=np.array([[0.0, 0, 1], [0, 1, 0], [1, 0, 0]]),
        normals=np.array([[1.0, 0, 0]] * 3),
        mu=0.5,
    )
    args.update(kwargs)
    with pytest.raises(ValueError, match=f"^{name}"):
        fgrasp.quality(**args)


def test_bad_batch_input_names_grasp_and_contact(rng):
    c, n = random_grasps(rng, 5, 3)
    t = np.cross(n, [0.0, 0.0, 1.0])
    t[3, 2] = n[3, 2]
    with pytest.raises(ValueError, match="^tangents: grasp 3, contact 2"):
        fgrasp.quality(c, n, 0.5, tangents=t)
    with pytest.raises(ValueError, match="^center"):
        fgrasp.quality(c, n, 0.5, center=np.zeros((4, 3)))
