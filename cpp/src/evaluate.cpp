// Dispatch between the quality methods.
#include "fast_quality.hpp"
#include "fgrasp/quality.hpp"

namespace fgrasp {

namespace {
// Every method fills the same fields for a given want (see Want), so results never depend on
// which computation happened to answer.
QualityResult for_want(QualityResult r, Want want) {
  switch (want) {
    case Want::Signed: break;
    case Want::Quality: r.signed_quality = r.quality; break;
    case Want::ForceClosure: r.quality = r.signed_quality = r.force_closed ? 1.0 : 0.0; break;
  }
  return r;
}
}  // namespace

const char* to_string(Solver s) {
  switch (s) {
    case Solver::Qhull: return "qhull";
    case Solver::Flat: return "flat";
    case Solver::PairTest: return "pair";
    case Solver::MinNorm: return "min-norm";
    case Solver::Epa: return "epa";
    case Solver::Hull: return "hull";
    case Solver::LocalHull: return "local-hull";
  }
  return "?";
}

QualityResult evaluate(const Wrenches& w, Method method, Want want, const ContactLayout& layout,
                       const WarmStart* hint, WarmStart* record) {
  if (record) *record = WarmStart{};
  if (method == Method::Qhull) return for_want(quality_qhull(w), want);
  const Index hull_points = method == Method::Auto ? kAutoHullPoints : Index{4095};
  if (auto fast = fast_quality(w, want, layout, hull_points, hint, record))
    return for_want(*fast, want);
  if (record) *record = WarmStart{};
  return for_want(quality_qhull(w), want);
}

QualityResult evaluate(const Wrenches& w, Method method, Want want, const ContactLayout& layout) {
  return evaluate(w, method, want, layout, nullptr, nullptr);
}

QualityResult evaluate(const Wrenches& w, Method method, Want want) {
  return evaluate(w, method, want, ContactLayout{});
}

QualityResult quality(const Grasp& grasp, double mu, const WrenchOptions& options) {
  return evaluate(wrench_points(grasp, mu, options), Method::Auto, Want::Signed);
}

}  // namespace fgrasp
