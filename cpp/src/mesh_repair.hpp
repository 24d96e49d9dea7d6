#pragma once
// The mesh repair policy (docs/algorithms/meshes.md, "Repair") and file reading, on CGAL. Only
// mesh_repair.cpp and mesh_io.cpp include CGAL; this header keeps its types out.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "fgrasp/mesh.hpp"

namespace fgrasp::detail {

/// Vertices and polygons as read or given, before any repair.
struct Soup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::size_t>> polygons;
};

/// How messages name a mesh: "vertices: row 3" and "faces: row 7" for arrays (source "faces"),
/// "mug.obj: vertex 3" and "mug.obj: face 7" for anything else.
struct Names {
  std::string source = "faces";
  bool arrays() const { return source == "faces"; }
  std::string vertex(std::size_t i) const;
  std::string face(std::size_t i) const;
  /// The mesh as a whole: "faces" or the source.
  const std::string& whole() const { return source; }
};

/// A repaired triangle mesh as arrays, and what the repair did and kept.
struct RepairedMesh {
  Points3 vertices;
  Triangles faces;
  Triangles across;  ///< face across edge i = (faces(f, i), faces(f, i + 1)), or -1 at a border
  bool closed = false;
  std::vector<std::string> warnings, repairs;
};

/// Checks a soup before the repair: at least one vertex and one polygon, finite coordinates
/// within kMaxMagnitude, polygons of >= 3 indices, indices in range.
/// @throws std::invalid_argument naming the first offending vertex or polygon.
void validate_soup(const Soup& soup, const Names& names);

/// Whether a soup already is what CGAL's orient_polygon_soup makes of it, so that step can be
/// skipped: every directed edge used once (an edge has at most two faces, of opposite
/// orientations) and the faces around each vertex one fan.
bool is_oriented_manifold(const std::vector<std::vector<std::size_t>>& polygons,
                          std::size_t point_count);

/// Applies the repair policy to a validated soup.
/// @throws std::invalid_argument if no face is left, or if CGAL reports a failure (its message
///         is kept); never aborts and never writes to stdout or stderr.
RepairedMesh repair(Soup soup, const Names& names);

/// Reads an OFF, OBJ, PLY or STL file into a soup, with CGAL's readers silenced: what they say
/// about a file they cannot read goes into the error message.
/// @throws std::invalid_argument naming the path and the problem.
Soup read_soup(const std::string& path);

}  // namespace fgrasp::detail
