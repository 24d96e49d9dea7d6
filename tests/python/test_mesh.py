"""fgrasp.Mesh: loading and repair, mass properties, queries against brute force, sampling, the
walk on the surface, and the contact-surface protocol (synthesis and statistics on a mesh)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy import stats as sps
from scipy.spatial.transform import Rotation

import fgrasp
from fgrasp import synthesis as sy
from fgrasp.mesh import Mesh, MeshWarning
from fgrasp.surfaces import SURFACES, evaluate_triples


def uv_sphere(radius: float = 1.0, rings: int = 48, segments: int = 96):
    """A closed, outward-oriented tessellated sphere (poles as single vertices)."""
    theta = np.linspace(0, np.pi, rings + 1)[1:-1]
    phi = np.arange(segments) * 2 * np.pi / segments
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1).reshape(-1, 3)
    vertices = radius * np.vstack([[0, 0, 1], ring, [0, 0, -1]])
    faces = []
    idx = lambda r, s: 1 + r * segments + s % segments  # noqa: E731
    for s in range(segments):
        faces.append([0, idx(0, s), idx(0, s + 1)])
        faces.append([len(vertices) - 1, idx(rings - 2, s + 1), idx(rings - 2, s)])
    for r in range(rings - 2):
        for s in range(segments):
            a, b, c, d = idx(r, s), idx(r, s + 1), idx(r + 1, s), idx(r + 1, s + 1)
            faces += [[a, c, b], [b, c, d]]
    return vertices, np.array(faces)


def box(size=(1.0, 2.0, 3.0), center=(0.0, 0.0, 0.0)):
    """A closed, outward-oriented box of 12 triangles."""
    s = np.asarray(size) / 2
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s + center
    f = [
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ]
    return v, np.array(f)


def divergence_theorem(vertices, faces):
    """Area, volume and volume centroid of a closed triangle mesh, in numpy."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    cross = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cross, axis=1).sum()
    signed = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0  # tetrahedra with the origin
    volume = signed.sum()
    centroid = (signed[:, None] * (a + b + c) / 4.0).sum(axis=0) / volume
    return area, volume, centroid


@pytest.fixture(scope="module")
def sphere():
    return Mesh(*uv_sphere(), name="sphere")


def test_mass_properties_of_a_box_and_a_sphere(sphere):
    v, f = box(center=(0.3, -0.2, 0.5))
    m = Mesh(v, f, name="box")
    assert m.is_closed and m.problems == []
    assert m.area == pytest.approx(2 * (2 + 6 + 3), rel=1e-12)
    assert m.volume == pytest.approx(6.0, rel=1e-12)
    np.testing.assert_allclose(m.center_of_mass, [0.3, -0.2, 0.5], atol=1e-12)
    assert m.max_radius == pytest.approx(math.sqrt(0.25 + 1 + 2.25), rel=1e-12)
    np.testing.assert_allclose(m.bounds, [[-0.2, -1.2, -1.0], [0.8, 0.8, 2.0]], atol=1e-12)
    # The tessellated sphere converges to the analytic values; the numpy divergence theorem
    # gives the discrete ones exactly.
    area, volume, centroid = divergence_theorem(sphere.vertices, sphere.faces)
    assert sphere.area == pytest.approx(area, rel=1e-12)
    assert sphere.volume == pytest.approx(volume, rel=1e-12)
    np.testing.assert_allclose(sphere.center_of_mass, centroid, atol=1e-12)
    assert sphere.area == pytest.approx(4 * math.pi, rel=2e-3)
    assert sphere.volume == pytest.approx(4 / 3 * math.pi, rel=3e-3)


def test_properties_of_a_real_mesh_against_numpy(cgal_meshes):
    m = Mesh.load(cgal_meshes / "elephant.off")
    area, volume, centroid = divergence_theorem(m.vertices, m.faces)
    assert m.is_closed
    assert m.area == pytest.approx(area, rel=1e-10)
    assert m.volume == pytest.approx(volume, rel=1e-10)
    np.testing.assert_allclose(m.center_of_mass, centroid, atol=1e-10 * m.max_radius)
    d = np.linalg.norm(m.vertices - m.center_of_mass, axis=1).max()
    assert m.max_radius == pytest.approx(d, rel=1e-12)


