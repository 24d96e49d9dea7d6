#include "fgrasp/grasp.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fgrasp/cone.hpp"
#include "fgrasp/tolerance.hpp"

namespace fgrasp {

namespace {
[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument(message); }

[[noreturn]] void fail_at(const char* arg, Index g, Index i, const char* what) {
  std::ostringstream s;
  s << arg << ": grasp " << g << ", contact " << i << " " << what;
  fail(s.str());
}

// A norm in [1 / kMaxMagnitude, kMaxMagnitude], computed without overflow (see tolerance.hpp).
bool norm_in_range(const Eigen::Map<const Vec3>& v) {
  const double norm = v.stableNorm();
  return norm >= 1.0 / kMaxMagnitude && norm <= kMaxMagnitude;
}
}  // namespace

void validate_mu(double mu) {
  if (!std::isfinite(mu) || mu < 0.0 || mu > kMaxMagnitude) {
    std::ostringstream s;
    s << "mu: friction coefficients must be finite, >= 0 and <= " << kMaxMagnitude << ", got "
      << mu;
    fail(s.str());
  }
}

void validate(const WrenchOptions& options) {
  if (options.edges < 3 || options.edges > kMaxEdges) {
    std::ostringstream s;
    s << "edges: expected an integer in [3, " << kMaxEdges << "], got " << options.edges;
    fail(s.str());
  }
  if (!std::isfinite(options.torque_scale) || options.torque_scale <= 0.0 ||
      options.torque_scale > kMaxMagnitude) {
    std::ostringstream s;
    s << "torque_scale: must be finite, > 0 and <= " << kMaxMagnitude << ", got "
      << options.torque_scale;
    fail(s.str());
  }
  const ContactModel& c = options.contact;
  const char* name = c.torsion_per_mu ? "torsion_per_mu" : "torsion";
  if (c.type == ContactType::Point) {
    if (c.torsion != 0.0 || c.torsion_per_mu)
      fail(std::string(name) + ": point contacts take no torsion, got " +
           std::to_string(c.torsion));
  } else if (!std::isfinite(c.torsion) || c.torsion <= 0.0 ||
             c.torsion * options.torque_scale > kMaxMagnitude) {
    std::ostringstream s;
    s << name << ": must be finite, > 0 and (times torque_scale) <= " << kMaxMagnitude << ", got "
      << c.torsion;
    fail(s.str());
  }
}

void validate_rows(Index m, const WrenchOptions& options) {
  const Index rows = m * rows_per_contact(options.contact, options.edges);
  if (rows > kMaxWrenchRows) {
    std::ostringstream s;
    s << "edges: " << options.edges << " edges on " << m << " contacts give " << rows
      << " wrench rows under this contact model, more than " << kMaxWrenchRows;
    fail(s.str());
  }
}

void validate(const Grasp& g) {
  const Index m = g.contacts.rows();
  if (m == 0) fail("contacts: a grasp needs at least one contact");
  detail::validate_contact_count(m);
  if (g.normals.rows() != m) {
    std::ostringstream s;
    s << "normals: expected " << m << " rows (one per contact), got " << g.normals.rows();
    fail(s.str());
  }
  if (g.tangents && g.tangents->rows() != m) {
    std::ostringstream s;
    s << "tangents: expected " << m << " rows (one per contact), got " << g.tangents->rows();
    fail(s.str());
  }
  // Grasp has no options: the lever arm is checked at the default torque scale.
  const double* z = g.center.data();
  detail::validate_center(z, 0);
  for (Index i = 0; i < m; ++i)
    detail::validate_contact(g.contacts.data() + 3 * i, g.normals.data() + 3 * i,
                             g.tangents ? g.tangents->data() + 3 * i : nullptr, z,
                             WrenchOptions{}.torque_scale, 0, i);
}

namespace detail {

void validate_contact_count(Index m) {
  if (m > kMaxContacts) {
    std::ostringstream s;
    s << "contacts: expected at most " << kMaxContacts << " contacts per grasp, got " << m;
    fail(s.str());
  }
}

void validate_center(const double* center, Index g) {
  if (center && !(Eigen::Map<const Vec3>(center).cwiseAbs().maxCoeff() <= kMaxMagnitude)) {
    std::ostringstream s;
    s << "center: grasp " << g << " contains NaN or inf or is beyond the accepted magnitude 1e50";
    fail(s.str());
  }
}

void validate_contact(const double* contact, const double* normal, const double* tangent,
                      const double* center, double torque_scale, Index g, Index i) {
  const Eigen::Map<const Vec3> cv(contact);
  if (!cv.allFinite()) fail_at("contacts", g, i, "contains NaN or inf");
  if (cv.cwiseAbs().maxCoeff() > kMaxMagnitude)
    fail_at("contacts", g, i, "is beyond the accepted magnitude 1e50");
  if (center &&
      (cv - Eigen::Map<const Vec3>(center)).cwiseAbs().maxCoeff() * torque_scale > kMaxMagnitude)
    fail_at("contacts", g, i, "has a lever arm (c - center) * torque_scale beyond 1e50");
  const Eigen::Map<const Vec3> nv(normal);
  if (!nv.allFinite()) fail_at("normals", g, i, "contains NaN or inf");
  if (nv.stableNorm() == 0.0) fail_at("normals", g, i, "is a zero normal");
  if (!norm_in_range(nv)) fail_at("normals", g, i, "has a norm outside [1e-50, 1e50]");
  if (tangent) {
    const Eigen::Map<const Vec3> t(tangent);
    if (!t.allFinite()) fail_at("tangents", g, i, "contains NaN or inf");
    if (!norm_in_range(t)) fail_at("tangents", g, i, "has a norm outside [1e-50, 1e50]");
    const Vec3 u = nv.normalized();
    if (!((t - t.dot(u) * u).norm() > 1e-9 * t.norm()))
      fail_at("tangents", g, i, "is zero or parallel to its normal");
  }
}

void fill_wrenches(const double* contacts, const double* normals, const double* tangents,
                   const Vec3& center, Index m, double mu, const WrenchOptions& options,
                   double* out) {
  const ContactModel& model = options.contact;
  const std::vector<Vec3> section = soft_section(model, options.edges);
  double tangential = mu, torsion = model.type == ContactType::Soft ? model.gamma(mu) : 0.0;
  if (options.circumscribed) {
    const auto [ab, c] = section_circumscribe_factor(model, options.edges);
    tangential *= ab;
    torsion *= c;
  }
  const Index rows = static_cast<Index>(section.size());
  for (Index i = 0; i < m; ++i) {
    const Vec3 n = Eigen::Map<const Vec3>(normals + 3 * i).normalized();
    Vec3 t1, t2;
    if (tangents) tangent_frame(n, Eigen::Map<const Vec3>(tangents + 3 * i), t1, t2);
    else tangent_frame(n, default_tangent(n), t1, t2);
    const Vec3 r = options.torque_scale * (Eigen::Map<const Vec3>(contacts + 3 * i) - center);
    const Vec3 spin = options.torque_scale * torsion * n;
    for (Index j = 0; j < rows; ++j) {
      const Vec3& p = section[static_cast<size_t>(j)];
      // Point contacts keep cone_edge's exact arithmetic (the paper's f_ij).
      const Vec3 f = model.type == ContactType::Point && !options.circumscribed
                         ? cone_edge(n, t1, t2, mu, static_cast<int>(j), options.edges)
                         : Vec3(n + tangential * (p.x() * t1 + p.y() * t2));
      Eigen::Map<Vec6> w(out + 6 * (i * rows + j));
      w.head<3>() = f;
      w.tail<3>() = r.cross(f);
      if (p.z() != 0.0) w.tail<3>() += p.z() * spin;
    }
  }
}
}  // namespace detail

Wrenches wrench_points(const Grasp& g, double mu, const WrenchOptions& options) {
  validate(g);
  validate(options);
  validate_mu(mu);
  const Index m = g.contacts.rows();
  validate_rows(m, options);
  Wrenches w(m * rows_per_contact(options.contact, options.edges), 6);
  detail::fill_wrenches(g.contacts.data(), g.normals.data(),
                        g.tangents ? g.tangents->data() : nullptr, g.center, m, mu, options,
                        w.data());
  return w;
}

}  // namespace fgrasp
