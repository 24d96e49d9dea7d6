#include "fgrasp/gripper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gripper_sweep.hpp"
#include "mesh_bvh.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif
#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace fgrasp {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// First touches closer than this fraction of the opening tie; among them the face that faces
// the pad most wins, so a pad resting on a face is not judged by the edge-on wall beside it.
constexpr double kTieFraction = 1e-9;
// A face whose outward normal has more than this component along the closing direction at the
// first touch is one the pad meets from inside the object.
constexpr double kLeavingTol = 1e-9;
// How far past the open face a triangle must reach, as a fraction of the opening, to cross it.
constexpr double kCrossFraction = 1e-9;
// How far a pose's rotation may be from orthonormal (as fgrasp.io.check_poses).
constexpr double kRigidTol = 1e-6;

int thread_count(int threads) {
#ifdef _OPENMP
  return threads > 0 ? threads : omp_get_max_threads();
#else
  (void)threads;
  return 1;
#endif
}

void check(bool ok, const std::string& name, const std::string& expected, double got) {
  if (!ok)
    throw std::invalid_argument(name + ": expected " + expected + ", got " + std::to_string(got));
}

void check_geometry(const ParallelJawGeometry& g) {
  check(std::isfinite(g.opening) && g.opening > 0, "opening", "a finite value > 0", g.opening);
  check(std::isfinite(g.depth_start) && std::isfinite(g.depth_end) && g.depth_end > g.depth_start,
        "depth", "finite (start, end) with end > start", g.depth_end - g.depth_start);
  check(std::isfinite(g.pad_width) && g.pad_width > 0, "pad_width", "a finite value > 0",
        g.pad_width);
  check(g.approach >= 0 && g.approach <= 2, "approach", "an axis 0, 1 or 2", g.approach);
  check(g.closing >= 0 && g.closing <= 2 && g.closing != g.approach, "closing",
        "an axis 0, 1 or 2 other than approach", g.closing);
  check(std::isfinite(g.squeeze) && g.squeeze >= 0, "squeeze", "a finite value >= 0", g.squeeze);
}

// As fgrasp.io.check_poses: finite, the last row (0, 0, 0, 1), the rotation orthonormal with
// determinant +1, each within kRigidTol.
void check_pose(const double* pose, Index row) {
  bool ok = true;
  for (int k = 0; k < 16; ++k) ok &= std::isfinite(pose[k]);
  const double last[4] = {0, 0, 0, 1};
  for (int k = 0; k < 4; ++k) ok &= std::abs(pose[12 + k] - last[k]) <= kRigidTol;
  if (ok) {
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = pose[4 * i + j];
    ok = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= kRigidTol &&
         std::abs(r.determinant() - 1.0) <= kRigidTol;
  }
  if (!ok)
    throw std::invalid_argument("poses: expected rigid transforms, row " + std::to_string(row) +
                                " is not one (NaN, a last row other than (0, 0, 0, 1), or no "
                                "rotation)");
}

// One list per thread, reused from pose to pose (a pose's two pads take turns).
std::vector<detail::PatchPolygon>& patches() {
  thread_local std::vector<detail::PatchPolygon> list;
  return list;
}
}  // namespace

PadRule pad_rule(const std::string& name) {
  if (name == "flush") return PadRule::flush;
  if (name == "first_touch") return PadRule::first_touch;
  if (name == "center") return PadRule::center;
  throw std::invalid_argument("rule: expected one of 'flush', 'first_touch', 'center', got '" +
                              name + "'");
}

