// Closest points and ray casts: the tree against brute force over every triangle (the same
// primitive tests, so this checks the traversal) and against CGAL's AABB tree (an independent
// implementation of both), plus thread independence and argument checks.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "mesh_bvh.hpp"
#include "test_mesh_shapes.hpp"

using namespace fgrasp;
using test::mesh_of;

namespace {
using K = CGAL::Epick;
using Triangle = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }
Vec3 corner(const Mesh& m, Index f, int k) { return m.vertices().row(m.faces()(f, k)).transpose(); }

std::vector<Triangle> triangles(const Mesh& m) {
  std::vector<Triangle> t;
  for (Index f = 0; f < m.faces().rows(); ++f)
    t.emplace_back(point(corner(m, f, 0)), point(corner(m, f, 1)), point(corner(m, f, 2)));
  return t;
}

// A closed sphere with displaced vertices and an open box: curved, flat, sharp and bordered.
std::vector<Mesh> meshes() {
  test::Shape s = test::icosphere(2);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> scale(0.8, 1.2);
  for (Index i = 0; i < s.vertices.rows(); ++i) s.vertices.row(i) *= scale(rng);
  // And two small ones: a tetrahedron (the tree is one leaf) and a cube of 12 triangles (a
  // four-wide ray node whose children are partly leaves, partly nodes, slots left empty).
  const test::Shape tetra =
      test::shape_of({Vec3(-1, -1, -1), Vec3(1.5, -1, -1), Vec3(-1, 1.5, -1), Vec3(-1, -1, 1.5)},
                     {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  return {mesh_of(s), mesh_of(test::box({2, 1, 1}, 3, Vec3(-1, -0.5, -0.5), 3)), mesh_of(tetra),
          mesh_of(test::box({2, 2, 2}, 1, Vec3(-1, -1, -1)))};
}

// Query points from just off the surface to far outside, and inside.
Points3 queries(Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> radius(0, 3);
  Points3 p(n, 3);
  for (Index i = 0; i < n; ++i)
    p.row(i) = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized().transpose() * radius(rng);
  return p;
}
}  // namespace

TEST_CASE("the closest point on a triangle agrees with CGAL's squared distance") {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> gauss;
  auto random = [&] { return Vec3(gauss(rng), gauss(rng), gauss(rng)); };
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 a = random(), b = random(), c = random(), p = 2 * random();
    Vec3 bary;
    const Vec3 q = detail::closest_on_triangle(p, a, b, c, bary);
    REQUIRE(bary.minCoeff() >= 0);
    REQUIRE(bary.sum() == Approx(1));
    REQUIRE((bary[0] * a + bary[1] * b + bary[2] * c - q).norm() < 1e-12);
    const double exact = CGAL::squared_distance(point(p), Triangle(point(a), point(b), point(c)));
    worst = std::max(worst, std::abs((q - p).squaredNorm() - exact) / std::max(1.0, exact));
  }
  REQUIRE(worst < 1e-12);
}

TEST_CASE("closest points match brute force over every triangle and CGAL's AABB tree") {
  for (const Mesh& m : meshes()) {
    const auto tris = triangles(m);
    Tree tree(tris.cbegin(), tris.cend());
    tree.accelerate_distance_queries();
    const Points3 p = queries(3000, 7);
    const ClosestPoints c = m.closest(p, 2);
    double worst = 0, worst_cgal = 0, off_face = 0;
    for (Index i = 0; i < p.rows(); ++i) {
      const Vec3 x = p.row(i).transpose();
      double brute = std::numeric_limits<double>::infinity();
      for (Index f = 0; f < m.faces().rows(); ++f) {
        Vec3 b;
        const Vec3 q =
            detail::closest_on_triangle(x, corner(m, f, 0), corner(m, f, 1), corner(m, f, 2), b);
        brute = std::min(brute, (q - x).norm());
      }
      worst = std::max(worst, std::abs(c.distances[i] - brute));
      worst_cgal = std::max(
          worst_cgal, std::abs(c.distances[i] * c.distances[i] - tree.squared_distance(point(x))));
      const Index f = c.faces[i];
      const Vec3 on = c.barycentric(i, 0) * corner(m, f, 0) +
                      c.barycentric(i, 1) * corner(m, f, 1) + c.barycentric(i, 2) * corner(m, f, 2);
      off_face = std::max(off_face, (on - c.points.row(i).transpose()).norm());
      REQUIRE(c.distances[i] == Approx((x - c.points.row(i).transpose()).norm()));
    }
    REQUIRE(worst == 0);  // the same primitive over the same triangles: bit for bit
    REQUIRE(worst_cgal < 1e-12);
    REQUIRE(off_face < 1e-14);
  }
}

