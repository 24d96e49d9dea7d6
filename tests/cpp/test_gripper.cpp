// Gripper pads: the Sutherland-Hodgman clip against hand-computed polygons, the prism sweep over
// the tree's triangles against the same sweep over every face, and the batch's argument checks.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "fgrasp/gripper.hpp"
#include "gripper_sweep.hpp"
#include "test_mesh_shapes.hpp"

using namespace fgrasp;
using detail::ClipVertex;
using test::mesh_of;

namespace {
double polygon_area(const ClipVertex* p, int n) {  // in the (0, 1) coordinates
  double twice = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 &a = p[i].local, &b = p[(i + 1) % n].local;
    twice += a[0] * b[1] - a[1] * b[0];
  }
  return 0.5 * std::abs(twice);
}

ParallelJawGeometry panda() { return {0.082, 0.066, 0.112, 0.02, 2, 0, 0.001}; }

// A random rotation and a grasp frame whose pads' centre lies near `target`.
Eigen::Matrix<double, 1, 16> random_pose(std::mt19937_64& rng, const Vec3& target, double spread) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  const Eigen::Matrix3d r = q.toRotationMatrix();
  const Vec3 centre = target + spread * Vec3(normal(rng), normal(rng), normal(rng));
  const Vec3 t = centre - 0.089 * r.col(2);  // the Franka pads' centre is 0.089 along z
  Eigen::Matrix<double, 1, 16> pose;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) pose[4 * i + j] = r(i, j);
    pose[4 * i + 3] = t[i];
  }
  pose.tail<4>() << 0, 0, 0, 1;
  return pose;
}
// Every face with its corners, as the brute-force sweep takes them.
std::vector<detail::FaceCorners> every_face(const Mesh& mesh) {
  std::vector<detail::FaceCorners> all;
  for (Index f = 0; f < mesh.faces().rows(); ++f) {
    auto corner = [&](int k) { return Vec3(mesh.vertices().row(mesh.faces()(f, k)).transpose()); };
    all.push_back({f, corner(0), corner(1), corner(2)});
  }
  return all;
}
}  // namespace

TEST_CASE("clipping a triangle keeps the part inside each plane", "[gripper]") {
  ClipVertex tri[3] = {{Vec3(0, 0, 0), Vec3::UnitX()},
                       {Vec3(1, 0, 2), Vec3::UnitY()},
                       {Vec3(0, 1, 4), Vec3::UnitZ()}};
  ClipVertex out[detail::kMaxClipped], out2[detail::kMaxClipped];
  // x <= 0.5 cuts the corner at (1, 0): a quadrilateral of area 1/2 - 1/8.
  int n = detail::clip_polygon(tri, 3, 0, 0.5, 1.0, out);
  REQUIRE(n == 4);
  CHECK(polygon_area(out, n) == Approx(0.375).margin(1e-15));
  for (int k = 0; k < n; ++k) {
    CHECK(out[k].local[0] <= 0.5);
    // Each corner is the barycentric combination of the triangle's corners.
    const Vec3 back = out[k].bary[0] * tri[0].local + out[k].bary[1] * tri[1].local +
                      out[k].bary[2] * tri[2].local;
    CHECK((back - out[k].local).norm() < 1e-15);
    CHECK(out[k].bary.sum() == Approx(1.0));
  }
  // Then y >= 0.25 as well (sign -1): the polygon (0, .25) (.5, .25) (.5, .5) (0, 1), of area
  // the integral of min(0.5, 1 - y) over y in [0.25, 1] = 0.125 + 0.125.
  const int m = detail::clip_polygon(out, n, 1, 0.25, -1.0, out2);
  REQUIRE(m == 4);
  CHECK(polygon_area(out2, m) == Approx(0.25).margin(1e-15));
  // Wholly outside and wholly inside.
  CHECK(detail::clip_polygon(tri, 3, 2, -1.0, 1.0, out) == 0);
  CHECK(detail::clip_polygon(tri, 3, 2, 5.0, 1.0, out) == 3);
  // Corners made on the plane lie on it exactly.
  n = detail::clip_polygon(tri, 3, 2, 1.0, 1.0, out);
  int on = 0;
  for (int k = 0; k < n; ++k) on += out[k].local[2] == 1.0;
  CHECK(on == 2);
}