namespace detail {

PadFrame pad_frame(const double* pose, const ParallelJawGeometry& g) {
  PadFrame f;
  const int third = 3 - g.approach - g.closing;
  const int columns[3] = {g.approach, third, g.closing};
  for (int i = 0; i < 3; ++i) {
    f.origin[i] = pose[4 * i + 3];
    for (int j = 0; j < 3; ++j) f.axes(i, j) = pose[4 * i + columns[j]];
  }
  return f;
}

OrientedBox swept_prism(const PadFrame& frame, const ParallelJawGeometry& g) {
  const double mid = 0.5 * (g.depth_start + g.depth_end);
  return {frame.origin + mid * frame.axes.col(0), frame.axes,
          Vec3(0.5 * (g.depth_end - g.depth_start), 0.5 * g.pad_width, 0.5 * g.opening)};
}

PadClipper::PadClipper(const PadFrame& frame, const ParallelJawGeometry& g, int pad, bool patch,
                       const Points3& face_normals, bool stop_on_cross)
    : g_(g),
      face_normals_(face_normals),
      origin_(frame.origin),
      patch_(patch),
      stop_on_cross_(stop_on_cross) {
  const double side = pad == 0 ? 1.0 : -1.0;
  to_local_.row(0) = frame.axes.col(0).transpose();
  to_local_.row(1) = frame.axes.col(1).transpose();
  to_local_.row(2) = side * frame.axes.col(2).transpose();
  half_ = 0.5 * g.opening;
  tie_ = kTieFraction * g.opening;
  cross_ = kCrossFraction * g.opening;
  margin_ = tie_ + (patch ? g.squeeze : 0.0);
  patches_ = &patches();
  patches_->clear();
}

// Inlined into the tree's traversal (Bvh::descend), which calls it for every triangle of a leaf.
[[gnu::always_inline]] inline void PadClipper::operator()(const FaceCorners& tri) {
  const double hw = 0.5 * g_.pad_width;
  // The prism's side planes (axis, bound, sign: keep sign * (x - bound) <= 0).
  const int axis[4] = {0, 0, 1, 1};
  const double bound[4] = {g_.depth_start, g_.depth_end, -hw, hw};
  const double sign[4] = {-1, 1, -1, 1};
  // Heights first: most triangles the tree hands over lie below the floor.
  const Vec3* corner[3] = {&tri.a, &tri.b, &tri.c};
  const auto& m = to_local_;
  double d[3][3], h[3];
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) d[k][i] = (*corner[k])[i] - origin_[i];
    h[k] = d[k][0] * m(2, 0) + d[k][1] * m(2, 1) + d[k][2] * m(2, 2);
  }
  const double h_lo = std::min({h[0], h[1], h[2]}), h_hi = std::max({h[0], h[1], h[2]});
  if (h_hi < floor_ || h_lo > half_) return;
  ClipVertex a[kMaxClipped], b[kMaxClipped];
  // Outcodes: bit p where a corner lies outside side plane p.
#ifdef __SSE2__
  // Both coordinates against both bounds in two compares: low bounds give bits 0 (approach) and
  // 1 (third), high bounds bits 2 and 3; the planes are numbered low approach, high approach,
  // low third, high third.
  const __m128d low = _mm_set_pd(bound[2], bound[0]), high = _mm_set_pd(bound[3], bound[1]);
  auto outcode = [&](const Vec3& x) {
    const __m128d v = _mm_loadu_pd(x.data());
    const unsigned below = unsigned(_mm_movemask_pd(_mm_cmplt_pd(v, low)));
    const unsigned above = unsigned(_mm_movemask_pd(_mm_cmpgt_pd(v, high)));
    return (below & 1u) | (above & 1u) << 1 | (below & 2u) << 1 | (above & 2u) << 2;
  };
#else
  auto outcode = [&](const Vec3& x) {
    return unsigned(x[0] < bound[0]) | unsigned(x[0] > bound[1]) << 1 |
           unsigned(x[1] < bound[2]) << 2 | unsigned(x[1] > bound[3]) << 3;
  };