TEST_CASE("ray hits match brute force over every triangle and CGAL's first intersection") {
  for (const Mesh& m : meshes()) {
    const auto tris = triangles(m);
    Tree tree(tris.cbegin(), tris.cend());
    const Index n = 3000;
    const Points3 origins = queries(n, 8), targets = queries(n, 9);
    const Points3 directions = targets - origins;
    const RayHits h = m.raycast(origins, directions, 2);
    Index hits = 0;
    for (Index i = 0; i < n; ++i) {
      const detail::Ray ray(origins.row(i).transpose(), directions.row(i).transpose());
      double best = std::numeric_limits<double>::infinity();
      FaceIndex face = -1;  // of equal t, the lowest face
      for (Index f = 0; f < m.faces().rows(); ++f) {
        double t;
        Vec3 b;
        if (detail::intersect(ray, corner(m, f, 0), corner(m, f, 1), corner(m, f, 2), best, t, b) &&
            t < best) {
          best = t;
          face = static_cast<FaceIndex>(f);
        }
      }
      REQUIRE(h.hit[i] == std::isfinite(best));
      REQUIRE(h.t[i] == best);
      REQUIRE(h.faces[i] == face);
      const auto cgal = tree.first_intersection(
          K::Ray_3(point(origins.row(i).transpose()), point(targets.row(i).transpose())));
      REQUIRE(h.hit[i] == bool(cgal));
      hits += h.hit[i];
      if (!h.hit[i]) {
        REQUIRE(h.faces[i] == -1);
        REQUIRE(std::isnan(h.points(i, 0)));
        continue;
      }
      const K::Point_3* q = boost::get<K::Point_3>(&cgal->first);
      REQUIRE(q != nullptr);
      const Vec3 expected = origins.row(i).transpose() + h.t[i] * directions.row(i).transpose();
      REQUIRE((Vec3(q->x(), q->y(), q->z()) - h.points.row(i).transpose()).norm() < 1e-12);
      REQUIRE((expected - h.points.row(i).transpose()).norm() < 1e-12);
    }
    REQUIRE(hits > n / 4);
  }
}

TEST_CASE("rays through shared edges and vertices of a grid hit it: the test is watertight") {
  const Mesh m = mesh_of(test::grid(8));
  std::vector<Vec3> targets;
  for (int i = 1; i < 8; ++i)
    for (int j = 1; j < 8; ++j) {
      targets.emplace_back(i, j, 0);              // a vertex shared by six triangles
      targets.emplace_back(i + 0.5, j, 0);        // the middle of an edge
      targets.emplace_back(i + 0.5, j + 0.5, 0);  // on a diagonal
    }
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> lean(-3, 3);
  Points3 origins(targets.size(), 3), directions(targets.size(), 3);
  for (size_t i = 0; i < targets.size(); ++i) {
    const Vec3 o(targets[i].x() + lean(rng), targets[i].y() + lean(rng), 5.0 / 3);
    origins.row(i) = o.transpose();
    directions.row(i) = (targets[i] - o).transpose();
  }
  const RayHits h = m.raycast(origins, directions, 1);
  REQUIRE(h.hit.all());
}