TEST_CASE("the pruned tree traversal sweeps exactly as a loop over every face", "[gripper]") {
  const Mesh mesh = mesh_of(test::icosphere(4, 0.03));
  const std::vector<detail::FaceCorners> all = every_face(mesh);
  const ParallelJawGeometry g = panda();
  std::mt19937_64 rng(7);
  int touched = 0, crossed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto pose = random_pose(rng, Vec3::Zero(), 0.02);
    const detail::PadFrame frame = detail::pad_frame(pose.data(), g);
    detail::PadSweep fast[2], slow[2];
    detail::sweep_pads(mesh, frame, g, true, fast);
    detail::sweep_pads(all, mesh.face_normals(), frame, g, true, slow);
    for (int pad = 0; pad < 2; ++pad) {
      // A minimum: the same whatever the order, up to where the floor cut the polygon first.
      CHECK(fast[pad].gap == Approx(slow[pad].gap).margin(1e-15));
      CHECK(fast[pad].crossed == slow[pad].crossed);
      if (!(slow[pad].gap < 1e300)) continue;
      ++touched;
      crossed += slow[pad].crossed;
      CHECK(fast[pad].face == slow[pad].face);
      CHECK((fast[pad].point - slow[pad].point).norm() < 1e-12);
      CHECK(fast[pad].patch_area == Approx(slow[pad].patch_area).epsilon(1e-12));
      CHECK((fast[pad].patch_centroid - slow[pad].patch_centroid).norm() < 1e-12);
      // The first touch is the closest point of the clipped surface along the closing axis.
      const double side = pad == 0 ? 1.0 : -1.0;
      const double u = (slow[pad].point - frame.origin).dot(frame.axes.col(2));
      CHECK(0.041 - side * u == Approx(slow[pad].gap).margin(1e-15));
    }
  }
  CHECK(touched > 100);  // the poses exercise touches and collisions alike
  CHECK(crossed > 10);
}

TEST_CASE("pad contacts stop sweeping only where the grasp is invalid anyway", "[gripper]") {
  // pad_contacts ends a pad's sweep at the first crossing triangle and skips pad 1 when pad 0
  // rules the grasp out; validity and every valid grasp's contacts must be those of the full
  // sweep over every face.
  const Mesh mesh = mesh_of(test::icosphere(4, 0.03));
  const std::vector<detail::FaceCorners> all = every_face(mesh);
  const ParallelJawGeometry g = panda();
  std::mt19937_64 rng(11);
  Poses poses(400, 16);
  for (Index i = 0; i < poses.rows(); ++i) poses.row(i) = random_pose(rng, Vec3::Zero(), 0.02);
  const PadContacts c = pad_contacts(mesh, poses, g, PadRule::flush, 2);
  int valid = 0, crossed = 0;
  for (Index i = 0; i < poses.rows(); ++i) {
    const detail::PadFrame frame = detail::pad_frame(poses.row(i).data(), g);
    detail::PadSweep slow[2];
    detail::sweep_pads(all, mesh.face_normals(), frame, g, true, slow);
    const double width = g.opening - slow[0].gap - slow[1].gap;
    const bool ok =
        detail::pad_allows_grasp(slow[0]) && detail::pad_allows_grasp(slow[1]) && width >= 0;
    crossed += slow[0].crossed || slow[1].crossed;
    REQUIRE(c.valid[i] == ok);
    if (!ok) continue;
    ++valid;
    CHECK(c.width[i] == Approx(width).margin(1e-15));
    for (int pad = 0; pad < 2; ++pad) {
      const Vec3 expected = slow[pad].patch_area > 0 ? slow[pad].patch_centroid : slow[pad].point;
      CHECK((c.contacts.row(2 * i + pad).transpose() - expected).norm() < 1e-12);
    }
  }
  CHECK(valid > 100);  // both kinds are exercised
  CHECK(crossed > 20);
}

