// fgrasp_bench_mesh: closest points and ray casts on a mesh of 100 000+ faces, fgrasp::Mesh
// against CGAL's AABB_tree (Epick triangles, accelerate_distance_queries) on the same queries in
// the same process, both parallel with OpenMP.
//
//   fgrasp_bench_mesh --mesh PATH [--queries N] [--threads T] [--noise F] [--seed S]
//                     [--min-faces M]
//
// The mesh is split into four triangles per face (edge midpoints) until it has at least
// min-faces (default 100 000). Query points are area-uniform surface samples moved by Gaussian
// noise of F (default 0.01) times the bounding-box diagonal; rays start on a sphere of one
// diagonal around the box centre and aim at such points. Prints queries per second of both,
// their ratio and how far the answers differ.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <random>
#include <string>

#include "fgrasp/mesh.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace fgrasp;

namespace {
using K = CGAL::Epick;
using Triangle = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

struct Args {
  std::string mesh;
  Index queries = 1'000'000, min_faces = 100'000;
  int threads = 2;
  double noise = 0.01;
  std::uint64_t seed = 0;
};

// An option's value into x: false unless it is a whole number (or any number, for a double).
template <typename T>
std::function<bool(const char*)> number(T& x) {
  return [&x](const char* v) {
    char* end = nullptr;
    const double d = std::strtod(v, &end);
    x = static_cast<T>(d);
    return end != v && *end == '\0' && static_cast<double>(x) == d;
  };
}

Args parse(int argc, char** argv) {
  Args a;
  const std::map<std::string, std::function<bool(const char*)>> options = {
      {"--mesh", [&](const char* v) { return !(a.mesh = v).empty(); }},
      {"--queries", number(a.queries)},
      {"--min-faces", number(a.min_faces)},
      {"--threads", number(a.threads)},
      {"--noise", number(a.noise)},
      {"--seed", number(a.seed)},
  };
  bool ok = argc % 2 == 1;
  for (int i = 1; ok && i + 1 < argc; i += 2) {
    const auto it = options.find(argv[i]);
    ok = it != options.end() && it->second(argv[i + 1]);
  }
  if (!ok || a.mesh.empty() || a.queries < 1 || a.threads < 1 || !(a.noise >= 0)) {
    std::fprintf(stderr,
                 "usage: fgrasp_bench_mesh --mesh PATH [--queries N] [--threads T] [--noise F] "
                 "[--seed S] [--min-faces M]\n");
    std::exit(2);
  }
  return a;
}

// Each triangle into four by its edge midpoints (shared between neighbours).
Mesh subdivided(const Mesh& m) {
  const Points3& v = m.vertices();
  const Triangles& f = m.faces();
  std::vector<Vec3> points;
  for (Index i = 0; i < v.rows(); ++i) points.push_back(v.row(i).transpose());
  std::map<std::pair<FaceIndex, FaceIndex>, FaceIndex> middle;
  auto mid = [&](FaceIndex a, FaceIndex b) {
    const auto key = std::minmax(a, b);
    const auto it = middle.find(key);
    if (it != middle.end()) return it->second;
    points.push_back(0.5 * (points[a] + points[b]));
    return middle[key] = static_cast<FaceIndex>(points.size() - 1);
  };
  Polygons g(4 * f.rows(), 3);
  for (Index t = 0; t < f.rows(); ++t) {
    const FaceIndex a = f(t, 0), b = f(t, 1), c = f(t, 2);
    const FaceIndex ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    g.row(4 * t) << a, ab, ca;
    g.row(4 * t + 1) << b, bc, ab;
    g.row(4 * t + 2) << c, ca, bc;
    g.row(4 * t + 3) << ab, bc, ca;
  }
  Points3 w(static_cast<Index>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) w.row(static_cast<Index>(i)) = points[i].transpose();
  return Mesh(w, g);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

K::Point_3 point(const Eigen::Ref<const Vec3>& p) { return {p.x(), p.y(), p.z()}; }
}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  Mesh m = Mesh::load(a.mesh);
  while (m.faces().rows() < a.min_faces) m = subdivided(m);
  const Index n = a.queries;

