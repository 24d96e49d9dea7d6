#include "fgrasp/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "fgrasp/tolerance.hpp"
#include "mesh_bvh.hpp"
#include "mesh_repair.hpp"
#include "mesh_walk.hpp"

namespace fgrasp {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr Index kRayAhead = 8;  // how many rays ahead a batch prefetches a ray's rows
// A closed mesh whose volume is below this fraction of area x bounding-box diagonal encloses
// nothing (two sheets back to back): its centre of mass is the area centroid.
constexpr double kFlatVolumeRelTol = 1e-9;
// A direction whose component in the face's plane is below this fraction of its length has none.
constexpr double kTangentRelTol = 1e-12;

// A SplitMix64 stream (Steele, Lea, Flood 2014) per sample, derived from (seed, index) alone:
// that makes a sample independent of the thread count.
struct Stream {
  std::uint64_t state;
  Stream(std::uint64_t seed, std::uint64_t index) : state(seed ^ mix(index + kGolden)) {}
  static constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return (mix(state += kGolden) >> 11) * 0x1.0p-53; }  // [0, 1)
};

int thread_count(int threads) {
#ifdef _OPENMP
  return threads > 0 ? threads : omp_get_max_threads();
#else
  (void)threads;
  return 1;
#endif
}

std::string row_text(const double* x) {
  std::ostringstream s;
  s << "(" << x[0] << ", " << x[1] << ", " << x[2] << ")";
  return s.str();
}

// Row i of an (N, 3) argument: finite and within kMaxMagnitude.
void check_row(const Eigen::Ref<const Points3>& a, Index i, const char* name) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(a(i, k)) || std::abs(a(i, k)) > kMaxMagnitude)
      throw std::invalid_argument(std::string(name) + ": row " + std::to_string(i) + " " +
                                  row_text(a.row(i).data()) +
                                  (std::isfinite(a(i, k)) ? " is too large" : " is not finite"));
}

void check_rows(Index rows, Index expected, const char* name, const char* of) {
  if (rows != expected)
    throw std::invalid_argument(std::string(name) + ": " + std::to_string(rows) + " rows for " +
                                std::to_string(expected) + " " + of);
}

// Barycentric coordinates within the tolerance of the simplex, clamped onto it.
Vec3 normalized_barycentric(const Vec3& x) {
  const Vec3 y = x.cwiseMax(0.0);
  return y / y.sum();
}

Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
  const double n = v.norm();
  return n > 0 ? Vec3(v / n) : fallback;
}

detail::Soup soup_of(const Eigen::Ref<const Points3>& vertices) {
  detail::Soup soup;
  soup.points.resize(vertices.rows());
  for (Index i = 0; i < vertices.rows(); ++i)
    soup.points[i] = {vertices(i, 0), vertices(i, 1), vertices(i, 2)};
  return soup;
}

// Negative indices cannot reach the soup's unsigned ones: checked here, with the value given.
std::vector<std::size_t> polygon_of(const FaceIndex* indices, Index size, Index f, Index vertices,
                                    const detail::Names& names) {
  std::vector<std::size_t> polygon(size);
  for (Index i = 0; i < size; ++i) {
    if (indices[i] < 0)
      throw std::invalid_argument(names.face(f) + " has vertex index " +
                                  std::to_string(indices[i]) + ", out of range for " +
                                  std::to_string(vertices) + " vertices");
    polygon[i] = static_cast<std::size_t>(indices[i]);
  }
  return polygon;
}
}  // namespace

struct Mesh::Data {
  detail::RepairedMesh mesh;
  Points3 face_normals, vertex_normals;
  std::vector<double> cumulative_area;  // prefix sums of the face areas, for sampling
  double area = 0, volume = kNaN, max_radius = 0;
  Vec3 center_of_mass = Vec3::Zero();
  detail::Bvh bvh;