#endif
  unsigned any = 0, all = 0xf;
  for (int k = 0; k < 3; ++k) {
    a[k].local = {d[k][0] * m(0, 0) + d[k][1] * m(0, 1) + d[k][2] * m(0, 2),
                  d[k][0] * m(1, 0) + d[k][1] * m(1, 1) + d[k][2] * m(1, 2), h[k]};
    a[k].bary = Vec3::Unit(k);
    const unsigned code = outcode(a[k].local);
    any |= code;
    all &= code;
  }
  if (all) return;  // every corner outside one side plane
  int n = 3;
  ClipVertex *poly = a, *spare = b;
  auto clip = [&](int axis, double bound, double sign) {
    n = clip_polygon(poly, n, axis, bound, sign, spare);
    std::swap(poly, spare);
  };
  double lo = h_lo, hi = h_hi;
  if (any) {
    // Only the planes some corner lies outside of: what the others would cut off is at most
    // rounding, since clipping makes convex combinations of the corners. The floor first (for
    // the prism's far end where it is lower): what lies below it cannot matter, and cutting it
    // off early leaves less to clip. It stays below the open face, so a triangle crossing that
    // is still seen to. A triangle inside the pad's column skips it: only the side planes gain
    // from it, and the patch is cut at its own limit in finish().
    const double cut = std::min(std::max(floor_, -half_), half_ - 2 * cross_);
    if (h_lo < cut) {
      clip(2, cut, -1.0);
      // What is left above the floor may lie wholly outside a side plane, or inside more of
      // them: clipping to a plane every corner is inside of changes nothing.
      any = 0;
      all = 0xf;
      for (int k = 0; k < n; ++k) {
        const unsigned code = outcode(poly[k].local);
        any |= code;
        all &= code;
      }
      if (all) return;  // also where nothing is left (n = 0)
    }
    for (int p = 0; p < 4 && n > 0; ++p)
      if (any >> p & 1u) clip(axis[p], bound[p], sign[p]);
    if (n == 0) return;
    lo = kInf;
    hi = -kInf;
    for (int k = 0; k < n; ++k) {
      lo = std::min(lo, poly[k].local[2]);
      hi = std::max(hi, poly[k].local[2]);
    }
  }
  // Within the pad's column, a triangle reaching both sides of its open face crosses it.
  sweep_.crossed |= hi > half_ + cross_ && lo < half_ - cross_;
  if (stop_on_cross_ && sweep_.crossed) {
    floor_ = kInf;
    return;
  }
  if (hi > half_) {
    clip(2, half_, 1.0);
    if (n == 0) return;
  }
  const double facing = -face_normals_.row(tri.face).dot(up());  // < 0: the face faces the pad
  // The first highest corner, by selects rather than branches.
  int top = 0;
  double height = poly[0].local[2];
  for (int k = 1; k < n; ++k) {
    const bool higher = poly[k].local[2] > height;
    top = higher ? k : top;
    height = higher ? poly[k].local[2] : height;
  }
  sweep_.gap = std::min(sweep_.gap, half_ - height);
  const bool better =
      height > best_height_ + tie_ || (height >= best_height_ - tie_ && facing < best_facing_);
  if (better) {
    best_height_ = std::max(best_height_, height);
    best_facing_ = facing;
    sweep_.face = tri.face;
    sweep_.bary = poly[top].bary;
    sweep_.point = sweep_.bary[0] * tri.a + sweep_.bary[1] * tri.b + sweep_.bary[2] * tri.c;
    sweep_.facing = facing;
  }
  best_height_ = std::max(best_height_, height);
  floor_ = best_height_ - margin_;
  if (patch_ && facing < 0 && height >= floor_) {
    detail::PatchPolygon& q = patches_->emplace_back();
    q.count = n;
    for (int k = 0; k < n; ++k) q.corners[k].local = poly[k].local;
  }
}

PadSweep PadClipper::finish() const {
  PadSweep s = sweep_;
  if (!patch_ || !(s.gap < kInf)) return s;
  // The patch: what faces the pad within `squeeze` of its first touch (height >= limit).
  const double limit = half_ - s.gap - g_.squeeze;
  double area = 0;
  Vec3 moment = Vec3::Zero();
  for (const PatchPolygon& q : *patches_) {
    LocalVertex clipped[kMaxClipped];
    const LocalVertex* out = q.corners;
    int n = q.count;
    bool above = true;
    for (int k = 0; k < n; ++k) above &= out[k].local[2] >= limit;
    if (!above) {
      n = clip_polygon(q.corners, q.count, 2, limit, -1.0, clipped);
      out = clipped;
    }
    // A fan over the convex polygon, each triangle weighted by its area on the pad plane.
    for (int k = 1; k + 1 < n; ++k) {
      const Vec3 e1 = out[k].local - out[0].local, e2 = out[k + 1].local - out[0].local;
      const double w = 0.5 * std::abs(e1[0] * e2[1] - e1[1] * e2[0]);
      area += w;
      moment += (w / 3.0) * (out[0].local + out[k].local + out[k + 1].local);
    }
  }
  s.patch_area = area;
  if (area > 0) s.patch_centroid = origin_ + to_local_.transpose() * (moment / area);
  return s;
}

bool pad_allows_grasp(const PadSweep& s) {
  return s.gap < kInf && !s.crossed && s.facing <= kLeavingTol;
}

void sweep_pads(const Mesh& mesh, const PadFrame& frame, const ParallelJawGeometry& g, bool patch,
                PadSweep sweeps[2], bool stop_when_invalid) {
  const OrientedBox prism = swept_prism(frame, g);
  for (int pad = 0; pad < 2; ++pad) {
    PadClipper clipper(frame, g, pad, patch, mesh.face_normals(), stop_when_invalid);
    mesh.tree().descend(prism, pad == 0 ? 1.0 : -1.0, clipper);  // up = clipper.up()
    sweeps[pad] = clipper.finish();
    if (stop_when_invalid && !pad_allows_grasp(sweeps[pad])) break;
  }
}

