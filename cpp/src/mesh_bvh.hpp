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

/// What descend's node test needs of its query: the oriented box's centre and axes, the height
/// direction `up` (its third axis, either way), and the *slab*, the part of the box at or above
/// the visitor's floor, which the nodes must meet: its offset from the centre (`shift` in the
/// world, `mid` along the third axis), its half extent along the box's axes (`half`) and along
/// each world axis (`reach`). Heights are measured from the box's centre, whatever the slab.
struct BoxQuery {
  double center[3], shift[3], reach[3], half[3], mid, up[3], abs_up[3];
  double axes[3][3], abs_axes[3][3];  ///< [world axis][box axis]
};

/// A node box's highest point along `up`, or -inf where it lies apart from the query's slab
/// (separating-axis test on the world's and the box's axes) or is empty (lo > hi): the test
/// Bvh::descend applies to every node, in double, written out once as the reference for its
/// SSE2 and AVX forms, which round every operation alike.
inline double box_top(const BoxQuery& q, const double lo[3], const double hi[3]) {
  constexpr double kMiss = -std::numeric_limits<double>::infinity();
  if (!(lo[0] <= hi[0])) return kMiss;  // an unused slot of a four-wide node
  double gap[3], half[3];
  for (int k = 0; k < 3; ++k) {
    gap[k] = 0.5 * (lo[k] + hi[k]) - q.center[k];
    half[k] = 0.5 * (hi[k] - lo[k]);
    if (std::abs(gap[k] - q.shift[k]) > half[k] + q.reach[k]) return kMiss;
  }
  for (int j = 0; j < 3; ++j) {
    const double along = q.axes[0][j] * gap[0] + q.axes[1][j] * gap[1] + q.axes[2][j] * gap[2];
    const double reach =
        q.abs_axes[0][j] * half[0] + q.abs_axes[1][j] * half[1] + q.abs_axes[2][j] * half[2];
    if (std::abs(j == 2 ? along - q.mid : along) > q.half[j] + reach) return kMiss;
  }
  return (gap[0] * q.up[0] + gap[1] * q.up[1] + gap[2] * q.up[2]) +
         (half[0] * q.abs_up[0] + half[1] * q.abs_up[1] + half[2] * q.abs_up[2]);
}

/// Narrows q's slab to the part of `box` (q's box) at heights >= floor, lowered by a hair
/// (1e-9 of the box's half height) so that rounding never drops a node the floor keeps.
void set_slab(BoxQuery& q, const OrientedBox& box, double up_sign, double floor);

#ifdef __SSE2__
/// box_top of four children at once, two per SSE2 operation, by the same operations in the same
/// order, so the same bits.
void four_box_tops_sse2(const float (&bound)[2][3][4], const BoxQuery& q, double top[4]);
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FGRASP_AVX_NODE_TEST 1
/// The node test of Bvh::descend for four children at once in AVX: top[j] is box_top of child
/// j (its highest point along `up`, or -inf where it lies apart from the slab or the slot is
/// empty), by the same operations in the same order, so the same bits. Call it only where
/// cpu_has_avx() holds.
void four_box_tops_avx(const float (&bound)[2][3][4], const BoxQuery& q, double top[4]);
#endif
/// Whether this processor runs AVX instructions and this build has the AVX node test (checked
/// once).
bool cpu_has_avx();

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

  /// Calls visit(FaceCorners) for the triangles of every leaf whose box overlaps the part of
  /// `box` at heights >= visit.floor() (separating-axis test on the three axes of each box; the
  /// nine edge cross products are skipped, so a few triangles that miss it come too: callers
  /// clip), highest first along up = up_sign * box.axes.col(2) (height (x - box.center) . up),
  /// and skips every node whose highest point lies below visit.floor(), a bound the visitor may
  /// raise as triangles come: the box it tests nodes against shrinks with it. It walks the
  /// four-wide nodes of the ray path (their float boxes are rounded outward, so a test that drops
  /// one drops its double box too), testing a node's four children at once in AVX where the
  /// processor has it, two at a time in SSE2 elsewhere, with the same bits. The order depends on
  /// the tree alone, so the visits are the same for any thread count.
  template <class Visitor>
  void descend(const OrientedBox& box, double up_sign, Visitor& visit) const;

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
  /// Up to three waiting children per four-wide node, one node per two binary levels: 1.5x the
  /// depth bound of the build (mesh_bvh.cpp), with room.
  static constexpr int kDescendStack = 192;
};