  explicit Data(detail::RepairedMesh repaired);
  Vec3 corner(FaceIndex f, int k) const { return mesh.vertices.row(mesh.faces(f, k)).transpose(); }
  Vec3 at(FaceIndex f, const Vec3& b) const {
    return b[0] * corner(f, 0) + b[1] * corner(f, 1) + b[2] * corner(f, 2);
  }
  // Validates (faces, barycentric) rows: faces in range, coordinates finite and on the simplex
  // within kBarycentricTol.
  void check_locations(const Eigen::Ref<const FaceIndices>& faces,
                       const Eigen::Ref<const Points3>& barycentric) const;
  // check_locations, then the clamped, renormalised coordinates.
  Points3 locations(const Eigen::Ref<const FaceIndices>& faces,
                    const Eigen::Ref<const Points3>& barycentric) const;
};

Mesh::Data::Data(detail::RepairedMesh repaired) : mesh(std::move(repaired)) {
  const Points3& v = mesh.vertices;
  const Triangles& t = mesh.faces;
  const Index nf = t.rows();
  face_normals.resize(nf, 3);
  vertex_normals = Points3::Zero(v.rows(), 3);
  cumulative_area.resize(nf);
  const Vec3 lo = v.colwise().minCoeff().transpose(), hi = v.colwise().maxCoeff().transpose();
  const Vec3 origin = 0.5 * (lo + hi);  // sums about the box centre lose fewer digits
  Vec3 area_moment = Vec3::Zero(), volume_moment = Vec3::Zero();
  double volume6 = 0;
  std::vector<FaceIndex> first_face(v.rows(), -1);
  for (Index f = 0; f < nf; ++f) {
    const Vec3 a = corner(f, 0) - origin, b = corner(f, 1) - origin, c = corner(f, 2) - origin;
    const Vec3 cross = (b - a).cross(c - a);
    const double doubled = cross.norm();
    // Zero-area faces are gone, so a zero cross product is underflow: scale the edges first.
    const double scale = std::max({(b - a).norm(), (c - a).norm(), 1e-300});
    const Vec3 n = unit_or(cross, unit_or(((b - a) / scale).cross((c - a) / scale), Vec3::UnitZ()));
    face_normals.row(f) = n.transpose();
    area += 0.5 * doubled;
    cumulative_area[f] = area;
    area_moment += 0.5 * doubled * (a + b + c) / 3.0;
    const double tet6 = a.dot(b.cross(c));
    volume6 += tet6;
    volume_moment += tet6 * (a + b + c) / 4.0;
    const Vec3 p[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const Vec3 e1 = p[(k + 1) % 3] - p[k], e2 = p[(k + 2) % 3] - p[k];
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      vertex_normals.row(t(f, k)) += angle * n.transpose();
      if (first_face[t(f, k)] < 0) first_face[t(f, k)] = f;
    }
  }
  for (Index i = 0; i < v.rows(); ++i)
    vertex_normals.row(i) =
        unit_or(vertex_normals.row(i).transpose(), face_normals.row(first_face[i]).transpose())
            .transpose();
  const double diagonal = (hi - lo).norm();
  const Vec3 area_centroid = origin + area_moment / area;
  if (mesh.closed) {
    volume = volume6 / 6.0;
    if (volume > kFlatVolumeRelTol * area * diagonal) {
      center_of_mass = origin + volume_moment / volume6;
    } else {
      center_of_mass = area_centroid;
      mesh.warnings.push_back(
          "no volume: the closed surface encloses none (its sheets lie back to back); the centre "
          "of mass is the area centroid");
    }
  } else {
    center_of_mass = area_centroid;
  }
  max_radius = (v.rowwise() - center_of_mass.transpose()).rowwise().norm().maxCoeff();
  bvh = detail::Bvh(v, t);
}

void Mesh::Data::check_locations(const Eigen::Ref<const FaceIndices>& faces,
                                 const Eigen::Ref<const Points3>& barycentric) const {
  check_rows(barycentric.rows(), faces.rows(), "barycentric", "faces");
  const Index nf = mesh.faces.rows();
  for (Index i = 0; i < faces.rows(); ++i) {
    if (faces[i] < 0 || faces[i] >= nf)
      throw std::invalid_argument("faces: row " + std::to_string(i) + " is face " +
                                  std::to_string(faces[i]) + ", out of range for " +
                                  std::to_string(nf) + " faces");
    const Vec3 x = barycentric.row(i).transpose();
    // The message is built only on failure: formatting every row cost more than the lookup.
    auto fail = [&](const char* what) {
      return std::invalid_argument("barycentric: row " + std::to_string(i) + " " +
                                   row_text(x.data()) + what);
    };
    if (!x.allFinite()) throw fail(" is not finite");
    if (x.minCoeff() < -kBarycentricTol) throw fail(" has a negative coordinate");
    if (std::abs(x.sum() - 1.0) > kBarycentricTol) throw fail(" does not sum to 1");
  }
}

