// The only file that talks to qhull.
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/SVD>

#include "fgrasp/quality.hpp"
#include "fgrasp/tolerance.hpp"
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
  double min_offset(int& facets) {
    qhT* qh = &qh_;  // the FORALL macros name it qh
    facetT* facet;
    double lambda_min = HUGE_VAL;
    facets = 0;
    FORALLfacets {
      lambda_min = std::min(lambda_min, -facet->offset);
      ++facets;
    }
    return lambda_min;
  }

 private:
  qhT qh_;
};

// The affine hull of W: which principal directions of the centred set are missing.
struct AffineAnalysis {
  bool flat = false;       // some direction has singular value <= kRankRelTol * largest
  double flat_offset = 0;  // dist(0, aff W) along the missing directions
  double thin_offset = 0;  // |<mean, v>| along the thinnest direction v alone
};

AffineAnalysis analyse_affine_hull(const Wrenches& w) {
  const Vec6 mean = w.colwise().mean().transpose();
  const Eigen::MatrixXd centred = w.rowwise() - mean.transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();  // min(n, 6) values, descending
  const double largest = sv.size() ? sv(0) : 0.0;
  AffineAnalysis a;
  Vec6 missing = Vec6::Zero();
  for (Index k = 0; k < 6; ++k) {
    const double along = svd.matrixV().col(k).dot(mean);
    if (k >= sv.size() || !(sv(k) > kRankRelTol * largest)) {
      a.flat = true;
      missing += along * svd.matrixV().col(k);
    }
    if (k == 5) a.thin_offset = std::abs(along);
  }
  a.flat_offset = missing.norm();
  return a;
}

}  // namespace

QualityResult quality_qhull(const Wrenches& w) {
  using detail::snap_quality;
  const double band = quality_tolerance(w);
  const AffineAnalysis affine = analyse_affine_hull(w);
  // No interior, so Q = 0. The flat hull is the limit of thin polytopes whose two facets along
  // the missing direction v have offsets +-<p, v>: Q^ = -dist(0, aff W) is their value.
  if (affine.flat)
    return snap_quality(-affine.flat_offset, band, Solver::Qhull, 0, HullStatus::Flat);

  // "Q0": no pre-merging, the fast exact option on these inputs (about 3x faster than merged
  // facets and exact to 1e-15); on a precision error retry with qhull's merged defaults, whose
  // merged facets are still exact supporting hyperplanes to ~1e-15.
  static const char* const kOptions[] = {"qhull Q0", "qhull"};
  for (int attempt = 0; attempt < 2; ++attempt) {
    std::vector<double> points(w.data(), w.data() + w.size());
    QhullRun run;
    if (run.run(points, kOptions[attempt]) != qh_ERRnone) continue;
    int facets = 0;
    const double q = run.min_offset(facets);
    return snap_quality(q, band, Solver::Qhull, facets,
                        attempt == 0 ? HullStatus::Full : HullStatus::Retried);
  }
  // qhull could not build the hull (nearly flat input): treat the thinnest direction as missing.
  return snap_quality(-affine.thin_offset, band, Solver::Qhull, 0, HullStatus::Failed);
}

}  // namespace fgrasp
