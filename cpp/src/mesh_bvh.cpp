#include "mesh_bvh.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#ifdef FGRASP_AVX_NODE_TEST
#include <immintrin.h>
#endif

namespace fgrasp::detail {

namespace {
constexpr std::uint32_t kLeafSize = 4;
constexpr int kBins = 16;
// Below this depth the surface-area heuristic chooses the split; deeper, the median halves the
// triangles, so no tree is deeper than this plus log2 of the face count (the stacks' bound).
constexpr int kSahDepth = 40;
constexpr int kStackSize = 128;
// A four-wide node leaves up to three children waiting for every two levels of the binary tree
// below it: 1.5 x the depth bound above, with room.
constexpr int kRayStackSize = 192;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Slab distances are rounded; widening the far one by a few ulps keeps a ray that grazes a box
// from missing the triangle on its face (Ize, "Robust BVH ray traversal", JCGT 2013).
constexpr double kSlabWiden = 1.0 + 4.0 * std::numeric_limits<double>::epsilon();

// A node waiting on a traversal stack, with its distance (squared, or along the ray).
struct Pending {
  std::uint32_t node;
  double key;
};

// A float at or below x, and one at or above it: boxes rounded outward still contain their
// triangles, so the ray tree prunes nothing the double tree would keep. Coordinates beyond the
// float range (a mesh may reach 1e50) become the largest float or infinity, never a cast out of
// range (undefined behaviour).
float round_down(double x) {
  constexpr double kMax = std::numeric_limits<float>::max();
  if (x > kMax) return std::numeric_limits<float>::max();
  if (x < -kMax) return -std::numeric_limits<float>::infinity();
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float round_up(double x) { return -round_down(-x); }

double half_area(const Eigen::Array3d& lo, const Eigen::Array3d& hi) {
  const Eigen::Array3d e = (hi - lo).max(0.0);
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}
}  // namespace

struct Bvh::Item {
  Eigen::Array3d lo, hi, centroid;
  std::uint32_t face;
};

Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& bary) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a, bp = p - b, cp = p - c;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap), d3 = ab.dot(bp), d4 = ac.dot(bp);
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  auto at = [&](double u, double v, double w) {
    bary = {u, v, w};
    return Vec3(u * a + v * b + w * c);
  };
  // The Voronoi regions of the vertices, then of the edges, then the face.
  if (d1 <= 0 && d2 <= 0) return at(1, 0, 0);
  if (d3 >= 0 && d4 <= d3) return at(0, 1, 0);
  if (d6 >= 0 && d5 <= d6) return at(0, 0, 1);
  const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return at(1 - v, v, 0);
  }
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return at(1 - w, 0, w);
  }
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(0, 1 - w, w);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return at(1 - v - w, v, w);
}

Ray::Ray(const Vec3& o, const Vec3& d) : origin(o), direction(d) {
  // A zero component gives +inf whatever its sign (-0 + 0.0 is +0): with 1 / -0 = -inf, an origin
  // on a box's slab plane made 0 * -inf = NaN on one side and -inf on the other, a miss.
  for (int i = 0; i < 3; ++i) inverse[i] = 1.0 / (d[i] + 0.0);
  Eigen::Index dominant = 0;
  d.cwiseAbs().maxCoeff(&dominant);
  kz = static_cast<int>(dominant);
  kx = (kz + 1) % 3;
  ky = (kx + 1) % 3;
  if (d[kz] < 0) std::swap(kx, ky);  // keeps the winding, so the edge tests keep their signs
  sx = d[kx] / d[kz];
  sy = d[ky] / d[kz];
  sz = 1.0 / d[kz];
}

