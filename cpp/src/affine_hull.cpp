// A wrench set at the resolution of the rank band: absent directions and near rows; the affine
// weights of points on a hyperplane.
#include "affine_hull.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include <Eigen/QR>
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
  a.mean = mean;
  a.directions = v;
  a.reach = reach;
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

namespace {

// One pass of merge_close_rows: each component of the within-radius pairs becomes its centroid.
bool merge_pass(const Wrenches& w, double radius, Wrenches& out) {
  sweep.sort(w, radius);
  const size_t n = static_cast<size_t>(w.rows());
  // Union-find over the pairs within radius: the components do not depend on the rows' order.
  thread_local std::vector<Index> parent;
  parent.resize(n);
  std::iota(parent.begin(), parent.end(), Index{0});
  const auto root = [&](Index i) {
    while (parent[static_cast<size_t>(i)] != i) {
      parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
      i = parent[static_cast<size_t>(i)];
    }
    return i;
  };
  const double r2 = radius * radius;
  bool close = false;
  for (Index b = 0; b < w.rows(); ++b)
    sweep.near(b, [&](Index a) {
      const double d2 = (w.row(a) - w.row(b)).squaredNorm();
      if (d2 <= r2) {
        close = close || d2 > 0.0;
        const Index ra = root(a), rb = root(b);
        if (ra != rb) parent[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
      }
      return true;
    });
  if (!close) return false;  // exact duplicates only
  // Each component stands for its centroid: a function of the set, not of its order, and moved
  // by a rigid motion of the grasp with it.
  thread_local std::vector<Index> members;
  thread_local std::vector<char> duplicates;  // every member equals the component's root row
  members.assign(n, 0);
  duplicates.assign(n, 1);
  Wrenches sum = Wrenches::Zero(w.rows(), 6);
  for (Index i = 0; i < w.rows(); ++i) {
    const size_t r = static_cast<size_t>(root(i));
    sum.row(static_cast<Index>(r)) += w.row(i);
    ++members[r];
    if (w.row(i) != w.row(static_cast<Index>(r))) duplicates[r] = 0;
  }
  out.resize(w.rows(), 6);
  for (Index i = 0; i < w.rows(); ++i) {
    const size_t r = static_cast<size_t>(root(i));
    // A component of exact duplicates keeps its rows' bits (their mean may round differently).
    if (duplicates[r]) out.row(i) = w.row(i);
    else out.row(i) = sum.row(static_cast<Index>(r)) / static_cast<double>(members[r]);
  }
  return true;
}

}  // namespace

bool merge_close_rows(const Wrenches& w, double radius, Wrenches& out) {
  if (!merge_pass(w, radius, out)) return false;
  // Two centroids can lie within radius of each other (or of a row) though no two of their
  // members do; merge again until the rows that remain are pairwise farther apart than radius,
  // as the qhull path needs (sub-band clusters can make qhull's merging run without end). Each
  // pass removes at least one distinct row, so this ends within w.rows() passes.
  Wrenches next;
  for (Index pass = 0; pass < w.rows() && merge_pass(out, radius, next); ++pass) out.swap(next);
  return true;
}

Eigen::VectorXd affine_weights(const Wrenches& w, const std::vector<Index>& on,
                               const Vec6& target) {
  const Index k = static_cast<Index>(on.size());
  if (k >= 6 && k <= 64 && target.norm() > 0.0) {
    // The rows lie on the hyperplane <u, x> = |target| (u = target / |target|: the answering
    // facet's, or aff W's nearest point's), so with an orthonormal basis B of u's complement the
    // constraints read B^T W beta = 0, sum_k beta_k = 1: 6 independent equations where the rows
    // span the hyperplane. Their least-norm solution, from a QR of the k x 6 transpose.
    const Eigen::HouseholderQR<Vec6> reflect(target);
    const Eigen::Matrix<double, 6, 6> basis = reflect.householderQ();
    Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 64, 6> m(k, 6);
    for (Index c = 0; c < k; ++c) {
      m.row(c).head<5>() = w.row(on[static_cast<size_t>(c)]) * basis.rightCols<5>();
      m(c, 5) = 1.0;
    }
    const Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 64, 6>> qr(m);
    const auto r = qr.matrixQR().topRows<6>();
    const auto diagonal = r.diagonal().cwiseAbs();
    if (diagonal.minCoeff() > 1e-12 * diagonal.maxCoeff()) {
      // beta = Q [y; 0] with R^T y = e_6.
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 64, 1> full =
          Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 64, 1>::Zero(k);
      full.head<6>() = r.triangularView<Eigen::Upper>().transpose().solve(Vec6::Unit(5));
      return qr.householderQ() * full;
    }
  }
  // The 7 x k system [w_on^T; 1^T] beta = [target; 1]: up to 64 points without allocating
  // (facets rarely hold more).
  Eigen::Matrix<double, 7, 1> b;
  b.head<6>() = target;
  b(6) = 1.0;
  const auto solve = [&](auto&& a) -> Eigen::VectorXd {
    for (Index c = 0; c < k; ++c) {
      a.col(c).template head<6>() = w.row(on[static_cast<size_t>(c)]).transpose();
      a(6, c) = 1.0;
    }
    return a.completeOrthogonalDecomposition().solve(b);
  };
  if (k > 64) return solve(Eigen::MatrixXd(7, k));
  return solve(Eigen::Matrix<double, 7, Eigen::Dynamic, 0, 7, 64>(7, k));
}

}  // namespace fgrasp::detail
