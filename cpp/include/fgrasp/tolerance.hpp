#pragma once
// The one tolerance policy of fgrasp. Every quality path (qhull, and the fast paths) uses it.
#include "fgrasp/types.hpp"

namespace fgrasp {

/// Relative tolerance on the signed quality Q^.
///
/// Facets through the origin are the common case for random grasps (for every contact pair the
/// wrenches of both contacts span a 5-D hyperplane through the origin): there Q^ is exactly 0 but
/// comes out of floating point as +-1e-17. The quality scales linearly with the wrenches, so the
/// band is relative to the largest wrench norm: |Q^| <= kQualityRelTol * max_ij |w_ij| is snapped
/// to 0, and a grasp is force-closed iff Q^ > that band.
inline constexpr double kQualityRelTol = 1e-10;

/// Relative threshold on the singular values of the centred wrench set below which the set is
/// treated as lower-dimensional (one or two contacts, repeated or collinear contacts).
inline constexpr double kRankRelTol = 1e-9;

/// Largest magnitude accepted for friction values, torque scales, contact coordinates and lever
/// arms, and the range [1 / kMaxMagnitude, kMaxMagnitude] for the norms of normals and tangents.
/// Beyond it squared norms and hull determinants would overflow or underflow in doubles and the
/// quality would be silently wrong, so such input is rejected instead (std::invalid_argument).
inline constexpr double kMaxMagnitude = 1e50;

/// Absolute tolerance band for a wrench set: kQualityRelTol * max(1, max row norm).
/// The floor of 1 keeps the band meaningful for tiny wrench sets (forces have unit normal
/// component, so |w| >= 1 always holds for wrenches built by fgrasp anyway).
double quality_tolerance(const Wrenches& w);

}  // namespace fgrasp