def test_normals_point_inward(sphere):
    p, n = sphere.sample(500, seed=2)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    assert np.all(np.einsum("ij,ij->i", n, p) < -0.99)  # inward on the unit sphere
    assert np.all(
        np.einsum("ij,ij->i", sphere.face_normals, sphere.vertices[sphere.faces].mean(axis=1)) < 0
    )


def _brute_closest(vertices, faces, q):
    """Closest point on each triangle by sampling a fine barycentric grid, then the best."""
    k = 60
    i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
    keep = i + j <= k
    b = np.stack([i[keep], j[keep], k - i[keep] - j[keep]], -1) / k
    pts = np.einsum("gk,fkd->fgd", b, vertices[faces]).reshape(-1, 3)
    d = np.linalg.norm(pts[None] - q[:, None], axis=-1)
    return d.min(axis=1)


def test_closest_points_against_brute_force():
    v, f = box()
    m = Mesh(v, f)
    q = np.random.default_rng(4).uniform(-3, 3, (200, 3))
    points, normals, faces = m.closest(q)
    dist = np.linalg.norm(points - q, axis=1)
    assert np.all(dist <= _brute_closest(m.vertices, m.faces, q) + 1e-12)
    # Exactly: the distance to an axis-aligned box.
    half = np.array([0.5, 1.0, 1.5])
    outside = np.linalg.norm(np.maximum(np.abs(q) - half, 0), axis=1)
    inside = np.min(half - np.abs(q), axis=1)
    exact = np.where(outside > 0, outside, inside)
    np.testing.assert_allclose(dist, exact, atol=1e-12)
    assert np.all((faces >= 0) & (faces < len(m.faces)))


def test_raycasts_against_brute_force(sphere):
    rng = np.random.default_rng(5)
    origins = rng.uniform(-2, 2, (300, 3))
    directions = rng.normal(size=(300, 3))
    hit, points, normals, faces = sphere.raycast(origins, directions)
    # Brute force: the first t >= 0 over every triangle (Moller-Trumbore in numpy).
    tri = sphere.vertices[sphere.faces]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    for k in range(len(origins)):
        o, d = origins[k], directions[k]
        p = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, p)
        ok = np.abs(det) > 1e-15
        s = o - tri[:, 0]
        u = np.einsum("ij,ij->i", s, p) / np.where(ok, det, 1)
        qv = np.cross(s, e1)
        w = (qv @ d) / np.where(ok, det, 1)
        t = np.einsum("ij,ij->i", e2, qv) / np.where(ok, det, 1)
        inside = ok & (u >= -1e-12) & (w >= -1e-12) & (u + w <= 1 + 1e-12) & (t >= 0)
        if not inside.any():
            assert not hit[k] and faces[k] == -1 and np.isnan(points[k]).all()
            continue
        assert hit[k]
        np.testing.assert_allclose(points[k], o + t[inside].min() * d, atol=1e-9)
        assert np.dot(normals[k], points[k]) < 0  # inward


def test_sampling_is_area_uniform_seeded_and_thread_independent():
    v, f = box(size=(1.0, 2.0, 4.0))
    m = Mesh(v, f)
    p1, n1 = m.sample(40000, seed=7, threads=1)
    p2, n2 = m.sample(40000, seed=7, threads=2)
    assert np.array_equal(p1, p2) and np.array_equal(n1, n2)
    assert np.array_equal(m.sample(100, seed=7)[0], p1[:100])  # prefixes
    _, _, faces = m.closest(p1)
    tri = m.vertices[m.faces]
    areas = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    counts = np.bincount(faces, minlength=len(m.faces))
    assert sps.chisquare(counts, areas / areas.sum() * len(p1)).pvalue > 1e-3


def test_queries_do_not_depend_on_the_thread_count(sphere):
    q = np.random.default_rng(8).normal(size=(5000, 3))
    one = sphere.closest(q, threads=1)
    two = sphere.closest(q, threads=2)
    assert all(np.array_equal(a, b) for a, b in zip(one, two))
    d = np.random.default_rng(9).normal(size=(5000, 3))
    one, two = sphere.raycast(q, d, threads=1), sphere.raycast(q, d, threads=2)
    assert all(np.array_equal(a, b, equal_nan=True) for a, b in zip(one, two))


