// A wrench set at the resolution of the rank band: absent directions and near rows.
#include "affine_hull.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include <Eigen/SVD>

namespace fgrasp::detail {

AffineHull analyse_affine_hull(const Wrenches& w, double band) {
  AffineHull a;
  if (w.rows() == 0) return a;
  const Vec6 mean = w.colwise().mean().transpose();
  const Eigen::MatrixXd centred = w.rowwise() - mean.transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 6, 6> v = svd.matrixV();  // columns by descending singular value
  // Along each direction, the farthest wrench from the centroid: unlike a singular value, it does
  // not grow with the number of rows, and rounding noise stays far below the band.
  const Vec6 reach = (centred * v).cwiseAbs().colwise().maxCoeff().transpose();
  double absent = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double along = v.col(k).dot(mean);
    if (reach(k) > band) ++a.dimension;
    else absent += along * along;
  }
  a.offset = std::sqrt(absent);
  a.thin_offset = std::abs(v.col(5).dot(mean));
  return a;
}

namespace {

// Rows sorted by their projection on a fixed direction with no rational relation between its
// coordinates: rows within `radius` of each other are within `window` of each other in this order,
// and distinct rows rarely share a key, so the scans below stay near-linear.
struct Sweep {
  std::vector<double> key;
  std::vector<Index> order, position;
  double window = 0.0;

  void sort(const Wrenches& w, double radius) {
    static const Vec6 u = Vec6(0.4172, 0.2539, 0.6427, 0.3118, 0.1875, 0.4696).normalized();
    const size_t n = static_cast<size_t>(w.rows());
    key.resize(n);
    order.resize(n);
    position.resize(n);
    double largest = 0.0;
    for (size_t i = 0; i < n; ++i) {
      key[i] = w.row(static_cast<Index>(i)).dot(u.transpose());
      largest = std::max(largest, std::abs(key[i]));
    }
    std::iota(order.begin(), order.end(), Index{0});
    std::sort(order.begin(), order.end(), [&](Index a, Index b) {
      const double ka = key[static_cast<size_t>(a)], kb = key[static_cast<size_t>(b)];
      return ka < kb || (ka == kb && a < b);
    });
    for (size_t p = 0; p < n; ++p) position[static_cast<size_t>(order[p])] = static_cast<Index>(p);
    window = radius + 1e-14 * largest;  // keys of rows within radius differ by that, plus rounding
  }

  // f(a) for every row a that may lie within radius of row b (b itself excluded), until f says
  // stop.
  template <class F>
  void near(Index b, F&& f) const {
    const size_t p = static_cast<size_t>(position[static_cast<size_t>(b)]);
    const double kb = key[static_cast<size_t>(b)];
    for (size_t q = p; q-- > 0 && kb - key[static_cast<size_t>(order[q])] <= window;)
      if (!f(order[q])) return;
    for (size_t q = p + 1; q < order.size() && key[static_cast<size_t>(order[q])] - kb <= window;
         ++q)
      if (!f(order[q])) return;
  }
};

thread_local Sweep sweep;

}  // namespace

bool has_close_rows(const Wrenches& w, double radius) {
  sweep.sort(w, radius);
  const double r2 = radius * radius;
  bool found = false;
  for (Index b = 0; b < w.rows() && !found; ++b)
    sweep.near(b, [&](Index a) {
      const double d2 = (w.row(a) - w.row(b)).squaredNorm();
      found = d2 > 0.0 && d2 <= r2;
      return !found;
    });
  return found;
}

bool merge_close_rows(const Wrenches& w, double radius, Wrenches& out) {
  sweep.sort(w, radius);
  thread_local std::vector<Index> stands_for;
  stands_for.resize(static_cast<size_t>(w.rows()));
  const double r2 = radius * radius;
  bool changed = false;
  // In index order, so every earlier row already has its final representative.
  for (Index b = 0; b < w.rows(); ++b) {
    Index first = b;
    sweep.near(b, [&](Index a) {
      if (a < first && stands_for[static_cast<size_t>(a)] == a &&
          (w.row(a) - w.row(b)).squaredNorm() <= r2)
        first = a;
      return true;
    });
    stands_for[static_cast<size_t>(b)] = first;
    changed = changed || w.row(first) != w.row(b);
  }
  if (!changed) return false;
  out.resize(w.rows(), 6);
  for (Index i = 0; i < w.rows(); ++i) out.row(i) = w.row(stands_for[static_cast<size_t>(i)]);
  return true;
}

}  // namespace fgrasp::detail
