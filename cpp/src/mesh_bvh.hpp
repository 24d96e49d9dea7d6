#pragma once
// The bounding-volume hierarchy behind Mesh::closest and Mesh::raycast: one axis-aligned box tree
// over the triangles, built once, read-only afterwards (so any number of threads may query it).
// CGAL's AABB_tree answers the same queries 3-5x slower (bench/RESULTS.md, "Meshes"), which is
// why this one exists; the tests hold it to brute force over every triangle and to CGAL's tree.
#include <cstdint>
#include <limits>
#include <vector>

#include "fgrasp/mesh.hpp"

namespace fgrasp::detail {

/// The point of triangle abc closest to p (Ericson, Real-Time Collision Detection, 5.1.5), and
/// its barycentric coordinates in `bary` (each in [0, 1], summing to 1). The triangle must not
/// be degenerate.
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& bary);

/// A ray prepared for the watertight ray-triangle test of Woop, Benthin and Wald (JCGT 2013): a
/// ray through a shared edge or vertex hits at least one of the triangles there.
struct Ray {
  Vec3 origin, direction, inverse;  ///< inverse: 1 / direction per axis (+-inf for 0)
  int kx = 0, ky = 1, kz = 2;       ///< kz: the dominant axis of the direction
  double sx = 0, sy = 0, sz = 1;    ///< the shear that maps the direction onto +z
  Ray(const Vec3& origin, const Vec3& direction);
};

/// Where `ray` meets triangle abc with 0 <= t <= t_max, from either side: t (in units of the
/// direction) and barycentric coordinates. False for a miss or a triangle seen edge-on.
bool intersect(const Ray& ray, const Vec3& a, const Vec3& b, const Vec3& c, double t_max, double& t,
               Vec3& bary);

/// The indices of the points in Morton (Z-curve) order of their positions: queries taken in
/// this order reuse the tree's nodes in cache. A stable order, so the same for any thread count.
std::vector<std::uint32_t> spatial_order(const Eigen::Ref<const Points3>& points);

class Bvh {
 public:
  Bvh() = default;
  /// Builds the tree over the faces (binned surface-area heuristic, at most 4 triangles a leaf).
  Bvh(const Points3& vertices, const Triangles& faces);

  struct Nearest {
    FaceIndex face = -1;
    double distance2 = std::numeric_limits<double>::infinity();
    Vec3 point, bary;
  };
  /// The closest point on any triangle; ties keep the first triangle met in the tree's order.
  Nearest closest(const Vec3& p) const;

  struct Hit {
    FaceIndex face = -1;
    double t = std::numeric_limits<double>::infinity();
    Vec3 bary;
  };
  /// The first hit along the ray (smallest t >= 0); face -1 if it misses.
  Hit first_hit(const Ray& ray) const;

 private:
  struct Node {
    double lo[3], hi[3];
    std::uint32_t index;  ///< leaf: first triangle; internal: the right child (left is next)
    std::uint32_t count;  ///< leaf: number of triangles; internal: 0
  };
  struct Triangle {
    Vec3 a, b, c;
  };
  struct Item;  // a triangle's box and centroid while building
  void build(std::vector<Item>& items, std::uint32_t begin, std::uint32_t end, int depth);
  std::vector<Node> nodes_;
  std::vector<Triangle> triangles_;  ///< in leaf order
  std::vector<FaceIndex> faces_;     ///< the mesh face of each of triangles_
};

}  // namespace fgrasp::detail