Points3 Mesh::Data::locations(const Eigen::Ref<const FaceIndices>& faces,
                              const Eigen::Ref<const Points3>& barycentric) const {
  check_locations(faces, barycentric);
  Points3 b(faces.rows(), 3);
  for (Index i = 0; i < faces.rows(); ++i)
    b.row(i) = normalized_barycentric(barycentric.row(i).transpose()).transpose();
  return b;
}

Mesh::Mesh(std::shared_ptr<const Data> data) : data_(std::move(data)) {}

namespace {
std::shared_ptr<const Mesh::Data> build(detail::Soup soup, const detail::Names& names) {
  detail::validate_soup(soup, names);
  return std::make_shared<const Mesh::Data>(detail::repair(std::move(soup), names));
}
}  // namespace

Mesh::Mesh(const Eigen::Ref<const Points3>& vertices, const Eigen::Ref<const Polygons>& faces,
           const std::string& source) {
  const detail::Names names{source};
  if (faces.rows() > 0 && faces.cols() < 3)
    throw std::invalid_argument((names.arrays() ? std::string("faces") : source) + ": " +
                                std::to_string(faces.cols()) +
                                " vertex indices per face; a face needs at least 3");
  detail::Soup soup = soup_of(vertices);
  soup.polygons.reserve(faces.rows());
  for (Index f = 0; f < faces.rows(); ++f)
    soup.polygons.push_back(
        polygon_of(faces.row(f).data(), faces.cols(), f, vertices.rows(), names));
  data_ = build(std::move(soup), names);
}

