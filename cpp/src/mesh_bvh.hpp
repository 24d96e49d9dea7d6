#pragma once
// The bounding-volume hierarchy behind Mesh::closest and Mesh::raycast: one axis-aligned box tree
// over the triangles, built once, read-only afterwards (so any number of threads may query it).
// CGAL's AABB_tree answers the same queries 3-5x slower (bench/RESULTS.md, "Meshes"), which is
// why this one exists; the tests hold it to brute force over every triangle and to CGAL's tree.
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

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

/// What descend's node test needs of its query: the oriented box, its half extent along each
/// world axis (reach), and the height direction `up`.
struct BoxQuery {
  double center[3], reach[3], half[3], up[3], abs_up[3];
  double axes[3][3], abs_axes[3][3];  ///< [world axis][box axis]
};

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FGRASP_AVX_NODE_TEST 1
/// The node test of Bvh::descend for four children at once in AVX: top[j] is child j's highest
/// point along `up`, or -inf where it and the box are apart (or the slot is empty). The same
/// operations in the same order as descend's SSE2 test, so the same bits. Call it only where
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

  /// Calls visit(FaceCorners) for the triangles of every leaf whose box overlaps `box`
  /// (separating-axis test on the three axes of each box; the nine edge cross products are
  /// skipped, so a few triangles that miss the box come too: callers clip), highest first along
  /// `up` (height (x - box.center) . up), and skips every node whose highest point lies below
  /// visit.floor(), a bound the visitor may raise as triangles come. It walks the four-wide
  /// nodes of the ray path (their float boxes are rounded outward, so a test that drops one
  /// drops its double box too), testing a node's four children at once in AVX where the
  /// processor has it, two at a time in SSE2 elsewhere, with the same bits. The order depends on
  /// the tree alone, so the visits are the same for any thread count.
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
  /// Up to three waiting children per four-wide node, one node per two binary levels: 1.5x the
  /// depth bound of the build (mesh_bvh.cpp), with room.
  static constexpr int kDescendStack = 192;
};

