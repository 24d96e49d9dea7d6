#pragma once
// Linearised Coulomb friction cones (paper Sec. II-A).
#include <cmath>
#include <utility>
#include <vector>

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

/// The contact model of every wrench set (docs/algorithms/contacts.md).
enum class ContactType {
  Point,  ///< Coulomb friction at a point: the paper's l-edge cone
  Soft,   ///< a soft finger: also a torsional friction |tau_n| <= gamma f_n about the normal
};

/// How a soft contact couples tangential force and torsion.
enum class SoftModel {
  Decoupled,  ///< |f_t| <= mu f_n and |tau_n| <= gamma f_n independently (Dex-Net, MuJoCo)
  Elliptic,   ///< |f_t|^2 / mu^2 + tau_n^2 / gamma^2 <= f_n^2 (GraspIt!'s soft contact)
};

/// The contact model: point contacts, or soft ones with a torsional coefficient gamma (a length,
/// in the units of the contacts), given directly or as rho with gamma = rho mu (Dex-Net's
/// convention, so gamma grows with mu).
struct ContactModel {
  ContactType type = ContactType::Point;
  SoftModel soft_model = SoftModel::Decoupled;
  double torsion = 0.0;         ///< soft: gamma, or rho with torsion_per_mu; point: 0
  bool torsion_per_mu = false;  ///< gamma = torsion * mu
  /// gamma at friction mu.
  double gamma(double mu) const { return torsion_per_mu ? torsion * mu : torsion; }
};

/// Latitude rings per hemisphere of the elliptic model at `edges` azimuths: ceil(l / 4), so that
/// latitudes are spaced about as finely as the azimuths (2 pi / l).
inline int elliptic_rings(int edges) { return (edges + 3) / 4; }

/// Rows per contact: l (point), 2 l (decoupled), l (2 m - 1) + 2 (elliptic, m elliptic_rings).
Index rows_per_contact(const ContactModel& model, int edges);

/// The unit section of a contact's limit surface at f_n = 1, one (a, b, c) per row: the wrench
/// points are f = n + mu (a t1 + b t2), tau_n = gamma c. Point: the l cone edges (cos, sin, 0),
/// phi_j = 2 pi j / l. Decoupled: the l edges with c = +1, then with c = -1. Elliptic: on the unit
/// sphere, the l edges (ring 0), then for k = 1..m-1 the ring at latitude theta_k = k pi / (2 m),
/// (cos theta_k cos phi_j, cos theta_k sin phi_j, +-sin theta_k) (the + ring, then the - ring),
/// then the poles (0, 0, +1) and (0, 0, -1). All inscribed in the true section.
std::vector<Vec3> soft_section(const ContactModel& model, int edges);

/// What scales the unit section so that its polytope contains the true one: (factor on a and b,
/// factor on c). Point and decoupled: 1 / cos(pi / l) on a, b (the circumscribed polygon) and 1 on
/// c (the torsion segment is exact). Elliptic: 1 / r for both, r the inradius of the polytope of
/// the unit sphere's section (its nearest facet's distance from the centre).
std::pair<double, double> section_circumscribe_factor(const ContactModel& model, int edges);

}  // namespace fgrasp