namespace {
// intersect, inlined into the traversal.
inline bool watertight(const Ray& r, const Vec3& a, const Vec3& b, const Vec3& c, double t_max,
                       double& t, Vec3& bary) {
  const Vec3 A = a - r.origin, B = b - r.origin, C = c - r.origin;
  const double ax = A[r.kx] - r.sx * A[r.kz], ay = A[r.ky] - r.sy * A[r.kz];
  const double bx = B[r.kx] - r.sx * B[r.kz], by = B[r.ky] - r.sy * B[r.kz];
  const double cx = C[r.kx] - r.sx * C[r.kz], cy = C[r.ky] - r.sy * C[r.kz];
  // Edge functions: the same products for an edge shared by two triangles, with opposite signs,
  // so no ray slips between them (this file is compiled without floating-point contraction).
  const double u = cx * by - cy * bx;
  const double v = ax * cy - ay * cx;
  const double w = bx * ay - by * ax;
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
  const double det = u + v + w;
  if (det == 0) return false;
  const double tt = u * r.sz * A[r.kz] + v * r.sz * B[r.kz] + w * r.sz * C[r.kz];
  if (det > 0 ? (tt < 0 || tt > t_max * det) : (tt > 0 || tt < t_max * det)) return false;
  t = tt / det;
  bary = {u / det + 0.0, v / det + 0.0, w / det + 0.0};  // + 0.0: no -0 from u = -0
  return true;
}
}  // namespace

bool intersect(const Ray& ray, const Vec3& a, const Vec3& b, const Vec3& c, double t_max, double& t,
               Vec3& bary) {
  return watertight(ray, a, b, c, t_max, t, bary);
}

Bvh::Bvh(const Points3& vertices, const Triangles& faces) {
  const auto n = static_cast<std::uint32_t>(faces.rows());
  std::vector<Item> items(n);
  for (std::uint32_t f = 0; f < n; ++f) {
    Item& it = items[f];
    it.lo = it.hi = vertices.row(faces(f, 0)).transpose().array();
    for (int k = 1; k < 3; ++k) {
      it.lo = it.lo.min(vertices.row(faces(f, k)).transpose().array());
      it.hi = it.hi.max(vertices.row(faces(f, k)).transpose().array());
    }
    it.centroid = 0.5 * (it.lo + it.hi);
    it.face = f;
  }
  nodes_.reserve(2 * n / kLeafSize + 1);
  triangles_.reserve(n);
  faces_.reserve(n);
  if (n) build(items, 0, n, 0);
  if (n > kLeafSize) {
    ray_nodes_.reserve(nodes_.size() / 2);
    build_ray_node(0);
  }
  for (FaceIndex f : faces_)
    triangles_.push_back({vertices.row(faces(f, 0)).transpose(),
                          vertices.row(faces(f, 1)).transpose(),
                          vertices.row(faces(f, 2)).transpose()});
}

