#pragma once
// Exact derivatives of the signed quality Q^ (paper Sec. III-C) from the facet its certificate
// names, and by the chain rule through the wrench points w_ij(c, n, t, mu, z, s) to the grasp
// (docs/algorithms/gradients.md).
#include <cstdint>
#include <vector>

#include "fgrasp/batch.hpp"
#include "fgrasp/quality.hpp"

namespace fgrasp {

/// Q^ of one wrench set with its derivative with respect to every wrench point.
struct WrenchGradient {
  double signed_quality = 0.0;  ///< Q^, as evaluate(w, method, Want::Signed)
  Wrenches d_wrenches;          ///< (rows, 6): dQ^ / dw_k
  /// The unit outward normal a of the hyperplane that gives Q^ (h_W(a) = Q^ for the support
  /// function h_W): the wrench direction the contacts can apply least of. Zero where W is flat
  /// with the origin in its affine hull and no hyperplane was found.
  Vec6 normal = Vec6::Zero();
  /// The minimum is attained by more than one facet (or by a facet with more points on it than
  /// its contacts' structure explains) within kKinkRel * max(1, max|w|): d_wrenches is then the
  /// subgradient of the canonical answering facet, one of several.
  bool kink = false;
  Solver solver = Solver::Qhull;  ///< which computation answered Q^
};

/// Two offsets (or a point and a hyperplane) closer than kKinkRel * max(1, max|w|) count as tied.
inline constexpr double kKinkRel = 1e-9;

/// The derivative of Q^ with respect to the wrench points, from the facet <a, x> = lambda (|a| = 1)
/// that the certificate names: with the points w_k on it and lambda a = sum_k beta_k w_k,
/// sum_k beta_k = 1 (beta of least norm), dQ^/dw_k = beta_k a. A flat W has Q^ = -dist(0, aff W)
/// = -|p| with p = sum_k beta_k w_k its point nearest the origin: dQ^/dw_k = -beta_k p / |p|. On
/// the Q^ = 0 plateau (|Q^| inside the band) the derivative is 0. `layout` enables the pair test
/// and the per-contact count of the kink test; without one, `contact_rows` > 0 (soft contacts)
/// counts each block of that many rows by the affine rank of its points on the facet. Throws only
/// std::bad_alloc.
WrenchGradient wrench_gradient(const Wrenches& w, Method method, const ContactLayout& layout = {},
                               Index contact_rows = 0);

/// One contact's data, as raw 3-vectors (tangent null: default_tangent of the normal).
struct ContactData {
  const double* contact = nullptr;
  const double* normal = nullptr;
  const double* tangent = nullptr;
  Vec3 center = Vec3::Zero();
};

/// Derivatives of a scalar with respect to one contact's data and the grasp-wide parameters it
/// shares (accumulated: pull_back adds to them).
struct ContactGradient {
  Vec3 contact = Vec3::Zero();
  Vec3 normal = Vec3::Zero();
  Vec3 tangent = Vec3::Zero();  ///< zero when the tangent is the default one
  Vec3 center = Vec3::Zero();
  double mu = 0.0;
  double torque_scale = 0.0;
};

/// A contact's wrench rows as a function of its data: how one contact becomes its rows, and the
/// pull-back of a derivative with respect to those rows to the contact's data (the vector-Jacobian
/// product of the rows' derivatives). One per contact model of cone.hpp (options.contact).
struct WrenchModel {
  virtual ~WrenchModel() = default;
  /// Rows per contact.
  virtual int rows(const WrenchOptions& options) const = 0;
  /// The contact's rows(options) x 6 wrench rows, row-major, into `out`.
  virtual void wrenches(const ContactData& c, double mu, const WrenchOptions& options,
                        double* out) const = 0;
  /// Adds to `grad` the derivative of a scalar whose derivative with respect to the rows is
  /// d_rows (rows(options) x 6, row-major).
  virtual void pull_back(const ContactData& c, double mu, const WrenchOptions& options,
                         const double* d_rows, ContactGradient& grad) const = 0;
};

/// The point contact of the linearised Coulomb cone (paper Sec. II-A): rows
/// w_ij = (f_ij, s (c - z) x f_ij) with f_ij = n^ + mu (cos phi_j t1 + sin phi_j t2), n^ = n / |n|,
/// t1 the normalised projection of t onto the tangent plane, t2 = n^ x t1, as fill_wrenches.
struct PointContact final : WrenchModel {
  int rows(const WrenchOptions& options) const override { return options.edges; }
  void wrenches(const ContactData& c, double mu, const WrenchOptions& options,
                double* out) const override;
  void pull_back(const ContactData& c, double mu, const WrenchOptions& options,
                 const double* d_rows, ContactGradient& grad) const override;
};

/// A soft finger, decoupled or elliptic (options.contact, docs/algorithms/contacts.md): rows
/// w_k = (f_k, s (c - z) x f_k + s gamma c_k n^) with f_k = n^ + mu (a_k t1 + b_k t2) over the
/// points (a_k, b_k, c_k) of soft_section, gamma = options.contact.gamma(mu) (so d/dmu also
/// moves gamma with torsion_per_mu), as fill_wrenches.
struct SoftContact final : WrenchModel {
  int rows(const WrenchOptions& options) const override;
  void wrenches(const ContactData& c, double mu, const WrenchOptions& options,
                double* out) const override;
  void pull_back(const ContactData& c, double mu, const WrenchOptions& options,
                 const double* d_rows, ContactGradient& grad) const override;
};

/// Q^ and its derivatives for N grasps (docs/algorithms/gradients.md), row-major outputs.
struct GradientBatch {
  std::vector<double> value;         ///< (N) Q^
  MatrixRM contacts, normals;        ///< (N * m, 3) dQ^/dc_i, dQ^/dn_i
  MatrixRM tangents;                 ///< (N * m, 3) dQ^/dt_i (zero without tangents)
  MatrixRM center;                   ///< (N, 3) dQ^/dz
  std::vector<double> mu;            ///< (N) dQ^/dmu
  std::vector<double> torque_scale;  ///< (N) dQ^/ds
  MatrixRM normal;                   ///< (N, 6) the answering hyperplane's outward normal
  std::vector<std::uint8_t> kink;    ///< (N) 1 where the minimum is attained more than once
};

/// Q^ and its derivatives with respect to every input of every grasp of the batch at one friction
/// value (mus of size 1) or one per grasp (size N), in parallel (options.threads; each grasp is
/// independent, so the result does not depend on the thread count). options.group is ignored.
/// Validates as quality_batch. Returns false if `poll` asked to stop.
/// @throws std::invalid_argument as validate, or for a mus of another size.
bool gradient_batch(const GraspBatchView& batch, const std::vector<double>& mus,
                    const BatchOptions& options, GradientBatch& out,
                    const InterruptPoll& poll = {});

}  // namespace fgrasp