TEST_CASE("axis rays on the tree's box planes hit what brute force hits, for +0 and -0 alike") {
  // A ray along an axis, starting on planes through vertices (the planes of the tree's boxes),
  // with its zero components +0 or -0: 1 / -0 = -inf must not turn "on the plane" into a miss.
  for (const Mesh& m : meshes()) {
    const Index nv = m.vertices().rows();
    Points3 origins(6 * 4 * nv, 3), directions(6 * 4 * nv, 3);
    Index row = 0;
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {-1.0, 1.0})
        for (int zeros = 0; zeros < 4; ++zeros)
          for (Index v = 0; v < nv; ++v) {
            Vec3 o = m.vertices().row(v).transpose(), d;
            o[axis] = -3 * sign;
            const int a = (axis + 1) % 3, b = (axis + 2) % 3;
            d[axis] = sign;
            d[a] = zeros & 1 ? -0.0 : 0.0;
            d[b] = zeros & 2 ? -0.0 : 0.0;
            origins.row(row) = o.transpose();
            directions.row(row++) = d.transpose();
          }
    const RayHits h = m.raycast(origins, directions, 2);
    Index hits = 0;
    for (Index i = 0; i < origins.rows(); ++i) {
      const detail::Ray ray(origins.row(i).transpose(), directions.row(i).transpose());
      double best = std::numeric_limits<double>::infinity();
      FaceIndex face = -1;  // of equal t, the lowest face
      for (Index f = 0; f < m.faces().rows(); ++f) {
        double t;
        Vec3 b;
        if (detail::intersect(ray, corner(m, f, 0), corner(m, f, 1), corner(m, f, 2), best, t, b) &&
            t < best) {
          best = t;
          face = static_cast<FaceIndex>(f);
        }
      }
      INFO("ray " << i << " from " << origins.row(i) << " along " << directions.row(i));
      REQUIRE(h.hit[i] == std::isfinite(best));
      if (h.hit[i]) REQUIRE(h.t[i] == best);
      REQUIRE(h.faces[i] == face);
      hits += h.hit[i];
    }
    REQUIRE(hits > origins.rows() / 2);
  }
}

TEST_CASE("the tree's slab test, scalar, SSE2 and AVX, gives the written-out test's bits") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0, 1);
  int kept = 0, apart = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    // A query box cut at a random floor, and four child boxes about it, one slot sometimes empty.
    detail::OrientedBox box;
    box.center = 0.01 * Vec3(normal(rng), normal(rng), normal(rng));
    box.axes = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                   .normalized()
                   .toRotationMatrix();
    box.half = Vec3(0.02 * unit(rng), 0.01 * unit(rng), 0.04 * unit(rng));
    const double up_sign = unit(rng) < 0.5 ? 1.0 : -1.0;
    const double floor = trial % 3 == 0 ? -std::numeric_limits<double>::infinity()
                                        : box.half[2] * (2 * unit(rng) - 1);
    detail::BoxQuery q;
    for (int k = 0; k < 3; ++k) {
      q.center[k] = box.center[k];
      q.up[k] = up_sign * box.axes(k, 2);
      q.abs_up[k] = std::abs(q.up[k]);
      for (int j = 0; j < 3; ++j) {
        q.axes[k][j] = box.axes(k, j);
        q.abs_axes[k][j] = std::abs(box.axes(k, j));
      }
    }
    detail::set_slab(q, box, up_sign, floor);
    alignas(64) float bound[2][3][4];
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 3; ++k) {
        const float c = float(0.02 * normal(rng)), r = float(0.01 * unit(rng));
        bound[0][k][j] = c - r;
        bound[1][k][j] = c + r;
      }
    if (trial % 5 == 0) {  // an unused slot: an empty box
      for (int k = 0; k < 3; ++k) {
        bound[0][k][3] = std::numeric_limits<float>::infinity();
        bound[1][k][3] = -std::numeric_limits<float>::infinity();
      }
    }
#ifdef __SSE2__
    double sse2[4];
    detail::four_box_tops_sse2(bound, q, sse2);
#endif
#ifdef FGRASP_AVX_NODE_TEST
    double avx[4];
    if (detail::cpu_has_avx()) detail::four_box_tops_avx(bound, q, avx);