void Bvh::build(std::vector<Item>& items, std::uint32_t begin, std::uint32_t end, int depth) {
  const std::uint32_t node = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Array3d lo = items[begin].lo, hi = items[begin].hi;
  Eigen::Array3d clo = items[begin].centroid, chi = clo;
  for (std::uint32_t i = begin + 1; i < end; ++i) {
    lo = lo.min(items[i].lo);
    hi = hi.max(items[i].hi);
    clo = clo.min(items[i].centroid);
    chi = chi.max(items[i].centroid);
  }
  for (int k = 0; k < 3; ++k) {
    nodes_[node].lo[k] = lo[k];
    nodes_[node].hi[k] = hi[k];
  }
  const std::uint32_t n = end - begin;
  if (n <= kLeafSize) {
    nodes_[node].index = static_cast<std::uint32_t>(faces_.size());
    nodes_[node].count = n;
    for (std::uint32_t i = begin; i < end; ++i) faces_.push_back(items[i].face);
    return;
  }
  // Binned surface-area heuristic over all three axes (Wald 2007).
  int axis = -1;
  double split = 0, best = kInf;
  const Eigen::Array3d extent = chi - clo;
  for (int k = 0; depth < kSahDepth && k < 3; ++k) {
    if (!(extent[k] > 0)) continue;
    std::array<std::uint32_t, kBins> count{};
    std::array<Eigen::Array3d, kBins> blo, bhi;
    blo.fill(Eigen::Array3d::Constant(kInf));
    bhi.fill(Eigen::Array3d::Constant(-kInf));
    const double scale = kBins / extent[k];
    for (std::uint32_t i = begin; i < end; ++i) {
      const int bin =
          std::min(kBins - 1, static_cast<int>((items[i].centroid[k] - clo[k]) * scale));
      ++count[bin];
      blo[bin] = blo[bin].min(items[i].lo);
      bhi[bin] = bhi[bin].max(items[i].hi);
    }
    std::array<double, kBins> right_cost{};
    Eigen::Array3d rlo = Eigen::Array3d::Constant(kInf), rhi = Eigen::Array3d::Constant(-kInf);
    std::uint32_t right = 0;
    for (int b = kBins - 1; b > 0; --b) {
      rlo = rlo.min(blo[b]);
      rhi = rhi.max(bhi[b]);
      right += count[b];
      right_cost[b] = right ? right * half_area(rlo, rhi) : 0.0;
    }
    Eigen::Array3d llo = Eigen::Array3d::Constant(kInf), lhi = Eigen::Array3d::Constant(-kInf);
    std::uint32_t left = 0;
    for (int b = 0; b < kBins - 1; ++b) {
      llo = llo.min(blo[b]);
      lhi = lhi.max(bhi[b]);
      left += count[b];
      if (left == 0 || left == n) continue;
      const double cost = left * half_area(llo, lhi) + right_cost[b + 1];
      if (cost < best) {
        best = cost;
        axis = k;
        split = clo[k] + (b + 1) / scale;
      }
    }
  }
  std::uint32_t mid = begin;
  if (axis >= 0) {
    mid = static_cast<std::uint32_t>(
        std::partition(items.begin() + begin, items.begin() + end,
                       [&](const Item& it) { return it.centroid[axis] < split; }) -
        items.begin());
  }
  if (mid == begin || mid == end) {
    // No useful plane (coincident centroids, or too deep): halve along the longest extent.
    int longest = 0;
    extent.maxCoeff(&longest);
    mid = begin + n / 2;
    std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                     [&](const Item& x, const Item& y) {
                       return x.centroid[longest] < y.centroid[longest] ||
                              (x.centroid[longest] == y.centroid[longest] && x.face < y.face);
                     });
  }
  build(items, begin, mid, depth + 1);
  nodes_[node].index = static_cast<std::uint32_t>(nodes_.size());
  nodes_[node].count = 0;
  build(items, mid, end, depth + 1);
}

std::uint32_t Bvh::build_ray_node(std::uint32_t node) {
  const auto at = static_cast<std::uint32_t>(ray_nodes_.size());
  ray_nodes_.emplace_back();
  // The node's two children; an internal one, largest box first, gives way to its own two.
  std::uint32_t child[kRayWidth] = {node + 1, nodes_[node].index};
  int n = 2;
  auto area = [&](std::uint32_t c) {
    const Node& x = nodes_[c];
    return half_area(Eigen::Array3d(x.lo[0], x.lo[1], x.lo[2]),
                     Eigen::Array3d(x.hi[0], x.hi[1], x.hi[2]));
  };
  while (n < kRayWidth) {
    int open = -1;
    for (int j = 0; j < n; ++j)
      if (!nodes_[child[j]].count && (open < 0 || area(child[j]) > area(child[open]))) open = j;
    if (open < 0) break;
    const std::uint32_t c = child[open];
    for (int j = n; j > open + 1; --j) child[j] = child[j - 1];
    child[open] = c + 1;
    child[open + 1] = nodes_[c].index;
    ++n;
  }
  for (int j = 0; j < kRayWidth; ++j) {
    RayNode& r = ray_nodes_[at];
    r.index[j] = r.count[j] = 0;
    for (int k = 0; k < 3; ++k) {
      r.bound[0][k][j] = std::numeric_limits<float>::infinity();
      r.bound[1][k][j] = -std::numeric_limits<float>::infinity();
    }
  }
  for (int j = 0; j < n; ++j) {
    const Node& c = nodes_[child[j]];
    for (int k = 0; k < 3; ++k) {
      ray_nodes_[at].bound[0][k][j] = round_down(c.lo[k]);
      ray_nodes_[at].bound[1][k][j] = round_up(c.hi[k]);
    }
    ray_nodes_[at].count[j] = c.count;
    const std::uint32_t index = c.count ? c.index : build_ray_node(child[j]);
    ray_nodes_[at].index[j] = index;  // after the call: it may move ray_nodes_
  }
  return at;
}

