"""Parallel-jaw grippers: pad contacts against analytic contacts on a box and a sphere."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fgrasp.gripper import CONTACT_RULES, ParallelJaw
from fgrasp.mesh import Mesh
from test_mesh import box, uv_sphere


def _turning_x_to(axis: np.ndarray) -> np.ndarray:
    """The rotation matrix that takes the x axis to the unit vector ``axis`` about their common
    normal (scipy's align_vectors warns on one vector pair before 1.11)."""
    x = np.array([1.0, 0.0, 0.0])
    normal = np.cross(x, axis)
    sine, cosine = np.linalg.norm(normal), float(x @ axis)
    if sine < 1e-12:
        return np.eye(3) if cosine > 0 else np.diag([-1.0, -1.0, 1.0])
    return Rotation.from_rotvec(normal / sine * np.arctan2(sine, cosine)).as_matrix()


def _frames(rng, count: int, closing_axis: np.ndarray) -> np.ndarray:
    """Grasp frames whose x axis (the Franka hand's closing axis) is ``closing_axis``, turned
    about it at random, centred at random points."""
    poses = np.tile(np.eye(4), (count, 1, 1))
    base = _turning_x_to(closing_axis)
    for i in range(count):
        spin = Rotation.from_rotvec(closing_axis * rng.uniform(0, 2 * np.pi)).as_matrix()
        poses[i, :3, :3] = spin @ base
    return poses


def test_pads_close_on_the_faces_of_a_box():
    size = np.array([0.05, 0.3, 0.3])  # thin along x: fits the Franka hand's 0.082 opening
    mesh = Mesh(*box(size=tuple(size)))
    rng = np.random.default_rng(3)
    poses = _frames(rng, 40, np.array([1.0, 0.0, 0.0]))
    # The pads (z from 0.066 to 0.112 in the frame) must lie over the box's faces.
    approach = poses[:, :3, 2]
    poses[:, :3, 3] = -0.089 * approach + rng.uniform(-0.05, 0.05, (40, 3)) * [0, 1, 1]
    for rule in ("flush", "first_touch"):
        pc = ParallelJaw.panda(rule=rule).contacts(mesh, poses)
        assert pc.valid.all()
        np.testing.assert_allclose(pc.width, size[0], atol=1e-12)
        np.testing.assert_allclose(pc.contacts[:, 0, 0], size[0] / 2, atol=1e-12)
        np.testing.assert_allclose(pc.contacts[:, 1, 0], -size[0] / 2, atol=1e-12)
    # Flush: the pads' normals, and the contact is the centre of the pad over the face. (A first
    # touch takes the mesh's smooth normal, which on a box's faces leans towards its corners.)
    pc = ParallelJaw.panda().contacts(mesh, poses)
    np.testing.assert_allclose(pc.normals[:, 0], np.tile([-1.0, 0, 0], (40, 1)), atol=1e-12)
    np.testing.assert_allclose(pc.normals[:, 1], np.tile([1.0, 0, 0], (40, 1)), atol=1e-12)
    centre = poses[:, :3, 3] + 0.089 * approach
    np.testing.assert_allclose(pc.contacts[:, 0, 1:], centre[:, 1:], atol=1e-9)


def test_pads_touch_a_sphere_where_the_closing_line_meets_it():
    r = 0.03
    mesh = Mesh(*uv_sphere(radius=r, rings=200, segments=400))
    rng = np.random.default_rng(4)
    axis = Rotation.random(30, random_state=5).apply([1.0, 0.0, 0.0])
    poses = np.stack([_frames(rng, 1, a)[0] for a in axis])
    poses[:, :3, 3] = -0.089 * poses[:, :3, 2]  # the pads' centre line through the centre
    g = ParallelJaw.panda(rule="first_touch")
    pc = g.contacts(mesh, poses, method="rays", grid=31)
    assert pc.valid.all()
    np.testing.assert_allclose(pc.contacts[:, 0], r * axis, atol=2e-5)
    np.testing.assert_allclose(pc.contacts[:, 1], -r * axis, atol=2e-5)
    np.testing.assert_allclose(pc.surface_normals[:, 0], -axis, atol=2e-3)
    np.testing.assert_allclose(pc.width, 2 * r, atol=2e-5)
    # The exact sweep touches the facetted sphere first at its extreme vertices along the
    # closing axis, within a facet of the smooth sphere's point.
    pc = g.contacts(mesh, poses)
    assert pc.valid.all()
    along = mesh.vertices @ axis.T
    np.testing.assert_allclose(pc.contacts[:, 0], mesh.vertices[along.argmax(axis=0)], atol=1e-12)
    np.testing.assert_allclose(pc.contacts[:, 1], mesh.vertices[along.argmin(axis=0)], atol=1e-12)
    np.testing.assert_allclose(pc.width, along.max(axis=0) - along.min(axis=0), atol=1e-12)
    np.testing.assert_allclose(pc.contacts[:, 0], r * axis, atol=5e-4)  # 200 rings: 4.7e-4
    np.testing.assert_allclose(pc.surface_normals[:, 0], -axis, atol=2e-2)


def test_misses_and_objects_too_big_are_invalid():
    small = Mesh(*uv_sphere(radius=0.02))
    big = Mesh(*uv_sphere(radius=0.06))  # wider than the 0.082 opening
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, -0.089]
    away = pose.copy()
    away[:3, 3] = [0.0, 0.5, -0.089]
    g = ParallelJaw.panda()
    assert g.contacts(small, pose).valid.tolist() == [True]
    assert g.contacts(small, away).valid.tolist() == [False]
    assert g.contacts(big, pose).valid.tolist() == [False]
    pc = g.contacts(big, pose)
    assert np.isnan(pc.contacts).all() and np.isnan(pc.width).all()


