// Mesh construction, the repair policy, mass properties, normals and sampling.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>

#include "mesh_repair.hpp"
#include "test_mesh_shapes.hpp"

using namespace fgrasp;
using test::box;
using test::icosphere;
using test::mesh_of;

namespace {
bool has(const std::vector<std::string>& messages, const std::string& start) {
  return std::any_of(messages.begin(), messages.end(),
                     [&](const std::string& m) { return m.rfind(start, 0) == 0; });
}

// The same triangles as a CGAL Surface_mesh, for CGAL's own area, volume and centroid.
CGAL::Surface_mesh<CGAL::Epick::Point_3> cgal_mesh(const Mesh& m) {
  CGAL::Surface_mesh<CGAL::Epick::Point_3> s;
  std::vector<CGAL::Surface_mesh<CGAL::Epick::Point_3>::Vertex_index> v;
  for (Index i = 0; i < m.vertices().rows(); ++i)
    v.push_back(s.add_vertex({m.vertices()(i, 0), m.vertices()(i, 1), m.vertices()(i, 2)}));
  for (Index f = 0; f < m.faces().rows(); ++f)
    s.add_face(v[m.faces()(f, 0)], v[m.faces()(f, 1)], v[m.faces()(f, 2)]);
  return s;
}

Vec3 corner(const Mesh& m, Index f, int k) { return m.vertices().row(m.faces()(f, k)).transpose(); }

Vec3 centre(const Mesh& m, Index f) {
  return (corner(m, f, 0) + corner(m, f, 1) + corner(m, f, 2)) / 3;
}

Vec3 at(const Mesh& m, Index f, const Vec3& b) {
  return b[0] * corner(m, f, 0) + b[1] * corner(m, f, 1) + b[2] * corner(m, f, 2);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST_CASE("a tessellated box has its analytic area, volume, centre of mass and bounds") {
  const Vec3 size(2, 3, 4), origin(-1, 5, 0.5);
  const Mesh m = mesh_of(box(size, 4, origin));
  REQUIRE(m.is_closed());
  REQUIRE(m.warnings().empty());
  REQUIRE(m.repairs().empty());
  REQUIRE(m.area() == Approx(2 * (6 + 12 + 8)).epsilon(1e-13));
  REQUIRE(m.volume() == Approx(24).epsilon(1e-13));
  REQUIRE((m.center_of_mass() - (origin + size / 2)).norm() < 1e-12);
  REQUIRE(m.max_radius() == Approx(size.norm() / 2).epsilon(1e-13));
  REQUIRE((m.bounds().row(0).transpose() - origin).norm() == 0);
  REQUIRE((m.bounds().row(1).transpose() - (origin + size)).norm() < 1e-15);
}

TEST_CASE("a tessellated sphere approaches the sphere's values and matches CGAL's measures") {
  const Vec3 c(0.3, -2, 1);
  const double r = 2;
  const Mesh m = mesh_of(icosphere(4, r, c));
  const auto s = cgal_mesh(m);
  namespace PMP = CGAL::Polygon_mesh_processing;
  REQUIRE(m.area() == Approx(PMP::area(s)).epsilon(1e-12));
  REQUIRE(m.volume() == Approx(PMP::volume(s)).epsilon(1e-12));
  const auto centroid = PMP::centroid(s);
  REQUIRE((m.center_of_mass() - Vec3(centroid.x(), centroid.y(), centroid.z())).norm() < 1e-12);
  // An inscribed polyhedron of 5120 faces: within 0.2 % of the sphere's area and volume.
  REQUIRE(m.area() == Approx(4 * M_PI * r * r).epsilon(2e-3));
  REQUIRE(m.volume() == Approx(4.0 / 3.0 * M_PI * r * r * r).epsilon(3e-3));
  REQUIRE(m.area() < 4 * M_PI * r * r);
  REQUIRE((m.center_of_mass() - c).norm() < 1e-12);
  REQUIRE(m.max_radius() == Approx(r).epsilon(1e-12));
}

TEST_CASE("a shell's centre of mass is its volume centroid, not its area centroid") {
  // A box with a small box attached at one corner: the area and volume centroids differ.
  test::Shape big = box({4, 4, 4}), small = box({1, 1, 1}, 1, Vec3(5, 0, 0));
  test::Shape both;
  both.vertices.resize(big.vertices.rows() + small.vertices.rows(), 3);
  both.vertices << big.vertices, small.vertices;
  both.faces.resize(big.faces.rows() + small.faces.rows(), 3);
  both.faces << big.faces, (small.faces.array() + big.vertices.rows()).matrix();
  const Mesh m = mesh_of(both);
  REQUIRE(m.volume() == Approx(65));
  const Vec3 expected = (64 * Vec3(2, 2, 2) + 1 * Vec3(5.5, 0.5, 0.5)) / 65;
  REQUIRE((m.center_of_mass() - expected).norm() < 1e-12);
}

TEST_CASE("an open mesh has no volume, the area centroid as centre of mass and a warning") {
  const Mesh m = mesh_of(box({2, 2, 2}, 2, Vec3::Zero(), 5));  // no +z side
  REQUIRE_FALSE(m.is_closed());
  REQUIRE(std::isnan(m.volume()));
  REQUIRE(m.area() == Approx(20));
  // Five unit-area-4 sides: the centroid is (1, 1, (4 * 1 + 0) / 5).
  REQUIRE((m.center_of_mass() - Vec3(1, 1, 0.8)).norm() < 1e-12);
  REQUIRE(m.warnings().size() == 1);
  REQUIRE(m.warnings()[0].rfind("open: 1 boundary loop (8 border edges);", 0) == 0);
  REQUIRE(m.warnings()[0].find("area centroid") != std::string::npos);
  // Outward is a guess for an open mesh, and here the right one.
  double least = 1;
  for (Index f = 0; f < m.faces().rows(); ++f)
    least = std::min(least, m.face_normals().row(f).dot(centre(m, f) - Vec3(1, 1, 1)));
  REQUIRE(least > 0);
}

TEST_CASE("the repair triangulates, merges, removes degenerate faces and orients outward") {
  // The unit cube as quads, with one quad reversed, vertex 0 repeated as vertex 8, a
  // degenerate polygon, a duplicate face and an unreferenced vertex 9.
  Points3 v(10, 3);
  v << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 0, 0, 0, 7, 7, 7;
  const std::vector<std::vector<FaceIndex>> quads = {
      {8, 3, 2, 1},  // bottom, outward, using the duplicate of vertex 0
      {4, 5, 6, 7},  // top
      {0, 1, 5, 4},  // front
      {2, 3, 7, 6},  // back
      {0, 4, 7, 3},  // left
      {1, 5, 6, 2},  // right, reversed (inward)
      {0, 8, 1},     // degenerate once 8 is merged into 0
      {4, 5, 6, 7},  // a duplicate of the top
  };
  const Mesh m(v, quads, "faces");
  REQUIRE(m.is_closed());
  REQUIRE(m.faces().rows() == 12);
  REQUIRE(m.vertices().rows() == 8);
  REQUIRE(m.warnings().empty());
  REQUIRE(has(m.repairs(), "merged 1 duplicate vertex"));
  REQUIRE(has(m.repairs(), "removed 1 degenerate polygon"));
  REQUIRE(has(m.repairs(), "removed 1 duplicate face"));
  REQUIRE(has(m.repairs(), "removed 1 unreferenced vertex"));
  REQUIRE(has(m.repairs(), "reoriented "));
  REQUIRE(has(m.repairs(), "triangulated 6 polygons"));
  REQUIRE(m.volume() == Approx(1));
  REQUIRE((m.center_of_mass() - Vec3(0.5, 0.5, 0.5)).norm() < 1e-12);
  for (Index f = 0; f < 12; ++f)
    REQUIRE(m.face_normals().row(f).dot(centre(m, f) - m.center_of_mass()) > 0);
}

TEST_CASE("an inward closed mesh is reversed to face outward, a zero-area face collapsed") {
  test::Shape s = icosphere(1);
  s.faces.col(1).swap(s.faces.col(2));
  const Mesh inward = mesh_of(s);
  REQUIRE(inward.repairs() == std::vector<std::string>{"reversed all faces to face outward"});
  REQUIRE(inward.volume() > 0);

  // A tetrahedron whose apex face is split at a point of an edge: one zero-area sliver.
  Points3 v(5, 3);
  v << 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 2, 1, 0, 0;
  Polygons f(5, 3);
  f << 0, 2, 1, 0, 3, 2, 1, 2, 3, 0, 4, 3, 4, 1, 3;
  Polygons with_sliver(6, 3);
  with_sliver << f, 0, 1, 4;  // (0, 1, 4) lies on the edge 0-1: zero area, and closes the gap
  const Mesh m(v, with_sliver);
  REQUIRE(has(m.repairs(), "removed 1 zero-area face"));
  REQUIRE(m.is_closed());
  REQUIRE(m.volume() == Approx(8.0 / 6.0));
}

TEST_CASE("a closed surface that encloses no volume has the area centroid and a warning") {
  // A tetrahedron flattened into the plane z = 0: closed, its faces overlap, volume 0.
  Points3 v(4, 3);
  v << 0, 0, 0, 2, 0, 0, 2, 2, 0, 0, 2, 0;
  Polygons f(4, 3);
  f << 0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2;
  const Mesh m(v, f);
  REQUIRE(m.is_closed());
  REQUIRE(has(m.warnings(), "self-intersecting: "));
  REQUIRE(has(m.warnings(), "no volume: "));
  REQUIRE(std::abs(m.volume()) < 1e-15);
  REQUIRE((m.center_of_mass() - Vec3(1, 1, 0)).norm() < 1e-12);
}

TEST_CASE("bad arrays raise invalid_argument naming the argument and the problem") {
  const test::Shape s = icosphere(0);
  Points3 v = s.vertices;
  v(3, 1) = std::nan("");
  REQUIRE(error_of([&] { Mesh(v, s.faces); }).rfind("vertices: row 3 has coordinates", 0) == 0);
  v(3, 1) = 1e300;
  REQUIRE(error_of([&] { Mesh(v, s.faces); }).find("beyond") != std::string::npos);
  Polygons f = s.faces;
  f(7, 2) = 12;
  REQUIRE(error_of([&] { Mesh(s.vertices, f); }) ==
          "faces: row 7 has vertex index 12, out of range for 12 vertices");
  f(7, 2) = -1;
  REQUIRE(error_of([&] { Mesh(s.vertices, f); }) ==
          "faces: row 7 has vertex index -1, out of range for 12 vertices");
  REQUIRE(error_of([&] { Mesh(s.vertices, Polygons(0, 3)); }) == "faces: no faces");
  REQUIRE(error_of([&] { Mesh(Points3(0, 3), s.faces); }) == "vertices: no vertices");
  REQUIRE(error_of([&] { Mesh(s.vertices, s.faces.leftCols(2)); }).find("at least 3") !=
          std::string::npos);
  Polygons flat(2, 3);
  flat << 0, 0, 1, 2, 2, 2;
  REQUIRE(error_of([&] { Mesh(s.vertices, flat); }) ==
          "faces: no face left after removing degenerate faces");
  std::vector<std::vector<FaceIndex>> named = {{0, 1}};
  REQUIRE(error_of([&] { Mesh(s.vertices, named, "part.obj"); }) ==
          "part.obj: face 0 has 2 vertex indices; a face needs at least 3");
}

TEST_CASE("vertex normals weigh faces by angle, so a cube corner's is the diagonal") {
  // Angle weights give every side of the corner a quarter turn however it is triangulated;
  // area or count weights would tilt the normal towards the side cut into more triangles.
  for (int n : {1, 3}) {
    const Mesh m = mesh_of(box({1, 1, 1}, n));
    for (Index i = 0; i < m.vertices().rows(); ++i) {
      const Vec3 p = m.vertices().row(i).transpose();
      if ((p.array() == 0 || p.array() == 1).all()) {
        const Vec3 expected = (2 * p - Vec3::Ones()).normalized();
        REQUIRE((m.vertex_normals().row(i).transpose() - expected).norm() < 1e-12);
      }
    }
  }
  const Mesh m = mesh_of(icosphere(2));
  FaceIndices faces(3);
  faces << 0, 5, 9;
  Points3 b(3, 3);
  b << 1, 0, 0, 0.2, 0.3, 0.5, 0.5, 0.5, 0;
  const Points3 smooth = m.normals_at(faces, b, true), flat = m.normals_at(faces, b, false);
  REQUIRE((smooth.row(0) - m.vertex_normals().row(m.faces()(0, 0))).norm() < 1e-15);
  for (Index i = 0; i < 3; ++i) {
    REQUIRE(smooth.row(i).norm() == Approx(1));
    REQUIRE(flat.row(i) == m.face_normals().row(faces[i]));
    // On a sphere the smooth normal is nearly radial, closer to it than the face normal.
    const Vec3 p = at(m, faces[i], b.row(i).transpose()).normalized();
    REQUIRE(smooth.row(i).dot(p) >= flat.row(i).dot(p) - 1e-15);
  }
  // One point at a time, unchecked, gives the batch's rows to the bit, within the tolerance
  // the batch accepts off the simplex as well.
  Points3 off = b;
  off.row(2) << -1e-13, 0.5, 0.5 + 1e-13;
  for (bool s : {true, false}) {
    const Points3 rows = m.normals_at(faces, off, s);
    for (Index i = 0; i < 3; ++i)
      REQUIRE(m.normal_at(faces[i], off.row(i).transpose(), s) == rows.row(i).transpose());
  }
  b(1, 0) = 0.3;
  REQUIRE(error_of([&] { m.normals_at(faces, b); }).find("does not sum to 1") != std::string::npos);
  b(1, 0) = 0.2;
  faces[2] = m.faces().rows();
  REQUIRE(error_of([&] { m.normals_at(faces, b); }) ==
          "faces: row 2 is face 320, out of range for 320 faces");
}

TEST_CASE("sampling is area-uniform over faces and within them, seeded, thread-independent") {
  // A sphere with randomly displaced vertices: faces of many different areas.
  test::Shape s = icosphere(2);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> scale(0.6, 1.4);
  for (Index i = 0; i < s.vertices.rows(); ++i) s.vertices.row(i) *= scale(rng);
  const Mesh m = mesh_of(s);
  const Index n = 400000;
  const SurfacePoints one = m.sample(n, 11, 1), two = m.sample(n, 11, 2);
  REQUIRE(one.faces == two.faces);
  REQUIRE(one.barycentric == two.barycentric);
  REQUIRE(one.points == two.points);
  const SurfacePoints prefix = m.sample(1000, 11, 2);
  REQUIRE(prefix.points == one.points.topRows(1000));
  REQUIRE(m.sample(1000, 12, 1).points != prefix.points);

  const Index nf = m.faces().rows();
  std::vector<double> area(nf), count(nf, 0.0);
  for (Index f = 0; f < nf; ++f)
    area[f] =
        0.5 * (corner(m, f, 1) - corner(m, f, 0)).cross(corner(m, f, 2) - corner(m, f, 0)).norm();
  Index corner_region = 0;  // samples with b0 > 1/2: a quarter of each triangle's area
  double off = 0;
  for (Index i = 0; i < n; ++i) {
    count[one.faces[i]] += 1;
    corner_region += one.barycentric(i, 0) > 0.5;
    off = std::max(off, std::abs(one.barycentric.row(i).sum() - 1) +
                            one.barycentric.row(i).cwiseMin(0).norm());
    off = std::max(off, (at(m, one.faces[i], one.barycentric.row(i).transpose()) -
                         one.points.row(i).transpose())
                            .norm());
  }
  REQUIRE(off < 1e-14);
  double chi2 = 0;
  for (Index f = 0; f < nf; ++f) {
    const double expected = n * area[f] / m.area();
    chi2 += (count[f] - expected) * (count[f] - expected) / expected;
  }
  const double dof = nf - 1;
  REQUIRE(chi2 < dof + 5 * std::sqrt(2 * dof));  // a 5-sigma bound, for a fixed seed
  REQUIRE(chi2 > dof - 5 * std::sqrt(2 * dof));
  REQUIRE(std::abs(corner_region - 0.25 * n) < 5 * std::sqrt(n * 0.25 * 0.75));
  REQUIRE_THROWS_AS(m.sample(-1, 0), std::invalid_argument);
}

TEST_CASE("the oriented-manifold shortcut agrees with CGAL's is_polygon_soup_a_polygon_mesh") {
  // Random pieces of a sphere, some faces reversed: open fans, vertices where two fans meet,
  // inconsistent orientations; and three faces on one edge.
  auto soup = [](const Polygons& f, const std::vector<bool>& keep, const std::vector<bool>& flip) {
    std::vector<std::vector<std::size_t>> p;
    for (Index i = 0; i < f.rows(); ++i) {
      if (!keep[i]) continue;
      std::vector<std::size_t> q = {std::size_t(f(i, 0)), std::size_t(f(i, 1)),
                                    std::size_t(f(i, 2))};
      if (flip[i]) std::swap(q[1], q[2]);
      p.push_back(q);
    }
    return p;
  };
  const test::Shape s = icosphere(2);
  std::mt19937_64 rng(9);
  std::bernoulli_distribution drop_few(0.01), drop_many(0.3), reverse(0.01);
  int both = 0, neither = 0;
  for (int round = 0; round < 300; ++round) {
    std::vector<bool> keep(s.faces.rows()), flip(s.faces.rows());
    for (Index i = 0; i < s.faces.rows(); ++i) {
      keep[i] = round == 0 || !(round % 2 ? drop_few(rng) : drop_many(rng));
      flip[i] = round % 4 == 3 && reverse(rng);
    }
    const auto p = soup(s.faces, keep, flip);
    const bool ours = detail::is_oriented_manifold(p, s.vertices.rows());
    REQUIRE(ours == CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(p));
    (ours ? both : neither) += 1;
  }
  REQUIRE(both > 10);
  REQUIRE(neither > 10);
  const std::vector<std::vector<std::size_t>> fin = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  REQUIRE_FALSE(detail::is_oriented_manifold(fin, 5));
  REQUIRE_FALSE(CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(fin));
}
