#pragma once
// The exact pad sweep behind fgrasp::pad_contacts (docs/algorithms/grippers.md, "The exact
// sweep"): triangles clipped to the prism both pads sweep, in the grasp frame's coordinates.
#include <limits>
#include <type_traits>
#include <vector>

#include "fgrasp/gripper.hpp"
#include "mesh_bvh.hpp"

namespace fgrasp::detail {

/// A polygon corner in the pad frame (coordinates along approach, third and closing axes) with
/// its barycentric coordinates in the triangle it was clipped from.
struct ClipVertex {
  Vec3 local, bary;
};

/// A polygon corner in the pad frame alone (what the flush patch keeps).
struct LocalVertex {
  Vec3 local;
};

/// The most corners a triangle keeps through the prism's six planes and the patch plane.
inline constexpr int kMaxClipped = 10;

/// Sutherland-Hodgman: the part of the convex polygon in[0..n) with sign * local[axis] <=
/// sign * bound, written to out (at most n + 1 corners); returns its corner count. Corners made
/// on the plane get local[axis] = bound exactly. Vertex is ClipVertex or LocalVertex.
template <class Vertex>
inline int clip_polygon(const Vertex* in, int n, int axis, double bound, double sign, Vertex* out) {
  int m = 0;
  // Edges (previous, current), so no index wraps around.
  const Vertex* prev = &in[n - 1];
  double dp = sign * (prev->local[axis] - bound);
  for (int i = 0; i < n; ++i) {
    const Vertex& cur = in[i];
    const double dc = sign * (cur.local[axis] - bound);
    if ((dp <= 0) != (dc <= 0)) {
      const double t = dp / (dp - dc);
      Vertex& v = out[m++];
      v.local = prev->local + t * (cur.local - prev->local);
      if constexpr (std::is_same_v<Vertex, ClipVertex>)
        v.bary = prev->bary + t * (cur.bary - prev->bary);
      v.local[axis] = bound;
    }
    if (dc <= 0) out[m++] = cur;
    prev = &cur;
    dp = dc;
  }
  return m;
}

/// The grasp frame split into its axes: local = (axes^T (x - origin)), axes columns (approach,
/// third, closing).
struct PadFrame {
  Vec3 origin;
  Eigen::Matrix3d axes;
};
PadFrame pad_frame(const double* pose, const ParallelJawGeometry& gripper);

/// The prism both pads sweep: approach in [depth_start, depth_end], third in +-pad_width / 2,
/// closing in +-opening / 2.
OrientedBox swept_prism(const PadFrame& frame, const ParallelJawGeometry& gripper);

/// A clipped polygon that may belong to a pad's flush patch, in the pad's coordinates.
struct PatchPolygon {
  PatchPolygon() {}  // uninitialised: PadClipper writes the corners it keeps, no zeroing first
  int count;
  LocalVertex corners[kMaxClipped];
};

/// What one pad finds as it closes.
struct PadSweep {
  double gap = std::numeric_limits<double>::infinity();  ///< closing distance to the first touch
  FaceIndex face = -1;                                   ///< first touch: face, barycentric
  Vec3 bary = Vec3::Zero();
  Vec3 point = Vec3::Zero();  ///< first touch, in the mesh's frame
  double facing = 0;          ///< outward face normal . closing direction at the first touch
  bool crossed = false;       ///< a triangle crosses the pad's open face
  double patch_area = 0;      ///< flush patch: area projected onto the pad plane
  Vec3 patch_centroid = Vec3::Zero();  ///< its centroid, in the mesh's frame
};

/// One pad's sweep over triangles given in any order (call it on each, then finish()). Pad 0
/// closes along -closing, pad 1 along +closing; in the pad's coordinates (s, w, h), h = +-u is
/// the height towards the pad, so its gap to a point is opening / 2 - h. floor() is the height
/// below which no triangle can change the result (Bvh::descend prunes with it). With
/// stop_on_cross, the first triangle that crosses the pad's open face ends the sweep (floor()
/// becomes +inf): the grasp is invalid whatever else the pad meets, so the rest of the result
/// is left as it stands.
class PadClipper {
 public:
  PadClipper(const PadFrame& frame, const ParallelJawGeometry& gripper, int pad, bool patch,
             const Points3& face_normals, bool stop_on_cross = false);
  void operator()(const FaceCorners& triangle);
  double floor() const { return floor_; }
  /// The direction of increasing height in the mesh's frame.
  Vec3 up() const { return to_local_.row(2).transpose(); }
  PadSweep finish() const;

 private:
  const ParallelJawGeometry& g_;
  const Points3& face_normals_;
  Vec3 origin_;
  // Rows: approach, third, up; row-major, so each row is a contiguous vector.
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> to_local_;
  bool patch_, stop_on_cross_;
  double half_, margin_, tie_, cross_;
  double floor_ = -std::numeric_limits<double>::infinity();
  double best_height_ = -std::numeric_limits<double>::infinity();
  double best_facing_ = std::numeric_limits<double>::infinity();
  PadSweep sweep_;
  std::vector<PatchPolygon>* patches_;  // candidates for the flush patch, this thread's list
};

/// Whether a pad's sweep allows a grasp: it touches, nothing crosses its open face, and it does
/// not meet the object from inside (docs/algorithms/grippers.md, "Validity").
bool pad_allows_grasp(const PadSweep& sweep);

/// Both pads' sweeps: with the tree (pruned traversals), or over every triangle of `all` (the
/// brute-force reference the tests hold the tree to). With stop_when_invalid (the tree only),
/// a pad stops at the first crossing triangle and pad 1 is not swept where pad 0 does not allow
/// the grasp (its sweep is left empty): what is kept is exactly what decides validity and, for
/// a valid grasp, the whole result.
void sweep_pads(const Mesh& mesh, const PadFrame& frame, const ParallelJawGeometry& gripper,
                bool patch, PadSweep sweeps[2], bool stop_when_invalid = false);
void sweep_pads(const std::vector<FaceCorners>& all, const Points3& face_normals,
                const PadFrame& frame, const ParallelJawGeometry& gripper, bool patch,
                PadSweep sweeps[2]);

}  // namespace fgrasp::detail
