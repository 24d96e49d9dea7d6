#include "mesh_walk.hpp"

#include <algorithm>
#include <cmath>

namespace fgrasp::detail {

namespace {
// A barycentric coordinate this small at an edge crossing means the walk is at a vertex.
constexpr double kVertexTol = 1e-12;
// Leaving a vertex, the direction keeps this angle (radians) from the corner's edges, so the
// next step enters the face instead of running along its edge.
constexpr double kAngleMargin = 1e-9;
// The least component across the edge a walk leaves by: a direction that rounding turned back
// along the edge still enters the next face.
constexpr double kMinCrossing = 1e-12;
// A vertex with more faces than this around it is treated as a border.
constexpr int kMaxValence = 1 << 16;

class Walker {
 public:
  explicit Walker(const SurfaceView& s) : s_(s) {}

  Vec3 point(FaceIndex f, int k) const { return s_.vertices.row(s_.faces(f, k)).transpose(); }
  const Vec3 normal(FaceIndex f) const { return s_.normals.row(f).transpose(); }

  int local(FaceIndex f, FaceIndex vertex) const {
    return s_.faces(f, 0) == vertex ? 0 : s_.faces(f, 1) == vertex ? 1 : 2;
  }

  /// The angle of face f at its corner k.
  double corner(FaceIndex f, int k) const {
    const Vec3 p = point(f, k);
    const Vec3 a = point(f, (k + 1) % 3) - p, b = point(f, (k + 2) % 3) - p;
    return std::atan2(a.cross(b).norm(), a.dot(b));
  }

  /// Unit vector along the first edge of corner k (towards vertex k + 1).
  Vec3 first_edge(FaceIndex f, int k) const {
    return (point(f, (k + 1) % 3) - point(f, k)).normalized();
  }

  /// The direction at angle phi from the corner's first edge, turning towards its second (the
  /// counter-clockwise sense about the face normal).
  Vec3 at_angle(FaceIndex f, int k, double phi) const {
    const Vec3 e = first_edge(f, k);
    return std::cos(phi) * e + std::sin(phi) * normal(f).cross(e);
  }

  /// The signed angle of a direction in the plane of f from the first edge of corner k.
  double angle_of(FaceIndex f, int k, const Vec3& d) const {
    const Vec3 e = first_edge(f, k);
    return std::atan2(normal(f).dot(e.cross(d)), e.dot(d));
  }

  /// The barycentric velocity of a direction in the plane of face f: db with sum 0 and
  /// sum_i db_i p_i = d.
  Vec3 velocity(FaceIndex f, const Vec3& d) const {
    const Vec3 p0 = point(f, 0);
    const Vec3 e1 = point(f, 1) - p0, e2 = point(f, 2) - p0;
    const double g11 = e1.dot(e1), g12 = e1.dot(e2), g22 = e2.dot(e2);
    const double r1 = e1.dot(d), r2 = e2.dot(d);
    const double det = g11 * g22 - g12 * g12;
    const double b1 = (g22 * r1 - g12 * r2) / det, b2 = (g11 * r2 - g12 * r1) / det;
    return {-b1 - b2, b1, b2};
  }

  /// The total angle of the faces around the vertex at corner k of f, or a negative value if the
  /// vertex is on a border.
  double total_angle(FaceIndex f, int k) const {
    const FaceIndex vertex = s_.faces(f, k);
    double sum = 0;
    FaceIndex h = f;
    int kh = k;
    for (int n = 0; n < kMaxValence; ++n) {
      sum += corner(h, kh);
      h = s_.across(h, (kh + 2) % 3);
      if (h < 0) return -1;
      kh = local(h, vertex);
      if (h == f) return sum;
    }
    return -1;
  }