def test_geodesic_steps_follow_great_circles_on_a_sphere():
    m = Mesh(*uv_sphere(rings=96, segments=192))
    p, _ = m.sample(50, seed=3)
    p = m.check_coordinates(p)
    step = np.random.default_rng(1).normal(size=(50, 2))
    step *= 0.8 / np.linalg.norm(step, axis=1, keepdims=True)  # 0.8 rad on the unit sphere
    end, taken, stopped = m.displace(p, step)
    assert not stopped.any()
    np.testing.assert_allclose(taken, step, atol=1e-12)
    # Great circle from p with initial direction d: p cos(s) + d sin(s).
    _, n, t1 = m.contact_frame(p)
    d = step[:, :1] * t1 + step[:, 1:] * np.cross(n, t1)
    s = np.linalg.norm(d, axis=1, keepdims=True)
    expected = p * np.cos(s) + d / s * np.sin(s)
    assert np.abs(end - expected).max() < 5e-3  # the tessellation's chord error


def test_geodesic_steps_on_a_cylinder_are_helices():
    # The open cylinder of radius 1 and height 2: unrolled, geodesics are straight lines.
    cyl = fgrasp.surfaces.Surface(lambda u, t: 1.0 + 0.0 * u, -1.0, 1.0, name="cylinder")
    with pytest.warns(MeshWarning, match="open"):
        m = Mesh(*cyl.tessellate(64, 256))
    assert not m.is_closed
    rng = np.random.default_rng(2)
    start = np.stack(
        [np.cos(a := rng.uniform(0, 2 * np.pi, 40)), np.sin(a), rng.uniform(-0.2, 0.2, 40)], -1
    )
    start = m.closest(start)[0]
    _, n, t1 = m.contact_frame(start)
    step = rng.normal(size=(40, 2))
    step *= 0.5 / np.linalg.norm(step, axis=1, keepdims=True)
    end, _, stopped = m.displace(start, step)
    assert not stopped.any()
    d = step[:, :1] * t1 + step[:, 1:] * np.cross(n, t1)
    axial = d[:, 2]
    around = np.einsum("ij,ij->i", d, np.stack([-np.sin(a), np.cos(a), 0 * a], -1))
    ang = np.arctan2(start[:, 1], start[:, 0]) + around  # radius 1: arc length = angle
    expected = np.stack([np.cos(ang), np.sin(ang), start[:, 2] + axial], -1)
    assert np.abs(end - expected).max() < 2e-3


def test_a_walk_stops_at_the_border_of_an_open_mesh():
    cyl = fgrasp.surfaces.Surface(lambda u, t: 1.0 + 0.0 * u, -1.0, 1.0, name="cylinder")
    with pytest.warns(MeshWarning, match="open"):
        m = Mesh(*cyl.tessellate(16, 64))
    start = m.closest(np.array([[1.0, 0.0, 0.0]]))[0]
    _, n, t1 = m.contact_frame(start)
    up = np.array([[np.dot([0, 0, 1], t1[0]), np.dot([0, 0, 1], np.cross(n[0], t1[0]))]])
    end, taken, stopped = m.displace(start, 5.0 * up / np.linalg.norm(up))
    assert stopped.any()
    assert end[0, 2] == pytest.approx(1.0, abs=1e-9)  # at the top border
    assert np.linalg.norm(taken) == pytest.approx(1.0, abs=1e-6)


