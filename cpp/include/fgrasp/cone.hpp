#pragma once
// Linearised Coulomb friction cones (paper Sec. II-A).
#include <cmath>

#include "fgrasp/types.hpp"

namespace fgrasp {

/// The first tangent direction used when the caller gives none: a deterministic function of the
/// unit normal alone. Take the coordinate axis e_k with the smallest |n_k| (the lowest k on ties)
/// and return e_k projected onto the tangent plane of n, normalised.
/// The rule is discontinuous where the smallest component changes: pass tangents explicitly when
/// Q must vary smoothly with the contact (gradient ascent on surfaces).
Vec3 default_tangent(const Vec3& unit_normal);

/// Unit tangent frame (t1, t2) with t2 = n x t1 for a unit normal n and a first direction hint.
/// The hint is projected onto the tangent plane and normalised.
/// @throws std::invalid_argument if the hint is (numerically) parallel to n.
void tangent_frame(const Vec3& unit_normal, const Vec3& hint, Vec3& t1, Vec3& t2);

/// Edge j of l of the linearised cone: n + mu (cos(2 pi j / l) t1 + sin(2 pi j / l) t2).
inline Vec3 cone_edge(const Vec3& n, const Vec3& t1, const Vec3& t2, double mu, int j, int l) {
  const double phi = 2.0 * M_PI * j / l;
  return n + mu * (std::cos(phi) * t1 + std::sin(phi) * t2);
}

/// The `edges` cone edges f_j = n + mu (cos(2 pi j / l) t1 + sin(2 pi j / l) t2), j = 0..l-1,
/// one per row: the inscribed regular polygon of radius mu in the plane <f, n> = 1, so
/// <f_j, n> = 1 for every edge (paper Sec. II-A, l = 8 there).
Points3 cone_edges(const Vec3& unit_normal, const Vec3& t1, double mu, int edges);

}  // namespace fgrasp
