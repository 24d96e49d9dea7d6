#pragma once
// Private to the core: quality_qhull with the hyperplane that gave Q^, for the gradient of Q^.
#include <cmath>

#include "fgrasp/quality.hpp"

namespace fgrasp::detail {

/// The facet of qhull's hull whose offset is Q^.
struct QhullPlane {
  bool known = false;           ///< false for flat or failed hulls
  Vec6 normal = Vec6::Zero();   ///< its unit outward normal
  double runner_up = HUGE_VAL;  ///< the least offset of a facet on another hyperplane
};

/// quality_qhull (quality.hpp), also filling `plane` (if not null) where a hull was built.
QualityResult quality_qhull(const Wrenches& w, QhullPlane* plane);

}  // namespace fgrasp::detail
