"""`fgrasp score`: every input format, every output format, resume after SIGKILL, bad input."""

import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import fgrasp
import fgrasp.surfaces
from fgrasp.scoring.inputs import CSV_EVERY, csv_columns, open_source
from fgrasp.scoring.outputs import read_output

MUS = (0.4, 0.8)
LAW = "uniform(0.3, 0.6)"


@pytest.fixture(scope="module")
def grasps():
    c, n = fgrasp.sample_generic(3000, seed=11)
    keep = np.concatenate([np.flatnonzero(fgrasp.force_closure(c, n, 1.0))[:25], np.arange(15)])
    return c[keep], n[keep]


def _reference(c, n, **geometry):
    """The columns by the public functions one by one."""
    q = fgrasp.quality(c, n, list(MUS), **geometry)
    s = fgrasp.sensitivity(c, n, **geometry)
    mf = fgrasp.min_friction(c, n, **geometry)
    r = fgrasp.robust_quality(c, n, stats.uniform(0.3, 0.6), min_friction=mf, **geometry)
    out = {"q_mu0.4": q[:, 0], "q_mu0.8": q[:, 1], "s": s, "min_friction": mf}
    out["qhat_mu0.8"] = fgrasp.quality(c, n, 0.8, signed=True, **geometry)
    out["phi_mu0.4"] = fgrasp.phi_from(q[:, 0], s)
    out["p_force_closure"], out["expected_q"] = r.p_force_closure, r.expected_quality
    out["q_p0.5"] = r.quantiles[:, 1]
    return out


def _check(columns, reference):
    for name, value in reference.items():
        np.testing.assert_array_equal(columns[name], value, err_msg=name)
    assert columns["valid"].dtype == bool and columns["valid"].all()


def _write_inputs(tmp_path, c, n):
    files = {}
    files["npz"] = tmp_path / "g.npz"
    np.savez(files["npz"], contacts=c, normals=n)
    files["npy"] = tmp_path / "g.npy"
    np.save(files["npy"], np.concatenate([c, n], axis=2))
    files["csv"] = tmp_path / "g.csv"
    table = np.stack([c, n], axis=2).reshape(len(c), -1)
    np.savetxt(
        files["csv"],
        table,
        delimiter=",",
        fmt="%.17g",
        header=",".join(csv_columns("contacts", c.shape[1])),
        comments="",
    )
    files["npz_compressed"] = tmp_path / "gz.npz"
    np.savez_compressed(files["npz_compressed"], contacts=c, normals=n)
    files["npz_fortran"] = tmp_path / "f.npz"  # Fortran order: read whole, not by offset
    np.savez(files["npz_fortran"], contacts=np.asfortranarray(c), normals=n)
    # blank lines, comments and CRLF line ends, which np.loadtxt skips or accepts
    lines = files["csv"].read_text().splitlines()
    lines[3:3] = ["", "# a comment"]
    files["csv_crlf"] = tmp_path / "crlf.csv"
    files["csv_crlf"].write_bytes(("\r\n".join(lines) + "\r\n\r\n").encode())
    files["json"] = tmp_path / "g.json"
    files["json"].write_text(json.dumps({"contacts": c.tolist(), "normals": n.tolist()}))
    return files


def test_each_input_format_gives_the_reference_columns(tmp_path, grasps):
    c, n = grasps
    reference = _reference(c, n)
    for kind, path in _write_inputs(tmp_path, c, n).items():
        result = fgrasp.score(path, mu=MUS, friction=LAW, chunk=30, progress=False)
        assert result.count == len(c), kind
        _check(result.columns, reference)


def _whole(path: Path) -> dict[str, np.ndarray]:
    """The reference: the file parsed whole, as the readers did before they streamed."""
    if path.suffix == ".npz":
        with np.load(path) as z:
            return {"contacts": z["contacts"], "normals": z["normals"]}
    if path.suffix == ".csv":
        t = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        t = t.reshape(len(t), -1, 2, 3)
        return {"contacts": t[:, :, 0], "normals": t[:, :, 1]}
    data = json.loads(path.read_text())
    return {k: np.asarray(data[k], dtype=float) for k in ("contacts", "normals")}