template <class Visitor>
void Bvh::descend(const OrientedBox& box, const Vec3& up, Visitor& visit) const {
  constexpr double kMiss = -std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return;
  const Eigen::Matrix3d abs_axes = box.axes.cwiseAbs();
  const Vec3 reach = abs_axes * box.half;  // the box's half extent along each world axis
  const Vec3 abs_up = up.cwiseAbs();
  // A box's highest point along `up`, or kMiss where it and `box` are apart (or it is empty).
  auto top_of = [&](const double lo[3], const double hi[3]) {
    if (!(lo[0] <= hi[0])) return kMiss;  // an unused slot of a four-wide node
    Vec3 centre, half;
    for (int k = 0; k < 3; ++k) {
      centre[k] = 0.5 * (lo[k] + hi[k]);
      half[k] = 0.5 * (hi[k] - lo[k]);
    }
    const Vec3 gap = centre - box.center;
    for (int k = 0; k < 3; ++k)
      if (std::abs(gap[k]) > half[k] + reach[k]) return kMiss;
    const Vec3 along = box.axes.transpose() * gap, node_reach = abs_axes.transpose() * half;
    for (int j = 0; j < 3; ++j)
      if (std::abs(along[j]) > box.half[j] + node_reach[j]) return kMiss;
    return gap.dot(up) + half.dot(abs_up);
  };
  const Node& root = nodes_[0];
  const double root_top = top_of(root.lo, root.hi);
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
  // apart from `box` or below the floor stands for one that is too): half the levels, and the
  // four children's tests side by side.
  struct Entry {
    std::uint32_t index, count;  // a RayNode (count 0) or a leaf's triangles
    double top;
  };
  Entry stack[kDescendStack];
  int size = 0;
  stack[size++] = {0, 0, root_top};
  BoxQuery bq;
  for (int k = 0; k < 3; ++k) {
    bq.center[k] = box.center[k];
    bq.reach[k] = reach[k];
    bq.half[k] = box.half[k];
    bq.up[k] = up[k];
    bq.abs_up[k] = abs_up[k];
    for (int j = 0; j < 3; ++j) {
      bq.axes[k][j] = box.axes(k, j);
      bq.abs_axes[k][j] = abs_axes(k, j);
    }
  }
  [[maybe_unused]] const bool avx = cpu_has_avx();
#ifdef __SSE2__
  // The query's numbers, broadcast once: the visitor is called between nodes, and the compiler
  // cannot tell that it leaves `box` and `up` alone, so it would load them again for every node.
  struct Broadcast {
    __m128d center[3], reach[3], half[3], up[3], abs_up[3], axes[3][3], abs_axes[3][3];
  } q;
  for (int k = 0; k < 3; ++k) {
    q.center[k] = _mm_set1_pd(bq.center[k]);
    q.reach[k] = _mm_set1_pd(bq.reach[k]);
    q.half[k] = _mm_set1_pd(bq.half[k]);
    q.up[k] = _mm_set1_pd(bq.up[k]);
    q.abs_up[k] = _mm_set1_pd(bq.abs_up[k]);
    for (int j = 0; j < 3; ++j) {
      q.axes[k][j] = _mm_set1_pd(bq.axes[k][j]);
      q.abs_axes[k][j] = _mm_set1_pd(bq.abs_axes[k][j]);
    }
  }
#endif
  while (size > 0) {
    const Entry e = stack[--size];
    if (e.top < visit.floor()) continue;
    if (e.count) {
      visit_leaf(e.index, e.count);
      continue;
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
      // Two children at a time, in double: top_of's operations, in its order.
      for (int h = 0; h < kRayWidth; h += 2) {
        auto load = [&](int side, int k) {
          return _mm_cvtps_pd(_mm_castsi128_ps(
              _mm_loadl_epi64(reinterpret_cast<const __m128i*>(&node.bound[side][k][h]))));
        };
        const __m128d sign = _mm_set1_pd(-0.0), one_half = _mm_set1_pd(0.5);
        __m128d gap[3], half[3];
        __m128d apart = _mm_setzero_pd();
        const __m128d lo0 = load(0, 0), hi0 = load(1, 0);
        for (int k = 0; k < 3; ++k) {
          const __m128d lo = k ? load(0, k) : lo0, hi = k ? load(1, k) : hi0;
          gap[k] = _mm_sub_pd(_mm_mul_pd(one_half, _mm_add_pd(lo, hi)), q.center[k]);
          half[k] = _mm_mul_pd(one_half, _mm_sub_pd(hi, lo));
          apart = _mm_or_pd(
              apart, _mm_cmpgt_pd(_mm_andnot_pd(sign, gap[k]), _mm_add_pd(half[k], q.reach[k])));
        }
        for (int j = 0; j < 3; ++j) {
          __m128d along = _mm_mul_pd(q.axes[0][j], gap[0]);
          __m128d node_reach = _mm_mul_pd(q.abs_axes[0][j], half[0]);
          for (int k = 1; k < 3; ++k) {
            along = _mm_add_pd(along, _mm_mul_pd(q.axes[k][j], gap[k]));
            node_reach = _mm_add_pd(node_reach, _mm_mul_pd(q.abs_axes[k][j], half[k]));
          }
          apart = _mm_or_pd(
              apart, _mm_cmpgt_pd(_mm_andnot_pd(sign, along), _mm_add_pd(q.half[j], node_reach)));
        }
        __m128d height = _mm_mul_pd(gap[0], q.up[0]);
        __m128d extent = _mm_mul_pd(half[0], q.abs_up[0]);
        for (int k = 1; k < 3; ++k) {
          height = _mm_add_pd(height, _mm_mul_pd(gap[k], q.up[k]));
          extent = _mm_add_pd(extent, _mm_mul_pd(half[k], q.abs_up[k]));
        }
        // An unused slot's empty box (lo > hi) has NaN centres, which no test rejects: its
        // lo <= hi fails instead.
        const __m128d keep = _mm_andnot_pd(apart, _mm_cmple_pd(lo0, hi0));
        const __m128d value = _mm_add_pd(height, extent);
        _mm_storeu_pd(top + h,
                      _mm_or_pd(_mm_and_pd(keep, value), _mm_andnot_pd(keep, _mm_set1_pd(kMiss))));
      }
#else
      for (int j = 0; j < kRayWidth; ++j) {
        const double lo[3] = {node.bound[0][0][j], node.bound[0][1][j], node.bound[0][2][j]};
        const double hi[3] = {node.bound[1][0][j], node.bound[1][1][j], node.bound[1][2][j]};
        top[j] = top_of(lo, hi);
      }
#endif
    }
    // The children that meet the box above the floor, pushed lowest first: the highest is
    // searched first and raises the floor for the others. They are gathered without a branch
    // (which ones is as good as random to a branch predictor), then sorted by insertion.
    const double floor = visit.floor();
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
