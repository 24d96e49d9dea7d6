#pragma once
// The L1 grasp quality of Ferrari and Canny: Q_mu and its signed form Q^_mu (paper Sec. II-A,
// III-C), computed from the convex hull of the wrench points with libqhull_r.
#include "fgrasp/grasp.hpp"

namespace fgrasp {

/// What the hull computation met.
enum class HullStatus {
  Full,        ///< a full-dimensional hull from qhull's fast options ("Q0")
  Retried,     ///< qhull's fast options hit a precision error; the merged default options worked
  Flat,        ///< the wrench set spans less than R^6: no interior
  Failed,      ///< qhull failed with every option set: flat along its thinnest direction
};

/// The quality of one wrench set.
struct QualityResult {
  double signed_quality = 0.0;  ///< Q^ = min_j lambda_j (snapped to 0 inside the tolerance band)
  double quality = 0.0;         ///< Q = Q^ if the grasp is force-closed, else 0
  bool force_closed = false;    ///< Q^ > quality_tolerance(W)
  int facets = 0;               ///< facets of the hull (0 for Flat / Failed)
  HullStatus status = HullStatus::Full;
};

/// Q^ and Q of conv W by libqhull_r, one qhT per call, never writing to stdout or stderr.
///
/// Full-dimensional W: conv W = {x : <x, v_j> <= lambda_j} with unit v_j; Q^ = min_j lambda_j
/// (paper Sec. III-C), Q = max(0, Q^) (Sec. II-A) under the tolerance policy of tolerance.hpp:
/// |Q^| inside the band becomes exactly 0 (a facet through the origin), so Q = 0 there.
/// qhull runs with "Q0" (no pre-merging; about 3x faster than merged facets and exact to 1e-15 on
/// these inputs); a precision error retries once with qhull's merged default options.
///
/// Lower-dimensional W (one or two contacts, repeated contacts, all forces in a plane...) has no
/// interior, so Q = 0. Its flat hull is the limit of thin polytopes whose two facets along the
/// missing direction v have offsets +-<p, v>; we define Q^ = -dist(0, aff W) (0 when the origin
/// lies in the affine hull), the value of those two facets. If qhull fails on a nearly flat set
/// (Failed), the thinnest principal direction is taken as the missing one.
QualityResult quality_qhull(const Wrenches& w);

/// Which algorithm computes the quality.
enum class Method {
  Auto,   ///< the fast exact path where it can certify its answer, qhull elsewhere
  Qhull,  ///< always qhull: the reference oracle
  Fast,   ///< the fast exact path (with the same qhull fallback where it cannot certify)
};

/// What a caller needs from a wrench set; the fast path stops as early as that allows.
enum class Want {
  Quality,      ///< Q (0 unless force-closed)
  Signed,       ///< Q^
  ForceClosure, ///< only whether Q > 0 (quality fields then hold 1 / 0)
};

/// Quality of a wrench set by the chosen method. Every method follows the tolerance policy of
/// tolerance.hpp and agrees with quality_qhull to 1e-9 outside the tolerance band.
QualityResult evaluate(const Wrenches& w, Method method, Want want);

/// Convenience: quality of one grasp at friction mu.
QualityResult quality(const Grasp& grasp, double mu, const WrenchOptions& options = {});

}  // namespace fgrasp