Bvh::Nearest Bvh::closest(const Vec3& p) const {
  Nearest best;
  if (nodes_.empty()) return best;
  const double px = p[0], py = p[1], pz = p[2];
  auto box_distance2 = [&](const Node& node) {  // branch-free: one of each pair is 0
    const double dx = std::max(node.lo[0] - px, 0.0) + std::max(px - node.hi[0], 0.0);
    const double dy = std::max(node.lo[1] - py, 0.0) + std::max(py - node.hi[1], 0.0);
    const double dz = std::max(node.lo[2] - pz, 0.0) + std::max(pz - node.hi[2], 0.0);
    return dx * dx + dy * dy + dz * dz;
  };
  Pending stack[kStackSize];  // left uninitialised: zeroing it would cost a query's worth
  int top = 0;
  stack[top++] = {0, box_distance2(nodes_[0])};
  while (top > 0) {
    const Pending next = stack[--top];
    if (next.key >= best.distance2) continue;
    const Node& node = nodes_[next.node];
    if (node.count) {
      for (std::uint32_t i = node.index; i < node.index + node.count; ++i) {
        const Triangle& t = triangles_[i];
        Vec3 bary;
        const Vec3 q = closest_on_triangle(p, t.a, t.b, t.c, bary);
        const double e2 = (q - p).squaredNorm();
        if (e2 < best.distance2) best = {faces_[i], e2, q, bary};
      }
      continue;
    }
    const std::uint32_t left = next.node + 1, right = node.index;
    const double dl = box_distance2(nodes_[left]), dr = box_distance2(nodes_[right]);
    // The nearer child goes on top, so it is searched first and prunes the farther one.
    if (dl <= dr) {
      if (dr < best.distance2) stack[top++] = {right, dr};
      if (dl < best.distance2) stack[top++] = {left, dl};
    } else {
      if (dl < best.distance2) stack[top++] = {left, dl};
      if (dr < best.distance2) stack[top++] = {right, dr};
    }
  }
  return best;
}

void set_slab(BoxQuery& q, const OrientedBox& box, double up_sign, double floor) {
  // Heights h = up . (x - centre) run over [-H, H]; the slab is [h_lo, H], which along the box's
  // third axis (u = up_sign * h) is centred at up_sign * (h_lo + H) / 2.
  const double top = box.half[2];
  const double h_lo = std::min(std::max(floor - 1e-9 * top, -top), top);
  q.mid = up_sign * (0.5 * (h_lo + top));
  q.half[0] = box.half[0];
  q.half[1] = box.half[1];
  q.half[2] = 0.5 * (top - h_lo);
  for (int k = 0; k < 3; ++k) {
    q.shift[k] = q.axes[k][2] * q.mid;
    q.reach[k] =
        q.abs_axes[k][0] * q.half[0] + q.abs_axes[k][1] * q.half[1] + q.abs_axes[k][2] * q.half[2];
  }
}

