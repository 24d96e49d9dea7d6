#pragma once
// Private to the core: a wrench set at the resolution of the rank band (tolerance.hpp,
// kRankRelTol): which directions of its affine hull are absent, dist(0, aff W), and which rows
// stand for one.
#include <vector>

#include "fgrasp/types.hpp"

namespace fgrasp::detail {

/// The affine hull of W, at a resolution `band`.
struct AffineHull {
  int dimension = 0;         ///< principal directions kept (6: W spans R^6)
  double offset = 0.0;       ///< dist(0, aff W): the centroid's part along the absent directions
  double thin_offset = 0.0;  ///< the centroid's part along the thinnest principal direction alone
  Vec6 mean = Vec6::Zero();  ///< the centroid c
  Eigen::Matrix<double, 6, 6> directions = Eigen::Matrix<double, 6, 6>::Identity();  ///< v_k
  Vec6 reach = Vec6::Zero();  ///< max_i |<w_i - c, v_k>| along each v_k
};

/// The principal directions v_k of the centred set (c the centroid, by an SVD) and, along each,
/// max_i |<w_i - c, v_k>|: a direction whose value is at most `band` is absent (every wrench lies
/// within `band` of the centroid along it). `offset` projects the centroid onto the orthonormal
/// absent directions; it is exact for a perturbation of W by a few ulps, so its absolute error is
/// about 1e-16 * max|w| times the ratio of the largest to the smallest kept singular value.
/// An empty W has dimension 0 and offset 0. Throws only std::bad_alloc.
AffineHull analyse_affine_hull(const Wrenches& w, double band);

/// True if two rows of w differ by a Euclidean distance in (0, radius]. Throws only std::bad_alloc.
bool has_close_rows(const Wrenches& w, double radius);

/// Rows closer than `radius` stand for one: the components of the pairs within `radius` (chains
/// included) are each replaced by their centroid, so that the result depends on the set of rows
/// and not on their order. Writes the result to `out` and returns true only if some pair of
/// distinct rows was that close (exact duplicates change nothing); `out` is untouched otherwise.
/// Deterministic; throws only std::bad_alloc.
bool merge_close_rows(const Wrenches& w, double radius, Wrenches& out);

/// The weights beta of least norm with sum_k beta_k w_{on_k} = target and sum_k beta_k = 1, for
/// rows `on` of w lying on the hyperplane <u, x> = |target|, u = target / |target| (the facet
/// through them with lambda a = target, or aff W with target its point nearest the origin): the
/// gradient's dQ^/dw_k = beta_k a (gradient.hpp). A QR of the reduced 6-equation system where the
/// rows span that hyperplane, else a complete orthogonal decomposition of the 7 x k system (the
/// reference the tests hold the first against). Throws only std::bad_alloc.
Eigen::VectorXd affine_weights(const Wrenches& w, const std::vector<Index>& on, const Vec6& target);

}  // namespace fgrasp::detail