Mesh::Mesh(const Eigen::Ref<const Points3>& vertices,
           const std::vector<std::vector<FaceIndex>>& faces, const std::string& source) {
  const detail::Names names{source};
  detail::Soup soup = soup_of(vertices);
  soup.polygons.reserve(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    soup.polygons.push_back(polygon_of(faces[f].data(), static_cast<Index>(faces[f].size()),
                                       static_cast<Index>(f), vertices.rows(), names));
  data_ = build(std::move(soup), names);
}

Mesh Mesh::load(const std::string& path) {
  return Mesh(build(detail::read_soup(path), detail::Names{path}));
}

const Points3& Mesh::vertices() const { return data_->mesh.vertices; }
const Triangles& Mesh::faces() const { return data_->mesh.faces; }
const Triangles& Mesh::faces_across() const { return data_->mesh.across; }
const std::vector<std::string>& Mesh::warnings() const { return data_->mesh.warnings; }
const std::vector<std::string>& Mesh::repairs() const { return data_->mesh.repairs; }
bool Mesh::is_closed() const { return data_->mesh.closed; }
double Mesh::area() const { return data_->area; }
double Mesh::volume() const { return data_->volume; }
const Vec3& Mesh::center_of_mass() const { return data_->center_of_mass; }
double Mesh::max_radius() const { return data_->max_radius; }
const Points3& Mesh::face_normals() const { return data_->face_normals; }
const Points3& Mesh::vertex_normals() const { return data_->vertex_normals; }

Eigen::Matrix<double, 2, 3, Eigen::RowMajor> Mesh::bounds() const {
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> b;
  b.row(0) = vertices().colwise().minCoeff();
  b.row(1) = vertices().colwise().maxCoeff();
  return b;
}

Points3 Mesh::normals_at(const Eigen::Ref<const FaceIndices>& faces,
                         const Eigen::Ref<const Points3>& barycentric, bool smooth) const {
  const Data& d = *data_;
  d.check_locations(faces, barycentric);  // normal_at clamps as locations does
  Points3 out(faces.rows(), 3);
  for (Index i = 0; i < faces.rows(); ++i)
    out.row(i) = normal_at(faces[i], barycentric.row(i).transpose(), smooth).transpose();
  return out;
}

Vec3 Mesh::normal_at(FaceIndex face, const Vec3& barycentric, bool smooth) const {
  const Data& d = *data_;
  const Vec3 n = d.face_normals.row(face).transpose();
  if (!smooth) return n;
  const Vec3 b = normalized_barycentric(barycentric);
  Vec3 s = Vec3::Zero();
  for (int k = 0; k < 3; ++k) s += b[k] * d.vertex_normals.row(d.mesh.faces(face, k)).transpose();
  return unit_or(s, n);
}

SurfacePoints Mesh::sample(Index count, std::uint64_t seed, int threads) const {
  if (count < 0) throw std::invalid_argument("count: must be >= 0, got " + std::to_string(count));
  const Data& d = *data_;
  SurfacePoints out;
  out.faces.resize(count);
  out.barycentric.resize(count, 3);
  out.points.resize(count, 3);
  const auto& cumulative = d.cumulative_area;
  [[maybe_unused]] const int t = thread_count(threads);
#pragma omp parallel for schedule(static) num_threads(t)
  for (Index i = 0; i < count; ++i) {
    Stream rng(seed, static_cast<std::uint64_t>(i));
    const double u = rng.uniform() * d.area;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    const FaceIndex f = std::min<FaceIndex>(it - cumulative.begin(), cumulative.size() - 1);
    // Uniform in the triangle: b = (1 - sqrt(r1), sqrt(r1) (1 - r2), sqrt(r1) r2).
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    const Vec3 b(1.0 - r1, r1 * (1.0 - r2), r1 * r2);
    out.faces[i] = f;
    out.barycentric.row(i) = b.transpose();
    out.points.row(i) = d.at(f, b).transpose();
  }
  return out;
}

ClosestPoints Mesh::closest(const Eigen::Ref<const Points3>& points, int threads) const {
  const Index n = points.rows();
  for (Index i = 0; i < n; ++i) check_row(points, i, "points");
  const Data& d = *data_;
  ClosestPoints out;
  out.faces.resize(n);
  out.barycentric.resize(n, 3);
  out.points.resize(n, 3);
  out.distances.resize(n);
  // Neighbouring queries one after the other: the tree's nodes stay in cache (30 % faster).
  const std::vector<std::uint32_t> order = detail::spatial_order(points);
  [[maybe_unused]] const int t = thread_count(threads);
#pragma omp parallel for schedule(dynamic, 256) num_threads(t)
  for (Index k = 0; k < n; ++k) {
    const Index i = order[k];
    const detail::Bvh::Nearest q = d.bvh.closest(points.row(i).transpose());
    out.faces[i] = q.face;
    out.barycentric.row(i) = q.bary.transpose();
    out.points.row(i) = q.point.transpose();
    out.distances[i] = std::sqrt(q.distance2);
  }
  return out;
}

const detail::Bvh& Mesh::tree() const { return data_->bvh; }

RayHits Mesh::raycast(const Eigen::Ref<const Points3>& origins,
                      const Eigen::Ref<const Points3>& directions, int threads) const {
  const Index n = origins.rows();
  check_rows(directions.rows(), n, "directions", "origins");
  [[maybe_unused]] const int t = thread_count(threads);
  // The rows are checked in parallel (a serial pass cost 3 % of a batch); the first bad row is
  // then checked again as before, which throws its message.
  auto fine = [](const Eigen::Ref<const Points3>& a, Index i) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(a(i, k)) || std::abs(a(i, k)) > kMaxMagnitude) return false;
    return true;
  };
  Index first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad) num_threads(t)
  for (Index i = 0; i < n; ++i)
    if (!fine(origins, i) || !fine(directions, i) || directions.row(i).squaredNorm() == 0)
      first_bad = std::min(first_bad, i);
  if (first_bad < n) {
    check_row(origins, first_bad, "origins");
    check_row(directions, first_bad, "directions");
    throw std::invalid_argument("directions: row " + std::to_string(first_bad) + " is zero");
  }
  const Data& d = *data_;
  RayHits out;
  out.hit.resize(n);
  out.t.resize(n);
  out.faces.resize(n);
  out.barycentric.resize(n, 3);
  out.points.resize(n, 3);
  // Rays in Morton order of origin + direction (their point at t = 1: the target of a ray aimed
  // at a point, the direction of a camera's unit rays): neighbouring rays one after the other
  // walk the same nodes and triangles, in cache (bench/RESULTS.md, "Meshes").
  const std::vector<std::uint32_t> order = detail::spatial_order(origins, directions);