#ifdef __SSE2__
void four_box_tops_sse2(const float (&bound)[2][3][4], const BoxQuery& q, double top[4]) {
  constexpr double kMiss = -std::numeric_limits<double>::infinity();
  const __m128d sign = _mm_set1_pd(-0.0), one_half = _mm_set1_pd(0.5);
  for (int h = 0; h < 4; h += 2) {
    auto load = [&](int side, int k) {
      return _mm_cvtps_pd(
          _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(&bound[side][k][h]))));
    };
    __m128d gap[3], half[3];
    __m128d apart = _mm_setzero_pd();
    const __m128d lo0 = load(0, 0), hi0 = load(1, 0);
    for (int k = 0; k < 3; ++k) {
      const __m128d lo = k ? load(0, k) : lo0, hi = k ? load(1, k) : hi0;
      gap[k] = _mm_sub_pd(_mm_mul_pd(one_half, _mm_add_pd(lo, hi)), _mm_set1_pd(q.center[k]));
      half[k] = _mm_mul_pd(one_half, _mm_sub_pd(hi, lo));
      const __m128d off = _mm_sub_pd(gap[k], _mm_set1_pd(q.shift[k]));
      apart = _mm_or_pd(apart, _mm_cmpgt_pd(_mm_andnot_pd(sign, off),
                                            _mm_add_pd(half[k], _mm_set1_pd(q.reach[k]))));
    }
    for (int j = 0; j < 3; ++j) {
      __m128d along = _mm_mul_pd(_mm_set1_pd(q.axes[0][j]), gap[0]);
      __m128d node_reach = _mm_mul_pd(_mm_set1_pd(q.abs_axes[0][j]), half[0]);
      for (int k = 1; k < 3; ++k) {
        along = _mm_add_pd(along, _mm_mul_pd(_mm_set1_pd(q.axes[k][j]), gap[k]));
        node_reach = _mm_add_pd(node_reach, _mm_mul_pd(_mm_set1_pd(q.abs_axes[k][j]), half[k]));
      }
      if (j == 2) along = _mm_sub_pd(along, _mm_set1_pd(q.mid));
      apart = _mm_or_pd(apart, _mm_cmpgt_pd(_mm_andnot_pd(sign, along),
                                            _mm_add_pd(_mm_set1_pd(q.half[j]), node_reach)));
    }
    __m128d height = _mm_mul_pd(gap[0], _mm_set1_pd(q.up[0]));
    __m128d extent = _mm_mul_pd(half[0], _mm_set1_pd(q.abs_up[0]));
    for (int k = 1; k < 3; ++k) {
      height = _mm_add_pd(height, _mm_mul_pd(gap[k], _mm_set1_pd(q.up[k])));
      extent = _mm_add_pd(extent, _mm_mul_pd(half[k], _mm_set1_pd(q.abs_up[k])));
    }
    // An unused slot's empty box (lo > hi) has NaN centres, which no test rejects: its lo <= hi
    // fails instead.
    const __m128d keep = _mm_andnot_pd(apart, _mm_cmple_pd(lo0, hi0));
    _mm_storeu_pd(top + h, _mm_or_pd(_mm_and_pd(keep, _mm_add_pd(height, extent)),
                                     _mm_andnot_pd(keep, _mm_set1_pd(kMiss))));
  }
}
#endif