  auto start = std::chrono::steady_clock::now();
  const Mesh timed(m.vertices(), m.faces());
  const double t_build = seconds_since(start);
  std::vector<Triangle> triangles;
  for (Index f = 0; f < m.faces().rows(); ++f)
    triangles.emplace_back(point(m.vertices().row(m.faces()(f, 0)).transpose()),
                           point(m.vertices().row(m.faces()(f, 1)).transpose()),
                           point(m.vertices().row(m.faces()(f, 2)).transpose()));
  start = std::chrono::steady_clock::now();
  Tree tree(triangles.cbegin(), triangles.cend());
  tree.build();
  tree.accelerate_distance_queries();
  const double t_tree = seconds_since(start);

  const auto bounds = m.bounds();
  const Vec3 centre = 0.5 * (bounds.row(0) + bounds.row(1)).transpose();
  const double diagonal = (bounds.row(1) - bounds.row(0)).norm();
  const SurfacePoints surface = m.sample(n, a.seed, a.threads);
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> gauss;
  Points3 queries(n, 3), origins(n, 3), directions(n, 3);
  for (Index i = 0; i < n; ++i) {
    const Vec3 jitter(gauss(rng), gauss(rng), gauss(rng));
    queries.row(i) = surface.points.row(i) + a.noise * diagonal * jitter.transpose();
    const Vec3 u = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
    origins.row(i) = (centre + diagonal * u).transpose();
    directions.row(i) = queries.row(i) - origins.row(i);
  }
  std::printf(
      "mesh %s: %lld faces, %lld vertices; %lld queries, noise %.3g x diagonal, threads %d\n",
      a.mesh.c_str(), static_cast<long long>(m.faces().rows()),
      static_cast<long long>(m.vertices().rows()), static_cast<long long>(n), a.noise, a.threads);
  std::printf("build: fgrasp::Mesh (repair + tree) %.3f s, CGAL AABB_tree + kd-tree %.3f s\n",
              t_build, t_tree);

  start = std::chrono::steady_clock::now();
  const ClosestPoints ours = timed.closest(queries, a.threads);
  const double t_ours = seconds_since(start);
  std::vector<double> cgal_distance(n);
  start = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(dynamic, 256) num_threads(a.threads)
  for (Index i = 0; i < n; ++i) {
    const K::Point_3 q = point(queries.row(i).transpose());
    cgal_distance[i] = std::sqrt(CGAL::squared_distance(q, tree.closest_point(q)));
  }
  const double t_cgal = seconds_since(start);
  double worst = 0;
  for (Index i = 0; i < n; ++i)
    worst = std::max(worst, std::abs(ours.distances[i] - cgal_distance[i]));
  std::printf("closest  CGAL %.0f q/s  fgrasp %.0f q/s  ratio %.2fx  max |distance diff| %.1e\n",
              n / t_cgal, n / t_ours, t_cgal / t_ours, worst);

  start = std::chrono::steady_clock::now();
  const RayHits hits = timed.raycast(origins, directions, a.threads);
  const double r_ours = seconds_since(start);
  std::vector<double> cgal_t(n);
  start = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(dynamic, 256) num_threads(a.threads)
  for (Index i = 0; i < n; ++i) {
    const K::Ray_3 ray(point(origins.row(i).transpose()), point(queries.row(i).transpose()));
    const auto hit = tree.first_intersection(ray);
    cgal_t[i] = std::numeric_limits<double>::infinity();
    if (hit)
      if (const K::Point_3* p = boost::get<K::Point_3>(&hit->first))
        cgal_t[i] = std::sqrt(CGAL::squared_distance(*p, ray.source())) / directions.row(i).norm();
  }
  const double r_cgal = seconds_since(start);
  Index agree = 0, hit_count = 0;
  for (Index i = 0; i < n; ++i) {
    hit_count += hits.hit[i];
    agree += hits.hit[i] == std::isfinite(cgal_t[i]) &&
             (!hits.hit[i] || std::abs(hits.t[i] - cgal_t[i]) < 1e-9);
  }
  std::printf(
      "rays     CGAL %.0f rays/s  fgrasp %.0f rays/s  ratio %.2fx  hits %.1f %%  "
      "agree %.4f %%\n",
      n / r_cgal, n / r_ours, r_cgal / r_ours, 100.0 * hit_count / n, 100.0 * agree / n);
  return 0;
}
