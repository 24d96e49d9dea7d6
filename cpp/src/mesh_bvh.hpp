#pragma once
// The bounding-volume hierarchy behind Mesh::closest and Mesh::raycast: one axis-aligned box tree
// over the triangles, built once, read-only afterwards (so any number of threads may query it).
// CGAL's AABB_tree answers the same queries 3-5x slower (bench/RESULTS.md, "Meshes"), which is
// why this one exists; the tests hold it to brute force over every triangle and to CGAL's tree.
#include <cmath>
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
/// The same for the points a + b (row by row), without forming them.
std::vector<std::uint32_t> spatial_order(const Eigen::Ref<const Points3>& a,
                                         const Eigen::Ref<const Points3>& b);

/// A box in any orientation: centre + sum_j x_j axes.col(j) with |x_j| <= half[j]; the axes are
/// orthonormal.
struct OrientedBox {
  Vec3 center;
  Eigen::Matrix3d axes;
  Vec3 half;
};

/// A triangle the tree hands to a caller: its mesh face and corners.
struct FaceCorners {
  FaceIndex face;
  Vec3 a, b, c;
};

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
    Vec3 point;  ///< bary[0] a + bary[1] b + bary[2] c of the face's corners
  };
  /// The first hit along the ray (smallest t >= 0); face -1 if it misses.
  Hit first_hit(const Ray& ray) const;

  /// Calls visit(FaceCorners) for the triangles of every leaf whose box overlaps `box`
  /// (separating-axis test on the three axes of each box; the nine edge cross products are
  /// skipped, so a few triangles that miss the box come too: callers clip), highest first along
  /// `up` (height (x - box.center) . up), and skips every node whose highest point lies below
  /// visit.floor(), a bound the visitor may raise as triangles come. The order depends on the
  /// tree alone, so the visits are the same for any thread count.
  template <class Visitor>
  void descend(const OrientedBox& box, const Vec3& up, Visitor& visit) const;

 private:
  struct Node {
    double lo[3], hi[3];
    std::uint32_t index;  ///< leaf: first triangle; internal: the right child (left is next)
    std::uint32_t count;  ///< leaf: number of triangles; internal: 0
  };
  /// Rays walk a four-wide tree: each binary node with its children and grandchildren in one
  /// node, so half the levels, half the dependent cache misses on the way down.
  static constexpr int kRayWidth = 4;
  /// A node as rays see it: its (up to) four children's boxes in two cache lines, floats
  /// rounded outward (each box contains the double box it stands for), laid out
  /// [lo/hi][axis][child] so a ray's near and far planes of all children lie side by side.
  /// An unused slot has an empty box (lo +inf, hi -inf), which every ray misses.
  struct alignas(64) RayNode {
    float bound[2][3][kRayWidth];
    std::uint32_t index[kRayWidth];  ///< internal child: its RayNode; leaf: its first triangle
    std::uint32_t count[kRayWidth];  ///< leaf child: number of triangles; internal child: 0
  };
  struct Triangle {
    Vec3 a, b, c;
  };
  struct Item;  // a triangle's box and centroid while building
  void build(std::vector<Item>& items, std::uint32_t begin, std::uint32_t end, int depth);
  std::uint32_t build_ray_node(std::uint32_t node);
  std::vector<Node> nodes_;
  std::vector<RayNode>
      ray_nodes_;  ///< the internal nodes of nodes_, in the same (depth-first) order
  std::vector<Triangle> triangles_;  ///< in leaf order
  std::vector<FaceIndex> faces_;     ///< the mesh face of each of triangles_
  static constexpr int kDescendStack = 128;
};

template <class Visitor>
void Bvh::descend(const OrientedBox& box, const Vec3& up, Visitor& visit) const {
  constexpr double kMiss = -std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return;
  const Eigen::Matrix3d abs_axes = box.axes.cwiseAbs();
  const Vec3 reach = abs_axes * box.half;  // the box's half extent along each world axis
  const Vec3 abs_up = up.cwiseAbs();
  // The node's highest point along `up`, or kMiss where the node and the box are apart.
  auto top_of = [&](const Node& node) {
    Vec3 centre, half;
    for (int k = 0; k < 3; ++k) {
      centre[k] = 0.5 * (node.lo[k] + node.hi[k]);
      half[k] = 0.5 * (node.hi[k] - node.lo[k]);
    }
    const Vec3 gap = centre - box.center;
    for (int k = 0; k < 3; ++k)
      if (std::abs(gap[k]) > half[k] + reach[k]) return kMiss;
    const Vec3 along = box.axes.transpose() * gap, node_reach = abs_axes.transpose() * half;
    for (int j = 0; j < 3; ++j)
      if (std::abs(along[j]) > box.half[j] + node_reach[j]) return kMiss;
    return gap.dot(up) + half.dot(abs_up);
  };
  struct Entry {
    std::uint32_t node;
    double top;
  };
  Entry stack[kDescendStack];
  int size = 0;
  const double root = top_of(nodes_[0]);
  if (root == kMiss) return;
  stack[size++] = {0, root};
  while (size > 0) {
    const Entry e = stack[--size];
    if (e.top < visit.floor()) continue;
    const Node& node = nodes_[e.node];
    if (node.count) {
      for (std::uint32_t i = node.index; i < node.index + node.count; ++i)
        visit(FaceCorners{faces_[i], triangles_[i].a, triangles_[i].b, triangles_[i].c});
      continue;
    }
    const std::uint32_t left = e.node + 1, right = node.index;
    const double tl = top_of(nodes_[left]), tr = top_of(nodes_[right]);
    const double floor = visit.floor();
    // The higher child goes on top, so it is searched first and raises the floor for the other.
    const bool left_first = tl >= tr;
    const Entry first{left_first ? left : right, left_first ? tl : tr};
    const Entry second{left_first ? right : left, left_first ? tr : tl};
    if (second.top != kMiss && !(second.top < floor)) stack[size++] = second;
    if (first.top != kMiss && !(first.top < floor)) stack[size++] = first;
  }
}

}  // namespace fgrasp::detail