#endif
    for (int j = 0; j < 4; ++j) {
      // Written out: the slab is the box's part at heights >= floor (less 1e-9 of its half
      // height), a box with the same axes.
      const double lo[3] = {bound[0][0][j], bound[0][1][j], bound[0][2][j]};
      const double hi[3] = {bound[1][0][j], bound[1][1][j], bound[1][2][j]};
      double expected = -std::numeric_limits<double>::infinity();
      if (lo[0] <= hi[0]) {
        double gap[3], h[3];
        bool sep = false;
        for (int k = 0; k < 3; ++k) {
          gap[k] = 0.5 * (lo[k] + hi[k]) - q.center[k];
          h[k] = 0.5 * (hi[k] - lo[k]);
          sep |= std::abs(gap[k] - q.shift[k]) > h[k] + q.reach[k];
        }
        for (int i = 0; i < 3; ++i) {
          double along = q.axes[0][i] * gap[0] + q.axes[1][i] * gap[1] + q.axes[2][i] * gap[2];
          if (i == 2) along -= q.mid;
          const double node_reach =
              q.abs_axes[0][i] * h[0] + q.abs_axes[1][i] * h[1] + q.abs_axes[2][i] * h[2];
          sep |= std::abs(along) > q.half[i] + node_reach;
        }
        if (!sep)
          expected = (gap[0] * q.up[0] + gap[1] * q.up[1] + gap[2] * q.up[2]) +
                     (h[0] * q.abs_up[0] + h[1] * q.abs_up[1] + h[2] * q.abs_up[2]);
      }
      CHECK(detail::box_top(q, lo, hi) == expected);  // bit for bit, -inf included
#ifdef __SSE2__
      CHECK(sse2[j] == expected);
#endif
#ifdef FGRASP_AVX_NODE_TEST
      if (detail::cpu_has_avx()) CHECK(avx[j] == expected);
#endif
      (std::isinf(expected) ? apart : kept)++;
    }
    // The slab: the box's extent above the floor along up, nothing else of it changed.
    const double h_lo = std::max(floor - 1e-9 * box.half[2], -box.half[2]);
    CHECK(q.half[2] == Approx(0.5 * (box.half[2] - h_lo)).margin(1e-15));
    CHECK(up_sign * q.mid == Approx(0.5 * (box.half[2] + h_lo)).margin(1e-15));
    CHECK(q.half[0] == box.half[0]);
  }
  CHECK(kept > 500);  // both outcomes are exercised
  CHECK(apart > 500);
}

TEST_CASE("closest, raycast, walk and sample are bit-identical on 1 and 2 threads") {
  const Mesh m = meshes()[0];
  const Points3 p = queries(5000, 4), d = queries(5000, 5);
  const ClosestPoints c1 = m.closest(p, 1), c2 = m.closest(p, 2);
  REQUIRE(c1.faces == c2.faces);
  REQUIRE(c1.points == c2.points);
  REQUIRE(c1.barycentric == c2.barycentric);
  REQUIRE(c1.distances == c2.distances);
  const RayHits r1 = m.raycast(p, d, 1), r2 = m.raycast(p, d, 2);
  REQUIRE(r1.hit == r2.hit);
  REQUIRE(r1.faces == r2.faces);
  REQUIRE(r1.barycentric.cwiseEqual(r2.barycentric).count() ==
          r1.barycentric.cwiseEqual(r1.barycentric).count());  // NaN where both miss
  const Eigen::VectorXd lengths = Eigen::VectorXd::LinSpaced(5000, 0, 3);
  const WalkEnds w1 = m.walk(c1.faces, c1.barycentric, d, lengths, 1);
  const WalkEnds w2 = m.walk(c1.faces, c1.barycentric, d, lengths, 2);
  REQUIRE(w1.faces == w2.faces);
  REQUIRE(w1.points == w2.points);
  REQUIRE(w1.directions == w2.directions);
  REQUIRE(w1.walked == w2.walked);
}

TEST_CASE("rays on a mesh beyond the float range hit what brute force hits") {
  // The ray tree's boxes are floats: coordinates of 1e45 (past 3.4e38) must round outward to
  // the largest float or infinity and still let every hit through.
  for (double scale : {1e45, 1e-40}) {
    test::Shape s = test::icosphere(2);
    s.vertices *= scale;
    const Mesh m = mesh_of(s);
    const Index n = 2000;
    const Points3 origins = scale * queries(n, 12), directions = scale * queries(n, 13) - origins;
    const RayHits h = m.raycast(origins, directions, 2);
    Index hits = 0;
    for (Index i = 0; i < n; ++i) {
      const detail::Ray ray(origins.row(i).transpose(), directions.row(i).transpose());
      double best = std::numeric_limits<double>::infinity();
      for (Index f = 0; f < m.faces().rows(); ++f) {
        double t;
        Vec3 b;
        if (detail::intersect(ray, corner(m, f, 0), corner(m, f, 1), corner(m, f, 2), best, t, b))
          best = std::min(best, t);
      }
      REQUIRE(h.hit[i] == std::isfinite(best));
      if (h.hit[i]) REQUIRE(h.t[i] == best);
      hits += h.hit[i];
    }
    REQUIRE(hits > n / 4);
  }
}

