#pragma once
#include <vector>
// A grasp g = (c_1..c_m, n_1..n_m, z) and the wrench points of its linearised cones.
#include <optional>

#include "fgrasp/cone.hpp"
#include "fgrasp/types.hpp"

namespace fgrasp {

/// A grasp: m contacts with inward normals (need not be unit; zero is an error), optional first
/// tangent directions for the cone edges, and the centre of mass z (paper Sec. II-A).
struct Grasp {
  Points3 contacts;                 ///< (m, 3) contact points c_i
  Points3 normals;                  ///< (m, 3) inward normals n_i (normalised on use)
  std::optional<Points3> tangents;  ///< (m, 3) first cone-edge directions; default_tangent if empty
  Vec3 center = Vec3::Zero();       ///< centre of mass z
};

/// How wrench points are built from a grasp.
struct WrenchOptions {
  int edges = 8;              ///< cone edges l per contact, in [3, kMaxEdges]
  double torque_scale = 1.0;  ///< torque multiplier (GraspIt: 1 / max radius); the paper uses 1
  ContactModel contact;       ///< point (the paper's) or soft contacts (cone.hpp)
  /// The circumscribed polytope of the true limit surface instead of the inscribed one (cone
  /// sections scaled by section_circumscribe_factor): the upper end of quality_bounds.
  bool circumscribed = false;
};

/// The wrench points of a grasp, (m * rows_per_contact(contact, edges), 6), contact-major (the
/// rows of contact i are consecutive). Point contacts: w_ij = (f_ij, s (c_i - z) x f_ij), one per
/// cone edge (paper Sec. II-A, s = torque_scale); soft contacts: w = (f, s (c_i - z) x f + s tau
/// n_i) over the points (f, tau) of soft_section (docs/algorithms/contacts.md).
/// @throws std::invalid_argument on bad shapes, non-finite values, mu < 0, edges outside
///         [3, kMaxEdges], more than kMaxContacts contacts, more than kMaxWrenchRows rows, a bad
///         contact model, a zero normal or a tangent parallel to its normal (messages name the
///         argument).
Wrenches wrench_points(const Grasp& grasp, double mu, const WrenchOptions& options = {});

/// Checks a grasp's shapes and values; the message names the offending argument.
/// @throws std::invalid_argument
void validate(const Grasp& grasp);
void validate(const WrenchOptions& options);
void validate_mu(double mu);

/// Checks that m contacts under these options give at most kMaxWrenchRows wrench rows.
/// @throws std::invalid_argument "edges: ..." otherwise.
void validate_rows(Index m, const WrenchOptions& options);

namespace detail {
/// Checks the number of contacts of a grasp against kMaxContacts (tolerance.hpp).
/// @throws std::invalid_argument "contacts: expected at most ..." if there are more.
void validate_contact_count(Index m);

/// Checks the centre of mass of grasp g (null: the origin, nothing to check).
/// @throws std::invalid_argument "center: grasp g ..." if it is not finite or beyond kMaxMagnitude.
void validate_center(const double* center, Index g);

/// Checks contact i of grasp g, given as raw 3-vectors (tangent null: default_tangent; center
/// null: the origin): finite values within kMaxMagnitude, a lever arm (c - center) * torque_scale
/// within it, a non-zero normal and a tangent with norms in [1 / kMaxMagnitude, kMaxMagnitude],
/// a tangent not parallel to its normal. The batch and the single-grasp checks both use it.
/// @throws std::invalid_argument "<contacts|normals|tangents>: grasp g, contact i ..."
void validate_contact(const double* contact, const double* normal, const double* tangent,
                      const double* center, double torque_scale, Index g, Index i);

/// Writes the wrenches of one grasp given as raw row-major arrays (m x 3 each; tangents may be
/// null) into `out` ((m * edges) x 6, row-major). Inputs are assumed validated.
void fill_wrenches(const double* contacts, const double* normals, const double* tangents,
                   const Vec3& center, Index m, double mu, const WrenchOptions& options,
                   double* out);

/// soft_section(model, edges) (cone.hpp), kept per thread: wrench sets are built millions of
/// times with the same few sections. The reference stays valid for the thread's lifetime.
const std::vector<Vec3>& cached_section(const ContactModel& model, int edges);

/// What fill_wrenches takes from a contact before the friction value enters: the unit normal,
/// the tangent frame (t1, t2) and the lever arm torque_scale * (c - center).
struct ContactFrame {
  Vec3 n, t1, t2, r;
};

/// The frames of one grasp's m contacts (arguments as fill_wrenches), for building its wrenches
/// at many friction values with assemble_wrenches.
std::vector<ContactFrame> contact_frames(const double* contacts, const double* normals,
                                         const double* tangents, const Vec3& center, Index m,
                                         const WrenchOptions& options);

/// fill_wrenches from the contacts' frames: the same rows, to the bit.
void assemble_wrenches(const std::vector<ContactFrame>& frames, double mu,
                       const WrenchOptions& options, double* out);
}  // namespace detail

}  // namespace fgrasp