#ifdef FGRASP_AVX_NODE_TEST
// Compiled for AVX whatever the build's flags, and called only where the processor has it: the
// four children in one register instead of two halves. No FMA, so every product is rounded as
// in box_top.
__attribute__((target("avx"))) void four_box_tops_avx(const float (&bound)[2][3][4],
                                                      const BoxQuery& q, double top[4]) {
  const __m256d sign = _mm256_set1_pd(-0.0), one_half = _mm256_set1_pd(0.5);
  __m256d gap[3], half[3];
  __m256d apart = _mm256_setzero_pd();
  const __m256d lo0 = _mm256_cvtps_pd(_mm_load_ps(bound[0][0]));
  const __m256d hi0 = _mm256_cvtps_pd(_mm_load_ps(bound[1][0]));
  for (int k = 0; k < 3; ++k) {
    const __m256d lo = k ? _mm256_cvtps_pd(_mm_load_ps(bound[0][k])) : lo0;
    const __m256d hi = k ? _mm256_cvtps_pd(_mm_load_ps(bound[1][k])) : hi0;
    gap[k] = _mm256_sub_pd(_mm256_mul_pd(one_half, _mm256_add_pd(lo, hi)),
                           _mm256_broadcast_sd(&q.center[k]));
    half[k] = _mm256_mul_pd(one_half, _mm256_sub_pd(hi, lo));
    const __m256d off = _mm256_sub_pd(gap[k], _mm256_broadcast_sd(&q.shift[k]));
    apart = _mm256_or_pd(
        apart, _mm256_cmp_pd(_mm256_andnot_pd(sign, off),
                             _mm256_add_pd(half[k], _mm256_broadcast_sd(&q.reach[k])), _CMP_GT_OQ));
  }
  for (int j = 0; j < 3; ++j) {
    __m256d along = _mm256_mul_pd(_mm256_broadcast_sd(&q.axes[0][j]), gap[0]);
    __m256d node_reach = _mm256_mul_pd(_mm256_broadcast_sd(&q.abs_axes[0][j]), half[0]);
    for (int k = 1; k < 3; ++k) {
      along = _mm256_add_pd(along, _mm256_mul_pd(_mm256_broadcast_sd(&q.axes[k][j]), gap[k]));
      node_reach =
          _mm256_add_pd(node_reach, _mm256_mul_pd(_mm256_broadcast_sd(&q.abs_axes[k][j]), half[k]));
    }
    if (j == 2) along = _mm256_sub_pd(along, _mm256_broadcast_sd(&q.mid));
    apart = _mm256_or_pd(
        apart,
        _mm256_cmp_pd(_mm256_andnot_pd(sign, along),
                      _mm256_add_pd(_mm256_broadcast_sd(&q.half[j]), node_reach), _CMP_GT_OQ));
  }
  __m256d height = _mm256_mul_pd(gap[0], _mm256_broadcast_sd(&q.up[0]));
  __m256d extent = _mm256_mul_pd(half[0], _mm256_broadcast_sd(&q.abs_up[0]));
  for (int k = 1; k < 3; ++k) {
    height = _mm256_add_pd(height, _mm256_mul_pd(gap[k], _mm256_broadcast_sd(&q.up[k])));
    extent = _mm256_add_pd(extent, _mm256_mul_pd(half[k], _mm256_broadcast_sd(&q.abs_up[k])));
  }
  // An empty slot (lo > hi) has NaN centres, which no test rejects: its lo <= hi fails instead.
  const __m256d keep = _mm256_andnot_pd(apart, _mm256_cmp_pd(lo0, hi0, _CMP_LE_OQ));
  const __m256d miss = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
  _mm256_storeu_pd(top, _mm256_or_pd(_mm256_and_pd(keep, _mm256_add_pd(height, extent)),
                                     _mm256_andnot_pd(keep, miss)));
}

bool cpu_has_avx() {
  static const bool avx = [] {
    __builtin_cpu_init();  // may run before the constructor that fills in the CPU model
    return __builtin_cpu_supports("avx") != 0;
  }();
  return avx;
}
#else
bool cpu_has_avx() { return false; }
#endif

