#pragma once
// Private to the core: the fast exact quality path, certified early rejects that prove Q = 0, an
// expanding-polytope solver for Q when the origin is inside conv W, and a small certified 6-D
// hull for the signed Q^ when it is outside. qhull (quality_qhull) stays the reference and the
// fallback for everything this path cannot certify.
#include <array>
#include <optional>
#include <vector>

#include "fgrasp/quality.hpp"

namespace fgrasp {

/// Certificates of one fast_quality call, to start the next on a nearby wrench set from (see
/// fast_quality). Indices are rows of the wrench set; a cone generator index equal to `rows`
/// stands for the point x of conv W given by `near_points` and `near_weights`.
struct WarmStart {
  enum class Kind { None, Inside, Outside };
  Kind kind = Kind::None;
  Index rows = 0;
  std::vector<int> inner;          ///< Inside: the EPA polytope's vertices in insertion order
  std::array<int, 7> simplex{};    ///< Outside: the simplex of W that orients the facets
  std::array<int, 6> facet{};      ///< Outside: the facet that gave Q^
  int near_size = 0;               ///< Wolfe's point x = sum_t near_weights[t] w[near_points[t]]
                                   ///< where the origin was outside or on the boundary (0: none)
  std::array<int, 7> near_points{};
  std::array<double, 7> near_weights{};
  struct Cone {                    ///< w_i + sum_k lam[k] (g_k - w_i) dropped row i
    int size = 0;                  ///< 0: not tested; -1: tested and kept
    std::array<int, 6> gen{};
    std::array<double, 6> lam{};
  };
  std::vector<Cone> cones;         ///< Outside: one per row
};

/// Method::Auto computes the signed quality of wrench sets larger than this with qhull when the
/// origin is outside conv W: a simplicial hull of many points has many more facets than qhull's
/// merged one (measured: the fast hull is still 3-7x faster than qhull "Q0" at 96 points, m = 6,
/// l = 16; beyond 128 points it is untested). Method::Fast always tries its own hull first.
inline constexpr Index kAutoHullPoints = 128;

/// Q, Q^ or force closure of conv W (paper Sec. II-A, III-C) by certified fast computations, or
/// std::nullopt where none of them can certify the answer (the caller then runs quality_qhull).
/// Fields: as evaluate() documents per Want (for Want::ForceClosure only force_closed, with
/// quality = signed_quality = 1 / 0; for Want::Quality signed_quality = quality).
///
/// Tolerance policy (tolerance.hpp; band = quality_tolerance(w) = kQualityRelTol * max(1, max|w|)):
/// |Q^| <= band snaps to 0, force-closed iff Q^ > band, exactly as quality_qhull. Every
/// answer rests on a certificate whose own slack is at most 1e-12 * max(1, max|w|):
///  - Q^ <= band: a hyperplane with W on one side and the origin at most band inside it
///    (the pair test, the minimum-norm point's separating direction, the EPA's last facet);
///  - Q^ >= -band: the minimum-norm point x of conv W (x is in conv W) has |x| <= band, and
///    Q^ >= -dist(0, conv W) always;
///  - Q = lambda > band: the EPA's inner polytope contains the origin (so Q >= lambda) and its
///    nearest facet supports W up to 1e-12 (so Q <= lambda + 1e-12);
///  - Q^ from the hull: every facet of a closed simplicial complex with vertices in W supports W;
///  - Q^ from the local hull: a certified facet gives Q^ <= B; a point y of the tangent cone of
///    conv W at w with |y| < -B proves that no facet through w is below B; the facets below B
///    are then facets of the hull of the remaining points, certified like the full hull's.
///
/// Steps, cheapest first, each stopping as early as `want` allows:
///  1. fewer than 7 rows, or a layout with at most two contacts: W has no interior, Q = 0
///     (for Want::Signed the flat Q^ = -dist(0, aff W) is left to quality_qhull);
///  2. the contact-pair test (needs `layout`, m >= 3): for a pair (i, j) the functional vanishing
///     on both contacts' wrenches is rotation about the line c_i c_j, which at contact k reads
///     <f, a_k> with a_k = (c_j - c_i) x (c_k - c_i). If every other contact's cone edges give it
///     one sign, that hyperplane through the origin supports W and Q = 0. This tests the
///     linearised cones exactly (the true-cone test |a.n| >= mu |a_t| rejects fewer);
///  3. Wolfe's minimum-norm point of conv W (the GJK idea in 6-D), stopped as soon as some
///     iterate x gives min_i <w_i, x> >= -0.01 band |x|: then Q <= 0.01 band, Q = 0;
///  4. the expanding polytope (EPA; Zheng, T-RO 2013) from the minimum-norm simplex: take the
///     facet nearest the origin, add the support point of W along its normal while it lies
///     beyond the facet by more than 1e-12 max(1, max|w|); Want::ForceClosure stops as soon as
///     the inner polytope's distance exceeds the band;
///  5. Want::Signed with the origin outside (Q^ <= band proven by step 2, 3 or 4): Wolfe's
///     algorithm run to convergence gives a point x of conv W, so Q^ >= -dist(0, conv W) >= -|x|;
///     with |x| <= band, Q^ = 0 (the Q^ = 0 plateau of a pair hyperplane through the origin).
///     Otherwise the local hull (outside_quality.hpp, Solver::LocalHull): a facet found by gift
///     wrapping from the supporting hyperplane facing the origin bounds Q^ <= B; every point of
///     W that a cone-distance test proves to lie on no facet below B is dropped, and the
///     certified hull of the rest gives the facets below B (each checked against all of W).
///     Where the facet passes through the nearest point (B <= -|x| up to the slack) or no other
///     point is kept, it settles Q^ alone (facets = 1). Where any step cannot certify, a
///     beneath-beyond (Quickhull-ordered) simplicial hull of all of W (Solver::Hull), certified
///     as in Mehlhorn et al. "Checking geometric programs": closed, every facet through its
///     vertices with an interior point beneath, every point of W (hence the vertex opposite
///     each ridge: local convexity) beneath every facet; the nearest facet is then recomputed
///     from its vertices. Without pre-merging its facets are qhull "Q0"'s simplicial facets.
/// Degenerate input: a wrench set that is flat, or nearly so by quality_qhull's criterion
/// (singular values below kRankRelTol), is left to quality_qhull, so the Flat policy is the same.
/// Thin simplices, topology errors and iteration or size limits give std::nullopt.
/// Throws nothing beyond std::bad_alloc. Uses thread_local work buffers only: reentrant, and the
/// result depends on nothing but the arguments.
///
/// Warm starts: `record` (if given) receives the certificates of this call, and a later call on
/// a nearby wrench set (the same rows moved a little, as in a finite-difference stencil) given
/// them as `hint` starts its search there: the EPA from the recorded inner polytope, the signed
/// Q^ outside force closure from the recorded facet and the recorded cone points of the points
/// it dropped (outside_quality.hpp). Each warm answer is certified from scratch, and the answer's
/// hyperplane is always recomputed from its six vertices in index order, so a hint changes the
/// result only where two facets tie within the certificate slack; a hint that does not fit
/// costs the time to find that out, and the cold search runs.
std::optional<QualityResult> fast_quality(const Wrenches& w, Want want,
                                          const ContactLayout& layout = {},
                                          Index max_hull_points = 4095,
                                          const WarmStart* hint = nullptr,
                                          WarmStart* record = nullptr);

namespace detail {

/// The contact-pair test (step 2 of fast_quality): true if some pair hyperplane through the
/// origin has every wrench of the other contacts on one side (up to rounding), proving Q = 0.
/// Needs a layout with count * edges == w.rows() and count >= 3; returns false otherwise.
bool pair_test_rejects(const Wrenches& w, const ContactLayout& layout);

}  // namespace detail

}  // namespace fgrasp
