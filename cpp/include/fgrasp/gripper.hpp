#pragma once
// Parallel-jaw grippers: where two rigid rectangular pads closing on a mesh touch it, computed
// exactly (each pad's swept prism clipped against the triangles), for batches of grasp frames.
// The pad model, the contact rules and the validity rules are docs/algorithms/grippers.md.
#include <string>

#include "fgrasp/mesh.hpp"

namespace fgrasp {

/// A parallel-jaw gripper in its grasp frame: the fingers close along frame axis `closing`, the
/// hand approaches along `approach`; each pad is the rectangle approach in [depth_start,
/// depth_end] x third axis in [-pad_width / 2, pad_width / 2], open at closing = +-opening / 2.
struct ParallelJawGeometry {
  double opening = 0;
  double depth_start = 0, depth_end = 0;
  double pad_width = 0;
  int approach = 2, closing = 0;
  double squeeze = 0.001;  ///< depth of the flush patch past the first touch
};

/// How a pad's contact is taken (docs/algorithms/grippers.md, "Contact rules").
enum class PadRule { flush, first_touch, center };

/// The rule named "flush", "first_touch" or "center".
/// @throws std::invalid_argument naming "rule" for any other name.
PadRule pad_rule(const std::string& name);

/// One 4x4 homogeneous grasp frame per row, row-major (row i = pose(i, 0..3, 0..3)).
using Poses = Eigen::Matrix<double, Eigen::Dynamic, 16, Eigen::RowMajor>;

/// Per grasp i and pad p (p = 0 the pad on the +closing side), row 2 i + p of the point arrays.
/// Where a grasp is invalid its points and normals are NaN, its faces -1 and its width NaN.
struct PadContacts {
  Points3 contacts;         ///< (2N, 3)
  Points3 normals;          ///< (2N, 3) inward unit contact normals
  Points3 surface_normals;  ///< (2N, 3) the surface's inward smooth normal at the contact
  Bools valid;              ///< (N)
  Eigen::VectorXd width;    ///< (N) the object's extent between the pads along the closing axis
  /// (2N) the first touch of each pad: face and barycentric coordinates (rule first_touch's
  /// contact; flush's surface normal is taken there).
  FaceIndices touch_faces;
  Points3 touch_barycentric;  ///< (2N, 3)
};

/// Closes the pads of `gripper` on `mesh` for every grasp frame (in the mesh's frame): each pad's
/// first touch, flush patch and contact by `rule`, and the validity of each grasp
/// (docs/algorithms/grippers.md). The same result for any thread count (threads <= 0: OpenMP's
/// default).
/// @throws std::invalid_argument naming the field of the geometry ("opening", "depth",
///         "pad_width", "approach", "closing", "squeeze") or "poses" (non-finite entries).
PadContacts pad_contacts(const Mesh& mesh, const Eigen::Ref<const Poses>& poses,
                         const ParallelJawGeometry& gripper, PadRule rule, int threads = 0);

}  // namespace fgrasp