def test_streamed_readers_read_any_row_range_as_the_whole_file_does(tmp_path):
    rng = np.random.default_rng(5)
    count = 2 * CSV_EVERY + 700  # the CSV index holds 3 offsets; ranges cross them
    c, n = rng.normal(size=(count, 4, 3)), rng.normal(size=(count, 4, 3))
    ranges = [(0, 1), (0, count), (1000, 2100), (CSV_EVERY - 1, CSV_EVERY + 1), (count - 1, count)]
    ranges += [(1500, 1600), (10, 20), (2 * CSV_EVERY, 2 * CSV_EVERY + 5)]  # backwards too
    for name, path in _write_inputs(tmp_path, c, n).items():
        if name == "npy":
            continue
        whole = _whole(path)
        np.testing.assert_array_equal(whole["contacts"], c)
        source = open_source(path)
        try:
            assert source.count == count and source.kind == "contacts", name
            for start, stop in ranges:
                got = source.read(start, stop)
                for key in ("contacts", "normals"):
                    np.testing.assert_array_equal(
                        got[key], whole[key][start:stop], err_msg=f"{name} {key} {start}:{stop}"
                    )
        finally:
            source.close()


@pytest.mark.parametrize("layout", ["compact", "indent", "spaced", "reordered"])
def test_the_json_index_finds_every_element_under_any_formatting(tmp_path, layout):
    """Other keys with strings full of brackets, quotes and backslashes (one across the index's
    block boundary), nested objects, literals, and any whitespace: the streamed rows are the
    file's, read in any order."""
    from fgrasp.scoring.inputs import _JSON_BLOCK

    rng = np.random.default_rng(11)
    count = 2 * CSV_EVERY + 300
    c, n = rng.normal(size=(count, 3, 3)), rng.normal(size=(count, 3, 3))
    tricky = 'a [b] {c} "d" \\ \\" ,:'
    # a string that ends just past the first block, its escaped quotes on the boundary
    long = "x" * (_JSON_BLOCK - 40) + '\\"]}' * 10
    obj = {"note": tricky, "long": long, "meta": {"a": [1, {"b": "]"}], "c": None}}
    obj.update(contacts=c.tolist(), flag=True, normals=n.tolist(), scale=2.5)
    if layout == "reordered":
        obj = dict(reversed(list(obj.items())))
    kw = {"indent": 2} if layout == "indent" else {}
    if layout == "spaced":
        kw = {"separators": (" ,\n ", " :\t")}
    (tmp_path / "g.json").write_text(json.dumps(obj, **kw))
    source = open_source(tmp_path / "g.json")
    assert source.count == count
    for start, stop in [(0, count), (count - 1, count), (1500, 1600), (3, CSV_EVERY + 3), (0, 1)]:
        got = source.read(start, stop)
        np.testing.assert_array_equal(got["contacts"], c[start:stop])
        np.testing.assert_array_equal(got["normals"], n[start:stop])


def test_tangents_and_centres_stream_with_their_grasps(tmp_path, grasps):
    c, n = grasps
    t = np.cross(n, [0.3, 0.5, 0.8])
    t /= np.linalg.norm(t, axis=2, keepdims=True)
    z = np.random.default_rng(2).normal(scale=0.05, size=(len(c), 3))
    np.savez_compressed(tmp_path / "per_grasp.npz", contacts=c, normals=n, tangents=t, center=z)
    got = fgrasp.score(tmp_path / "per_grasp.npz", mu=MUS, friction=LAW, chunk=7, progress=False)
    _check(got.columns, _reference(c, n, center=z, tangents=t))
    shared = {"contacts": c.tolist(), "normals": n.tolist(), "center": [0.1, 0.0, -0.1]}
    (tmp_path / "shared.json").write_text(json.dumps(shared))
    got = fgrasp.score(tmp_path / "shared.json", mu=MUS, friction=LAW, chunk=7, progress=False)
    _check(got.columns, _reference(c, n, center=np.array([0.1, 0.0, -0.1])))


