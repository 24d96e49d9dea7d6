"""Dataset readers: ACRONYM .h5 files and graspnetAPI arrays, written here by the tests."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fgrasp.io import check_poses, read_acronym, read_graspnet, write_graspnet
from test_mesh import box

h5py = pytest.importorskip("h5py")


def _poses(rng, count):
    p = np.tile(np.eye(4), (count, 1, 1))
    p[:, :3, :3] = Rotation.random(count, random_state=int(rng.integers(2**31))).as_matrix()
    p[:, :3, 3] = rng.normal(size=(count, 3))
    return p


def _write_acronym(path, poses, success, mesh_file="meshes/Box/box.obj", **extra):
    with h5py.File(path, "w") as f:
        f["grasps/transforms"] = poses
        f["grasps/qualities/flex/object_in_gripper"] = success.astype(np.int64)
        f["object/file"] = mesh_file
        f["object/scale"] = extra.get("scale", 0.5)
        f["object/friction"] = 1.0
        f["object/mass"] = 0.25
        f["object/com"] = np.array([0.1, 0.2, 0.3])
        f["gripper/type"] = "panda"


def _write_obj(path, vertices, faces):
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"v {x} {y} {z}" for x, y, z in vertices] + [
        f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces
    ]
    path.write_text("\n".join(lines) + "\n")


def test_acronym_files_round_trip_with_their_scaled_mesh(tmp_path):
    rng = np.random.default_rng(1)
    poses, success = _poses(rng, 30), rng.random(30) < 0.5
    _write_acronym(tmp_path / "box.h5", poses, success)
    v, f = box(size=(2.0, 4.0, 6.0))
    _write_obj(tmp_path / "meshes" / "Box" / "box.obj", v, f)
    obj = read_acronym(tmp_path / "box.h5", mesh_root=tmp_path)
    np.testing.assert_allclose(obj.poses, poses, atol=0)
    assert np.array_equal(obj.success, success)
    assert (obj.friction, obj.mass, obj.scale, obj.gripper) == (1.0, 0.25, 0.5, "panda")
    np.testing.assert_allclose(obj.center_of_mass, [0.1, 0.2, 0.3])
    assert obj.mesh_file == "meshes/Box/box.obj"
    assert obj.mesh.volume == pytest.approx(48 * 0.125)  # scaled by 0.5 in each axis
    assert read_acronym(tmp_path / "box.h5").mesh is None


def test_bad_acronym_files_name_the_file_and_key(tmp_path):
    rng = np.random.default_rng(2)
    (tmp_path / "text.h5").write_text("not hdf5")
    with pytest.raises(ValueError, match="text.h5: expected an ACRONYM HDF5 file"):
        read_acronym(tmp_path / "text.h5")
    with h5py.File(tmp_path / "partial.h5", "w") as f:
        f["grasps/transforms"] = _poses(rng, 3)
    with pytest.raises(ValueError, match="partial.h5: expected the key 'grasps/qualities"):
        read_acronym(tmp_path / "partial.h5")
    bad = _poses(rng, 5)
    bad[3, :3, :3] *= 2.0
    _write_acronym(tmp_path / "scaled.h5", bad, np.ones(5, bool))
    with pytest.raises(ValueError, match="scaled.h5: grasps/transforms: .* row 3"):
        read_acronym(tmp_path / "scaled.h5")
    _write_acronym(tmp_path / "short.h5", _poses(rng, 5), np.ones(4, bool))
    with pytest.raises(ValueError, match="object_in_gripper: expected 5 labels"):
        read_acronym(tmp_path / "short.h5")
    _write_acronym(tmp_path / "nomesh.h5", _poses(rng, 2), np.ones(2, bool))
    with pytest.raises(ValueError, match="nomesh.h5: object/file: the mesh .* is not found"):
        read_acronym(tmp_path / "nomesh.h5", mesh_root=tmp_path)


def test_graspnet_arrays_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    poses = _poses(rng, 12)
    a = np.zeros((12, 17))
    a[:, 0], a[:, 1], a[:, 2], a[:, 3] = rng.random(12), 0.05, 0.02, 0.03
    a[:, 4:13] = poses[:, :3, :3].reshape(-1, 9)
    a[:, 13:16] = poses[:, :3, 3]
    a[:, 16] = rng.integers(0, 88, 12)
    g = read_graspnet(a)
    np.testing.assert_allclose(g.poses, poses, atol=1e-15)
    assert np.array_equal(g.array, a)
    write_graspnet(tmp_path / "grasps.npy", g)
    assert np.array_equal(read_graspnet(tmp_path / "grasps.npy").array, a)
    a32 = a.astype(np.float32)  # graspnetAPI stores float32: rotations off by ~1e-7 pass
    assert read_graspnet(a32).poses.shape == (12, 4, 4)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda a: a[:, :16], "shape \\(N, 17\\)"),
        (lambda a: np.where(np.arange(17) == 5, np.nan, a), "row 0 has NaN"),
        (lambda a: a * np.where(np.arange(17) == 4, 3.0, 1.0), "rotation: .* row 0"),
    ],
)
def test_bad_graspnet_arrays_name_the_problem(make, match):
    a = np.zeros((2, 17))
    a[:, 4:13] = np.eye(3).ravel()
    with pytest.raises(ValueError, match=match):
        read_graspnet(make(a))


def test_poses_must_be_rigid():
    p = np.tile(np.eye(4), (3, 1, 1))
    assert check_poses(p).shape == (3, 4, 4)
    for bad, row in ((np.diag([1, 1, -1, 1.0]), 1), (np.full((4, 4), np.nan), 2)):
        q = p.copy()
        q[row] = bad
        with pytest.raises(ValueError, match=f"poses: .* row {row}"):
            check_poses(q)
    q = p.copy()
    q[0, 3, 0] = 1.0
    with pytest.raises(ValueError, match="row 0"):
        check_poses(q)