Bvh::Hit Bvh::first_hit(const Ray& ray) const {
  Hit best;
  if (nodes_.empty()) return best;
  const double o[3] = {ray.origin[0], ray.origin[1], ray.origin[2]};
  const double inv[3] = {ray.inverse[0], ray.inverse[1], ray.inverse[2]};
  // The box a ray meets first along an axis is the low plane for a positive direction: picking
  // the planes by sign once per ray leaves no swap in the slab test.
  const int near[3] = {inv[0] < 0, inv[1] < 0, inv[2] < 0};
#ifdef __SSE2__
  const __m128d origin[3] = {_mm_set1_pd(o[0]), _mm_set1_pd(o[1]), _mm_set1_pd(o[2])};
  const __m128d inverse[3] = {_mm_set1_pd(inv[0]), _mm_set1_pd(inv[1]), _mm_set1_pd(inv[2])};
  const __m128d widen = _mm_set1_pd(kSlabWiden);
#endif
  // The root, in double: entry distance or a miss.
  {
    const Node& root = nodes_[0];
    double t0 = 0, t1 = kInf;
    for (int k = 0; k < 3; ++k) {
      const double a = ((near[k] ? root.hi[k] : root.lo[k]) - o[k]) * inv[k];
      const double b = ((near[k] ? root.lo[k] : root.hi[k]) - o[k]) * inv[k];
      // NaN (origin on a slab plane of a zero direction component) leaves the bound unchanged.
      t0 = a > t0 ? a : t0;
      t1 = b * kSlabWiden < t1 ? b * kSlabWiden : t1;
    }
    if (!(t0 <= t1)) return best;
  }
  std::uint32_t best_triangle = 0;
  // The hit point from the corners still in cache, as Mesh's at(face, bary) forms it.
  auto finish = [&]() {
    if (best.face >= 0) {
      const Triangle& tri = triangles_[best_triangle];
      best.point = best.bary[0] * tri.a + best.bary[1] * tri.b + best.bary[2] * tri.c;
    }
    return best;
  };
  auto test_leaf = [&](std::uint32_t first, std::uint32_t count) {
    for (std::uint32_t i = first; i < first + count; ++i) {
      const Triangle& tri = triangles_[i];
      double t;
      Vec3 bary;
      // Equal t: the lower face, as a loop over all faces in order would keep.
      if (watertight(ray, tri.a, tri.b, tri.c, best.t, t, bary) &&
          (t < best.t || (t == best.t && faces_[i] < best.face))) {
        best.face = faces_[i];
        best.t = t;
        best.bary = bary;
        best_triangle = i;
      }
    }
  };
  if (nodes_[0].count) {
    test_leaf(nodes_[0].index, nodes_[0].count);
    return finish();
  }
  struct Entry {
    std::uint32_t index, count;  // a RayNode (count 0) or a leaf's triangles
    double t;                    // where the ray enters its box
  };
  // The far child is read after the near one's subtree: asked for now, it is in cache by then.
  auto prefetch = [&](std::uint32_t index, std::uint32_t count) {
    const char* p = count ? reinterpret_cast<const char*>(&triangles_[index])
                          : reinterpret_cast<const char*>(&ray_nodes_[index]);
    const std::size_t bytes = count ? count * sizeof(Triangle) : sizeof(RayNode);
#if defined(__GNUC__) || defined(__clang__)
    for (std::size_t b = 0; b < bytes; b += 64) __builtin_prefetch(p + b);
#else
    static_cast<void>(p);
    static_cast<void>(bytes);
#endif
  };
  Entry stack[kRayStackSize];
  int top = 0;
  Entry e{0, 0, 0};
  for (;;) {
    if (e.count) {
      test_leaf(e.index, e.count);
    } else {
      const RayNode& node = ray_nodes_[e.index];
      double entry[kRayWidth];
      int mask = 0;
#ifdef __SSE2__
      // Two children at a time, in double: the same operations as the scalar loop below
      // (max_pd(a, t0) is a > t0 ? a : t0, so a NaN leaves the bound, as there).
      for (int h = 0; h < kRayWidth; h += 2) {
        __m128d t0 = _mm_setzero_pd(), t1 = _mm_set1_pd(best.t);
        for (int k = 0; k < 3; ++k) {
          const __m128d lo = _mm_cvtps_pd(_mm_castsi128_ps(
              _mm_loadl_epi64(reinterpret_cast<const __m128i*>(&node.bound[near[k]][k][h]))));
          const __m128d hi = _mm_cvtps_pd(_mm_castsi128_ps(
              _mm_loadl_epi64(reinterpret_cast<const __m128i*>(&node.bound[1 - near[k]][k][h]))));
          const __m128d a = _mm_mul_pd(_mm_sub_pd(lo, origin[k]), inverse[k]);
          const __m128d b = _mm_mul_pd(_mm_mul_pd(_mm_sub_pd(hi, origin[k]), inverse[k]), widen);
          t0 = _mm_max_pd(a, t0);
          t1 = _mm_min_pd(b, t1);
        }
        mask |= _mm_movemask_pd(_mm_cmple_pd(t0, t1)) << h;
        _mm_storeu_pd(entry + h, t0);
      }
#else
      for (int j = 0; j < kRayWidth; ++j) {
        double t0 = 0, t1 = best.t;
        for (int k = 0; k < 3; ++k) {
          const double a = (static_cast<double>(node.bound[near[k]][k][j]) - o[k]) * inv[k];
          const double b =
              (static_cast<double>(node.bound[1 - near[k]][k][j]) - o[k]) * inv[k] * kSlabWiden;
          t0 = a > t0 ? a : t0;
          t1 = b < t1 ? b : t1;
        }
        entry[j] = t0;
        mask |= (t0 <= t1) << j;
      }
#endif
      if (mask) {
        // The children the ray enters, nearest entry first; the others wait on the stack,
        // farthest deepest, and are dropped if a hit comes before them.
        int hit[kRayWidth], m = 0;
        for (int j = 0; j < kRayWidth; ++j) {
          if (!(mask >> j & 1)) continue;
          int at = m++;
          for (; at > 0 && entry[j] < entry[hit[at - 1]]; --at) hit[at] = hit[at - 1];
          hit[at] = j;
        }
        for (int q = m - 1; q > 0; --q) {
          const int j = hit[q];
          prefetch(node.index[j], node.count[j]);
          stack[top++] = {node.index[j], node.count[j], entry[j]};
        }
        e = {node.index[hit[0]], node.count[hit[0]], entry[hit[0]]};
        continue;
      }
    }
    do {
      if (top == 0) return finish();
      e = stack[--top];
    } while (e.t > best.t);
  }
}

