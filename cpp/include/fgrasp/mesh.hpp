#pragma once
// Triangle meshes as contact surfaces: loading and repair (CGAL), mass properties, normals,
// area-uniform sampling, closest points, ray casts and straightest-geodesic walks.
// The design notes are docs/algorithms/meshes.md. No CGAL type appears here: the repair is
// compiled once in the core, and users of this header do not pay for CGAL's headers.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fgrasp/types.hpp"

namespace fgrasp {

namespace detail {
class Bvh;
}

using FaceIndex = std::int64_t;
/// One index per row (faces of a batch of surface points).
using FaceIndices = Eigen::Matrix<FaceIndex, Eigen::Dynamic, 1>;
/// One triangle per row: vertex indices, counter-clockwise seen from outside on a closed mesh.
using Triangles = Eigen::Matrix<FaceIndex, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// One polygon of k >= 3 vertex indices per row, as given by a user.
using Polygons = Eigen::Matrix<FaceIndex, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Bools = Eigen::Matrix<bool, Eigen::Dynamic, 1>;

/// How far barycentric coordinates given to a query may be off: each >= -kBarycentricTol and
/// |sum - 1| <= kBarycentricTol. Accepted coordinates are clamped to >= 0 and renormalised.
inline constexpr double kBarycentricTol = 1e-6;

/// Points on the surface: face f and barycentric coordinates (b0, b1, b2) of its vertices
/// (faces(f, 0..2)), and the point sum_i b_i v_i.
struct SurfacePoints {
  FaceIndices faces;    ///< (N)
  Points3 barycentric;  ///< (N, 3)
  Points3 points;       ///< (N, 3)
};

/// The closest surface point of each query point, and its distance.
struct ClosestPoints : SurfacePoints {
  Eigen::VectorXd distances;  ///< (N)
};

/// The first hit of each ray origin + t * direction, t >= 0. Where a ray misses: hit false,
/// t = +inf, face -1, barycentric and point NaN.
struct RayHits : SurfacePoints {
  Bools hit;          ///< (N)
  Eigen::VectorXd t;  ///< (N) in units of |direction|
};

/// The end of each walk, the unit tangent carried to it, the length walked and whether the walk
/// stopped at a border before its full length.
struct WalkEnds : SurfacePoints {
  Points3 directions;      ///< (N, 3) unit, in the plane of the end face
  Eigen::VectorXd walked;  ///< (N) the length actually walked
  Bools stopped;           ///< (N) true where the walk reached a border of an open mesh
};

/// A repaired, validated triangle mesh. Immutable after construction; copies share its data, and
/// every query is safe to call from many threads at once.
///
/// Construction follows one repair policy (docs/algorithms/meshes.md, "Repair"): polygons are
/// triangulated, duplicate vertices merged, degenerate and duplicate faces removed, orientation
/// made consistent and, for a closed mesh, outward. What the repair did is in repairs(); problems
/// it kept (open, non-manifold, self-intersecting, no volume) are in warnings(), each saying what
/// follows from it. Units are untouched. Nothing is ever written to stdout or stderr.
class Mesh {
 public:
  /// A mesh from vertex coordinates (V, 3) and polygons (F, k), k >= 3, of vertex indices.
  /// `source` names the mesh in error messages: with the default "faces" they name the
  /// arguments ("vertices: row 3 ...", "faces: row 7 ..."); otherwise they start with the source
  /// ("mug.obj: vertex 3 ...").
  /// @throws std::invalid_argument for no vertices or faces, non-finite coordinates or beyond
  ///         kMaxMagnitude, face indices out of range, or no face left after the repair.
  Mesh(const Eigen::Ref<const Points3>& vertices, const Eigen::Ref<const Polygons>& faces,
       const std::string& source = "faces");

  /// The same from polygons of any sizes (each >= 3 indices).
  /// @throws std::invalid_argument as above; a polygon with fewer than 3 indices is an error.
  Mesh(const Eigen::Ref<const Points3>& vertices, const std::vector<std::vector<FaceIndex>>& faces,
       const std::string& source);

  /// Reads an OFF, OBJ, PLY or STL file (by its extension, any case) and builds the mesh.
  /// @throws std::invalid_argument naming the path and the problem: cannot open it, unknown
  ///         extension, unreadable or non-numeric content, empty, non-finite coordinates, face
  ///         indices out of range.
  static Mesh load(const std::string& path);

