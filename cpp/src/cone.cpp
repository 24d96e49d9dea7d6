#include "fgrasp/cone.hpp"

#include <cmath>
#include <stdexcept>

namespace fgrasp {

Vec3 default_tangent(const Vec3& n) {
  Index k = 0;
  for (Index i = 1; i < 3; ++i)
    if (std::abs(n[i]) < std::abs(n[k])) k = i;
  Vec3 e = Vec3::Unit(k);
  // |n_k| <= 1/sqrt(3), so the projection has norm >= sqrt(2/3): never degenerate.
  return (e - e.dot(n) * n).normalized();
}

void tangent_frame(const Vec3& n, const Vec3& hint, Vec3& t1, Vec3& t2) {
  const Vec3 projected = hint - hint.dot(n) * n;
  const double norm = projected.norm();
  if (!(norm > 1e-9 * hint.norm()) || norm == 0.0)
    throw std::invalid_argument("tangents: a tangent is zero or parallel to its normal");
  t1 = projected / norm;
  t2 = n.cross(t1);
}

Points3 cone_edges(const Vec3& n, const Vec3& t1, double mu, int edges) {
  const Vec3 t2 = n.cross(t1);
  Points3 f(edges, 3);
  for (int j = 0; j < edges; ++j) f.row(j) = cone_edge(n, t1, t2, mu, j, edges).transpose();
  return f;
}

}  // namespace fgrasp
