// The only file that talks to qhull.
#include <cmath>
#include <cstdio>
#include <vector>

#include "affine_hull.hpp"
#include "fgrasp/quality.hpp"
#include "fgrasp/tolerance.hpp"
#include "qhull_plane.hpp"
#include "snap_quality.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace fgrasp {

namespace {

// qhull reports warnings and errors on a FILE*; we give it one that discards everything, so
// that nothing ever reaches the user's stderr. Shared by all threads (stdio locks it).
FILE* qhull_sink() {
  static FILE* sink = [] {
    FILE* f = std::fopen("/dev/null", "w");
    return f ? f : std::tmpfile();
  }();
  return sink;
}

// One qhT per call: libqhull_r is reentrant when each thread owns its qhT.
class QhullRun {
 public:
  QhullRun() { qh_zero(&qh_, qhull_sink()); }
  ~QhullRun() {
    int curlong = 0, totlong = 0;
    qh_freeqhull(&qh_, !qh_ALL);
    qh_memfreeshort(&qh_, &curlong, &totlong);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  /// Runs qhull on `points` (n x 6, row-major); returns qhull's exit code.
  int run(std::vector<double>& points, const char* options) {
    return qh_new_qhull(&qh_, 6, static_cast<int>(points.size() / 6), points.data(), False,
                        const_cast<char*>(options), nullptr, qhull_sink());
  }

  /// min over facets of lambda_j = -offset_j (qhull's facets satisfy <v, x> + offset <= 0).
  /// `plane` (if any) gets that facet's unit outward normal and the runner-up offset.
  double min_offset(int& facets, detail::QhullPlane* plane) {
    qhT* qh = &qh_;  // the FORALL macros name it qh
    facetT* facet;
    facetT* least = nullptr;
    double lambda_min = HUGE_VAL;
    facets = 0;
    FORALLfacets {
      if (-facet->offset < lambda_min) {
        lambda_min = -facet->offset;
        least = facet;
      }
      ++facets;
    }
    if (plane && least) {
      plane->known = true;
      for (int c = 0; c < 6; ++c) plane->normal[c] = least->normal[c];
      FORALLfacets {
        double d = 0.0;
        for (int c = 0; c < 6; ++c)
          d += (facet->normal[c] - least->normal[c]) * (facet->normal[c] - least->normal[c]);
        // Simplicial facets of one hyperplane ("Q0") have normals equal to rounding.
        if (std::sqrt(d) > 1e-8) plane->runner_up = std::min(plane->runner_up, -facet->offset);
      }
    }
    return lambda_min;
  }

 private:
  qhT qh_;
};

}  // namespace

QualityResult quality_qhull(const Wrenches& input) { return detail::quality_qhull(input, nullptr); }

namespace detail {

QualityResult quality_qhull(const Wrenches& input, QhullPlane* plane) {
  using detail::snap_quality;
  if (plane) *plane = QhullPlane{};
  const double band = quality_tolerance(input);
  const double resolution = rank_tolerance(input);
  // No interior, so Q = 0. The flat hull is the limit of thin polytopes whose two facets along
  // the missing direction v have offsets +-<p, v>: Q^ = -dist(0, aff W) is their value.
  const auto flat = [&](const detail::AffineHull& a) {
    return snap_quality(-a.offset, band, Solver::Qhull, 0, HullStatus::Flat);
  };
  detail::AffineHull affine = detail::analyse_affine_hull(input, resolution);
  if (affine.dimension < 6) return flat(affine);
  // Rows within the resolution stand for one (tolerance.hpp): their sub-band facets would make
  // Q^ a function of the input's rounding, and qhull's merging can loop forever on such clusters.
  Wrenches merged;
  const bool was_merged = detail::merge_close_rows(input, resolution, merged);
  const Wrenches& w = was_merged ? merged : input;
  if (was_merged) affine = detail::analyse_affine_hull(w, resolution);
  if (affine.dimension < 6) return flat(affine);

  // "Q0": no pre-merging, the fast exact option on these inputs (about 3x faster than merged
  // facets and exact to 1e-15); on a precision error retry with qhull's merged defaults, whose
  // merged facets are still exact supporting hyperplanes to ~1e-15, then with its centrum
  // pre-merging "C-0", which builds nearly collapsed cones where the defaults give up.
  static const char* const kOptions[] = {"qhull Q0", "qhull", "qhull C-0"};
  for (int attempt = 0; attempt < 3; ++attempt) {
    std::vector<double> points(w.data(), w.data() + w.size());
    QhullRun run;
    if (run.run(points, kOptions[attempt]) != qh_ERRnone) continue;
    int facets = 0;
    const double q = run.min_offset(facets, plane);
    return snap_quality(q, band, Solver::Qhull, facets,
                        attempt == 0 ? HullStatus::Full : HullStatus::Retried);
  }
  // qhull could not build the hull (nearly flat input): treat the thinnest direction as missing.
  return snap_quality(-affine.thin_offset, band, Solver::Qhull, 0, HullStatus::Failed);
}

}  // namespace detail

}  // namespace fgrasp