TEST_CASE("the Morton order of a + b is that of the formed sums, a permutation") {
  const Points3 a = queries(3000, 6), b = queries(3000, 7);
  const std::vector<std::uint32_t> sum = detail::spatial_order(a, b);
  REQUIRE(sum == detail::spatial_order(Points3(a + b)));
  std::vector<std::uint32_t> sorted = sum;
  std::sort(sorted.begin(), sorted.end());
  for (std::uint32_t i = 0; i < sorted.size(); ++i) REQUIRE(sorted[i] == i);
  // Neighbours in the order are near: the mean step is well below that of the input order.
  auto mean_step = [&](const std::vector<std::uint32_t>& order) {
    double total = 0;
    for (size_t k = 1; k < order.size(); ++k)
      total +=
          (a.row(order[k]) + b.row(order[k]) - a.row(order[k - 1]) - b.row(order[k - 1])).norm();
    return total / double(order.size() - 1);
  };
  std::vector<std::uint32_t> identity(sum.size());
  for (std::uint32_t i = 0; i < identity.size(); ++i) identity[i] = i;
  REQUIRE(mean_step(sum) < 0.25 * mean_step(identity));
}

TEST_CASE("a ray's hit point is its face's corners weighted by its barycentric coordinates") {
  for (const Mesh& m : meshes()) {
    const Points3 origins = queries(2000, 10), directions = queries(2000, 11) - origins;
    const RayHits h = m.raycast(origins, directions, 2);
    for (Index i = 0; i < origins.rows(); ++i) {
      if (!h.hit[i]) continue;
      const Vec3 b = h.barycentric.row(i).transpose();
      const Index f = h.faces[i];
      const Vec3 at = b[0] * corner(m, f, 0) + b[1] * corner(m, f, 1) + b[2] * corner(m, f, 2);
      // Equal to the bit where no multiply-add is fused (x86-64); a few ulps anywhere.
      REQUIRE((h.points.row(i).transpose() - at).norm() <= 1e-15 * (1 + at.norm()));
    }
  }
}

TEST_CASE("batch queries validate their arguments, naming them") {
  const Mesh m = mesh_of(test::icosphere(1));
  auto message = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  };
  Points3 p = Points3::Zero(3, 3);
  p(1, 2) = std::numeric_limits<double>::infinity();
  REQUIRE(message([&] { m.closest(p); }) == "points: row 1 (0, 0, inf) is not finite");
  Points3 d = Points3::Ones(3, 3);
  d.row(2).setZero();
  REQUIRE(message([&] { m.raycast(Points3::Zero(3, 3), d); }) == "directions: row 2 is zero");
  REQUIRE(message([&] { m.raycast(Points3::Zero(2, 3), d); }) ==
          "directions: 3 rows for 2 origins");
  FaceIndices f = FaceIndices::Zero(3);
  Points3 b = Points3::Constant(3, 3, 1.0 / 3);
  const Eigen::VectorXd lengths = Eigen::VectorXd::Ones(3);
  b.row(0) << -0.1, 0.6, 0.5;
  REQUIRE(message([&] { m.walk(f, b, Points3::Ones(3, 3), lengths); }).find("negative") !=
          std::string::npos);
  b.row(0).setConstant(1.0 / 3);
  REQUIRE(message([&] { m.walk(f, b, Points3::Ones(3, 3), -lengths); }) ==
          "lengths: row 0 is -1; a length is finite and >= 0");
  Points3 normal = m.face_normals().topRows(1).replicate(3, 1);
  REQUIRE(message([&] { m.walk(f, b, normal, lengths); }).find("has no component along face 0") !=
          std::string::npos);
  REQUIRE_NOTHROW(m.walk(f, b, normal, Eigen::VectorXd::Zero(3)));
  f[1] = -1;
  REQUIRE(message([&] { m.walk(f, b, Points3::Ones(3, 3), lengths); }) ==
          "faces: row 1 is face -1, out of range for 80 faces");
}