void sweep_pads(const std::vector<FaceCorners>& all, const Points3& face_normals,
                const PadFrame& frame, const ParallelJawGeometry& g, bool patch,
                PadSweep sweeps[2]) {
  for (int pad = 0; pad < 2; ++pad) {
    PadClipper clipper(frame, g, pad, patch, face_normals);
    for (const FaceCorners& tri : all) clipper(tri);
    sweeps[pad] = clipper.finish();
  }
}

}  // namespace detail

PadContacts pad_contacts(const Mesh& mesh, const Eigen::Ref<const Poses>& poses,
                         const ParallelJawGeometry& g, PadRule rule, int threads) {
  check_geometry(g);
  const Index n = poses.rows();
  for (Index i = 0; i < n; ++i) check_pose(poses.row(i).data(), i);
  PadContacts out;
  out.contacts.setConstant(2 * n, 3, kNaN);
  out.normals.setConstant(2 * n, 3, kNaN);
  out.surface_normals.setConstant(2 * n, 3, kNaN);
  out.valid.setConstant(n, false);
  out.width.setConstant(n, kNaN);
  out.touch_faces.setConstant(2 * n, -1);
  out.touch_barycentric.setConstant(2 * n, 3, kNaN);
  const detail::Bvh& tree = mesh.tree();
  const Points3& vertices = mesh.vertices();
  const Triangles& faces = mesh.faces();
  const double half = 0.5 * g.opening, mid = 0.5 * (g.depth_start + g.depth_end);
  [[maybe_unused]] const int t = thread_count(threads);
#pragma omp parallel num_threads(t)
  {
#pragma omp for schedule(dynamic, 64)
    for (Index i = 0; i < n; ++i) {
      const detail::PadFrame frame = detail::pad_frame(poses.row(i).data(), g);
      detail::PadSweep sweep[2];
      detail::sweep_pads(mesh, frame, g, rule == PadRule::flush, sweep, true);
      bool valid = true;
      for (const detail::PadSweep& s : sweep) valid &= detail::pad_allows_grasp(s);
      const double width = g.opening - sweep[0].gap - sweep[1].gap;
      valid &= width >= 0;  // the two first touches do not pass each other
      Vec3 point[2], normal[2];
      FaceIndex face[2];
      Vec3 bary[2];
      for (int pad = 0; pad < 2 && valid; ++pad) {
        const double side = pad == 0 ? 1.0 : -1.0;
        const Vec3 direction = -side * frame.axes.col(2);
        face[pad] = sweep[pad].face;
        bary[pad] = sweep[pad].bary;
        point[pad] = sweep[pad].point;
        normal[pad] = direction;  // flush: the pad pushes along its closing direction
        if (rule == PadRule::flush && sweep[pad].patch_area > 0)
          point[pad] = sweep[pad].patch_centroid;
        if (rule == PadRule::center) {
          const detail::Ray ray(
              frame.origin + mid * frame.axes.col(0) + side * half * frame.axes.col(2), direction);
          const detail::Bvh::Hit h = tree.first_hit(ray);
          valid &= h.face >= 0 && h.t <= g.opening;
          if (!valid) break;
          face[pad] = h.face;
          bary[pad] = h.bary;
          point[pad] = Vec3::Zero();
          for (int k = 0; k < 3; ++k)
            point[pad] += h.bary[k] * vertices.row(faces(h.face, k)).transpose();
        }
      }
      if (!valid) continue;
      out.valid[i] = true;
      out.width[i] = width;
      for (int pad = 0; pad < 2; ++pad) {
        const Index row = 2 * i + pad;
        out.contacts.row(row) = point[pad].transpose();
        out.normals.row(row) = normal[pad].transpose();
        out.touch_faces[row] = sweep[pad].face;
        out.touch_barycentric.row(row) = sweep[pad].bary.transpose();
        // The smooth normal at the contact, inward.
        const Vec3 smooth = -mesh.normal_at(face[pad], bary[pad], true);
        out.surface_normals.row(row) = smooth.transpose();
        if (rule != PadRule::flush) out.normals.row(row) = smooth.transpose();
      }
    }
  }
  return out;
}

}  // namespace fgrasp
