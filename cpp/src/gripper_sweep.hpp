#pragma once
// The exact pad sweep behind fgrasp::pad_contacts (docs/algorithms/grippers.md, "The exact
// sweep"): triangles clipped to the prism both pads sweep, in the grasp frame's coordinates.
#include <limits>
#include <vector>

#include "fgrasp/gripper.hpp"
#include "mesh_bvh.hpp"

namespace fgrasp::detail {

/// A polygon corner in the pad frame (coordinates along approach, third and closing axes) with
/// its barycentric coordinates in the triangle it was clipped from.
struct ClipVertex {
  Vec3 local, bary;
};

/// The most corners a triangle keeps through the prism's six planes and the patch plane.
inline constexpr int kMaxClipped = 10;

/// Sutherland-Hodgman: the part of the convex polygon in[0..n) with sign * local[axis] <=
/// sign * bound, written to out (at most n + 1 corners); returns its corner count. Corners made
/// on the plane get local[axis] = bound exactly.
inline int clip_polygon(const ClipVertex* in, int n, int axis, double bound, double sign,
                        ClipVertex* out) {
  int m = 0;
  // Edges (previous, current), so no index wraps around.
  const ClipVertex* prev = &in[n - 1];
  double dp = sign * (prev->local[axis] - bound);
  for (int i = 0; i < n; ++i) {
    const ClipVertex& cur = in[i];
    const double dc = sign * (cur.local[axis] - bound);
    if ((dp <= 0) != (dc <= 0)) {
      const double t = dp / (dp - dc);
      ClipVertex& v = out[m++];
      v.local = prev->local + t * (cur.local - prev->local);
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
  int count;
  Vec3 corners[kMaxClipped];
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
/// below which no triangle can change the result (Bvh::descend prunes with it).
class PadClipper {
 public:
  PadClipper(const PadFrame& frame, const ParallelJawGeometry& gripper, int pad, bool patch,
             const Points3& face_normals);
  void operator()(const FaceCorners& triangle);
  double floor() const { return floor_; }
  /// The direction of increasing height in the mesh's frame.
  Vec3 up() const { return to_local_.row(2).transpose(); }
  PadSweep finish() const;

 private:
  const ParallelJawGeometry& g_;
  const Points3& face_normals_;
  Vec3 origin_;
  Eigen::Matrix3d to_local_;  // rows: approach, third, up
  bool patch_;
  double half_, margin_, tie_, cross_;
  double floor_ = -std::numeric_limits<double>::infinity();
  double best_height_ = -std::numeric_limits<double>::infinity();
  double best_facing_ = std::numeric_limits<double>::infinity();
  PadSweep sweep_;
  std::vector<PatchPolygon>* patches_;  // candidates for the flush patch, this thread's list
};

/// Both pads' sweeps: with the tree (pruned traversals), or over every triangle of `all` (the
/// brute-force reference the tests hold the tree to).
void sweep_pads(const Mesh& mesh, const PadFrame& frame, const ParallelJawGeometry& gripper,
                bool patch, PadSweep sweeps[2]);
void sweep_pads(const std::vector<FaceCorners>& all, const Points3& face_normals,
                const PadFrame& frame, const ParallelJawGeometry& gripper, bool patch,
                PadSweep sweeps[2]);

}  // namespace fgrasp::detail
