#pragma once
// Private to the fast quality path: the signed quality Q^ with the origin outside conv W.
#include "fast_quality.hpp"
#include "polytope6.hpp"

namespace fgrasp::detail {

/// Q^ = min_j lambda_j of W (paper Sec. III-C) when the origin is outside conv W, without the
/// full hull: a gift-wrapped facet bounds Q^ <= B, rows proven to lie on no facet below B are
/// dropped, and the certified hull of the rest gives the facets below B (the local hull of
/// docs/algorithms/fast-quality.md). `x` is a point of conv W (Wolfe's minimum-norm point, or a
/// recorded convex combination); `poly` must have been reset on W. On success `q` is Q^ up to
/// kCheckRel * scale and `facets` the local hull's facets (1 where the bound settled it); false
/// where it cannot certify an answer (the caller builds the full hull). `hint` (Outside, same
/// rows) starts from a nearby call's certificates, `record` gets this call's. Throws only
/// std::bad_alloc.
bool outside_min_offset(Polytope6& poly, const Wrenches& w, const Vec6& x, double scale, double& q,
                        int& facets, const WarmStart* hint = nullptr, WarmStart* record = nullptr);

}  // namespace fgrasp::detail