def test_streamed_readers_hold_one_chunk_not_the_file(tmp_path):
    """Opening a large file and reading a chunk from its middle allocates a small fraction of
    what the file's arrays take (tracemalloc sees numpy's and Python's allocations)."""
    import tracemalloc

    rng = np.random.default_rng(6)
    count = 150_000
    c, n = rng.normal(size=(count, 3, 3)), rng.normal(size=(count, 3, 3))
    arrays = c.nbytes + n.nbytes  # 21.6 MB
    np.savez(tmp_path / "g.npz", contacts=c, normals=n)
    np.savez_compressed(tmp_path / "gz.npz", contacts=c, normals=n)
    table = np.stack([c, n], axis=2).reshape(count, -1)
    header = ",".join(csv_columns("contacts", 3))
    np.savetxt(tmp_path / "g.csv", table, delimiter=",", fmt="%.6g", header=header, comments="")
    rounded = np.round(table, 6).reshape(count, 3, 2, 3)
    with open(tmp_path / "g.json", "w") as f:
        json.dump({"contacts": rounded[:, :, 0].tolist(), "normals": rounded[:, :, 1].tolist()}, f)
    del c, n, table, rounded
    for name in ("g.npz", "gz.npz", "g.csv", "g.json"):
        # JSON's chunk becomes Python lists first (about 2.2 KB a grasp): a tenth of the rows
        size = 1_500 if name.endswith(".json") else 15_000
        tracemalloc.start()
        try:
            source = open_source(tmp_path / name)
            rows = source.read(100_000, 100_000 + size)  # 2 MB of values, 3 MB of CSV text
            source.close()
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert source.count == count and rows["contacts"].shape == (size, 3, 3)
        assert (tmp_path / name).stat().st_size > arrays / 2
        # the chunk's values, read and converted (for JSON its lists), and a few blocks of file
        # or text; parsing the JSON file whole took 2.2 KB a grasp, 330 MB
        bound = 2_500 * size if size < 15_000 else 2 * 2 * rows["contacts"].nbytes
        assert peak < bound + 4e6 < arrays / 2.5, (name, peak)


@pytest.mark.parametrize("suffix", [".parquet", ".csv", ".npz"])
def test_each_output_format_round_trips(tmp_path, grasps, suffix):
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")  # optional: the minimum-versions run has none
    c, n = grasps
    np.savez(tmp_path / "g.npz", contacts=c, normals=n)
    memory = fgrasp.score(tmp_path / "g.npz", mu=MUS, friction=LAW, progress=False).columns
    out = tmp_path / f"scores{suffix}"
    result = fgrasp.score(tmp_path / "g.npz", out, mu=MUS, friction=LAW, chunk=25, progress=False)
    assert result.path == out and not Path(str(out) + ".parts").exists()
    back = read_output(out)
    assert list(back) == list(memory)
    for name in memory:
        np.testing.assert_array_equal(back[name], memory[name], err_msg=name)
    assert [f.name for f in tmp_path.iterdir() if f.name.endswith(".tmp")] == []


def test_surface_coordinates_and_points_on_a_mesh(tmp_path, cube_mesh_file):
    box = fgrasp.surfaces.SURFACES["box"]
    coords = box.sample_coordinates(60, 2).reshape(20, 3, 2)
    np.save(tmp_path / "uv.npy", coords)
    got = fgrasp.score(
        tmp_path / "uv.npy", surface="box", mu=MUS, friction=LAW, progress=False
    ).columns
    p, nn, t = box.contact_frame(box.check_coordinates(coords))
    _check(got, _reference(p, nn, center=box.center_of_mass, tangents=t))

    mesh = fgrasp.Mesh.load(cube_mesh_file)
    points = mesh.sample_coordinates(40, 3).reshape(10, 4, 3)
    np.savez(tmp_path / "pts.npz", points=points)
    got = fgrasp.score(
        tmp_path / "pts.npz", mesh=cube_mesh_file, mu=MUS, friction=LAW, progress=False
    ).columns
    p, nn, t = mesh.contact_frame(mesh.check_coordinates(points))
    _check(got, _reference(p, nn, center=mesh.center_of_mass, tangents=t))


