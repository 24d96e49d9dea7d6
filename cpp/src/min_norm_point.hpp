#pragma once
// Private to the fast quality path: Wolfe's minimum-norm point of conv W (the GJK idea in 6-D).
#include "fgrasp/types.hpp"

namespace fgrasp::detail {

/// Result of the minimum-norm-point computation.
struct MinNormPoint {
  enum class Kind {
    Separated,  ///< a direction u with min_i <w_i, u> >= -slack: the origin is (nearly) outside
    Inside,     ///< 7 affinely independent points whose simplex holds the origin strictly
    Touching,   ///< converged with the origin on or within |x| of conv W (lower-dim face)
    Failed,     ///< iteration limit or a numerically dependent active set
  };
  Kind kind = Kind::Failed;
  Vec6 x = Vec6::Zero();   ///< the last iterate: a point of conv W
  int simplex[7] = {};     ///< the active set (row indices)
  double weights[7] = {};  ///< x's convex weights on the active set (up to rounding)
  int size = 0;            ///< its size
};

/// Wolfe's minimum-norm-point algorithm (Wolfe 1976; step 3 of docs/algorithms/fast-quality.md)
/// on the rows of w, stopping at the first iterate that separates by the given slack
/// (Separated), at a full simplex around the origin (Inside) or at convergence (Touching); a
/// numerically dependent active set or 200 major steps give Failed. Deterministic; throws nothing.
/// `start` (optional, `start_size` <= 6 rows, e.g. a nearby set's active set) replaces the
/// nearest row as the first iterate when the least-norm point of its affine hull has positive
/// weights; the result is the same point, reached in fewer steps.
MinNormPoint min_norm_point(const Wrenches& w, double slack, const int* start = nullptr,
                            int start_size = 0);

}  // namespace fgrasp::detail
