"""The fast exact path (method="fast" / "auto") against the qhull reference (method="qhull")."""

import numpy as np
import pytest

import fgrasp
from conftest import random_grasps


def band(c, n, mu, **kw):
    """The tolerance band of each grasp: QUALITY_REL_TOL * max(1, max |w_ij|)."""
    return np.array(
        [
            fgrasp.QUALITY_REL_TOL
            * max(1.0, np.linalg.norm(fgrasp.wrenches(c[i], n[i], mu, **kw), axis=1).max())
            for i in range(len(c))
        ]
    )


@pytest.mark.parametrize(
    "contacts, edges, count", [(3, 8, 600), (4, 4, 500), (3, 16, 100), (5, 6, 200), (2, 8, 100)]
)
def test_fast_agrees_with_qhull(rng, contacts, edges, count):
    c, n = random_grasps(rng, count, contacts)
    center = rng.normal(scale=0.2, size=(count, 3))
    for mu in (0.4, 1.0):
        kw = dict(edges=edges, center=center, torque_scale=0.8)
        ref = fgrasp.quality(c, n, mu, signed=True, method="qhull", **kw)
        for method in ("fast", "auto"):
            signed = fgrasp.quality(c, n, mu, signed=True, method=method, **kw)
            np.testing.assert_allclose(signed, ref, rtol=0, atol=1e-9)
            q = fgrasp.quality(c, n, mu, method=method, **kw)
            np.testing.assert_allclose(q, np.maximum(ref, 0.0), rtol=0, atol=1e-9)
            fc = fgrasp.force_closure(c, n, mu, method=method, **kw)
            assert np.array_equal(fc, ref > 0)
            assert np.array_equal(fc, q > 0)


def test_force_closed_grasps_agree(rng):
    c, n = random_grasps(rng, 3000, 3)
    ref = fgrasp.quality(c, n, 1.0, signed=True, method="qhull")
    keep = ref > 0
    assert keep.sum() > 300
    fast = fgrasp.quality(c[keep], n[keep], 1.0, method="fast")
    np.testing.assert_allclose(fast, ref[keep], rtol=0, atol=1e-9)


def test_facets_through_the_origin_are_exactly_zero():
    # An antipodal pinch plus a third contact whose cone lies on one side of the contact plane.
    c = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0]])
    n = np.array([[-1.0, 0, 0], [1, 0, 0], [0, 0, 1]])
    for method in ("fast", "auto", "qhull"):
        assert fgrasp.quality(c, n, 0.5, signed=True, method=method) == 0.0
        assert not fgrasp.force_closure(c, n, 0.5, method=method)


def test_fast_results_do_not_depend_on_threads(rng):
    c, n = random_grasps(rng, 400, 4)
    one = fgrasp.quality(c, n, [0.5, 1.2], signed=True, method="fast", threads=1)
    two = fgrasp.quality(c, n, [0.5, 1.2], signed=True, method="fast", threads=2)
    assert np.array_equal(one, two)


def test_bad_method_is_a_value_error(rng):
    c, n = random_grasps(rng, 2, 3)
    with pytest.raises(ValueError, match="method"):
        fgrasp.quality(c, n, 0.5, method="exact")