@pytest.fixture
def cube_mesh_file(tmp_path):
    v = [[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    f = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ]
    path = tmp_path / "cube.off"
    path.write_text(
        "OFF\n8 12 0\n"
        + "".join(f"{a} {b} {c}\n" for a, b, c in v)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    )
    return path


def _run(args, **kw):
    env = dict(os.environ, PYTHONPATH=str(Path(fgrasp.__file__).parent.parent))
    return subprocess.run(
        [sys.executable, "-m", "fgrasp", "score", *map(str, args)],
        capture_output=True,
        text=True,
        env=env,
        **kw,
    )


def test_a_killed_run_resumes_to_the_same_output(tmp_path):
    c, n = fgrasp.sample_generic(3000, seed=4)
    np.save(tmp_path / "g.npy", np.concatenate([c, n], axis=2))
    args = [
        tmp_path / "g.npy",
        "--mu",
        "0.5",
        "--columns",
        "q,min_friction,valid",
        "--chunk",
        "50",
        "--threads",
        "1",
        "--no-progress",
    ]
    fgrasp.score(
        tmp_path / "g.npy",
        tmp_path / "whole.npz",
        mu=0.5,
        progress=False,
        columns=["q", "min_friction", "valid"],
        chunk=50,
        threads=1,
    )
    out = tmp_path / "killed.npz"
    env = dict(os.environ, PYTHONPATH=str(Path(fgrasp.__file__).parent.parent))
    proc = subprocess.Popen(
        [sys.executable, "-m", "fgrasp", "score", *map(str, args), "--out", str(out)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    parts = Path(str(out) + ".parts")
    deadline = time.monotonic() + 60
    while len(list(parts.glob("part-*.npz"))) < 5 and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = len(list(parts.glob("part-*.npz")))
    assert 5 <= kept < 60 and not out.exists()
    again = _run(args + ["--out", out])
    assert again.returncode == 0, again.stderr
    assert f"resuming: {kept} of 60 chunks already scored" in again.stderr
    assert out.read_bytes() == (tmp_path / "whole.npz").read_bytes()
    assert not parts.exists()


def test_other_options_discard_old_parts(tmp_path, grasps):
    c, n = grasps
    np.savez(tmp_path / "g.npz", contacts=c, normals=n)
    parts = tmp_path / "o.npz.parts"
    parts.mkdir()
    (parts / "manifest.json").write_text('{"key": "another run"}')
    np.savez(parts / f"part-{0:012d}.npz", **{"q_mu0.5": np.zeros(10)})
    notes = []
    fgrasp.score(
        tmp_path / "g.npz",
        tmp_path / "o.npz",
        mu=0.5,
        columns=["q"],
        progress=False,
        log=notes.append,
    )
    assert any("discarding 1 parts" in m for m in notes)
    np.testing.assert_array_equal(
        read_output(tmp_path / "o.npz")["q_mu0.5"], fgrasp.quality(c, n, 0.5)
    )


def _npz_bytes(**arrays) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def _bad_inputs(tmp_path, cube):
    c, n = fgrasp.sample_generic(5, seed=0)
    cases = []

    def add(name, writer, message, **kw):
        path = tmp_path / name
        writer(path)
        cases.append((path, kw, message))

    add("missing.npz", lambda p: np.savez(p, contacts=c), "the .npz key 'normals', it is missing")
    nan = c.copy()
    nan[3, 1, 2] = np.nan
    add(
        "nan.npz",
        lambda p: np.savez(p, contacts=nan, normals=n),
        "contacts: expected finite values, row 3 has NaN",
    )
    add(
        "shape.npz",
        lambda p: np.savez(p, contacts=c, normals=n[:, :2]),
        "normals: expected the shape of contacts",
    )
    add("shape.npy", lambda p: np.save(p, c), "expected contacts and normals of shape (N, m, 6)")
    add("empty.csv", lambda p: p.write_text(""), "the file is empty")
    header = ",".join(csv_columns("contacts", 3))
    add(
        "column.csv",
        lambda p: p.write_text(header.replace("normal2_y", "n2y") + "\n"),
        "the column 'normal2_y', it is missing",
    )
    add(
        "text.csv",
        lambda p: p.write_text(header + "\n" + ",".join(["1"] * 17 + ["x"]) + "\n"),
        "column 'normal2_z': expected a number, row 1 has 'x'",
    )
    add(
        "short.csv",
        lambda p: p.write_text(header + "\n" + ",".join(["1"] * 18) + "\n1,2\n"),
        "row 2: expected 18 columns, got 2",
    )
    add(
        "nan_z.npz",
        lambda p: np.savez_compressed(p, contacts=c, normals=np.where(c > 9, 0, np.inf)),
        "normals: expected finite values, row 0 has NaN or inf",
    )
    add(
        "text.npz",
        lambda p: np.savez(p, contacts=c.astype(str), normals=n),
        "contacts: expected real numbers, got dtype <U",
    )
    add(
        "cut.npz",
        lambda p: p.write_bytes(_npz_bytes(contacts=c, normals=n)[:-300]),
        "expected an .npz archive of arrays",
    )
    add(
        "nan.csv",
        lambda p: p.write_text(
            header
            + "\n"
            + ",".join(["1"] * 18)
            + "\n"
            + ",".join(["1"] * 5 + ["nan"] + ["1"] * 12)
            + "\n"
        ),
        "column 'normal0_z': expected finite values, row 2",
    )
    add(
        "ragged.json",
        lambda p: p.write_text(
            '{"contacts": [[[0,0,0]], [[1,1]]], "normals": [[[0,0,1]], [[1,0,0]]]}'
        ),
        "contacts: expected rows of numbers of shape (1, 3), row 2 is not",
    )
    add(
        "scalar.json",
        lambda p: p.write_text('{"contacts": [[[0,0,0]]], "normals": 1}'),
        "normals: expected an array of numbers, got another JSON value",
    )
    add(
        "text.json",
        lambda p: p.write_text(
            '{"contacts": [[[0,0,0]], [[0,"a",0]]], "normals": [[[0,0,1]], [[0,0,1]]]}'
        ),
        "contacts: expected",
    )
    add("list.json", lambda p: p.write_text("[1, 2]"), "expected a JSON object of arrays")
    add("bad.json", lambda p: p.write_text("{"), "expected JSON")
    add("empty.json", lambda p: p.write_text(""), "the file is empty")
    add(
        "cut.json",
        lambda p: p.write_text('{"contacts": [[[0,0,0]], [[1,1,1]]], "normals": [[[0,0,1]]'),
        "expected JSON",
    )
    add("after.json", lambda p: p.write_text('{"contacts": [], "normals": []} []'), "expected JSON")
    add(
        "ok.npz",
        lambda p: np.savez(p, contacts=c, normals=n),
        "friction: expected the name of a scipy.stats distribution",
        friction="nosuch(1)",
    )
    add(
        "ok2.npz",
        lambda p: np.savez(p, contacts=c, normals=n),
        "mesh: the mesh",
        mesh=tmp_path / "nothere.off",
    )
    add(
        "uv.npy",
        lambda p: np.save(p, np.zeros((4, 3, 2))),
        "surface: expected one of",
        surface="sphere",
    )
    add("poses.npy", lambda p: np.save(p, np.tile(np.eye(4), (3, 1, 1)) * 2), "gripper", mesh=cube)
    add(
        "robust.npz",
        lambda p: np.savez(p, contacts=c, normals=n),
        "friction: expected a friction law for the robust columns",
        columns=["robust"],
    )
    add("ext.txt", lambda p: p.write_text("1"), "expected a .npz, .npy, .csv, .json")
    add("zero.npy", lambda p: np.save(p, np.zeros((0, 3, 6))), "the array is empty")
    return cases


def test_malformed_inputs_each_get_their_error(tmp_path, cube_mesh_file):
    cases = _bad_inputs(tmp_path, cube_mesh_file)
    for path, kw, message in cases:
        with pytest.raises(ValueError) as e:
            fgrasp.score(path, progress=False, **kw)
        assert message in str(e.value), (path.name, str(e.value))
        if "mesh" not in kw and "surface" not in kw:
            assert path.name in str(e.value) or "friction" in str(e.value)
    with pytest.raises(ValueError, match="no such file"):
        fgrasp.score(tmp_path / "absent.npz", progress=False)
    with pytest.raises(ValueError, match="out: expected a .parquet, .csv or .npz file"):
        fgrasp.score(cases[-1][0], tmp_path / "o.xlsx", progress=False)


def test_a_bad_value_deep_in_a_streamed_file_is_named_by_its_row_in_the_file(tmp_path):
    rng = np.random.default_rng(9)
    c, n = rng.normal(size=(6000, 3, 3)), rng.normal(size=(6000, 3, 3))
    files = _write_inputs(tmp_path, c, n)  # the CSV is 2.1 MB: a chunk spans 1 MiB blocks
    lines = files["csv"].read_text().splitlines(keepends=True)
    bad = lines[5001].split(",")  # the data row 5001 (the header is row 0)
    bad[4] = "1.0.0"
    lines[5001] = ",".join(bad)
    files["csv"].write_text("".join(lines))
    for chunk in (10_000, 700):
        with pytest.raises(ValueError, match="column 'normal0_y': expected a number, row 5001"):
            fgrasp.score(files["csv"], columns=["valid"], chunk=chunk, progress=False)
    (tmp_path / "deep.json").write_text(
        json.dumps({"contacts": c.tolist(), "normals": n.tolist()}).replace(
            repr(float(n[5555, 1, 2])), "NaN", 1
        )
    )
    for chunk in (10_000, 700):
        with pytest.raises(
            ValueError, match="deep.json: normals: expected finite values, row 5555"
        ):
            fgrasp.score(tmp_path / "deep.json", columns=["valid"], chunk=chunk, progress=False)
    n[4321, 2, 1] = np.inf
    np.savez_compressed(tmp_path / "inf.npz", contacts=c, normals=n)
    for chunk in (10_000, 700):
        with pytest.raises(ValueError, match="inf.npz: normals: expected finite values, row 4321"):
            fgrasp.score(tmp_path / "inf.npz", columns=["valid"], chunk=chunk, progress=False)


def test_the_cli_reports_bad_input_in_one_line(tmp_path):
    (tmp_path / "empty.csv").write_text("")
    done = _run([tmp_path / "empty.csv", "--out", tmp_path / "o.csv"])
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "empty.csv" in done.stderr
    assert done.stderr.startswith("fgrasp score: error: ")
    done = _run([tmp_path / "empty.csv", "--mu", "a,b"])
    assert done.returncode == 2 and "--mu: expected comma-separated numbers" in done.stderr


def test_gripper_poses_and_graspnet_arrays(tmp_path):
    from fgrasp.gripper import ParallelJaw
    from fgrasp.io import GraspnetGrasps, write_graspnet

    v = 0.04 * np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]  # fmt: skip
    cube = tmp_path / "small.off"
    cube.write_text(
        "OFF\n8 12 0\n"
        + "".join(f"{a:.17g} {b:.17g} {c:.17g}\n" for a, b, c in v)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    )
    mesh = fgrasp.Mesh.load(cube)
    # The Franka hand approaches along +z with its pads 0.066-0.112 ahead: around the cube's
    # middle for the first five poses, far off it for the last.
    poses = np.tile(np.eye(4), (6, 1, 1))
    poses[:, :3, 3] = [0.02, 0.02, 0.02 - 0.089]
    poses[:5, 1, 3] += np.linspace(-0.01, 0.01, 5)
    poses[5, :3, 3] = [1.0, 1.0, 1.0]
    np.save(tmp_path / "poses.npy", poses)
    got = fgrasp.score(
        tmp_path / "poses.npy",
        mesh=cube,
        gripper="panda",
        mu=MUS,
        columns=["q", "valid"],
        progress=False,
    ).columns
    pads = ParallelJaw.panda().contacts(mesh, poses)
    np.testing.assert_array_equal(got["valid"], pads.valid)
    assert pads.valid[:5].all() and not pads.valid[5]
    q = fgrasp.quality(pads.contacts[:5], pads.normals[:5], 0.4, center=mesh.center_of_mass)
    np.testing.assert_array_equal(got["q_mu0.4"][:5], q)
    assert got["q_mu0.4"][5] == 0

    # graspnetAPI: approach along x, closing along y, one gripper per width.
    frames = np.tile(np.eye(4), (4, 1, 1))
    frames[:, :3, 3] = [0.02, 0.02, 0.02]
    widths = np.array([0.06, 0.08, 0.06, 0.01])  # the last does not fit around the cube
    g = GraspnetGrasps(
        np.ones(4), widths, np.full(4, 0.02), np.full(4, 0.02), frames, np.zeros(4, dtype=int)
    )
    write_graspnet(tmp_path / "gn.npy", g)
    got = fgrasp.score(
        tmp_path / "gn.npy",
        mesh=cube,
        gripper="graspnet",
        mu=MUS,
        columns=["q", "valid"],
        progress=False,
    ).columns
    for k, width in enumerate(widths):
        pads = ParallelJaw.graspnet(width, 0.02, 0.02).contacts(mesh, frames[k : k + 1])
        assert got["valid"][k] == pads.valid[0]
        if pads.valid[0]:
            q = fgrasp.quality(pads.contacts[0], pads.normals[0], 0.4, center=mesh.center_of_mass)
            assert got["q_mu0.4"][k] == q
    assert got["valid"][:3].all() and not got["valid"][3]

    # ACRONYM: the same poses in an .h5 naming the mesh (at scale 2 of a half-size file).
    h5py = pytest.importorskip("h5py")
    (tmp_path / "meshes").mkdir()
    half = "".join(f"{a / 2:.17g} {b / 2:.17g} {c / 2:.17g}\n" for a, b, c in v)
    (tmp_path / "meshes" / "half.off").write_text(
        "OFF\n8 12 0\n" + half + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    )
    _write_acronym(tmp_path, h5py, poses, "meshes/half.off", 2.0)
    from_h5 = fgrasp.score(
        tmp_path / "object.h5", mesh_root=tmp_path, mu=MUS, columns=["q", "valid"], progress=False
    ).columns
    from_npy = fgrasp.score(
        tmp_path / "poses.npy",
        mesh=cube,
        gripper="panda",
        mu=MUS,
        columns=["q", "valid"],
        progress=False,
    ).columns
    np.testing.assert_array_equal(from_h5["valid"], from_npy["valid"])
    np.testing.assert_allclose(from_h5["q_mu0.4"], from_npy["q_mu0.4"], rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="the mesh needs --mesh-root"):
        fgrasp.score(tmp_path / "object.h5", progress=False)


# -- soft contacts ---------------------------------------------------------------------------
SOFT = {"contact": "soft", "soft_model": "elliptic", "torsion_per_mu": 0.3}


def _pinches(count: int, seed: int = 8):
    """Antipodal two-contact grasps: point contacts never resist the turn about the line between
    them, soft ones do by torsion."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(count, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    r = rng.uniform(0.3, 1.0, (count, 1))
    return np.stack([r * d, -r * d], 1), np.stack([-d, d], 1)


def test_soft_contacts_score_pinches_closed_and_point_contacts_do_not(tmp_path):
    c, n = _pinches(8)
    np.savez(tmp_path / "pinch.npz", contacts=c, normals=n)
    kw = dict(mu=MUS, friction=LAW, chunk=5, progress=False)
    soft = fgrasp.score(tmp_path / "pinch.npz", **kw, **SOFT).columns
    _check(soft, _reference(c, n, **SOFT))
    assert np.all(soft["q_mu0.4"] > 0) and np.all(soft["p_force_closure"] == 1.0)
    point = fgrasp.score(tmp_path / "pinch.npz", **kw).columns
    assert np.all(point["q_mu0.4"] == 0) and np.all(point["q_mu0.8"] == 0)
    assert np.all(np.isinf(point["min_friction"])) and np.all(point["p_force_closure"] == 0)


def test_the_cli_scores_gripper_poses_on_a_mesh_with_soft_contacts(tmp_path, capsys):
    from fgrasp.cli import main
    from fgrasp.gripper import ParallelJaw

    v = 0.04 * np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]  # fmt: skip
    cube = tmp_path / "small.off"
    cube.write_text(
        "OFF\n8 12 0\n"
        + "".join(f"{a:.17g} {b:.17g} {c:.17g}\n" for a, b, c in v)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    )
    poses = np.tile(np.eye(4), (4, 1, 1))
    poses[:, :3, 3] = [0.02, 0.02, 0.02 - 0.089]  # the pads around the cube's middle
    poses[:, 1, 3] += np.linspace(-0.01, 0.01, 4)
    np.save(tmp_path / "poses.npy", poses)
    common = ["--mesh", cube, "--gripper", "panda", "--mu", "0.4,0.8", "--columns", "q,valid"]
    soft_args = ["--contact", "contact=soft", "--contact", "torsion=0.002", "--no-progress"]
    # The command line's own parser and entry point, in process (a subprocess costs seconds).
    args = ["score", tmp_path / "poses.npy", "--out", tmp_path / "soft.csv", *common, *soft_args]
    assert main(list(map(str, args))) == 0
    soft = read_output(tmp_path / "soft.csv")
    kw = dict(mesh=cube, gripper="panda", mu=MUS, columns=["q", "valid"], progress=False)
    point = fgrasp.score(tmp_path / "poses.npy", **kw).columns
    mesh = fgrasp.Mesh.load(cube)
    pads = ParallelJaw.panda().contacts(mesh, poses)
    assert pads.valid.all() and pads.contacts.shape[1] == 2
    geometry = dict(center=mesh.center_of_mass, contact="soft", torsion=0.002)
    q = fgrasp.quality(pads.contacts, pads.normals, 0.8, **geometry)
    np.testing.assert_array_equal(soft["q_mu0.8"], q)
    assert np.all(soft["q_mu0.8"] > 0) and np.all(point["q_mu0.8"] == 0)
    capsys.readouterr()
    assert main(list(map(str, ["score", tmp_path / "poses.npy", *common, *soft_args[:2]]))) == 2
    assert "fgrasp score: error: torsion" in capsys.readouterr().err


def test_the_score_command_loads_neither_the_experiments_nor_matplotlib(tmp_path, grasps):
    c, n = grasps
    np.savez(tmp_path / "g.npz", contacts=c, normals=n)
    code = (
        "import sys\n"
        "from fgrasp.cli import main\n"
        "try:\n"
        "    main(['score', '--help'])\n"
        "except SystemExit as e:\n"
        "    assert e.code == 0\n"
        "args = ['score', sys.argv[1], '--no-progress', '--friction', 'norm(0.5, 0.1)']\n"
        "assert main(args) == 0\n"
        "heavy = ('fgrasp.experiments', 'fgrasp.reproduce', 'fgrasp.plotting', 'matplotlib')\n"
        "print('LOADED', [m for m in heavy if m in sys.modules])\n"
    )
    env = dict(os.environ, PYTHONPATH=str(Path(fgrasp.__file__).parent.parent))
    done = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "g.npz")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert done.returncode == 0, done.stderr
    assert "usage: fgrasp score" in done.stdout and "p_force_closure" in done.stdout
    assert done.stdout.splitlines()[-1] == "LOADED []"


def _write_acronym(tmp_path, h5py, poses, mesh: str, scale: float):
    """An ACRONYM .h5 at tmp_path/object.h5: ``poses`` of the panda on ``mesh`` (relative to
    tmp_path) at ``scale``, all labelled successful."""
    with h5py.File(tmp_path / "object.h5", "w") as h:
        h["grasps/transforms"] = poses
        h["grasps/qualities/flex/object_in_gripper"] = np.ones(len(poses), dtype=np.int64)
        h["object/file"] = mesh
        h["object/scale"] = scale
        h["object/friction"] = 1.0
        h["object/mass"] = 0.1
        h["object/com"] = np.full(3, 0.02)
        h["gripper/type"] = "panda"
    return tmp_path / "object.h5"


def _acronym_file(tmp_path, h5py):
    """An ACRONYM .h5 naming meshes/cube.off (scale 1), four panda poses around its middle."""
    poses = np.tile(np.eye(4), (4, 1, 1))
    poses[:, :3, 3] = [0.02, 0.02, 0.02 - 0.089]
    poses[:, 1, 3] += np.linspace(-0.01, 0.01, 4)
    return _write_acronym(tmp_path, h5py, poses, "meshes/cube.off", 1.0)


def _cube_under(root: Path, size: float) -> Path:
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]  # fmt: skip
    v = [[x, y, z] for x in (0, size) for y in (0, size) for z in (0, size)]
    (root / "meshes").mkdir(parents=True)
    (root / "meshes" / "cube.off").write_text(
        "OFF\n8 12 0\n"
        + "".join(f"{a:.17g} {b:.17g} {c:.17g}\n" for a, b, c in v)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in f)
    )
    return root


def test_another_mesh_root_discards_the_parts_of_an_acronym_run(tmp_path, monkeypatch):
    import fgrasp.scoring.pipeline as pipeline

    h5 = _acronym_file(tmp_path, pytest.importorskip("h5py"))
    first, second = _cube_under(tmp_path / "a", 0.04), _cube_under(tmp_path / "b", 0.036)
    kw = dict(columns=["q", "valid"], mu=MUS, chunk=2, progress=False, **SOFT)
    want = {r: fgrasp.score(h5, mesh_root=r, **kw).columns for r in (first, second)}
    assert want[first]["valid"].all() and want[second]["valid"].all()
    assert not np.array_equal(want[first]["q_mu0.8"], want[second]["q_mu0.8"])

    class Killed(Exception):
        pass

    def killed(*args):
        raise Killed  # the parts are written, the merge never happens

    out = tmp_path / "o.npz"
    with monkeypatch.context() as m:
        m.setattr(pipeline, "write_output", killed)
        with pytest.raises(Killed):
            fgrasp.score(h5, out, mesh_root=first, **kw)
    assert len(list(Path(str(out) + ".parts").glob("part-*.npz"))) == 2
    notes: list[str] = []
    fgrasp.score(h5, out, mesh_root=second, log=notes.append, **kw)
    assert any("discarding 2 parts" in m for m in notes), notes
    got = read_output(out)
    for name in want[second]:
        np.testing.assert_array_equal(got[name], want[second][name], err_msg=name)
