#include "fgrasp/grasp.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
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

const std::vector<Vec3>& cached_section(const ContactModel& model, int edges) {
  // Keyed by what soft_section reads; entries are never erased, so references stay valid.
  thread_local std::map<std::tuple<ContactType, SoftModel, int>, std::vector<Vec3>> cache;
  thread_local const std::vector<Vec3>* last = nullptr;
  thread_local std::tuple<ContactType, SoftModel, int> last_key;
  const auto key = std::make_tuple(model.type, model.soft_model, edges);
  if (last && key == last_key) return *last;
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, soft_section(model, edges)).first;
  last = &it->second;
  last_key = key;
  return *last;
}

namespace {
ContactFrame frame_of(const double* contact, const double* normal, const double* tangent,
                      const Vec3& center, double torque_scale) {
  ContactFrame f;
  f.n = Eigen::Map<const Vec3>(normal).normalized();
  if (tangent) tangent_frame(f.n, Eigen::Map<const Vec3>(tangent), f.t1, f.t2);
  else tangent_frame(f.n, default_tangent(f.n), f.t1, f.t2);
  f.r = torque_scale * (Eigen::Map<const Vec3>(contact) - center);
  return f;
}

// The rows of one contact at friction mu.
void assemble_contact(const ContactFrame& c, const std::vector<Vec3>& section, double tangential,
                      double torsion, double torque_scale, double* out) {
  const Vec3 spin = torque_scale * torsion * c.n;
  for (size_t j = 0; j < section.size(); ++j) {
    const Vec3& p = section[j];
    // For point contacts this is cone_edge's arithmetic to the bit (the paper's f_ij): the
    // section's ring holds 1.0 * cos(phi) and 1.0 * sin(phi), and tangential is mu.
    const Vec3 f = c.n + tangential * (p.x() * c.t1 + p.y() * c.t2);
    Eigen::Map<Vec6> w(out + 6 * j);
    w.head<3>() = f;
    w.tail<3>() = c.r.cross(f);
    if (p.z() != 0.0) w.tail<3>() += p.z() * spin;
  }
}

// The tangential and torsional scales of the section at friction mu.
std::pair<double, double> section_scales(const WrenchOptions& options, double mu) {
  const ContactModel& model = options.contact;
  double tangential = mu, torsion = model.type == ContactType::Soft ? model.gamma(mu) : 0.0;
  if (options.circumscribed) {
    const auto [ab, c] = section_circumscribe_factor(model, options.edges);
    tangential *= ab;
    torsion *= c;
  }
  return {tangential, torsion};
}
}  // namespace

void fill_wrenches(const double* contacts, const double* normals, const double* tangents,
                   const Vec3& center, Index m, double mu, const WrenchOptions& options,
                   double* out) {
  const std::vector<Vec3>& section = cached_section(options.contact, options.edges);
  const auto [tangential, torsion] = section_scales(options, mu);
  const Index rows = static_cast<Index>(section.size());
  for (Index i = 0; i < m; ++i)
    assemble_contact(frame_of(contacts + 3 * i, normals + 3 * i,
                              tangents ? tangents + 3 * i : nullptr, center, options.torque_scale),
                     section, tangential, torsion, options.torque_scale, out + 6 * i * rows);
}

std::vector<ContactFrame> contact_frames(const double* contacts, const double* normals,
                                         const double* tangents, const Vec3& center, Index m,
                                         const WrenchOptions& options) {
  std::vector<ContactFrame> frames;
  frames.reserve(static_cast<size_t>(m));
  for (Index i = 0; i < m; ++i)
    frames.push_back(frame_of(contacts + 3 * i, normals + 3 * i,
                              tangents ? tangents + 3 * i : nullptr, center, options.torque_scale));
  return frames;
}

void assemble_wrenches(const std::vector<ContactFrame>& frames, double mu,
                       const WrenchOptions& options, double* out) {
  const std::vector<Vec3>& section = cached_section(options.contact, options.edges);
  const auto [tangential, torsion] = section_scales(options, mu);
  const Index rows = static_cast<Index>(section.size());
  for (size_t i = 0; i < frames.size(); ++i)
    assemble_contact(frames[i], section, tangential, torsion, options.torque_scale,
                     out + 6 * static_cast<Index>(i) * rows);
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
