"""Parallel-jaw grippers: pad contacts against analytic contacts on a box and a sphere."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fgrasp.gripper import ParallelJaw
from fgrasp.mesh import Mesh
from test_mesh import box, uv_sphere


def _frames(rng, count: int, closing_axis: np.ndarray) -> np.ndarray:
    """Grasp frames whose x axis (the Franka hand's closing axis) is ``closing_axis``, turned
    about it at random, centred at random points."""
    poses = np.tile(np.eye(4), (count, 1, 1))
    for i in range(count):
        spin = Rotation.from_rotvec(closing_axis * rng.uniform(0, 2 * np.pi)).as_matrix()
        base = Rotation.align_vectors([closing_axis], [[1.0, 0.0, 0.0]])[0].as_matrix()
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
    pc = ParallelJaw.panda(rule="first_touch").contacts(mesh, poses, grid=31)
    assert pc.valid.all()
    np.testing.assert_allclose(pc.contacts[:, 0], r * axis, atol=2e-5)
    np.testing.assert_allclose(pc.contacts[:, 1], -r * axis, atol=2e-5)
    np.testing.assert_allclose(pc.surface_normals[:, 0], -axis, atol=2e-3)
    np.testing.assert_allclose(pc.width, 2 * r, atol=2e-5)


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