TEST_CASE("a pad closing on a box face touches it flush over the pad's whole area", "[gripper]") {
  const Mesh mesh = mesh_of(test::box(Vec3(0.05, 0.3, 0.3), 1, Vec3(-0.025, -0.15, -0.15)));
  Poses pose(1, 16);
  pose << 1, 0, 0, 0, 0, 1, 0, 0.01, 0, 0, 1, -0.089, 0, 0, 0, 1;
  const PadContacts c = pad_contacts(mesh, pose, panda(), PadRule::flush, 1);
  REQUIRE(c.valid[0]);
  CHECK(c.width[0] == Approx(0.05).margin(1e-12));
  CHECK((c.contacts.row(0) - Eigen::RowVector3d(0.025, 0.01, 0)).norm() < 1e-12);
  CHECK((c.contacts.row(1) - Eigen::RowVector3d(-0.025, 0.01, 0)).norm() < 1e-12);
  CHECK((c.normals.row(0) - Eigen::RowVector3d(-1, 0, 0)).norm() == 0);
}

TEST_CASE("pad contacts' surface normals are the mesh's smooth normals at the touches",
          "[gripper]") {
  const Mesh mesh = mesh_of(test::icosphere(3, 0.03));
  std::mt19937_64 rng(13);
  Poses poses(300, 16);
  for (Index i = 0; i < poses.rows(); ++i) poses.row(i) = random_pose(rng, Vec3::Zero(), 0.02);
  for (PadRule rule : {PadRule::flush, PadRule::first_touch}) {
    const PadContacts c = pad_contacts(mesh, poses, panda(), rule, 2);
    std::vector<Index> rows;
    for (Index r = 0; r < c.touch_faces.rows(); ++r)
      if (c.valid[r / 2]) rows.push_back(r);
    REQUIRE(rows.size() > 100);
    FaceIndices faces(rows.size());
    Points3 bary(rows.size(), 3);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      faces[k] = c.touch_faces[rows[k]];
      bary.row(k) = c.touch_barycentric.row(rows[k]);
    }
    const Points3 smooth = mesh.normals_at(faces, bary, true);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      REQUIRE(c.surface_normals.row(rows[k]) == -smooth.row(k));
      if (rule == PadRule::first_touch) REQUIRE(c.normals.row(rows[k]) == -smooth.row(k));
    }
    for (Index r = 0; r < c.touch_faces.rows(); ++r)
      if (!c.valid[r / 2]) REQUIRE(c.surface_normals.row(r).array().isNaN().all());
  }
}

TEST_CASE("pad contacts are the same for any thread count", "[gripper]") {
  const Mesh mesh = mesh_of(test::icosphere(3, 0.03));
  std::mt19937_64 rng(11);
  Poses poses(500, 16);
  for (Index i = 0; i < poses.rows(); ++i) poses.row(i) = random_pose(rng, Vec3::Zero(), 0.02);
  for (PadRule rule : {PadRule::flush, PadRule::first_touch, PadRule::center}) {
    const PadContacts one = pad_contacts(mesh, poses, panda(), rule, 1);
    const PadContacts two = pad_contacts(mesh, poses, panda(), rule, 2);
    CHECK(one.valid == two.valid);
    CHECK(((one.contacts.array() == two.contacts.array()) ||
           (one.contacts.array().isNaN() && two.contacts.array().isNaN()))
              .all());
    CHECK(one.valid.count() > 50);
  }
}

TEST_CASE("pad contacts reject bad geometry and poses by name", "[gripper]") {
  const Mesh mesh = mesh_of(test::icosphere(1));
  Poses pose(1, 16);
  pose << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  auto fails = [&](ParallelJawGeometry g, const char* name) {
    CHECK_THROWS_WITH(pad_contacts(mesh, pose, g, PadRule::flush),
                      Catch::Matchers::StartsWith(name));
  };
  ParallelJawGeometry g = panda();
  g.opening = 0;
  fails(g, "opening");
  g = panda();
  g.depth_end = g.depth_start;
  fails(g, "depth");
  g = panda();
  g.pad_width = std::nan("");
  fails(g, "pad_width");
  g = panda();
  g.closing = g.approach;
  fails(g, "closing");
  g = panda();
  g.squeeze = -1;
  fails(g, "squeeze");
  Poses bad = pose;
  bad(0, 5) = 2;
  CHECK_THROWS_WITH(pad_contacts(mesh, bad, panda(), PadRule::flush),
                    Catch::Matchers::StartsWith("poses"));
  bad = pose;
  bad(0, 3) = std::nan("");
  CHECK_THROWS_WITH(pad_contacts(mesh, bad, panda(), PadRule::flush),
                    Catch::Matchers::StartsWith("poses"));
  CHECK_THROWS_WITH(pad_rule("magic"), Catch::Matchers::StartsWith("rule"));
}
