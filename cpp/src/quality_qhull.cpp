// The only file that talks to qhull.
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <string>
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

// The coordinates qhull sees: the wrenches themselves, or, where qhull fails on them with every
// option set, their whitened image y = D V^T (w - c), D = diag(1 / reach_k) over the principal
// directions. qhull's precision tolerances are relative to the coordinates' size, so facets
// across directions 1e-9 thin (several cones at one contact point at tiny mu) can defeat all
// its merging options; the affine image has the same facets, well conditioned. A facet
// <a, y> + o <= 0 is <V D a, w> - <V D a, c> + o <= 0 in wrench space. Only a fallback: whitening
// also resolves structure that qhull's merging leaves out of the raw hull, far below the band.
struct Frame {
  bool whitened = false;
  Vec6 mean = Vec6::Zero();
  Eigen::Matrix<double, 6, 6> to_normal = Eigen::Matrix<double, 6, 6>::Identity();  // V D

  static Frame whitening(const detail::AffineHull& a) {
    Frame f;
    f.whitened = true;
    f.mean = a.mean;
    f.to_normal = a.directions * a.reach.cwiseInverse().asDiagonal();
    return f;
  }

  /// Row-major n x 6 coordinates of w for qhull.
  std::vector<double> points(const Wrenches& w) const {
    if (!whitened) return {w.data(), w.data() + w.size()};
    const Wrenches y = (w.rowwise() - mean.transpose()) * to_normal;
    return {y.data(), y.data() + y.size()};
  }

  /// A qhull facet (unit normal a and offset o in qhull's coordinates) as lambda, its offset in
  /// wrench space, and its unit outward normal there.
  double to_wrench_space(const double* a, double o, Vec6& normal) const {
    const Eigen::Map<const Vec6> qhull_normal(a);
    if (!whitened) {
      normal = qhull_normal;
      return -o;
    }
    const Vec6 n = to_normal * qhull_normal;
    const double length = n.norm();
    normal = n / length;
    return (n.dot(mean) - o) / length;
  }
};

/// The merges one qhull run may make on `points` wrench points before it is given up. qhull's
/// merging has no bound of its own: on some clusters of nearly equal wrenches its flipped-facet
/// merges cycle forever (seven contacts, four at one point, mu = 1e-9:
/// tests/cpp/test_degenerate.cpp). Finished runs on the fuzz families make at most 132 merges per
/// point and 43 516 in all (docs/algorithms/fast-quality.md); a cycling run makes about 130 000 a
/// second.
long qhull_merge_budget(long points) { return 100'000 + 1'000 * points; }

// One qhT per call: libqhull_r is reentrant when each thread owns its qhT.
//
// A run's error stream is its own: it discards what qhull writes, and it ends the run when
// the merge budget is spent. qhull's trace option "TMn" turns tracing on at the n-th merge, so
// the first trace line reaches the stream while qhull is still inside its merge loop; from there
// the stream leaves through qhull's own error exit (the longjmp to qh.errexit that qh_new_qhull
// set up, with only C frames of qhull and stdio in between). What qhull allocated is freed by
// qh_freeqhull as after any qhull error.
class QhullRun {
 public:
  QhullRun() : err_(open_stream()) { qh_zero(&qh_, err_); }
  ~QhullRun() {
    int curlong = 0, totlong = 0;
    stopped_ = true;  // the stream takes qh_freeqhull's and fclose's writes silently
    qh_freeqhull(&qh_, !qh_ALL);
    qh_memfreeshort(&qh_, &curlong, &totlong);
    if (err_ != qhull_sink()) std::fclose(err_);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  /// Runs qhull on `points` (n x 6, row-major) within the merge budget; returns qhull's exit
  /// code (qh_ERRqhull when the budget ran out).
  int run(std::vector<double>& points, const char* options) {
    const long count = static_cast<long>(points.size() / 6);
    std::string flags = options;
    if (err_ != qhull_sink()) flags += " TM" + std::to_string(qhull_merge_budget(count));
    return qh_new_qhull(&qh_, 6, static_cast<int>(count), points.data(), False, flags.data(),
                        nullptr, err_);
  }

  /// min over facets of lambda_j = -offset_j (qhull's facets satisfy <v, x> + offset <= 0), in
  /// the wrench space `frame` maps back to. `plane` (if any) gets that facet's unit outward
  /// normal and the runner-up offset.
  double min_offset(const Frame& frame, int& facets, detail::QhullPlane* plane) {
    qhT* qh = &qh_;  // the FORALL macros name it qh
    facetT* facet;
    Vec6 least_normal = Vec6::Zero();
    double lambda_min = HUGE_VAL;
    facets = 0;
    FORALLfacets {
      Vec6 normal;
      const double lambda = frame.to_wrench_space(facet->normal, facet->offset, normal);
      if (lambda < lambda_min) {
        lambda_min = lambda;
        least_normal = normal;
      }
      ++facets;
    }
    if (plane && facets > 0) {
      plane->known = true;
      plane->normal = least_normal;
      FORALLfacets {
        Vec6 normal;
        const double lambda = frame.to_wrench_space(facet->normal, facet->offset, normal);
        // Simplicial facets of one hyperplane ("Q0") have normals equal to rounding.
        if ((normal - least_normal).norm() > 1e-8)
          plane->runner_up = std::min(plane->runner_up, lambda);
      }
    }
    return lambda_min;
  }

 private:
  FILE* open_stream() {
#ifdef __GLIBC__
    cookie_io_functions_t io{};
    io.write = &QhullRun::on_write;
    if (FILE* f = fopencookie(this, "w", io)) {
      std::setvbuf(f, nullptr, _IONBF, 0);  // every line reaches on_write as it is written
      return f;
    }
#endif
    return qhull_sink();  // no budget: runs on other C libraries are unbounded, as before
  }

#ifdef __GLIBC__
  static ssize_t on_write(void* cookie, const char*, size_t size) {
    auto* self = static_cast<QhullRun*>(cookie);
    // Tracing is on only past the budget ("TMn"; no other trace option is given).
    if (!self->stopped_ && self->qh_.IStracing > 0) {
      self->stopped_ = true;
      std::longjmp(self->qh_.errexit, qh_ERRqhull);
    }
    return static_cast<ssize_t>(size);
  }
#endif

  qhT qh_;
  FILE* err_;
  bool stopped_ = false;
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
  // pre-merging "C-0", which builds nearly collapsed cones where the defaults give up, and last
  // with "Q12", which accepts the wide merges of duplicated ridges that clusters of cones at one
  // contact point produce at tiny mu (without it, such sets fell through to the thinnest-direction
  // guess below, off by up to 96 % from the exact hull).
  static const char* const kOptions[] = {"qhull Q0", "qhull", "qhull C-0", "qhull Q12"};
  const Frame frames[] = {Frame{}, Frame::whitening(affine)};
  for (int attempt = 0; attempt < 8; ++attempt) {
    const Frame& frame = frames[attempt / 4];
    std::vector<double> points = frame.points(w);
    QhullRun run;
    if (run.run(points, kOptions[attempt % 4]) != qh_ERRnone) continue;
    int facets = 0;
    const double q = run.min_offset(frame, facets, plane);
    return snap_quality(q, band, Solver::Qhull, facets,
                        attempt == 0 ? HullStatus::Full : HullStatus::Retried);
  }
  // qhull could not build the hull (nearly flat input): treat the thinnest direction as missing.
  return snap_quality(-affine.thin_offset, band, Solver::Qhull, 0, HullStatus::Failed);
}

}  // namespace detail

}  // namespace fgrasp
