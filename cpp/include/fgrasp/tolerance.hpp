#pragma once
// The one tolerance policy of fgrasp, and the limits on the size of its input. Every quality path
// (qhull, and the fast paths) uses them.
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

/// Relative resolution of the wrench set: with band = rank_tolerance(W), structure of W smaller
/// than the band is not resolved, so that Q^ does not depend on the rounding of the input.
/// - A principal direction v of the centred set (centroid c) along which every wrench lies within
///   the band of the centroid, max_i |<w_i - c, v>| <= band, counts as absent: W spans less than
///   R^6 (one or two contacts, repeated contacts, mu = 0 or mu so small that each cone is within
///   the band of a point or a line). Such a W has Q = 0 and Q^ = -dist(0, aff W), the distance
///   to the affine hull of the directions kept (HullStatus::Flat).
/// - A row within the band of an earlier row counts as that row (a cone narrower than the band is
///   one point, also in a full-dimensional set).
/// A cone of friction mu at a contact whose wrench has norm |w| is about mu * |w| wide, so a
/// single contact switches from "one point" to "the cone's plane" at mu of order kRankRelTol
/// (docs/algorithms/fast-quality.md gives the numbers of an example).
inline constexpr double kRankRelTol = 1e-10;

/// Largest magnitude accepted for friction values, torque scales, contact coordinates and lever
/// arms, and the range [1 / kMaxMagnitude, kMaxMagnitude] for the norms of normals and tangents.
/// Beyond it squared norms and hull determinants would overflow or underflow in doubles and the
/// quality would be silently wrong, so such input is rejected instead (std::invalid_argument).
inline constexpr double kMaxMagnitude = 1e50;

/// Limits on the size of the input, so that memory and time stay bounded: cone edges per contact
/// in [3, kMaxEdges], at most kMaxContacts contacts per grasp (so at most kMaxEdges * kMaxContacts
/// wrench rows per hull; a hull's cost grows steeply with its rows, about a minute for 3 contacts
/// of 1024 edges) and at most kMaxSamples grasps per sample_generic call. Beyond them the core
/// throws std::invalid_argument naming the argument.
inline constexpr int kMaxEdges = 1024;
inline constexpr int kMaxContacts = 256;
inline constexpr Index kMaxSamples = 2147483647;  // 2^31 - 1
/// The most wrench rows of one grasp (kMaxEdges * kMaxContacts, what point contacts can reach):
/// soft contacts have more rows per contact (cone.hpp, rows_per_contact) and meet it sooner.
inline constexpr Index kMaxWrenchRows = Index{kMaxEdges} * kMaxContacts;

/// Absolute tolerance band for a wrench set: kQualityRelTol * max(1, max row norm).
/// The floor of 1 keeps the band meaningful for tiny wrench sets (forces have unit normal
/// component, so |w| >= 1 always holds for wrenches built by fgrasp anyway).
double quality_tolerance(const Wrenches& w);

/// Absolute resolution of a wrench set (see kRankRelTol): kRankRelTol * max(1, max row norm).
double rank_tolerance(const Wrenches& w);

}  // namespace fgrasp
