#include "fgrasp/grasp.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fgrasp/batch.hpp"
#include "fgrasp/cone.hpp"
#include "fgrasp/tolerance.hpp"

namespace fgrasp {

namespace {
[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument(message); }
}  // namespace

void validate_mu(double mu) {
  if (!std::isfinite(mu) || mu < 0.0 || mu > kMaxMagnitude) {
    std::ostringstream s;
    s << "mu: friction coefficients must be finite, >= 0 and <= " << kMaxMagnitude << ", got " << mu;
    fail(s.str());
  }
}

void validate(const WrenchOptions& options) {
  if (options.edges < 3) {
    std::ostringstream s;
    s << "edges: a linearised cone needs at least 3 edges, got " << options.edges;
    fail(s.str());
  }
  if (!std::isfinite(options.torque_scale) || options.torque_scale <= 0.0 ||
      options.torque_scale > kMaxMagnitude) {
    std::ostringstream s;
    s << "torque_scale: must be finite, > 0 and <= " << kMaxMagnitude << ", got "
      << options.torque_scale;
    fail(s.str());
  }
}

void validate(const Grasp& g) {
  const Index m = g.contacts.rows();
  if (m == 0) fail("contacts: a grasp needs at least one contact");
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
  GraspBatchView one;
  one.contacts = g.contacts.data();
  one.normals = g.normals.data();
  one.tangents = g.tangents ? g.tangents->data() : nullptr;
  one.centers = g.center.data();
  one.shared_center = true;
  one.count = 1;
  one.contacts_per_grasp = m;
  validate(one, {}, WrenchOptions{});
}

namespace detail {
void fill_wrenches(const double* contacts, const double* normals, const double* tangents,
                   const Vec3& center, Index m, double mu, const WrenchOptions& options,
                   double* out) {
  const int l = options.edges;
  for (Index i = 0; i < m; ++i) {
    const Vec3 n = Eigen::Map<const Vec3>(normals + 3 * i).normalized();
    Vec3 t1, t2;
    if (tangents)
      tangent_frame(n, Eigen::Map<const Vec3>(tangents + 3 * i), t1, t2);
    else
      tangent_frame(n, default_tangent(n), t1, t2);
    const Vec3 r = options.torque_scale * (Eigen::Map<const Vec3>(contacts + 3 * i) - center);
    for (int j = 0; j < l; ++j) {
      const Vec3 f = cone_edge(n, t1, t2, mu, j, l);
      Eigen::Map<Vec6> w(out + 6 * (i * l + j));
      w.head<3>() = f;
      w.tail<3>() = r.cross(f);
    }
  }
}
}  // namespace detail

Wrenches wrench_points(const Grasp& g, double mu, const WrenchOptions& options) {
  validate(g);
  validate(options);
  validate_mu(mu);
  const Index m = g.contacts.rows();
  Wrenches w(m * options.edges, 6);
  detail::fill_wrenches(g.contacts.data(), g.normals.data(),
                        g.tangents ? g.tangents->data() : nullptr, g.center, m, mu, options,
                        w.data());
  return w;
}

}  // namespace fgrasp
