#pragma once
// Private to the batch functions: a certified prediction of a grasp's minimum friction from one
// open force-closure test (docs/algorithms/min-friction.md).
#include <functional>

#include "fast_quality.hpp"

namespace fgrasp::detail {

/// What one prediction proved: a friction value at which the grasp is open (NaN: none beyond the
/// tested one) and one at which it is force-closed (NaN: none).
struct ThresholdBracket {
  double open = NAN;
  double closed = NAN;
};

/// W(mu) = A + mu B for a grasp's wrench rows (cone.hpp builds them so for every contact model):
/// a prediction r of the minimum friction mu* > `mu` from an open test at `mu`, proved on both
/// sides and never trusted:
/// - open at r - half_width by a hyperplane with every row of W on one side (up to rounding, so
///   Q^ stays below the band), or by the contact-pair test;
/// - force-closed at r + half_width by evaluate() with Want::ForceClosure (the same answer as any
///   force-closure test).
/// The prediction comes from what kept the origin out at `mu`:
/// - a contact pair whose hyperplane through the origin has every other wrench on one side (the
///   Q = 0 plateau of contact-pair test): r is where the last such pair lets a wrench across;
/// - otherwise the face of conv W nearest the origin, six rows `face` (Wolfe's point, or null):
///   the origin leaves through it, so r is the first mu at which the six points are linearly
///   dependent, the least positive root of det(W_S(mu) + t B_S), from the eigenvalues of
///   W_S(mu)^-1 B_S. The closed test starts from the face and the row deepest behind it.
/// `w` is W(mu), open; `below` a friction value known to be force-closed (or inf);
/// `wrenches_at` builds W at a friction value. A failed step leaves the fields NaN; a closed
/// test at r + half_width that comes out open proves that value open instead, and `record`
/// (if given) then gets that test's certificates, from which the next prediction starts. Throws
/// only std::bad_alloc.
ThresholdBracket predict_threshold(const Wrenches& w, double mu, const int* face, double below,
                                   double half_width, Method method, const ContactLayout& layout,
                                   const std::function<Wrenches(double)>& wrenches_at,
                                   WarmStart* record = nullptr);

}  // namespace fgrasp::detail
