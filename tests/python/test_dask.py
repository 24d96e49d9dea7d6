"""fgrasp on Dask: the batch functions on dask arrays, and `fgrasp score` on a LocalCluster of
two processes giving the bytes of a local run, also when a worker is killed mid-run."""

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import fgrasp
from fgrasp.scoring.inputs import csv_columns

da = pytest.importorskip("dask.array")
distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def grasps():
    return fgrasp.sample_generic(600, seed=21)


def test_batch_functions_on_dask_arrays_match_numpy(grasps):
    import dask

    import fgrasp.dask as fd

    c, n = grasps
    dc, dn = da.from_array(c, chunks=(250, 3, 3)), da.from_array(n, chunks=(250, 3, 3))
    with dask.config.set(scheduler="threads"):
        np.testing.assert_array_equal(fd.quality(dc, dn, 0.7).compute(), fgrasp.quality(c, n, 0.7))
        got = fd.quality(dc, dn, [0.3, 0.9]).compute()
        np.testing.assert_array_equal(got, fgrasp.quality(c, n, [0.3, 0.9]))
        np.testing.assert_array_equal(
            fd.sensitivity(dc[:300], dn[:300]).compute(), fgrasp.sensitivity(c[:300], n[:300])
        )
        np.testing.assert_array_equal(
            fd.min_friction(dc[:300], dn[:300]).compute(), fgrasp.min_friction(c[:300], n[:300])
        )
        np.testing.assert_array_equal(
            fd.force_closure(dc, dn, 0.7).compute() > 0, fgrasp.force_closure(c, n, 0.7)
        )
    with pytest.raises(ValueError, match="contacts: expected dask arrays of shape"):
        fd.quality(dc[:, :, :2], dn[:, :, :2], 0.7)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=50
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def _files(tmp_path, grasps):
    c, n = grasps
    np.save(tmp_path / "g.npy", np.concatenate([c, n], axis=2))
    return tmp_path / "g.npy"


def test_local_cluster_writes_the_bytes_of_a_local_run(tmp_path, grasps, client):
    path = _files(tmp_path, grasps)
    kw = dict(mu=[0.5], friction="norm(0.5, 0.1)", chunk=50, progress=False)
    fgrasp.score(path, tmp_path / "local.parquet", threads=2, **kw)
    fgrasp.score(path, tmp_path / "dask.parquet", scheduler=client, **kw)
    assert (tmp_path / "dask.parquet").read_bytes() == (tmp_path / "local.parquet").read_bytes()
    # the streamed readers feed the cluster the same rows: a compressed .npz and a .csv
    c, n = grasps
    np.savez_compressed(tmp_path / "gz.npz", contacts=c, normals=n)
    header = ",".join(csv_columns("contacts", c.shape[1]))
    table = np.stack([c, n], axis=2).reshape(len(c), -1)
    np.savetxt(tmp_path / "g.csv", table, delimiter=",", fmt="%.17g", header=header, comments="")
    for name in ("gz.npz", "g.csv"):
        out = tmp_path / f"dask-{name}.parquet"
        fgrasp.score(tmp_path / name, out, scheduler=client, **kw)
        assert out.read_bytes() == (tmp_path / "local.parquet").read_bytes(), name


def test_a_mesh_goes_to_the_workers(tmp_path, client):
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]  # fmt: skip
    (tmp_path / "cube.off").write_text(
        "OFF\n8 12 0\n"
        + "".join(f"{a:g} {b:g} {c:g}\n" for a, b, c in v)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    )
    mesh = fgrasp.Mesh.load(tmp_path / "cube.off")
    np.save(tmp_path / "pts.npy", mesh.sample_coordinates(400, 1).reshape(100, 4, 3))
    kw = dict(mesh=tmp_path / "cube.off", mu=[0.5], chunk=30, progress=False)
    local = fgrasp.score(tmp_path / "pts.npy", **kw).columns
    remote = fgrasp.score(tmp_path / "pts.npy", scheduler=client, **kw).columns
    for name in local:
        np.testing.assert_array_equal(remote[name], local[name])


def test_a_worker_killed_mid_run_changes_nothing(tmp_path, grasps, client):
    path = _files(tmp_path, grasps)
    kw = dict(mu=[0.5], columns=["q", "s", "min_friction", "valid"], chunk=20, progress=False)
    fgrasp.score(path, tmp_path / "local.npz", **kw)
    out = tmp_path / "dask.npz"
    parts = Path(str(out) + ".parts")
    pids = list(client.run(os.getpid).values())
    errors = []

    def run():
        try:
            fgrasp.score(path, out, scheduler=client, **kw)
        except BaseException as e:  # surfaced by the assertion below
            errors.append(e)

    worker = threading.Thread(target=run)
    worker.start()
    deadline = time.monotonic() + 60
    while len(list(parts.glob("part-*.npz"))) < 4 and time.monotonic() < deadline:
        time.sleep(0.01)
    os.kill(pids[0], signal.SIGKILL)
    assert len(list(parts.glob("part-*.npz"))) < 30  # killed mid-run
    worker.join(120)
    assert not errors, errors
    assert out.read_bytes() == (tmp_path / "local.npz").read_bytes()
    client.wait_for_workers(2, timeout=60)


def test_scheduler_strings_are_checked():
    from fgrasp.dask import connect

    with pytest.raises(ValueError, match='scheduler: expected "local:N" with N >= 1'):
        connect("local:zero")


SOFT = {"contact": "soft", "soft_model": "elliptic", "torsion_per_mu": 0.3}


def test_soft_contacts_on_dask_arrays_and_on_the_cluster(tmp_path, grasps, client):
    import dask

    import fgrasp.dask as fd

    c, n = grasps[0][:120], grasps[1][:120]
    dc, dn = da.from_array(c, chunks=(50, 3, 3)), da.from_array(n, chunks=(50, 3, 3))
    with dask.config.set(scheduler="threads"):
        got = fd.quality(dc, dn, 0.5, **SOFT).compute()
        np.testing.assert_array_equal(got, fgrasp.quality(c, n, 0.5, **SOFT))
        got = fd.min_friction(dc, dn, **SOFT).compute()
        np.testing.assert_array_equal(got, fgrasp.min_friction(c, n, **SOFT))
    np.save(tmp_path / "g.npy", np.concatenate([c, n], axis=2))
    kw = dict(mu=[0.5], columns=["q", "min_friction", "valid"], chunk=40, progress=False, **SOFT)
    fgrasp.score(tmp_path / "g.npy", tmp_path / "local.npz", **kw)
    fgrasp.score(tmp_path / "g.npy", tmp_path / "dask.npz", scheduler=client, **kw)
    assert (tmp_path / "dask.npz").read_bytes() == (tmp_path / "local.npz").read_bytes()
