#pragma once
// Straightest-geodesic walks on a triangle mesh in barycentric coordinates (Polthier and
// Schmies, "Straightest geodesics on polyhedral surfaces", 1998; geometry-central's
// traceGeodesic is the same design). docs/algorithms/meshes.md gives the rules.
#include "fgrasp/mesh.hpp"

namespace fgrasp::detail {

/// The arrays a walk reads: consistently oriented triangles, their neighbours across each edge
/// (-1 at a border) and their unit normals.
struct SurfaceView {
  const Points3& vertices;
  const Triangles& faces;
  const Triangles& across;
  const Points3& normals;
};

struct WalkEnd {
  FaceIndex face;
  Vec3 bary;
  Vec3 direction;  ///< unit, in the plane of `face`
  double walked;
  bool stopped;  ///< reached a border (an edge or a vertex of one) before the full length
};

/// Faces a walk may cross before it gives up (walked < length, stopped false): far beyond any
/// contact step, it only bounds a walk asked to wind around an object millions of times.
inline constexpr long kMaxWalkFaces = 10'000'000;

/// One walk from (face, bary) along `direction` for `length`. The inputs are assumed valid:
/// bary within the face (>= 0, summing to 1), the direction with a component in the face's plane
/// unless length is 0, length finite and >= 0.
WalkEnd walk_one(const SurfaceView& surface, FaceIndex face, const Vec3& bary,
                 const Vec3& direction, double length);

}  // namespace fgrasp::detail