template <class Visitor>
void Bvh::descend(const OrientedBox& box, double up_sign, Visitor& visit) const {
  constexpr double kMiss = -std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return;
  BoxQuery bq;
  const Vec3 up = up_sign * box.axes.col(2);
  for (int k = 0; k < 3; ++k) {
    bq.center[k] = box.center[k];
    bq.up[k] = up[k];
    bq.abs_up[k] = std::abs(up[k]);
    for (int j = 0; j < 3; ++j) {
      bq.axes[k][j] = box.axes(k, j);
      bq.abs_axes[k][j] = std::abs(box.axes(k, j));
    }
  }
  double slab_floor = visit.floor();
  set_slab(bq, box, up_sign, slab_floor);
  const Node& root = nodes_[0];
  const double root_top = box_top(bq, root.lo, root.hi);
  if (root_top == kMiss) return;
  auto visit_leaf = [&](std::uint32_t first, std::uint32_t count) {
    for (std::uint32_t i = first; i < first + count; ++i)
      visit(FaceCorners{faces_[i], triangles_[i].a, triangles_[i].b, triangles_[i].c});
  };
  if (root.count) {
    visit_leaf(root.index, root.count);
    return;
  }
  // The four-wide nodes the rays walk (their float boxes contain the double ones, so a box
  // apart from the slab or below the floor stands for one that is too): half the levels, and
  // the four children's tests side by side.
  struct Entry {
    std::uint32_t index, count;  // a RayNode (count 0) or a leaf's triangles
    double top;
  };
  Entry stack[kDescendStack];
  int size = 0;
  stack[size++] = {0, 0, root_top};
  [[maybe_unused]] const bool avx = cpu_has_avx();
  while (size > 0) {
    const Entry e = stack[--size];
    const double floor = visit.floor();
    if (e.top < floor) continue;
    if (e.count) {
      visit_leaf(e.index, e.count);
      continue;
    }
    if (floor > slab_floor) {  // the floor rose: a thinner slab
      slab_floor = floor;
      set_slab(bq, box, up_sign, floor);
    }
    const RayNode& node = ray_nodes_[e.index];
    double top[kRayWidth];
#ifdef FGRASP_AVX_NODE_TEST
    if (avx) {
      four_box_tops_avx(node.bound, bq, top);
    } else
#endif
    {
#ifdef __SSE2__
      four_box_tops_sse2(node.bound, bq, top);
#else
      for (int j = 0; j < kRayWidth; ++j) {
        const double lo[3] = {node.bound[0][0][j], node.bound[0][1][j], node.bound[0][2][j]};
        const double hi[3] = {node.bound[1][0][j], node.bound[1][1][j], node.bound[1][2][j]};
        top[j] = box_top(bq, lo, hi);
      }
#endif
    }
    // The children that meet the slab above the floor, pushed lowest first: the highest is
    // searched first and raises the floor for the others. They are gathered without a branch
    // (which ones is as good as random to a branch predictor), then sorted by insertion.
    int order[kRayWidth], m = 0;
    for (int j = 0; j < kRayWidth; ++j) {
      order[m] = j;
      m += (top[j] != kMiss) & !(top[j] < floor);
    }
    for (int i = 1; i < m; ++i) {
      const int j = order[i];
      int at = i;
      for (; at > 0 && top[j] < top[order[at - 1]]; --at) order[at] = order[at - 1];
      order[at] = j;
    }
    for (int q = 0; q < m; ++q) {
      const int j = order[q];
      stack[size++] = {node.index[j], node.count[j], top[j]};
    }
  }
}

}  // namespace fgrasp::detail