namespace {
// The Morton order of point(i), i < n.
template <class Point>
std::vector<std::uint32_t> morton_order(Index n, const Point& point) {
  std::vector<std::uint32_t> order(n);
  for (Index i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  if (n < 2) return order;
  Eigen::Array3d lo = point(0), hi = lo;
  for (Index i = 1; i < n; ++i) {
    const Eigen::Array3d p = point(i);
    lo = lo.min(p);
    hi = hi.max(p);
  }
  const Eigen::Array3d extent = hi - lo;
  const Eigen::Array3d scale = (extent > 0).select(1023.0 / extent, 0.0);
  // 10 bits per axis, interleaved: a 30-bit Morton code.
  auto spread = [](std::uint32_t x) {
    x = (x | (x << 16)) & 0x030000FF;
    x = (x | (x << 8)) & 0x0300F00F;
    x = (x | (x << 4)) & 0x030C30C3;
    return (x | (x << 2)) & 0x09249249;
  };
  std::vector<std::uint32_t> key(n), other(n);
  for (Index i = 0; i < n; ++i) {
    const Eigen::Array3d u = ((point(i) - lo) * scale).min(1023.0);
    key[i] = spread(static_cast<std::uint32_t>(u[0])) |
             (spread(static_cast<std::uint32_t>(u[1])) << 1) |
             (spread(static_cast<std::uint32_t>(u[2])) << 2);
  }
  // Three stable passes of a radix sort, 10 bits each.
  for (int shift = 0; shift < 30; shift += 10) {
    std::vector<Index> start(1025, 0);
    for (Index i = 0; i < n; ++i) ++start[((key[order[i]] >> shift) & 1023) + 1];
    for (int b = 0; b < 1024; ++b) start[b + 1] += start[b];
    for (Index i = 0; i < n; ++i) other[start[(key[order[i]] >> shift) & 1023]++] = order[i];
    order.swap(other);
  }
  return order;
}
}  // namespace

std::vector<std::uint32_t> spatial_order(const Eigen::Ref<const Points3>& points) {
  return morton_order(points.rows(),
                      [&](Index i) { return Eigen::Array3d(points.row(i).transpose().array()); });
}

std::vector<std::uint32_t> spatial_order(const Eigen::Ref<const Points3>& a,
                                         const Eigen::Ref<const Points3>& b) {
  return morton_order(a.rows(), [&](Index i) {
    return Eigen::Array3d(a.row(i).transpose().array() + b.row(i).transpose().array());
  });
}

}  // namespace fgrasp::detail
