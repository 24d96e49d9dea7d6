#include "fgrasp/cone.hpp"

#include <algorithm>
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

Index rows_per_contact(const ContactModel& model, int edges) {
  if (model.type == ContactType::Point) return edges;
  if (model.soft_model == SoftModel::Decoupled) return 2 * Index{edges};
  return Index{edges} * (2 * Index{elliptic_rings(edges)} - 1) + 2;
}

std::vector<Vec3> soft_section(const ContactModel& model, int edges) {
  std::vector<Vec3> section;
  section.reserve(static_cast<size_t>(rows_per_contact(model, edges)));
  const auto ring = [&](double radius, double c) {
    for (int j = 0; j < edges; ++j) {
      const double phi = 2.0 * M_PI * j / edges;
      section.emplace_back(radius * std::cos(phi), radius * std::sin(phi), c);
    }
  };
  if (model.type == ContactType::Point) {
    ring(1.0, 0.0);
  } else if (model.soft_model == SoftModel::Decoupled) {
    ring(1.0, 1.0);
    ring(1.0, -1.0);
  } else {
    const int m = elliptic_rings(edges);
    ring(1.0, 0.0);
    for (int k = 1; k < m; ++k) {
      const double theta = k * M_PI / (2.0 * m);
      ring(std::cos(theta), std::sin(theta));
      ring(std::cos(theta), -std::sin(theta));
    }
    section.emplace_back(0.0, 0.0, 1.0);
    section.emplace_back(0.0, 0.0, -1.0);
  }
  return section;
}

namespace {
// The inradius of the polytope of the elliptic unit section: its facets are the quadrilaterals
// between neighbouring rings (triangles at the poles), all alike along a ring and mirrored
// between the hemispheres, so one per latitude band decides.
double elliptic_inradius(int edges) {
  const int m = elliptic_rings(edges);
  const auto point = [&](int k, int j) {
    const double theta = k * M_PI / (2.0 * m), phi = 2.0 * M_PI * j / edges;
    return Vec3(std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi), std::sin(theta));
  };
  double r = 1.0;
  for (int k = 0; k < m; ++k) {
    const Vec3 a = point(k, 0);
    const Vec3 normal = (point(k, 1) - a).cross(point(k + 1, 0) - a);
    r = std::min(r, std::abs(normal.dot(a)) / normal.norm());
  }
  return r;
}
}  // namespace

std::pair<double, double> section_circumscribe_factor(const ContactModel& model, int edges) {
  if (model.type == ContactType::Soft && model.soft_model == SoftModel::Elliptic) {
    const double f = 1.0 / elliptic_inradius(edges);
    return {f, f};
  }
  return {1.0 / std::cos(M_PI / edges), 1.0};
}

}  // namespace fgrasp
