#pragma once
// Private to the core: the fast exact quality path behind evaluate() (Method::Auto, Method::Fast).
// docs/algorithms/fast-quality.md describes its steps, certificates and tolerance policy.
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "fgrasp/quality.hpp"

namespace fgrasp {

/// The certificates of one fast_quality call, to warm-start the next on a nearby wrench set
/// (docs/algorithms/fast-quality.md, "Warm starts"). Indices are rows of the wrench set; a cone
/// generator index equal to `rows` stands for the point x given by near_points and near_weights.
struct WarmStart {
  enum class Kind { None, Inside, Outside };
  Kind kind = Kind::None;
  Index rows = 0;
  std::vector<int> inner;        ///< Inside: the EPA polytope's vertices in insertion order
  std::array<int, 7> simplex{};  ///< Outside: the simplex of W that orients the facets
  std::array<int, 6> facet{};    ///< Outside: the facet that gave Q^
  int near_size = 0;             ///< Wolfe's point x = sum_t near_weights[t] w[near_points[t]]
                                 ///< where the origin was outside or on the boundary (0: none)
  std::array<int, 7> near_points{};
  std::array<double, 7> near_weights{};
  struct Cone {    ///< w_i + sum_k lam[k] (g_k - w_i) dropped row i
    int size = 0;  ///< 0: not tested; -1: tested and kept
    std::array<int, 6> gen{};
    std::array<double, 6> lam{};
  };
  std::vector<Cone> cones;  ///< Outside: one per row
  /// The facet whose offset is Q^ (rows of W), for the gradient of Q^ (gradient.hpp): the EPA's
  /// certified facet, or the local or full hull's least one. answer_size 0: none recorded.
  int answer_size = 0;
  std::array<int, 6> answer{};
  /// The answer's hyperplane <answer_normal, x> = answer_offset (|answer_normal| = 1, W beneath
  /// it) as the certificate computed it, so that the gradient need not solve for it again.
  std::array<double, 6> answer_normal{};
  double answer_offset = 0.0;
  /// The least offset of a facet of the answer's polytope on another hyperplane (HUGE_VAL: none
  /// known), so that the gradient can tell where the minimum is attained twice (a kink).
  double runner_up = HUGE_VAL;
};

/// Method::Auto computes the signed quality of wrench sets larger than this with qhull when the
/// origin is outside conv W: a simplicial hull of many points has many more facets than qhull's
/// merged one (measured: the fast hull is still 3-7x faster than qhull "Q0" at 96 points, m = 6,
/// l = 16; beyond 128 points it is untested). Method::Fast always tries its own hull first.
inline constexpr Index kAutoHullPoints = 128;

/// Q, Q^ or force closure of conv W (paper Sec. II-A, III-C) from certified computations (pair
/// test, minimum-norm point, expanding polytope, local or full hull of at most max_hull_points
/// rows), or std::nullopt where none certifies its answer: the caller then runs quality_qhull.
/// Fields and tolerance policy as evaluate(). Degenerate W: fewer than 7 rows or two contacts give
/// Q = 0 (Solver::Flat) except for Want::Signed; that, any other flat or nearly flat W (simplices
/// thinner than thin_threshold, Q within twice the rank band of 0) and Q^ outside conv W for
/// rows closer than thin_threshold give std::nullopt. `record` gets this call's certificates,
/// `hint` starts from a nearby call's: they change the time, and the result only where two facets
/// tie within the certificate slack. Throws only std::bad_alloc; reentrant (thread_local buffers),
/// deterministic.
std::optional<QualityResult> fast_quality(const Wrenches& w, Want want,
                                          const ContactLayout& layout = {},
                                          Index max_hull_points = 4095,
                                          const WarmStart* hint = nullptr,
                                          WarmStart* record = nullptr);

/// evaluate() (quality.hpp), warm-started from `hint` and recording this call's certificates into
/// `record` (either may be null; Method::Qhull ignores both): as fast_quality, they change the
/// time, and the result only where two facets tie within the certificate slack.
QualityResult evaluate(const Wrenches& w, Method method, Want want, const ContactLayout& layout,
                       const WarmStart* hint, WarmStart* record);

namespace detail {

/// The contact-pair test (step 2 of fast_quality): true if some hyperplane through the origin
/// that holds both wrench sets of a contact pair has every wrench of the other contacts on one
/// side (up to rounding), proving Q = 0. Needs a layout with count * edges == w.rows() and
/// count >= 3; returns false otherwise. Throws nothing.
bool pair_test_rejects(const Wrenches& w, const ContactLayout& layout);

/// The side of the hyperplane through the origin that holds the wrenches of contacts i and j
/// (the pair test's hyperplane) on which every force of the other contacts lies, up to the
/// pair test's rounding: 1 or -1, 0 where all lie on it, kBothSides where some lie on each side
/// or c_i = c_j. The layout must be valid for the pair test (count >= 3, count * edges rows).
inline constexpr int kBothSides = 2;
int pair_side(const Wrenches& w, const ContactLayout& layout, Index i, Index j);

/// The six rows `face` of w as a 6 x 6 matrix.
inline Eigen::Matrix<double, 6, 6> face_rows(const Wrenches& w, const int* face) {
  Eigen::Matrix<double, 6, 6> rows;
  for (int k = 0; k < 6; ++k) rows.row(k) = w.row(face[k]);
  return rows;
}

/// Unit normal of the hyperplane {x : <a, x> = 1} through the six rows `face` of w (a / |a|,
/// pointing away from the origin's side), or false where they are (nearly) linearly dependent.
bool face_normal(const Wrenches& w, const int* face, Vec6& normal);

/// The six rows `face` of w and the row deepest behind their hyperplane (towards the origin), a
/// simplex from which the EPA starts next to that face: false where face_normal fails or w has
/// no seventh row. Rows must be in range.
bool simplex_behind_face(const Wrenches& w, const int* face, int* simplex);

}  // namespace detail

}  // namespace fgrasp