def test_graspnet_frame_approaches_along_x_and_closes_along_y():
    g = ParallelJaw.graspnet(width=0.06, height=0.02, depth=0.03)
    assert (g.approach, g.closing, g.third) == (0, 1, 2)
    mesh = Mesh(*box(size=(0.3, 0.04, 0.3)))
    pose = np.eye(4)
    pc = g.contacts(mesh, pose)
    assert pc.valid.all()
    np.testing.assert_allclose(pc.width, 0.04, atol=1e-12)
    np.testing.assert_allclose(pc.contacts[0, :, 1], [0.02, -0.02], atol=1e-12)


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: ParallelJaw(opening=0.0, depth=(0, 1), pad_width=0.01), "opening"),
        (lambda: ParallelJaw(opening=0.1, depth=(1, 0), pad_width=0.01), "depth"),
        (lambda: ParallelJaw(opening=0.1, depth=(0, 1), pad_width=-1), "pad_width"),
        (lambda: ParallelJaw(opening=0.1, depth=(0, 1), pad_width=0.01, closing=2), "closing"),
        (lambda: ParallelJaw(opening=0.1, depth=(0, 1), pad_width=0.01, rule="magic"), "rule"),
        (lambda: ParallelJaw.panda().contacts(Mesh(*box()), np.zeros((2, 4, 4))), "poses"),
        (lambda: ParallelJaw.panda().contacts(Mesh(*box()), np.full((4, 4), np.nan)), "poses"),
        (lambda: ParallelJaw.panda().contacts(Mesh(*box()), 2 * np.eye(4)), "poses"),
    ],
)
def test_bad_grippers_and_poses_name_the_argument(make, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        make()


def _random_frames(rng, count: int, centre: np.ndarray, spread: float) -> np.ndarray:
    """Franka grasp frames in random orientations whose pads' centre lies near ``centre``."""
    poses = np.tile(np.eye(4), (count, 1, 1))
    poses[:, :3, :3] = Rotation.random(count, random_state=rng.integers(1 << 31)).as_matrix()
    mid = centre + rng.normal(scale=spread, size=(count, 3))
    poses[:, :3, 3] = mid - 0.089 * poses[:, :3, 2]
    return poses


def _elephant(cgal_meshes) -> Mesh:
    m = Mesh.load(cgal_meshes / "elephant.off")
    scale = 0.05 / m.max_radius  # a hand-sized elephant: some grasps fit, some do not
    return Mesh((m.vertices - m.center_of_mass) * scale, m.faces)


@pytest.mark.parametrize("shape", ["box", "sphere", "elephant"])
def test_the_ray_grid_converges_to_the_exact_sweep(shape, cgal_meshes):
    mesh = {
        "box": lambda: Mesh(*box(size=(0.05, 0.06, 0.04))),
        "sphere": lambda: Mesh(*uv_sphere(radius=0.03, rings=40, segments=80)),
        "elephant": lambda: _elephant(cgal_meshes),
    }[shape]()
    rng = np.random.default_rng(21)
    poses = _random_frames(rng, 30, mesh.center_of_mass, 0.01)
    g = ParallelJaw.panda()
    exact = g.contacts(mesh, poses)
    assert 10 <= exact.valid.sum()
    agree, width_error, contact_error = [], [], []
    for grid in (3, 9, 27):
        rays = g.contacts(mesh, poses, method="rays", grid=grid)
        both = exact.valid & rays.valid
        agree.append(np.mean(exact.valid == rays.valid))
        width_error.append(np.median(np.abs(exact.width - rays.width)[both]))
        distance = np.linalg.norm(exact.contacts - rays.contacts, axis=2)
        contact_error.append(np.median(distance[both]))
        # A ray grid samples the surface the sweep clips: its widths are never larger.
        assert (rays.width[both] <= exact.width[both] + 1e-12).all()
    assert agree[2] >= agree[0] and agree[2] >= 0.9
    # The errors shrink with the pad's cells (0.046 x 0.02 / grid): about 3x per step. (Their
    # maximum converges more slowly: where the surface runs nearly along the closing axis at a
    # pad's rim, half a cell moves the first touch a long way.)
    for errors in (width_error, contact_error):
        assert errors[1] < errors[0] / 1.8 and errors[2] < errors[1] / 1.8
        assert errors[2] < 1.5e-3


def test_exact_and_ray_grid_answers_match_on_a_box_face_and_thread_counts_agree():
    mesh = Mesh(*box(size=(0.05, 0.3, 0.3)))
    rng = np.random.default_rng(8)
    poses = _frames(rng, 20, np.array([1.0, 0.0, 0.0]))
    poses[:, :3, 3] = -0.089 * poses[:, :3, 2] + rng.uniform(-0.05, 0.05, (20, 3)) * [0, 1, 1]
    g = ParallelJaw.panda()
    exact, rays = g.contacts(mesh, poses), g.contacts(mesh, poses, method="rays")
    for name in ("contacts", "normals", "width", "valid"):
        np.testing.assert_allclose(getattr(exact, name), getattr(rays, name), atol=1e-9)
    many = _random_frames(rng, 400, np.zeros(3), 0.02)
    for rule in CONTACT_RULES:
        one = ParallelJaw.panda(rule=rule).contacts(mesh, many, threads=1)
        two = ParallelJaw.panda(rule=rule).contacts(mesh, many, threads=2)
        for name in ("contacts", "normals", "surface_normals", "width", "valid"):
            np.testing.assert_array_equal(getattr(one, name), getattr(two, name))


def test_bad_methods_and_meshes_name_the_argument():
    g = ParallelJaw.panda()
    with pytest.raises(ValueError, match="^method"):
        g.contacts(Mesh(*box()), np.eye(4), method="magic")
    with pytest.raises(ValueError, match="^mesh"):
        g.contacts("mug.obj", np.eye(4))