  const Points3& vertices() const;  ///< (V, 3), after the repair
  const Triangles& faces() const;   ///< (F, 3), after the repair
  /// faces_across()(f, i): the face across edge i = (faces(f, i), faces(f, i + 1 mod 3)) of face
  /// f, or -1 where that edge is a border.
  const Triangles& faces_across() const;
  const std::vector<std::string>& warnings() const;  ///< problems kept, with what follows
  const std::vector<std::string>& repairs() const;   ///< what the repair changed
  bool is_closed() const;                            ///< no border edge
  double area() const;
  /// Enclosed volume of a closed mesh (0 if it encloses none), NaN for an open one.
  double volume() const;
  /// The solid's volume centroid at uniform density for a closed mesh that encloses a volume; the
  /// area centroid of the surface otherwise.
  const Vec3& center_of_mass() const;
  double max_radius() const;  ///< largest vertex distance from the centre of mass
  /// Row 0 the minimum, row 1 the maximum of the vertex coordinates.
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> bounds() const;
  const Points3& face_normals() const;  ///< (F, 3) unit, outward on a closed mesh
  /// (V, 3) unit: the normals of the incident faces weighted by their angles at the vertex (the
  /// first incident face's normal where they cancel).
  const Points3& vertex_normals() const;

  /// Normals at surface points: with smooth, the vertex normals interpolated by the barycentric
  /// coordinates and renormalised (the face normal where they cancel); else the face normal.
  /// @throws std::invalid_argument for faces out of range or bad barycentric coordinates.
  Points3 normals_at(const Eigen::Ref<const FaceIndices>& faces,
                     const Eigen::Ref<const Points3>& barycentric, bool smooth = true) const;
  /// One normal as normals_at gives it, unchecked: `face` must be in range and `barycentric`
  /// within the tolerance normals_at accepts (as the core's own queries return them).
  Vec3 normal_at(FaceIndex face, const Vec3& barycentric, bool smooth = true) const;

  /// `count` area-uniform surface points. Sample i is drawn from its own generator seeded by
  /// (seed, i), so the result is the same for any thread count (threads <= 0: OpenMP's default)
  /// and a smaller sample is a prefix of a larger one.
  /// @throws std::invalid_argument if count < 0.
  SurfacePoints sample(Index count, std::uint64_t seed, int threads = 0) const;

  /// The closest surface point to each point (ties: the first face the tree meets, the same for
  /// any thread count).
  /// @throws std::invalid_argument naming "points" for non-finite or too large coordinates.
  ClosestPoints closest(const Eigen::Ref<const Points3>& points, int threads = 0) const;

  /// The first surface hit along each ray origin + t * direction, t >= 0, from either side of a
  /// face (a ray starting on the surface hits it at t = 0; of hits at equal t, the lowest face).
  /// @throws std::invalid_argument naming "origins" or "directions" (zero, non-finite, too large,
  ///         or a count that differs).
  RayHits raycast(const Eigen::Ref<const Points3>& origins,
                  const Eigen::Ref<const Points3>& directions, int threads = 0) const;

  /// Walks each surface point (face, barycentric) along the tangent `direction` (projected onto
  /// the plane of its face) for `length`: the straightest geodesic of the polyhedral surface,
  /// unfolding each next face about the edge it crosses; through a vertex it leaves with equal
  /// angles on both sides (docs/algorithms/meshes.md, "Walking on the surface"). A walk stops at
  /// a border of an open mesh (stopped true, walked < length). Rows with length 0 stay put.
  /// @throws std::invalid_argument for bad faces or barycentric coordinates, non-finite
  ///         directions, directions without a tangent component where length > 0, or negative or
  ///         non-finite lengths; row counts must agree.
  WalkEnds walk(const Eigen::Ref<const FaceIndices>& faces,
                const Eigen::Ref<const Points3>& barycentric,
                const Eigen::Ref<const Points3>& directions,
                const Eigen::Ref<const Eigen::VectorXd>& lengths, int threads = 0) const;

  /// The box tree over the faces (cpp/src/mesh_bvh.hpp), for the core's own queries on the mesh
  /// (gripper pads); its type is private to the core.
  const detail::Bvh& tree() const;

  struct Data;  ///< the arrays, properties and tree (cpp/src/mesh.cpp)

 private:
  explicit Mesh(std::shared_ptr<const Data> data);
  std::shared_ptr<const Data> data_;
};

}  // namespace fgrasp
