// The repair policy of fgrasp meshes, in the order docs/algorithms/meshes.md gives it. CGAL does
// the topology (soup repair, orientation, triangulation, degeneracies, self-intersections); this
// file counts what each step changed and turns it into repairs and warnings.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/exceptions.h>

#include <algorithm>
#include <boost/iterator/function_output_iterator.hpp>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fgrasp/tolerance.hpp"
#include "mesh_repair.hpp"

namespace fgrasp::detail {

namespace {
namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using FaceHandle = SurfaceMesh::Face_index;
using Polygon = std::vector<std::size_t>;

std::string counted(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// An output iterator that only counts what is written to it.
auto counter(std::size_t& n) {
  return boost::make_function_output_iterator([&n](const auto&) { ++n; });
}

// orient_polygon_soup copies its visitor, so the counts live outside it.
struct OrientationCounts {
  std::size_t non_manifold_edges = 0, non_manifold_vertices = 0, duplicated = 0;
  std::vector<bool> reversed;  // a polygon may be reversed more than once while propagating
};
struct OrientationVisitor : PMP::Default_orientation_visitor {
  OrientationCounts* counts;
  explicit OrientationVisitor(OrientationCounts* c) : counts(c) {}
  void non_manifold_edge(std::size_t, std::size_t, std::size_t) { ++counts->non_manifold_edges; }
  void non_manifold_vertex(std::size_t, std::size_t) { ++counts->non_manifold_vertices; }
  void duplicated_vertex(std::size_t, std::size_t) { ++counts->duplicated; }
  void polygon_orientation_reversed(std::size_t p) { counts->reversed[p] = !counts->reversed[p]; }
};

std::array<SurfaceMesh::Halfedge_index, 3> halfedges_of(FaceHandle f, const SurfaceMesh& mesh) {
  const auto h = mesh.halfedge(f);
  return {h, mesh.next(h), mesh.next(mesh.next(h))};
}

std::array<std::size_t, 3> vertices_of(FaceHandle f, const SurfaceMesh& mesh) {
  const auto h = halfedges_of(f, mesh);
  return {mesh.target(h[0]).idx(), mesh.target(h[1]).idx(), mesh.target(h[2]).idx()};
}

Vec3 vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

// Steps 2-5 (docs/algorithms/meshes.md, "Repair") on the soup: exact duplicate points merged,
// polygons that collapse to fewer than three distinct vertices removed, duplicate polygons (either
// orientation) removed, pinched polygons split and unreferenced points dropped (CGAL's
// repair_polygon_soup).
void repair_soup(std::vector<Point>& points, std::vector<Polygon>& polygons,
                 std::vector<std::string>& repairs) {
  const std::size_t merged = PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
  if (merged)
    repairs.push_back("merged " + counted(merged, "duplicate vertex", "duplicate vertices"));
  std::size_t degenerate = 0;
  std::vector<Polygon> kept;
  kept.reserve(polygons.size());
  for (Polygon& p : polygons) {
    Polygon q;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p[i] != p[(i + 1) % p.size()]) q.push_back(p[i]);
    if (q.size() >= 3) kept.push_back(std::move(q));
    else ++degenerate;
  }
  polygons.swap(kept);
  if (degenerate)
    repairs.push_back("removed " +
                      counted(degenerate, "degenerate polygon", "degenerate polygons") +
                      " (fewer than 3 distinct vertices)");
  const std::size_t duplicates = PMP::merge_duplicate_polygons_in_polygon_soup(points, polygons);
  if (duplicates)
    repairs.push_back("removed " + counted(duplicates, "duplicate face", "duplicate faces"));
  const std::size_t points_before = points.size(), polygons_before = polygons.size();
  PMP::repair_polygon_soup(points, polygons);
  if (polygons.size() > polygons_before)
    repairs.push_back("split " + counted(polygons.size() - polygons_before, "pinched polygon",
                                         "pinched polygons"));
  if (points.size() < points_before)
    repairs.push_back("removed " + counted(points_before - points.size(), "unreferenced vertex",
                                           "unreferenced vertices"));
}

// Step 6: one consistent orientation per component; non-manifold vertices and edges are cut apart
// by duplicating their points.
void orient_soup(std::vector<Point>& points, std::vector<Polygon>& polygons,
                 std::vector<std::string>& repairs, std::vector<std::string>& warnings) {
  if (is_oriented_manifold(polygons, points.size())) return;  // most meshes: nothing to do
  OrientationCounts counts;
  counts.reversed.assign(polygons.size(), false);
  PMP::orient_polygon_soup(points, polygons,
                           CGAL::parameters::visitor(OrientationVisitor(&counts)));
  std::size_t reversed = 0;
  for (bool r : counts.reversed) reversed += r;
  if (reversed)
    repairs.push_back("reoriented " + counted(reversed, "face", "faces") +
                      " for a consistent orientation");
  if (counts.duplicated) {
    std::string what;
    if (counts.non_manifold_edges)
      what = counted(counts.non_manifold_edges, "edge", "edges") + " shared by more than two faces";
    if (counts.non_manifold_vertices)
      what += (what.empty() ? "" : " and ") +
              counted(counts.non_manifold_vertices, "vertex", "vertices") +
              " where faces meet only at the vertex";
    if (what.empty()) what = "an orientation that cannot be made consistent (a Moebius band)";
    warnings.push_back("non-manifold: " + what + "; " +
                       counted(counts.duplicated, "vertex was", "vertices were") +
                       " duplicated to cut the surface apart there, so it has borders there");
  }
}

// Step 8: polygons become triangles (CGAL's constrained triangulation in the polygon's plane; a
// fan where that fails, e.g. for a polygon far from planar).
void triangulate(SurfaceMesh& mesh, std::vector<std::string>& repairs,
                 std::vector<std::string>& warnings) {
  std::size_t polygons = 0;
  for (FaceHandle f : mesh.faces()) polygons += mesh.degree(f) > 3;
  if (!polygons) return;
  repairs.push_back("triangulated " + counted(polygons, "polygon", "polygons"));
  if (PMP::triangulate_faces(mesh)) return;
  std::size_t fans = 0;
  for (bool again = true; again;) {
    again = false;
    for (FaceHandle f : mesh.faces()) {
      if (mesh.degree(f) <= 3) continue;
      const auto h = mesh.halfedge(f);
      CGAL::Euler::split_face(h, mesh.next(mesh.next(h)), mesh);
      ++fans;
      again = true;
    }
  }
  warnings.push_back("non-planar polygons: " + counted(fans, "triangle was", "triangles were") +
                     " cut off as fans where the polygon's own triangulation failed; such "
                     "triangles may overlap");
}

// Step 9: zero-area triangles (collinear vertices, an exact test) go by CGAL's edge collapses and
// flips, which keep the surface closed; any CGAL cannot remove are deleted, leaving a hole.
void remove_degenerate(SurfaceMesh& mesh, std::vector<std::string>& repairs) {
  std::size_t degenerate = 0;
  for (FaceHandle f : mesh.faces()) degenerate += PMP::is_degenerate_triangle_face(f, mesh);
  if (degenerate) {
    std::string how = "by edge collapses and flips";
    if (!PMP::remove_degenerate_faces(mesh)) {
      std::vector<FaceHandle> left;
      for (FaceHandle f : mesh.faces())
        if (PMP::is_degenerate_triangle_face(f, mesh)) left.push_back(f);
      for (FaceHandle f : left) CGAL::Euler::remove_face(mesh.halfedge(f), mesh);
      how += "; " + counted(left.size(), "face", "faces") + " deleted, leaving holes";
    }
    mesh.collect_garbage();
    repairs.push_back("removed " + counted(degenerate, "zero-area face", "zero-area faces") + " " +
                      how);
  }
  if (PMP::remove_isolated_vertices(mesh)) mesh.collect_garbage();
}

// The signed volume of a set of faces seen from their area centroid: the enclosed volume of a
// closed component, and for an open one positive when its faces point away from the centroid.
double signed_volume(const std::vector<FaceHandle>& faces, const SurfaceMesh& mesh) {
  Vec3 centroid = Vec3::Zero();
  double area = 0.0;
  for (FaceHandle f : faces) {
    const auto v = vertices_of(f, mesh);
    const Vec3 a = vec(mesh.point(SurfaceMesh::Vertex_index(v[0])));
    const Vec3 b = vec(mesh.point(SurfaceMesh::Vertex_index(v[1])));
    const Vec3 c = vec(mesh.point(SurfaceMesh::Vertex_index(v[2])));
    const double w = 0.5 * (b - a).cross(c - a).norm();
    centroid += w * (a + b + c) / 3.0;
    area += w;
  }
  if (area > 0) centroid /= area;
  double volume = 0.0;
  for (FaceHandle f : faces) {
    const auto v = vertices_of(f, mesh);
    const Vec3 a = vec(mesh.point(SurfaceMesh::Vertex_index(v[0]))) - centroid;
    const Vec3 b = vec(mesh.point(SurfaceMesh::Vertex_index(v[1]))) - centroid;
    const Vec3 c = vec(mesh.point(SurfaceMesh::Vertex_index(v[2]))) - centroid;
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

// Step 11: outward faces. A closed mesh without self-intersections: CGAL's orient_to_bound_a_volume
// (nested shells alternate, a hollow ball's inner shell faces inward). Otherwise each connected
// component on its own faces the way that makes its signed volume positive.
void orient_outward(SurfaceMesh& mesh, bool closed, bool self_intersecting,
                    std::vector<std::string>& repairs) {
  std::vector<std::array<std::size_t, 3>> before;
  before.reserve(mesh.number_of_faces());
  for (FaceHandle f : mesh.faces()) before.push_back(vertices_of(f, mesh));
  if (closed && !self_intersecting) {
    PMP::orient_to_bound_a_volume(mesh);
  } else {
    auto component = mesh.add_property_map<FaceHandle, std::size_t>("f:fgrasp_component").first;
    const std::size_t count = PMP::connected_components(mesh, component);
    std::vector<std::vector<FaceHandle>> members(count);
    for (FaceHandle f : mesh.faces()) members[component[f]].push_back(f);
    for (const auto& faces : members)
      if (signed_volume(faces, mesh) < 0) PMP::reverse_face_orientations(faces, mesh);
    mesh.remove_property_map(component);
  }
  std::size_t reversed = 0, i = 0;
  for (FaceHandle f : mesh.faces()) {
    const auto now = vertices_of(f, mesh);
    const auto& was = before[i++];
    reversed += !(now == was || now == std::array<std::size_t, 3>{was[1], was[2], was[0]} ||
                  now == std::array<std::size_t, 3>{was[2], was[0], was[1]});
  }
  if (reversed == mesh.number_of_faces()) repairs.push_back("reversed all faces to face outward");
  else if (reversed)
    repairs.push_back("reversed " + counted(reversed, "face", "faces") + " to face outward");
}

RepairedMesh repair_unchecked(Soup soup, const Names& names) {
  RepairedMesh out;
  std::vector<Point> points;
  points.reserve(soup.points.size());
  for (const auto& p : soup.points) points.emplace_back(p[0], p[1], p[2]);
  soup.points = {};
  std::vector<Polygon> polygons = std::move(soup.polygons);

  repair_soup(points, polygons, out.repairs);
  if (polygons.empty())
    throw std::invalid_argument(names.whole() + ": no face left after removing degenerate faces");
  orient_soup(points, polygons, out.repairs, out.warnings);
  // Step 7: the soup is now a combinatorial manifold, which is what the conversion requires.
  SurfaceMesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  points = {};
  polygons = {};
  triangulate(mesh, out.repairs, out.warnings);
  remove_degenerate(mesh, out.repairs);
  if (mesh.number_of_faces() == 0)
    throw std::invalid_argument(names.whole() + ": no face left after removing degenerate faces");

  // Step 10: what is kept and only reported.
  std::size_t intersecting = 0, loops = 0, border_edges = 0;
  PMP::self_intersections(mesh, counter(intersecting));
  PMP::extract_boundary_cycles(mesh, counter(loops));
  for (auto h : mesh.halfedges()) border_edges += mesh.is_border(h);
  out.closed = border_edges == 0;
  orient_outward(mesh, out.closed, intersecting > 0, out.repairs);
  if (!out.closed)
    out.warnings.push_back(
        "open: " + counted(loops, "boundary loop", "boundary loops") + " (" +
        counted(border_edges, "border edge", "border edges") +
        "); the volume is undefined, the centre of mass is the area centroid, and outward is a "
        "guess (each piece faces away from its own area centroid)");
  if (intersecting)
    out.warnings.push_back(
        "self-intersecting: " + counted(intersecting, "pair", "pairs") +
        " of faces intersect; inside and outside are ambiguous there: each component faces "
        "outward by its own signed volume" +
        (out.closed ? ", and the volume and centre of mass count overlapping parts twice" : ""));

  // Step 12: arrays. After collect_garbage the indices run from 0 without gaps.
  out.vertices.resize(mesh.number_of_vertices(), 3);
  for (auto v : mesh.vertices()) out.vertices.row(v.idx()) = vec(mesh.point(v)).transpose();
  out.faces.resize(mesh.number_of_faces(), 3);
  out.across.resize(mesh.number_of_faces(), 3);
  for (FaceHandle f : mesh.faces()) {
    const auto h = halfedges_of(f, mesh);
    for (int i = 0; i < 3; ++i) {
      out.faces(f.idx(), i) = mesh.target(h[i]).idx();
      // Edge i runs from target(h[i]) to target(h[i + 1]): it is halfedge h[i + 1].
      const auto opposite = mesh.opposite(h[(i + 1) % 3]);
      out.across(f.idx(), i) =
          mesh.is_border(opposite) ? FaceIndex{-1} : FaceIndex(mesh.face(opposite).idx());
    }
  }
  return out;
}
}  // namespace

// Whether the soup already is what orient_polygon_soup makes of it: every directed edge used
// once (so an edge has at most two faces, of opposite orientations) and the faces around each
// vertex one fan. CGAL's is_polygon_soup_a_polygon_mesh says the same in 0.6 s for 200 000
// faces; this takes a tenth of that.
bool is_oriented_manifold(const std::vector<std::vector<std::size_t>>& polygons,
                          std::size_t point_count) {
  struct Corner {
    std::size_t vertex, next, prev;
  };
  std::vector<Corner> corners;
  std::vector<std::pair<std::size_t, std::size_t>> edges;
  for (const auto& p : polygons)
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::size_t next = p[(i + 1) % p.size()], prev = p[(i + p.size() - 1) % p.size()];
      corners.push_back({p[i], next, prev});
      edges.emplace_back(p[i], next);
    }
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;
  // Corners by vertex; the link of a vertex (next -> prev of each corner) must be one path or
  // one cycle, which a walk along it from a start without a predecessor covers whole.
  std::vector<std::size_t> start(point_count + 1, 0);
  for (const Corner& c : corners) ++start[c.vertex + 1];
  for (std::size_t v = 0; v < point_count; ++v) start[v + 1] += start[v];
  std::vector<std::pair<std::size_t, std::size_t>> link(corners.size());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (const Corner& c : corners) link[fill[c.vertex]++] = {c.next, c.prev};
  std::vector<std::size_t> targets;
  for (std::size_t v = 0; v < point_count; ++v) {
    const auto first = link.begin() + start[v], last = link.begin() + start[v + 1];
    if (first == last) continue;
    std::sort(first, last);
    targets.clear();
    for (auto e = first; e != last; ++e) targets.push_back(e->second);
    std::sort(targets.begin(), targets.end());
    // A start: a link vertex that no link edge points to; any vertex if the link is a cycle.
    std::size_t at = first->first;
    for (auto e = first; e != last; ++e)
      if (!std::binary_search(targets.begin(), targets.end(), e->first)) {
        at = e->first;
        break;
      }
    // Along the link until it ends (a path) or comes back to where it began (a cycle).
    const std::size_t begin = at, size = static_cast<std::size_t>(last - first);
    std::size_t walked = 0;
    while (walked < size) {
      const auto e = std::lower_bound(first, last, std::make_pair(at, std::size_t{0}));
      if (e == last || e->first != at) break;
      at = e->second;
      ++walked;
      if (at == begin) break;
    }
    if (walked != size) return false;
  }
  return true;
}

std::string Names::vertex(std::size_t i) const {
  return arrays() ? "vertices: row " + std::to_string(i) : source + ": vertex " + std::to_string(i);
}

std::string Names::face(std::size_t i) const {
  return arrays() ? "faces: row " + std::to_string(i) : source + ": face " + std::to_string(i);
}

void validate_soup(const Soup& soup, const Names& names) {
  if (soup.points.empty())
    throw std::invalid_argument((names.arrays() ? std::string("vertices") : names.source) +
                                ": no vertices");
  if (soup.polygons.empty()) throw std::invalid_argument(names.whole() + ": no faces");
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    const auto& p = soup.points[i];
    for (double x : p) {
      if (std::isfinite(x) && std::abs(x) <= kMaxMagnitude) continue;
      std::ostringstream s;
      s << names.vertex(i) << " has coordinates (" << p[0] << ", " << p[1] << ", " << p[2] << ")"
        << (std::isfinite(x) ? ", beyond " : ", not finite");
      if (std::isfinite(x)) s << kMaxMagnitude;
      throw std::invalid_argument(s.str());
    }
  }
  const std::size_t n = soup.points.size();
  for (std::size_t f = 0; f < soup.polygons.size(); ++f) {
    const Polygon& p = soup.polygons[f];
    if (p.size() < 3)
      throw std::invalid_argument(names.face(f) + " has " + std::to_string(p.size()) +
                                  " vertex indices; a face needs at least 3");
    for (std::size_t i : p)
      if (i >= n)
        throw std::invalid_argument(names.face(f) + " has vertex index " +
                                    std::to_string(static_cast<long long>(i)) +
                                    ", out of range for " + counted(n, "vertex", "vertices"));
  }
}

RepairedMesh repair(Soup soup, const Names& names) {
  try {
    return repair_unchecked(std::move(soup), names);
  } catch (const CGAL::Failure_exception& e) {
    // Release builds compile CGAL's preconditions out, so this is CGAL_error(): keep its words.
    throw std::invalid_argument(names.whole() + ": the repair failed in CGAL (" + e.expression() +
                                (e.message().empty() ? "" : ": " + e.message()) + ")");
  }
}

}  // namespace fgrasp::detail