  /// Turns around the vertex at corner k of f by the angle phi from the corner's first edge
  /// (counter-clockwise for phi > 0) and sets the face, corner and direction found there. False,
  /// changing nothing, if the turn runs into a border.
  bool turn(FaceIndex& face, int& corner_index, double phi, Vec3& direction) const {
    FaceIndex f = face;
    int k = corner_index;
    const FaceIndex vertex = s_.faces(f, k);
    // A turn within the margin of the corner's edges stays in the corner (a walk along a border
    // edge must not fall off the mesh by a rounding error).
    for (int n = 0; phi > corner(f, k) + kAngleMargin; ++n) {
      phi -= corner(f, k);
      f = s_.across(f, (k + 2) % 3);  // across the corner's second edge
      if (f < 0 || n > kMaxValence) return false;
      k = local(f, vertex);
    }
    for (int n = 0; phi < -kAngleMargin; ++n) {
      f = s_.across(f, k);  // across the corner's first edge
      if (f < 0 || n > kMaxValence) return false;
      k = local(f, vertex);
      phi += corner(f, k);
    }
    const double c = corner(f, k);
    phi = c > 2 * kAngleMargin ? std::clamp(phi, kAngleMargin, c - kAngleMargin) : 0.5 * c;
    direction = at_angle(f, k, phi);
    face = f;
    corner_index = k;
    return true;
  }

  /// Crosses edge j = (vertex j, vertex j + 1) of f, which the walk leaves by (i = j + 2 is the
  /// vertex opposite): the next face is unfolded about the edge, so the direction keeps its
  /// angle to it. False at a border.
  bool cross(FaceIndex& f, Vec3& b, Vec3& d, int i) const {
    const int j = (i + 1) % 3, l = (i + 2) % 3;
    const FaceIndex g = s_.across(f, j);
    if (g < 0) return false;
    const Vec3 pa = point(f, j), pb = point(f, l);
    const Vec3 e = (pb - pa).normalized();
    const Vec3 w = pa - point(f, i);
    const Vec3 out = (w - w.dot(e) * e).normalized();  // in f's plane, away from f
    const int ga = local(g, s_.faces(f, j)), gb = local(g, s_.faces(f, l));
    const Vec3 v = point(g, 3 - ga - gb) - pa;
    const Vec3 in = (v - v.dot(e) * e).normalized();  // in g's plane, into g
    d = (d.dot(e) * e + std::max(d.dot(out), kMinCrossing) * in).normalized();
    Vec3 bg = Vec3::Zero();
    bg[ga] = b[j];
    bg[gb] = b[l];
    b = bg;
    f = g;
    return true;
  }

 private:
  const SurfaceView& s_;
};

void clean(Vec3& b) {
  b = b.cwiseMax(0.0);
  b /= b.sum();
}
}  // namespace

WalkEnd walk_one(const SurfaceView& surface, FaceIndex face, const Vec3& bary,
                 const Vec3& direction, double length) {
  const Walker w(surface);
  FaceIndex f = face;
  Vec3 b = bary;
  const Vec3 n = w.normal(f);
  Vec3 d = direction - direction.dot(n) * n;
  if (d.squaredNorm() > 0) d.normalize();
  if (length == 0) return {f, b, d, 0.0, false};
  double walked = 0;
  for (long step = 0; step < kMaxWalkFaces; ++step) {
    const Vec3 db = w.velocity(f, d);
    double t_exit = std::numeric_limits<double>::infinity();
    int i = -1;
    for (int k = 0; k < 3; ++k) {
      if (db[k] >= 0) continue;
      const double t = std::max(0.0, b[k]) / -db[k];
      if (t < t_exit) {
        t_exit = t;
        i = k;
      }
    }
    if (i < 0 || t_exit >= length - walked) {
      b += (length - walked) * db;
      clean(b);
      return {f, b, d, length, false};
    }
    b += t_exit * db;
    b[i] = 0;
    clean(b);
    walked += t_exit;
    const int j = (i + 1) % 3, l = (i + 2) % 3;
    if (b[j] > kVertexTol && b[l] > kVertexTol) {
      if (!w.cross(f, b, d, i)) return {f, b, d, walked, true};
      continue;
    }
    // At a vertex. Where the walk starts there, the direction's own angle picks the face it
    // enters; further on, it leaves with equal angles on both sides (Polthier and Schmies).
    int k = b[j] > kVertexTol ? j : l;
    b = Vec3::Unit(k);
    double phi;
    if (walked == 0) {
      phi = w.angle_of(f, k, d);
    } else {
      const double total = w.total_angle(f, k);
      if (total < 0) return {f, b, d, walked, true};
      phi = std::clamp(w.angle_of(f, k, -d), 0.0, w.corner(f, k)) + 0.5 * total;
    }
    if (!w.turn(f, k, phi, d)) return {f, b, d, walked, true};
    b = Vec3::Unit(k);
  }
  return {f, b, d, walked, false};
}

}  // namespace fgrasp::detail
