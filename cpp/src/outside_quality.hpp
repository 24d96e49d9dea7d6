#pragma once
// Private to the fast quality path: the signed quality Q^ = min_j lambda_j (paper Sec. III-C)
// with the origin outside conv W, without building the whole hull.
#include "fast_quality.hpp"
#include "polytope6.hpp"

namespace fgrasp::detail {

/// Q^ of W when the origin is outside conv W, from a point x of conv W (Wolfe's minimum-norm
/// point, ideally run to convergence, or a recorded convex combination). `poly` must have been reset on W (its interior point
/// orients the facets). Returns false where it cannot certify an answer; the caller then builds
/// the full hull. On success `q` is Q^ (up to the certificate slack kCheckRel * scale) and
/// `facets` the facets of the local hull (1 where the first facet settled it).
///
/// 1. Upper bound: the supporting hyperplane of W with outward normal -x/|x| is rotated about
///    the points on it (gift wrapping) until six robustly independent points of W lie on it; it
///    is certified as a facet (all of W beneath it): Q^ <= B, its offset. If B <= -|x| (up to
///    the slack), Q^ = B, since Q^ >= -dist(0, conv W) >= -|x|.
/// 2. Which points can lie on a facet with offset below B: a facet with unit normal a through
///    w_i has a in the normal cone of conv W at w_i, so for every y in w_i + cone{w_k - w_i}
///    (the tangent cone, which also holds x - w_i), offset = <a, w_i> >= <a, y> >= -|y|. A point
///    y there with |y| < -B (found by a Lawson-Hanson non-negative least-squares walk towards
///    the origin) thus proves that every facet through w_i has offset > B: w_i is dropped.
/// 3. Every facet with offset below B has its six vertices among the points kept, so it is a
///    facet of their hull: that hull is built and certified like the full one, and each of its
///    facets below B that has all of W beneath it is a facet of conv W. Q^ is the least of
///    these offsets and B.
///
/// With a `hint` (WarmStart::Kind::Outside on the same rows) step 1 first tries the hinted
/// facet and step 2 first re-evaluates each dropped row's recorded cone point on the new rows;
/// rows the hint kept are kept. `record` receives the facet and the cone points of this call.
bool outside_min_offset(Polytope6& poly, const Wrenches& w, const Vec6& x, double scale,
                        double& q, int& facets, const WarmStart* hint = nullptr,
                        WarmStart* record = nullptr);

}  // namespace fgrasp::detail
