"""fgrasp.sim: the MuJoCo physics check against grasps whose slip friction is known by hand."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import fgrasp
from fgrasp import surfaces as fs

pytest.importorskip("mujoco")
from fgrasp import sim  # noqa: E402


def frustum(alpha: float, height: float = 0.6) -> fgrasp.Mesh:
    """A triangular frustum whose side faces lean inwards by ``alpha`` from the vertical."""
    inradius = np.array([0.5, 0.5 - height * math.tan(alpha)])
    angles = np.arange(3) * 2 * np.pi / 3
    rings = [
        np.stack([2 * r * np.cos(angles), 2 * r * np.sin(angles), np.full(3, z)], 1)
        for r, z in zip(inradius, (-height / 2, height / 2))
    ]
    faces = [[0, 2, 1], [3, 4, 5], [0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [2, 0, 3], [2, 3, 5]]
    return fgrasp.Mesh(np.concatenate(rings), faces, name="frustum")


def side_grasp(alpha: float, height: float = 0.6) -> tuple[np.ndarray, np.ndarray]:
    """One contact in the middle of each side face at z = 0, inward normals.

    Each normal leans by ``alpha`` from the horizontal, while the squeeze that balances needs
    horizontal forces: the grasp is force-closed exactly for mu > tan(alpha).
    """
    phi = 2 * np.pi * np.arange(3) / 3 + np.pi / 3
    r = 0.5 - 0.5 * height * math.tan(alpha)
    contacts = np.stack([r * np.cos(phi), r * np.sin(phi), np.zeros(3)], 1)
    outward = np.stack(
        [math.cos(alpha) * np.cos(phi), math.cos(alpha) * np.sin(phi), np.full(3, math.sin(alpha))],
        1,
    )
    return contacts, -outward


@pytest.mark.parametrize("degrees", [15.0, 25.0])
def test_slips_below_and_holds_above_the_hand_derived_friction(degrees):
    alpha = math.radians(degrees)
    mesh = frustum(alpha)
    c, n = side_grasp(alpha)
    analytic = math.tan(alpha)
    assert fgrasp.min_friction(c, n, center=mesh.center_of_mass) == pytest.approx(analytic, 1e-5)
    # No bisection: the bracket's ends decide, so mu_max comes back iff the grasp holds at
    # 1.4 x and slips at 0.7 x the analytic value.
    got = sim.slip_friction(
        mesh, c, n, mu_min=0.7 * analytic, mu_max=1.4 * analytic, bisection_steps=0, processes=1
    )
    assert got == pytest.approx(1.4 * analytic)


def test_bisection_finds_the_hand_derived_friction():
    alpha = math.radians(20.0)
    mesh = frustum(alpha)
    c, n = side_grasp(alpha)
    kw = dict(processes=1, bisection_steps=5, mu_min=0.2, mu_max=0.6)
    r = sim.slip_friction_details(mesh, c, n, **kw)
    # Small disturbances bias the threshold upwards a little; the bracket is 3.5 % wide.
    assert math.tan(alpha) <= r.slip_friction[0] <= 1.07 * math.tan(alpha)
    assert r.normal_error[0] == pytest.approx(0.0, abs=1e-9)
    assert r.load_share[0] == pytest.approx(1.0, abs=0.02)  # symmetric: equal loads
    assert r.mean_force[0] > 0


def test_a_grasp_that_cannot_hold_is_inf_and_frictionless_closure_is_zero():
    mesh = frustum(math.radians(20.0))
    c, n = side_grasp(math.radians(20.0))
    assert sim.slip_friction(mesh, c, n, mu_max=0.2, bisection_steps=0, processes=1) == math.inf
    # Two contacts on each face of a cube, offset along a different axis per face pair: every
    # force and torque is resisted by normal forces alone.
    cube = fgrasp.Mesh(*_cube_faces(_cube_vertices()), name="cube")
    contacts, normals = [], []
    for axis, offset_axis in ((0, 1), (1, 2), (2, 0)):
        for side in (0.5, -0.5):
            for offset in (0.25, -0.25):
                p = np.zeros(3)
                p[axis], p[offset_axis] = side, offset
                contacts.append(p)
                normals.append(-np.sign(side) * np.eye(3)[axis])
    assert fgrasp.min_friction(np.array(contacts), np.array(normals)) == 0.0
    assert sim.slip_friction(cube, contacts, normals, bisection_steps=0, processes=1) == 0.0


def test_soft_contacts_hold_at_the_same_friction_for_this_grasp():
    # The side grasp needs no torsion to balance, so the torsional coefficient cannot lower
    # its threshold below tan(alpha).
    alpha = math.radians(20.0)
    mesh = frustum(alpha)
    c, n = side_grasp(alpha)
    analytic = math.tan(alpha)
    kw = dict(mu_min=0.7 * analytic, mu_max=1.4 * analytic, bisection_steps=0, processes=1)
    assert sim.slip_friction(mesh, c, n, contact="soft", torsion=0.02, **kw) == pytest.approx(
        1.4 * analytic
    )


def test_a_soft_pinch_holds_by_torsion_above_the_hand_derived_coefficient():
    # Two antipodal fingertips on a cube: point contacts never resist the turn about the line
    # between them; soft ones do, by 2 gamma N against the disturbance's torque d N about it
    # (torque scale 1, lengths in the cube's units). So the pinch holds iff gamma >= d / 2.
    cube = fgrasp.Mesh(*_cube_faces(_cube_vertices()), name="cube")
    c = np.array([[0.5, 0.1, -0.05], [-0.5, 0.1, -0.05]])
    n = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    d = 0.03
    critical = d / 2
    soft = dict(contact="soft", torsion=critical)
    assert not fgrasp.force_closure(c, n, 0.5, center=cube.center_of_mass)
    assert fgrasp.force_closure(c, n, 0.5, center=cube.center_of_mass, **soft)
    # No bisection: 0.5 comes back iff the pinch holds at mu = 0.5, 1.0 iff only at 1.0.
    kw = dict(mu_min=0.5, mu_max=1.0, bisection_steps=0, processes=1, random_directions=0)
    kw["disturbance"] = d
    assert sim.slip_friction(cube, c, n, **kw) == math.inf
    assert sim.slip_friction(cube, c, n, contact="soft", torsion=0.8 * critical, **kw) == math.inf
    assert sim.slip_friction(cube, c, n, contact="soft", torsion=1.25 * critical, **kw) == 0.5
    # gamma = rho mu, fgrasp's torsion_per_mu: 0.8 x critical at mu = 0.5, 1.6 x at mu = 1.
    per_mu = dict(contact="soft", torsion_per_mu=1.6 * critical)
    assert sim.slip_friction(cube, c, n, **per_mu, **kw) == 1.0


def test_results_repeat_for_a_seed_and_do_not_depend_on_processes():
    alpha = math.radians(20.0)
    mesh = frustum(alpha)
    c, n = side_grasp(alpha)
    grasps = np.stack([c, c[[1, 2, 0]]]), np.stack([n, n[[1, 2, 0]]])  # contacts permuted
    kw = dict(bisection_steps=3, mu_min=0.2, mu_max=0.6, random_directions=3, seed=7)
    serial = sim.slip_friction(mesh, *grasps, processes=1, **kw)
    parallel = sim.slip_friction(mesh, *grasps, processes=2, **kw)
    again = sim.slip_friction(mesh, *grasps, processes=1, **kw)
    np.testing.assert_array_equal(serial, parallel)
    np.testing.assert_array_equal(serial, again)


def test_disturbance_directions():
    axes = sim.axis_directions()
    assert axes.shape == (12, 6)
    np.testing.assert_array_equal(np.abs(axes).sum(axis=1), 1.0)
    assert len({tuple(r) for r in axes}) == 12
    extra = np.array([[[3.0, 0, 0, 0, 4.0, 0]]] * 2)
    d = sim.disturbance_directions(2, 5, seed=3, extra=extra)
    assert d.shape == (2, 18, 6)
    np.testing.assert_allclose(np.linalg.norm(d, axis=2), 1.0)
    np.testing.assert_allclose(d[0, -1], [0.6, 0, 0, 0, 0.8, 0])
    np.testing.assert_array_equal(d, sim.disturbance_directions(2, 5, seed=3, extra=extra))
    assert not np.array_equal(d[0, 12:17], d[1, 12:17])  # each grasp its own draw


def test_a_non_convex_mesh_is_refused():
    # A cube with one top vertex pushed down into the body: a dent.
    v = _cube_vertices()
    cube = fgrasp.Mesh(*_cube_faces(v), name="cube")
    sim.sim_object(cube)  # convex: accepted
    dented = v.copy()
    dented[7] = [0.1, 0.1, 0.1]  # (+,+,+) corner moved inside
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fgrasp.MeshWarning)
        mesh = fgrasp.Mesh(*_cube_faces(dented), name="dented")
    with pytest.raises(ValueError, match=r"obj: expected a convex object.*dented: vertex 7"):
        sim.slip_friction(mesh, np.zeros((3, 3)), np.eye(3), processes=1)


def _cube_vertices():
    return np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float) - 0.5


def _cube_faces(v):
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    return v, [[a, b, c] for q in quads for a, b, c in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def test_surfaces_are_tessellated_and_checked():
    body = sim.sim_object(fs.SURFACES["box"], tessellation=(16, 32))
    assert np.all(body.signed_distance(body.vertices)[0] <= 1e-9)
    with pytest.raises(ValueError, match="obj: expected a convex object.*bottle"):
        sim.sim_object(fs.SURFACES["bottle"], tessellation=(16, 32))


def test_a_surface_grasp_simulates_on_its_tessellation():
    box = fs.SURFACES["box"]
    uv = np.array([[0.5, 0.0], [0.5, np.pi - 0.3], [0.5, np.pi + 0.3]])  # three side contacts
    c, n, _ = box.contact_frame(uv)
    r = sim.slip_friction_details(
        box, c, n, mu_min=0.05, mu_max=2.0, bisection_steps=2, processes=1, tessellation=(32, 64)
    )
    assert 0 < r.normal_error[0] < 0.1  # the facets' normals are not the surface's
    assert np.isfinite(r.slip_friction[0])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(impratio=-1.0), "impratio: expected"),
        (dict(contact="hard"), "contact: expected one of 'point', 'soft'"),
        (dict(torsion=0.01), 'torsion: expected None with contact="point"'),
        (dict(contact="soft"), "torsion: expected exactly one"),
        (dict(contact="soft", torsion=0.1, torsion_per_mu=0.1), "torsion: expected exactly one"),
        (dict(mu_min=2.0, mu_max=1.0), "mu_min: expected a value below mu_max"),
        (dict(push_depth=0.01), "push_depth: expected less than finger_radius"),
        (dict(bisection_steps=-1), "bisection_steps: expected"),
        (dict(tessellation=(8,)), "tessellation: expected a pair"),
        (dict(processes=0), "processes: expected"),
        (dict(friction=0.5), "friction: not a setting"),
        (dict(extra_directions=np.ones(5)), "extra_directions: expected shape"),
        (dict(extra_directions=np.zeros(6)), "extra_directions: expected non-zero"),
        (dict(settings="fast"), "settings: expected a SimSettings"),
        (dict(axis_directions=1), "axis_directions: expected True or False"),
        (
            dict(axis_directions=False, random_directions=0),
            "extra_directions: expected some direction",
        ),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(kwargs, match):
    mesh = frustum(math.radians(20.0))
    c, n = side_grasp(math.radians(20.0))
    with pytest.raises(ValueError, match=match):
        sim.slip_friction(mesh, c, n, **kwargs)


def test_bad_grasps_raise_value_errors_naming_them():
    mesh = frustum(math.radians(20.0))
    c, n = side_grasp(math.radians(20.0))
    with pytest.raises(ValueError, match="contacts: expected shape"):
        sim.slip_friction(mesh, c[:, :2], n)
    with pytest.raises(ValueError, match="normals: expected"):
        sim.slip_friction(mesh, c, n[:2])
    with pytest.raises(ValueError, match="normals: expected non-zero"):
        sim.slip_friction(mesh, c, np.zeros_like(n))
    with pytest.raises(ValueError, match="contacts: expected points on the surface.*grasp 0"):
        sim.slip_friction(mesh, c * 0.9, n)
    with pytest.raises(ValueError, match="obj: expected an fgrasp.Mesh"):
        sim.slip_friction("frustum", c, n)
    assert sim.slip_friction(mesh, np.zeros((0, 3, 3)), np.zeros((0, 3, 3))).shape == (0,)


def test_the_experiments_objects_are_convex_and_keep_probability_follows_the_law():
    from fgrasp.experiments.physics import ellipsoid_mesh, keep_probability

    mesh = ellipsoid_mesh(rings=8, segments=16)
    assert mesh.is_closed
    body = sim.sim_object(mesh)
    assert len(body.vertices) == len(mesh.vertices)  # every vertex on the hull
    np.testing.assert_allclose(
        keep_probability([0.1, 0.2, 0.6, 1.0, 2.0, np.inf], [0.2, 1.0]), [1, 1, 0.5, 0, 0, 0]
    )


def test_the_soft_brackets_match_the_cores_circumscribed_polytope():
    # With gamma = rho mu the elliptic section scales with mu, so the core's circumscribed
    # polytope at mu is the inscribed one at mu / inradius: the soft bracket's factor.
    from fgrasp.experiments.physics import bracket_factor, elliptic_inradius

    assert elliptic_inradius(4) == pytest.approx(1 / math.sqrt(3))  # the octahedron's
    p = {"edges": 8, "soft": {"soft_model": "elliptic", "torsion_per_mu": 0.2}}
    assert bracket_factor("point", p) == pytest.approx(math.cos(math.pi / 8))
    c, n = fgrasp.sample_generic(60, seed=5)
    soft = dict(contact="soft", soft_model="elliptic", torsion_per_mu=0.2, edges=8)
    closed = fgrasp.force_closure(c, n, 0.6, **soft)
    c, n = c[closed][:5], n[closed][:5]
    _, upper = fgrasp.quality_bounds(c, n, 0.6, **soft)
    inscribed = fgrasp.quality(c, n, 0.6 / bracket_factor("soft", p), **soft)
    np.testing.assert_allclose(upper, inscribed, rtol=1e-9)


def test_the_unresisted_wrench_breaks_a_grasp_its_opposite_does_not():
    # fgrasp's certificate names the wrench the grasp resists least; applied alone, a load that
    # the opposite direction cannot move the object with breaks the grasp along it.
    alpha = math.radians(20.0)
    mesh = frustum(alpha)
    c, n = side_grasp(alpha)
    mu = 1.4 * math.tan(alpha)
    d = fgrasp.unresisted_wrench(c, n, mu, center=mesh.center_of_mass)
    kw = dict(
        mu_min=0.5 * mu,
        mu_max=mu,
        bisection_steps=0,
        processes=1,
        axis_directions=False,
        random_directions=0,
        disturbance=0.1,
    )
    assert sim.slip_friction(mesh, c, n, extra_directions=d, **kw) == math.inf
    assert sim.slip_friction(mesh, c, n, extra_directions=-d, **kw) == pytest.approx(mu)
