// The derivative of Q^ from its certificate, and the chain rule through the wrench points
// (docs/algorithms/gradients.md).
#include "fgrasp/gradient.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "affine_hull.hpp"
#include "certificates.hpp"
#include "fast_quality.hpp"
#include "fgrasp/cone.hpp"
#include "fgrasp/tolerance.hpp"
#include "parallel.hpp"
#include "qhull_plane.hpp"

namespace fgrasp {

namespace {

// Points within this (relative) distance of the answering hyperplane carry its beta: the
// certificates put a facet's own points within 1e-11 of it, the band is 1e-10.
constexpr double kOnFacetRel = 1e-10;

// The number of affinely independent constraints the points within `tie` of the hyperplane
// (a, lambda) put on it, counting a contact's cone (a 2-D polygon, or one point where it has
// collapsed) as at most its own affine dimension + 1; without a layout, the affine rank + 1 of
// each block of contact_rows rows on it (soft contacts; 0: count the points). More than 6: the
// hyperplane is held by more points than its facet needs (a kink).
bool overdetermined(const Wrenches& w, const Vec6& a, double lambda, double tie,
                    const ContactLayout& layout, Index contact_rows) {
  const bool has_layout =
      layout.count > 0 && layout.edges > 0 && layout.count * layout.edges == w.rows();
  if (!has_layout && contact_rows > 0 && w.rows() % contact_rows == 0) {
    // Soft contacts: each contact's points on the hyperplane constrain it by their affine rank.
    const double resolution = rank_tolerance(w);
    Index constraints = 0;
    for (Index first = 0; first < w.rows(); first += contact_rows) {
      std::vector<Index> on;
      for (Index k = first; k < first + contact_rows; ++k)
        if (std::abs(w.row(k).dot(a.transpose()) - lambda) <= tie) on.push_back(k);
      if (on.empty()) continue;
      Eigen::MatrixXd spread(static_cast<Index>(on.size()), 6);
      for (size_t k = 0; k < on.size(); ++k)
        spread.row(static_cast<Index>(k)) = w.row(on[k]) - w.row(on[0]);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(spread);
      const Eigen::VectorXd sigma = svd.singularValues();
      Index rank = 0;
      for (Index k = 0; k < sigma.size(); ++k) rank += sigma(k) > resolution;
      constraints += rank + 1;
    }
    return constraints > 6;
  }
  if (!has_layout) {
    Index on = 0;
    for (Index k = 0; k < w.rows(); ++k)
      on += std::abs(w.row(k).dot(a.transpose()) - lambda) <= tie;
    return on > 6;
  }
  const double resolution = rank_tolerance(w);
  Index constraints = 0;
  for (Index i = 0; i < layout.count; ++i) {
    Index on = 0;
    double spread = 0.0;
    for (int j = 0; j < layout.edges; ++j) {
      const Index k = i * layout.edges + j;
      on += std::abs(w.row(k).dot(a.transpose()) - lambda) <= tie;
      spread = std::max(spread, (w.row(k) - w.row(i * layout.edges)).norm());
    }
    constraints += std::min<Index>(on, spread > resolution ? 3 : 1);
  }
  return constraints > 6;
}

// A hyperplane through the origin holding the wrenches of a contact pair with every other wrench
// on one side (the pair test's, docs/algorithms/fast-quality.md step 2), outward normal into `a`.
bool pair_plane(const Wrenches& w, const ContactLayout& layout, double tie, Vec6& a) {
  const Index m = layout.count;
  const int l = layout.edges;
  if (m < 2 || l < 1 || m * l != w.rows()) return false;
  Eigen::Matrix<double, Eigen::Dynamic, 6> pair(2 * l, 6);
  for (Index i = 0; i < m; ++i) {
    for (Index j = i + 1; j < m; ++j) {
      pair.topRows(l) = w.middleRows(i * l, l);
      pair.bottomRows(l) = w.middleRows(j * l, l);
      // The pair's wrenches span a 5-D subspace (the rotation about the line through the two
      // contacts is orthogonal to all of them): its normal is the kernel, from a rank-revealing
      // QR (R's last pivot is the smallest; back-substitute the leading 5 x 5 block).
      const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 6>> qr(pair);
      const Eigen::Matrix<double, Eigen::Dynamic, 6>& r = qr.matrixQR();
      if (!(std::abs(r(4, 4)) > 0.0)) continue;  // rank below 5: no single hyperplane
      Vec6 y;
      y(5) = 1.0;
      y.head<5>() =
          r.topLeftCorner<5, 5>().triangularView<Eigen::Upper>().solve(-r.block<5, 1>(0, 5));
      const Vec6 u = (qr.colsPermutation() * y).normalized();
      const Eigen::VectorXd along = w * u;
      if (along.maxCoeff() <= tie) a = u;
      else if (along.minCoeff() >= -tie) a = -u;
      else continue;
      return true;
    }
  }
  return false;
}

// Q^ = -dist(0, aff W) of a flat W: dQ^/dw_k = -beta_k p / |p| with p the nearest point.
void flat_gradient(const Wrenches& w, WrenchGradient& g) {
  const double band = rank_tolerance(w);
  const Vec6 mean = w.colwise().mean().transpose();
  const Eigen::MatrixXd centred = w.rowwise() - mean.transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 6, 6> v = svd.matrixV();
  const Vec6 reach = (centred * v).cwiseAbs().colwise().maxCoeff().transpose();
  Vec6 p = Vec6::Zero();
  int absent = -1;
  for (int k = 0; k < 6; ++k)
    if (!(reach(k) > band)) {
      p += v.col(k).dot(mean) * v.col(k);
      absent = k;
    }
  if (g.signed_quality == 0.0 || !(p.norm() > 0.0)) {
    // The origin in aff W: W lies on the hyperplane of an absent direction, either side.
    if (absent >= 0) g.normal = v.col(absent);
    return;
  }
  g.normal = -p.normalized();
  std::vector<Index> all(static_cast<size_t>(w.rows()));
  for (Index k = 0; k < w.rows(); ++k) all[static_cast<size_t>(k)] = k;
  const Eigen::VectorXd beta = detail::affine_weights(w, all, p);
  for (Index k = 0; k < w.rows(); ++k) g.d_wrenches.row(k) = beta(k) * g.normal.transpose();
}

}  // namespace

WrenchGradient wrench_gradient(const Wrenches& w, Method method, const ContactLayout& layout,
                               Index contact_rows) {
  WrenchGradient g;
  g.d_wrenches.setZero(w.rows(), 6);
  WarmStart record;
  const QualityResult q = evaluate(w, method, Want::Signed, layout, nullptr, &record);
  g.signed_quality = q.signed_quality;
  g.solver = q.solver;
  if (q.status == HullStatus::Flat) {
    flat_gradient(w, g);
    return g;
  }
  const double scale = detail::wrench_scale(w);
  const double tie = kKinkRel * scale;
  if (q.status == HullStatus::Failed) {  // nearly flat, qhull could not tell: no derivative
    g.kink = true;
    return g;
  }
  Vec6 a = Vec6::Zero();
  double lambda = 0.0;
  double runner_up = HUGE_VAL;
  bool known = false;
  if (q.signed_quality != 0.0 && record.answer_size == 6) {
    // The certificate's own hyperplane through the answer's six rows (canonical_plane).
    a = Eigen::Map<const Vec6>(record.answer_normal.data());
    lambda = record.answer_offset;
    if (std::abs(lambda - q.signed_quality) <= tie) {
      known = true;
      runner_up = record.runner_up;
    }
  }
  if (q.signed_quality == 0.0) {
    // The Q^ = 0 plateau: derivative 0; the normal of a supporting hyperplane through the origin.
    if (pair_plane(w, layout, tie, a)) {
      g.normal = a;
      return g;
    }
  }
  if (!known) {
    detail::QhullPlane plane;
    detail::quality_qhull(w, &plane);
    if (!plane.known) {
      g.kink = true;
      return g;
    }
    a = plane.normal;
    lambda = (w * a).maxCoeff();
    runner_up = plane.runner_up;
  }
  g.normal = a;
  if (q.signed_quality == 0.0) return g;
  std::vector<Index> on;
  for (Index k = 0; k < w.rows(); ++k)
    if (std::abs(w.row(k).dot(a.transpose()) - lambda) <= kOnFacetRel * scale) on.push_back(k);
  const Eigen::VectorXd beta = detail::affine_weights(w, on, lambda * a);
  for (size_t k = 0; k < on.size(); ++k)
    g.d_wrenches.row(on[k]) = beta(static_cast<Index>(k)) * a.transpose();
  g.kink = runner_up - lambda <= tie || overdetermined(w, a, lambda, tie, layout, contact_rows);
  return g;
}

namespace {

// The vector-Jacobian product of the rows w_k = (f_k, r x f_k + s gamma c_k n^),
// f_k = n^ + mu (a_k t1 + b_k t2), r = s (c - z), over the section points (a_k, b_k, c_k) (the
// point contact's have c_k = 0); d_gamma_d_mu is 0 or rho (gamma = rho mu).
void pull_back_section(const ContactData& c, double mu, double gamma, double d_gamma_d_mu,
                       const std::vector<Vec3>& section, double s, const double* d_rows,
                       ContactGradient& grad) {
  const Eigen::Map<const Vec3> raw_normal(c.normal);
  const double normal_norm = raw_normal.norm();
  const Vec3 n = raw_normal / normal_norm;
  // The hint t (the caller's tangent, or the default one, itself a function of n).
  Vec3 e = Vec3::Zero();
  Vec3 hint;
  double default_norm = 0.0;
  if (c.tangent) {
    hint = Eigen::Map<const Vec3>(c.tangent);
  } else {
    Index k = 0;
    for (Index i = 1; i < 3; ++i)
      if (std::abs(n[i]) < std::abs(n[k])) k = i;
    e = Vec3::Unit(k);
    const Vec3 projected = e - e.dot(n) * n;
    default_norm = projected.norm();
    hint = projected / default_norm;
  }
  const Vec3 p = hint - hint.dot(n) * n;
  const double p_norm = p.norm();
  const Vec3 t1 = p / p_norm;
  const Vec3 t2 = n.cross(t1);
  const Vec3 arm = Eigen::Map<const Vec3>(c.contact) - c.center;
  const Vec3 r = s * arm;

  Vec3 g_n = Vec3::Zero(), g_t1 = Vec3::Zero(), g_t2 = Vec3::Zero(), g_r = Vec3::Zero();
  double g_spin = 0.0;  // d/d(s gamma) of the torsion terms, sum_k c_k <g_tau_k, n^>
  for (size_t k = 0; k < section.size(); ++k) {
    const Vec3& q = section[k];
    const Vec3 f = n + mu * (q.x() * t1 + q.y() * t2);
    const Eigen::Map<const Vec3> g_force(d_rows + 6 * k), g_torque(d_rows + 6 * k + 3);
    // w = (f, r x f + s gamma c n): d<g, w> = <g_f + g_tau x r, df> + <f x g_tau, dr>
    // + c <g_tau, n> d(s gamma) + s gamma c <g_tau, dn>.
    const Vec3 h = g_force + g_torque.cross(r);
    g_r += f.cross(g_torque);
    g_n += h;
    g_t1 += mu * q.x() * h;
    g_t2 += mu * q.y() * h;
    grad.mu += h.dot(q.x() * t1 + q.y() * t2);
    if (q.z() != 0.0) {
      g_spin += q.z() * g_torque.dot(n);
      g_n += s * gamma * q.z() * g_torque;
    }
  }
  grad.contact += s * g_r;
  grad.center -= s * g_r;
  grad.torque_scale += g_r.dot(arm) + gamma * g_spin;
  grad.mu += s * d_gamma_d_mu * g_spin;
  // t2 = n x t1.
  g_n += t1.cross(g_t2);
  g_t1 += g_t2.cross(n);
  // t1 = p / |p|, p = t - <t, n> n.
  const Vec3 g_p = (g_t1 - g_t1.dot(t1) * t1) / p_norm;
  const Vec3 g_hint = g_p - g_p.dot(n) * n;
  g_n += -g_p.dot(n) * hint - hint.dot(n) * g_p;
  if (c.tangent) {
    grad.tangent += g_hint;
  } else {
    // hint = q / |q|, q = e - <e, n> n (default_tangent).
    const Vec3 g_q = (g_hint - g_hint.dot(hint) * hint) / default_norm;
    g_n += -g_q.dot(n) * e - e.dot(n) * g_q;
  }
  // n = raw / |raw|.
  grad.normal += (g_n - g_n.dot(n) * n) / normal_norm;
}

}  // namespace

void PointContact::wrenches(const ContactData& c, double mu, const WrenchOptions& options,
                            double* out) const {
  WrenchOptions point = options;
  point.contact = ContactModel{};
  detail::fill_wrenches(c.contact, c.normal, c.tangent, c.center, 1, mu, point, out);
}

void PointContact::pull_back(const ContactData& c, double mu, const WrenchOptions& options,
                             const double* d_rows, ContactGradient& grad) const {
  pull_back_section(c, mu, 0.0, 0.0, detail::cached_section(ContactModel{}, options.edges),
                    options.torque_scale, d_rows, grad);
}

int SoftContact::rows(const WrenchOptions& options) const {
  return static_cast<int>(rows_per_contact(options.contact, options.edges));
}

void SoftContact::wrenches(const ContactData& c, double mu, const WrenchOptions& options,
                           double* out) const {
  detail::fill_wrenches(c.contact, c.normal, c.tangent, c.center, 1, mu, options, out);
}

void SoftContact::pull_back(const ContactData& c, double mu, const WrenchOptions& options,
                            const double* d_rows, ContactGradient& grad) const {
  const ContactModel& model = options.contact;
  pull_back_section(c, mu, model.gamma(mu), model.torsion_per_mu ? model.torsion : 0.0,
                    detail::cached_section(model, options.edges), options.torque_scale, d_rows,
                    grad);
}

bool gradient_batch(const GraspBatchView& b, const std::vector<double>& mus,
                    const BatchOptions& options, GradientBatch& out, const InterruptPoll& poll) {
  validate(b, mus, options.wrench);
  const Index n = b.count;
  const Index m = b.contacts_per_grasp;
  if (mus.size() != 1 && static_cast<Index>(mus.size()) != n) {
    std::ostringstream s;
    s << "mu: expected one friction value or one per grasp (" << n << "), got " << mus.size();
    throw std::invalid_argument(s.str());
  }
  const size_t un = static_cast<size_t>(n);
  out.value.assign(un, 0.0);
  out.mu.assign(un, 0.0);
  out.torque_scale.assign(un, 0.0);
  out.kink.assign(un, 0);
  out.contacts.setZero(n * m, 3);
  out.normals.setZero(n * m, 3);
  out.tangents.setZero(n * m, 3);
  out.center.setZero(n, 3);
  out.normal.setZero(n, 6);
  if (n == 0) return true;
  const PointContact point;
  const SoftContact soft;
  const bool is_soft = options.wrench.contact.type == ContactType::Soft;
  const WrenchModel& model = is_soft ? static_cast<const WrenchModel&>(soft) : point;
  const int rows = model.rows(options.wrench);
  return detail::parallel_chunks(n, options.chunk, options.threads, 8, poll, [&](Index g) {
    const double mu = mus[mus.size() == 1 ? 0 : static_cast<size_t>(g)];
    const double* z = b.centers ? (b.shared_center ? b.centers : b.centers + 3 * g) : nullptr;
    const Vec3 center = z ? Vec3(z[0], z[1], z[2]) : Vec3::Zero();
    const auto contact = [&](Index i) {
      const Index row = 3 * (g * m + i);
      return ContactData{b.contacts + row, b.normals + row, b.tangents ? b.tangents + row : nullptr,
                         center};
    };
    Wrenches w(m * rows, 6);
    for (Index i = 0; i < m; ++i)
      model.wrenches(contact(i), mu, options.wrench, w.data() + 6 * i * rows);
    // The pair test and the per-cone kink count assume point contacts (as quality_batch).
    const ContactLayout layout =
        is_soft ? ContactLayout{} : ContactLayout{b.contacts + 3 * g * m, m, rows};
    const WrenchGradient wg = wrench_gradient(w, options.method, layout, is_soft ? rows : 0);
    ContactGradient shared;  // centre, mu, torque scale: summed over the contacts
    for (Index i = 0; i < m; ++i) {
      ContactGradient cg;
      model.pull_back(contact(i), mu, options.wrench, wg.d_wrenches.data() + 6 * i * rows, cg);
      out.contacts.row(g * m + i) = cg.contact.transpose();
      out.normals.row(g * m + i) = cg.normal.transpose();
      out.tangents.row(g * m + i) = cg.tangent.transpose();
      shared.center += cg.center;
      shared.mu += cg.mu;
      shared.torque_scale += cg.torque_scale;
    }
    const size_t ug = static_cast<size_t>(g);
    out.value[ug] = wg.signed_quality;
    out.center.row(g) = shared.center.transpose();
    out.mu[ug] = shared.mu;
    out.torque_scale[ug] = shared.torque_scale;
    out.normal.row(g) = wg.normal.transpose();
    out.kink[ug] = wg.kink ? 1 : 0;
  });
}

}  // namespace fgrasp
