#pragma once
// The L1 grasp quality of Ferrari and Canny: Q_mu and its signed form Q^_mu (paper Sec. II-A,
// III-C) of the convex hull of the wrench points, by libqhull_r or the certified fast path.
#include "fgrasp/grasp.hpp"

namespace fgrasp {

/// What the hull computation met.
enum class HullStatus {
  Full,     ///< a full-dimensional hull from qhull's fast options ("Q0")
  Retried,  ///< qhull's fast options hit a precision error; merged options ("qhull", "C-0",
            ///< "Q12"), on the wrenches or on their whitened image, worked
  Flat,     ///< the wrench set spans less than R^6 at the rank band (tolerance.hpp): no interior
  Failed,   ///< qhull failed with every option set: flat along its thinnest direction
};

/// Which computation produced a QualityResult (the fast path's certificates, or qhull).
enum class Solver {
  Qhull,      ///< quality_qhull (Method::Qhull, or the fast path's fallback)
  Flat,       ///< fewer than 7 wrenches or at most two contacts: no interior, Q = 0
  PairTest,   ///< the contact-pair hyperplane through the origin supports W: Q = 0
  MinNorm,    ///< the minimum-norm point of conv W gave a separating direction: Q = 0
  Epa,        ///< the expanding polytope certified the facet nearest the origin
  Hull,       ///< the fast path's own certified 6-D hull gave Q^ = min_j lambda_j
  LocalHull,  ///< origin outside: a certified facet and the hull of the points that could lie on
              ///< a lower one gave Q^, without the full hull
};

/// A short name of a solver ("qhull", "flat", "pair", "min-norm", "epa", "hull",
/// "local-hull").
const char* to_string(Solver solver);

/// The quality of one wrench set.
struct QualityResult {
  double signed_quality = 0.0;  ///< Q^ = min_j lambda_j (snapped to 0 inside the tolerance band)
  double quality = 0.0;         ///< Q = Q^ if the grasp is force-closed, else 0
  bool force_closed = false;    ///< Q^ > quality_tolerance(W)
  int facets = 0;               ///< facets of the answer's polytope: qhull's hull, the EPA's
                                ///< inner one, the fast (local) hull's simplicial ones, or 1
                                ///< where one certified facet settled Q^; 0 for Flat / Failed
  HullStatus status = HullStatus::Full;
  Solver solver = Solver::Qhull;  ///< which computation answered
};

/// Q^ and Q of conv W by libqhull_r, one qhT per call, never writing to stdout or stderr: with
/// conv W = {x : <x, v_j> <= lambda_j}, unit v_j, Q^ = min_j lambda_j (paper Sec. III-C) and
/// Q = max(0, Q^) (Sec. II-A), under the tolerance policy of tolerance.hpp. qhull runs with "Q0";
/// a precision error retries with its merged default options, then "C-0", then "Q12", and then
/// all four on the whitened set (HullStatus::Retried; docs/algorithms/fast-quality.md). Degenerate
/// input, at the resolution of the rank band (tolerance.hpp):
/// a W spanning less than R^6 (one or two contacts, repeated contacts, all forces in a plane,
/// cones narrower than the band) has Q = 0 and Q^ = -dist(0, aff W) (Flat); rows within the band
/// of each other count as their centroid; where qhull fails on a nearly flat set, its thinnest
/// principal direction counts as the missing one (Failed). Throws only std::bad_alloc.
QualityResult quality_qhull(const Wrenches& w);

/// Which algorithm computes the quality.
enum class Method {
  Auto,   ///< the fast exact path where it can certify its answer, qhull elsewhere
  Qhull,  ///< always qhull: the reference oracle
  Fast,   ///< the fast exact path (with the same qhull fallback where it cannot certify)
};

/// What a caller needs from a wrench set; the fast path stops as early as that allows.
/// The fields of the QualityResult that evaluate() fills, for every method alike:
enum class Want {
  Quality,       ///< Q and force_closed; signed_quality = quality (Q^ itself is not computed)
  Signed,        ///< Q^, Q and force_closed
  ForceClosure,  ///< only whether Q > 0: force_closed, and quality = signed_quality = 1 / 0
};

/// How a wrench set was built, when the caller knows it: contact-major rows, `edges` rows per
/// contact, contact i at contacts[3 i .. 3 i + 2]. It lets the fast path run the contact-pair
/// test (docs/algorithms/fast-quality.md, step 2). A default (empty) layout disables the test.
/// Point contacts only: the test and the two-contact shortcut of step 1 assume that no wrench
/// turns about the line between two contacts, which soft contacts' torsion does; give wrench sets
/// of soft contacts the empty layout.
struct ContactLayout {
  const double* contacts = nullptr;  ///< (m, 3) row-major contact points c_i, or null
  Index count = 0;                   ///< m
  int edges = 0;                     ///< l: rows per contact
};

/// Quality of a wrench set by the chosen method (paper Sec. II-A: Q_mu; Sec. III-C: Q^_mu).
/// Method::Qhull runs quality_qhull; Auto and Fast run the fast exact path
/// (docs/algorithms/fast-quality.md) and fall back to quality_qhull wherever it cannot certify
/// its answer (Auto also for Q^ outside force closure of more than 128 rows). Every method
/// follows the tolerance policy of tolerance.hpp and agrees with quality_qhull to 1e-9, force
/// closure included, outside the band. Degenerate input: as quality_qhull. Throws only
/// std::bad_alloc. Deterministic: the result does not depend on the thread or on earlier calls.
QualityResult evaluate(const Wrenches& w, Method method, Want want);

/// As above, with the layout of W (enables the contact-pair test). A layout whose
/// count * edges differs from w.rows() is ignored.
QualityResult evaluate(const Wrenches& w, Method method, Want want, const ContactLayout& layout);

/// Convenience: evaluate(wrench_points(grasp, mu, options), Method::Auto, Want::Signed).
/// @throws std::invalid_argument as wrench_points.
QualityResult quality(const Grasp& grasp, double mu, const WrenchOptions& options = {});

}  // namespace fgrasp