def test_quality_is_unchanged_on_a_rigidly_moved_mesh(cgal_meshes):
    m = Mesh.load(cgal_meshes / "elephant.off")
    r = evaluate_triples(m, 12, seed=4, with_sensitivity=False)
    R = Rotation.from_rotvec([0.3, -1.1, 2.0]).as_matrix()
    s = np.array([0.4, -2.0, 1.0])
    moved = Mesh(m.vertices @ R.T + s, m.faces)
    np.testing.assert_allclose(moved.center_of_mass, m.center_of_mass @ R.T + s, atol=1e-12)
    pts = moved.check_coordinates(r.coords @ R.T + s)
    c, n, t = moved.contact_frame(pts)
    np.testing.assert_allclose(n, r.normals @ R.T, atol=1e-9)
    tri = r.triples
    q = fgrasp.quality(c[tri], n[tri], 0.6, center=moved.center_of_mass, tangents=t[tri])
    q0 = fgrasp.quality(
        r.points[tri], r.normals[tri], 0.6, center=m.center_of_mass, tangents=r.tangents[tri]
    )
    # Cone tangents follow the principal axes, which move with the mesh (up to their sign,
    # which rotates each cone by half a turn: the same cone for even edges).
    np.testing.assert_allclose(q, q0, atol=1e-9)


def test_synthesis_and_statistics_run_on_a_mesh(cgal_meshes):
    m = Mesh.load(cgal_meshes / "elephant.off")
    r = evaluate_triples(m, 12, seed=1)
    assert r.coords.shape == (12, 3) and r.q.shape == (220,)
    x = r.coords[r.triples[:10]]
    res = sy.algorithm1(m, x, N=3, M=3, delta=0.05 * m.max_radius, return_trajectory=True)
    # Every iterate stays on the surface.
    flat = res.trajectory.reshape(-1, 3)
    assert np.abs(np.linalg.norm(m.closest(flat)[0] - flat, axis=1)).max() < 1e-9
    again = sy.algorithm1(m, x, N=3, M=3, delta=0.05 * m.max_radius, threads=1)
    assert np.array_equal(again.coords, res.coords)


def test_bad_input_names_the_argument_or_file(tmp_path):
    v, f = box()
    cases = [
        (lambda: Mesh(np.zeros((0, 3)), f), "^vertices"),
        (lambda: Mesh(v, np.zeros((0, 3), int)), "^faces"),
        (lambda: Mesh(np.where(v == v[0, 0], np.nan, v), f), "^vertices"),
        (lambda: Mesh(v, f + 100), "^faces"),
        (lambda: Mesh(v, f.astype(float)), "^faces"),
        (lambda: Mesh(v[:, :2], f), "^vertices"),
        (lambda: Mesh.load(tmp_path / "missing.off"), "missing.off"),
    ]
    (tmp_path / "empty.off").write_text("")
    (tmp_path / "words.off").write_text("OFF\nthree four five\n")
    (tmp_path / "mesh.xyz").write_text("0 0 0\n")
    cases += [
        (lambda p=p: Mesh.load(tmp_path / p), p) for p in ("empty.off", "words.off", "mesh.xyz")
    ]
    for make, match in cases:
        with pytest.raises(ValueError, match=match):
            make()
    m = Mesh(v, f)
    for call, name in [
        (lambda: m.closest(np.zeros((3, 2))), "^points"),
        (lambda: m.raycast(np.zeros((3, 3)), np.zeros((2, 3))), "^directions"),
        (lambda: m.sample(0), "^count"),
        (lambda: m.check_coordinates(np.array([[5.0, 0, 0]])), "^coords"),
    ]:
        with pytest.raises(ValueError, match=name):
            call()


def test_an_open_mesh_warns_and_falls_back_to_the_area_centroid():
    v, f = box()
    with pytest.warns(MeshWarning, match="open"):
        m = Mesh(v, f[:-2], name="lidless")
    assert not m.is_closed and math.isnan(m.volume)
    tri = m.vertices[m.faces]
    areas = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    np.testing.assert_allclose(
        m.center_of_mass, (areas @ tri.mean(axis=1)) / areas.sum(), atol=1e-12
    )


def test_paper_surfaces_as_meshes_keep_their_geometry():
    s = SURFACES["bottle"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)  # open at both ends, by design
        m = Mesh(*s.tessellate(128, 256))
    assert m.area == pytest.approx(s.area, rel=1e-3)
    np.testing.assert_allclose(m.center_of_mass, s.center_of_mass, atol=2e-3)
    uv = s.sample(20, seed=0)[0]
    p, n, _ = m.contact_frame(m.closest(s.point(uv))[0])
    assert np.all(np.einsum("ij,ij->i", n, s.normal(uv)) > 0.99)  # the same inward side
