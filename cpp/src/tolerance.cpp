// The tolerance policy of tolerance.hpp: the band, and what it does to a computed Q^.
#include "fgrasp/tolerance.hpp"

#include <algorithm>
#include <cmath>

#include "snap_quality.hpp"

namespace fgrasp {

namespace {
double scale_of(const Wrenches& w) {
  return std::max(1.0, w.rows() > 0 ? w.rowwise().norm().maxCoeff() : 0.0);
}
}  // namespace

double quality_tolerance(const Wrenches& w) { return kQualityRelTol * scale_of(w); }

double rank_tolerance(const Wrenches& w) { return kRankRelTol * scale_of(w); }

namespace detail {

QualityResult snap_quality(double signed_q, double band, Solver solver, int facets,
                           HullStatus status) {
  QualityResult r;
  r.signed_quality = std::abs(signed_q) <= band ? 0.0 : signed_q;
  r.force_closed = r.signed_quality > band;
  r.quality = r.force_closed ? r.signed_quality : 0.0;
  r.facets = facets;
  r.status = status;
  r.solver = solver;
  return r;
}

}  // namespace detail

}  // namespace fgrasp
