// The tolerance policy of tolerance.hpp: the band, and what it does to a computed Q^.
#include "fgrasp/tolerance.hpp"

#include <algorithm>
#include <cmath>

#include "snap_quality.hpp"

namespace fgrasp {

double quality_tolerance(const Wrenches& w) {
  const double scale = w.rows() > 0 ? w.rowwise().norm().maxCoeff() : 0.0;
  return kQualityRelTol * std::max(1.0, scale);
}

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