#pragma omp parallel for schedule(dynamic, 256) num_threads(t)
  for (Index k = 0; k < n; ++k) {
    const Index i = order[k];
#if defined(__GNUC__) || defined(__clang__)
    // Out of input order, each ray's rows miss the cache: ask for them a few rays ahead.
    if (k + kRayAhead < n) {
      const Index j = order[k + kRayAhead];
      __builtin_prefetch(origins.data() + j * origins.outerStride());
      __builtin_prefetch(directions.data() + j * directions.outerStride());
      __builtin_prefetch(&out.t[j], 1);
      __builtin_prefetch(&out.faces[j], 1);
      __builtin_prefetch(&out.barycentric(j, 0), 1);
      __builtin_prefetch(&out.points(j, 0), 1);
    }
#endif
    const detail::Ray ray(origins.row(i).transpose(), directions.row(i).transpose());
    const detail::Bvh::Hit h = d.bvh.first_hit(ray);
    out.hit[i] = h.face >= 0;
    out.t[i] = h.t;
    out.faces[i] = h.face;
    if (h.face >= 0) {
      out.barycentric.row(i) = h.bary.transpose();
      out.points.row(i) = h.point.transpose();  // d.at(h.face, h.bary), from the tree's copy
    } else {
      out.barycentric.row(i).setConstant(kNaN);
      out.points.row(i).setConstant(kNaN);
    }
  }
  return out;
}

WalkEnds Mesh::walk(const Eigen::Ref<const FaceIndices>& faces,
                    const Eigen::Ref<const Points3>& barycentric,
                    const Eigen::Ref<const Points3>& directions,
                    const Eigen::Ref<const Eigen::VectorXd>& lengths, int threads) const {
  const Data& d = *data_;
  const Points3 b = d.locations(faces, barycentric);
  const Index n = faces.rows();
  check_rows(directions.rows(), n, "directions", "faces");
  check_rows(lengths.rows(), n, "lengths", "faces");
  for (Index i = 0; i < n; ++i) {
    check_row(directions, i, "directions");
    if (!std::isfinite(lengths[i]) || lengths[i] < 0) {
      std::ostringstream s;
      s << "lengths: row " << i << " is " << lengths[i] << "; a length is finite and >= 0";
      throw std::invalid_argument(s.str());
    }
    const Vec3 dir = directions.row(i).transpose();
    const Vec3 normal = d.face_normals.row(faces[i]).transpose();
    if (lengths[i] > 0 && !((dir - dir.dot(normal) * normal).norm() > kTangentRelTol * dir.norm()))
      throw std::invalid_argument("directions: row " + std::to_string(i) + " " +
                                  row_text(dir.data()) + " has no component along face " +
                                  std::to_string(faces[i]));
  }
  const detail::SurfaceView view{d.mesh.vertices, d.mesh.faces, d.mesh.across, d.face_normals};
  WalkEnds out;
  out.faces.resize(n);
  out.barycentric.resize(n, 3);
  out.points.resize(n, 3);
  out.directions.resize(n, 3);
  out.walked.resize(n);
  out.stopped.resize(n);
  [[maybe_unused]] const int t = thread_count(threads);
#pragma omp parallel for schedule(dynamic, 64) num_threads(t)
  for (Index i = 0; i < n; ++i) {
    const detail::WalkEnd e = detail::walk_one(view, faces[i], b.row(i).transpose(),
                                               directions.row(i).transpose(), lengths[i]);
    out.faces[i] = e.face;
    out.barycentric.row(i) = e.bary.transpose();
    out.points.row(i) = d.at(e.face, e.bary).transpose();
    out.directions.row(i) = e.direction.transpose();
    out.walked[i] = e.walked;
    out.stopped[i] = e.stopped;
  }
  return out;
}

}  // namespace fgrasp
