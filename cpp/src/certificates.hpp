#pragma once
// Private to the fast quality path: the certificate slacks and the checks shared by the
// expanding polytope (fast_quality.cpp), the full hull and the local hull (outside_quality.cpp).
#include "fgrasp/types.hpp"
#include "polytope6.hpp"

namespace fgrasp::detail {

// Certificate slacks, relative to max(1, max|w|); all far inside the 1e-10 band and far above
// the ~1e-15 rounding of 6-D dot products on these inputs.
inline constexpr double kVisibleRel = 1e-12;   // a point beyond a facet by less is beneath it
inline constexpr double kConvergeRel = 1e-12;  // EPA: stop when no point is further beyond
inline constexpr double kCheckRel = 1e-11;     // hull certificate: all points beneath all facets
inline constexpr double kOriginRel = 1e-14;    // the minimum-norm point has reached the origin

/// max(1, max_i |w_i|): the scale every slack is relative to.
double wrench_scale(const Wrenches& w);

/// Simplices (or affine bases) of points of W thinner than thin_threshold are left to
/// quality_qhull, and so are signed sets with two distinct rows closer than it. A plane through a
/// simplex of smallest height h tilts by up to ~1e-16 max|w| / h under rounding, which stays
/// within the 1e-9 the fast path promises only for h above ~1e-7 max|w|. That is also far above
/// the rank band (tolerance.hpp): a simplex of smallest height h is at least h / 6 wide along
/// every direction, so some wrench lies h / 12 from the centroid along it, and W is not flat.
inline constexpr double kThinRel = 2e-7;

/// kThinRel * scale.
inline double thin_threshold(double scale) { return kThinRel * scale; }

/// Greedy completion of an affinely independent set s[0..size) of rows of w to 7 points: each
/// step adds the point farthest from the current affine hull. Returns the last (smallest)
/// distance, 0 on failure.
double extend_simplex(const Wrenches& w, int* s, int size);

/// The hull certificate (Mehlhorn et al., "Checking geometric programs") of a polytope built on
/// the rows of `points`: the complex is closed (symmetric adjacency; ridges are matched on
/// insertion), every facet passes through its vertices with the interior point beneath it, and
/// every point is beneath every facet up to `check`; then the facets' hyperplanes are exactly
/// those of conv(points) (docs/algorithms/fast-quality.md). `nearest` gets the facet of least
/// offset. False if any check fails.
bool certify_hull(const Polytope6& poly, const Wrenches& points, double check, int& nearest);

/// The hyperplane of the facet through the six points v of poly, computed canonically: from the
/// first six of its points (within `check` of it, in label order; label[p] is p's row in W, null:
/// p itself) whose successive residuals exceed `thin`. So one facet gives the same bits whichever
/// search found it and whichever of its points it stored (docs/algorithms/fast-quality.md,
/// "Canonical planes"). False if a plane is too thin to orient, or if the six picked span a
/// hyperplane whose offset differs from that of v's own by more than `check` (a neighbouring facet
/// beside a nearly collapsed cone: the caller then falls back).
bool canonical_plane(const Polytope6& poly, const std::array<int, 6>& v, const int* label,
                     double check, double thin, Polytope6::Facet& out);

}  // namespace fgrasp::detail
