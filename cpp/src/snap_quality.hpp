#pragma once
// Private to the core: the tolerance policy of tolerance.hpp applied to a computed Q^.
#include "fgrasp/quality.hpp"

namespace fgrasp::detail {

/// The QualityResult of a computed Q^ (paper Sec. III-C) under the one tolerance policy:
/// |Q^| <= band snaps to exactly 0, force_closed iff Q^ > band, and quality = Q^ if force-closed,
/// else 0 (Sec. II-A). Every quality path (qhull and the fast path's certificates) ends here, so
/// they cannot disagree on what a value inside the band means. Throws nothing.
QualityResult snap_quality(double signed_q, double band, Solver solver, int facets,
                           HullStatus status = HullStatus::Full);

}  // namespace fgrasp::detail
