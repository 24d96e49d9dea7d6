#include "outside_quality.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "certificates.hpp"

namespace fgrasp::detail {

namespace {

constexpr int kMaxConeSteps = 32;  // Lawson-Hanson outer iterations per point

// Step 1 of the local hull (docs/algorithms/fast-quality.md): gift wrapping from the
// supporting hyperplane facing the origin. verts gets six points of W on the final hyperplane
// whose successive residuals (each against the affine hull of the ones before) exceed `thin`.
bool wrap_facet(const Wrenches& w, const Vec6& x, double check, double thin,
                std::array<int, 6>& verts) {
  const Index n = w.rows();
  Vec6 a = -x / x.norm();
  int t0 = 0;
  for (Index i = 1; i < n; ++i)
    if (w.row(i).dot(a) > w.row(t0).dot(a)) t0 = static_cast<int>(i);
  const Vec6 base = w.row(t0).transpose();
  verts[0] = t0;
  Eigen::Matrix<double, 6, 5> e;  // orthonormal basis of the span of verts - base
  int k = 0;
  const auto residual = [&](Vec6 r) {
    for (int pass = 0; pass < 2; ++pass)
      for (int j = 0; j < k; ++j) r -= e.col(j).dot(r) * e.col(j);
    return r;
  };
  const auto chosen = [&](Index i) {
    return std::find(verts.begin(), verts.begin() + k + 1, static_cast<int>(i)) !=
           verts.begin() + k + 1;
  };
  const auto add = [&](Index i, const Vec6& r) {
    e.col(k) = r / r.norm();
    verts[++k] = static_cast<int>(i);
  };
  double b = base.dot(a);
  for (Index i = 0; i < n && k < 5; ++i) {  // the points already on the hyperplane
    if (chosen(i) || w.row(i).dot(a) < b - check) continue;
    const Vec6 r = residual(w.row(i).transpose() - base);
    if (r.norm() > thin) add(i, r);
  }
  while (k < 5) {
    // a stays orthogonal to the vertices' span (rounding would tilt it off the old vertices).
    a = residual(a);
    a /= a.norm();
    b = base.dot(a);
    // Aim the rotation at the point that leaves the least offset if it is the first one hit.
    int target = -1;
    double target_b = HUGE_VAL;
    Vec6 t;
    for (Index i = 0; i < n; ++i) {
      if (chosen(i)) continue;
      const Vec6 d = w.row(i).transpose() - base;
      Vec6 r = residual(d);
      r -= a.dot(r) * a;
      const double rn = r.norm();
      if (!(rn > thin)) continue;
      const double theta = std::atan2(std::max(0.0, -a.dot(d)), rn);
      const double bi = std::cos(theta) * b + std::sin(theta) * r.dot(base) / rn;
      if (bi < target_b) {
        target_b = bi;
        target = static_cast<int>(i);
        t = r / rn;
      }
    }
    if (target < 0) return false;
    // Rotate about the vertices' affine hull towards t until the first point is on the plane.
    int hit = -1;
    double hit_theta = HUGE_VAL;
    for (Index i = 0; i < n; ++i) {
      if (chosen(i)) continue;
      const Vec6 d = w.row(i).transpose() - base;
      const double tau = t.dot(d);
      if (!(tau > thin)) continue;
      const double theta = std::atan2(std::max(0.0, -a.dot(d)), tau);
      if (theta < hit_theta) {
        hit_theta = theta;
        hit = static_cast<int>(i);
      }
    }
    if (hit < 0) return false;
    a = std::cos(hit_theta) * a + std::sin(hit_theta) * t;
    const Vec6 r = residual(w.row(hit).transpose() - base);
    if (!(r.norm() > thin)) return false;
    add(hit, r);
  }
  return true;
}

// Step 2: true if some y in w_i + cone{w_k - w_i, x - w_i} has |y| < radius (w_i then lies on
// no facet with offset <= -radius). Lawson-Hanson active-set NNLS for min |w_i + D lambda|,
// lambda >= 0, stopped as soon as an iterate is short enough; false also where it gives up.
bool excluded(const Wrenches& w, Index i, const Vec6& x, double radius, WarmStart::Cone* proof) {
  const Index n = w.rows();
  const Vec6 wi = w.row(i).transpose();
  const auto gen = [&](Index k) -> Vec6 { return (k == n ? x : Vec6(w.row(k).transpose())) - wi; };
  if (wi.norm() < radius) return true;
  thread_local std::vector<char> banned;
  banned.assign(static_cast<size_t>(n) + 1, 0);
  banned[static_cast<size_t>(i)] = 1;
  // The generators and their lengths, once: the search below scans them on every outer step.
  thread_local std::vector<Vec6> gens;
  thread_local std::vector<double> lengths;
  gens.resize(static_cast<size_t>(n) + 1);
  lengths.resize(static_cast<size_t>(n) + 1);
  for (Index k = 0; k <= n; ++k) {
    gens[static_cast<size_t>(k)] = gen(k);
    lengths[static_cast<size_t>(k)] = gens[static_cast<size_t>(k)].norm();
  }
  int active[6];
  double lam[6];
  Vec6 d[6];
  int size = 0;
  Vec6 y = wi;
  for (int outer = 0; outer < kMaxConeSteps; ++outer) {
    // The generator along which |y| falls fastest.
    Index best = -1;
    double slope = -1e-12 * y.norm();
    for (Index k = 0; k <= n; ++k) {
      const size_t uk = static_cast<size_t>(k);
      if (banned[uk]) continue;
      const double gn = lengths[uk];
      if (!(gn > 0.0)) continue;
      const double s = gens[uk].dot(y) / gn;
      if (s < slope) {
        slope = s;
        best = k;
      }
    }
    if (best < 0 || size == 6) return false;  // y is (numerically) the nearest point of the cone
    active[size] = static_cast<int>(best);
    d[size] = gens[static_cast<size_t>(best)];
    lam[size] = 0.0;
    banned[static_cast<size_t>(best)] = 1;  // in the active set, or given up on
    ++size;
    for (int inner = 0; inner <= 6; ++inner) {
      // Unconstrained least squares on the active set: normal equations by Cholesky.
      double g[6][6], z[6];
      for (int p = 0; p < size; ++p) {
        for (int q = 0; q <= p; ++q) g[p][q] = d[p].dot(d[q]);
        z[p] = -d[p].dot(wi);
      }
      bool ok = true;
      for (int p = 0; p < size && ok; ++p) {
        for (int q = 0; q < p; ++q) g[p][p] -= g[p][q] * g[p][q];
        ok = g[p][p] > 1e-20 * d[p].squaredNorm();
        if (!ok) break;
        g[p][p] = std::sqrt(g[p][p]);
        for (int r = p + 1; r < size; ++r) {
          for (int q = 0; q < p; ++q) g[r][p] -= g[r][q] * g[p][q];
          g[r][p] /= g[p][p];
        }
      }
      if (!ok) {  // the new generator is (nearly) dependent on the active ones: drop it
        --size;
        break;
      }
      for (int p = 0; p < size; ++p) {
        for (int q = 0; q < p; ++q) z[p] -= g[p][q] * z[q];
        z[p] /= g[p][p];
      }
      for (int p = size - 1; p >= 0; --p) {
        for (int q = p + 1; q < size; ++q) z[p] -= g[q][p] * z[q];
        z[p] /= g[p][p];
      }
      double step = 1.0;
      int drop = -1;
      for (int p = 0; p < size; ++p)
        if (!(z[p] > 0.0)) {
          const double s = lam[p] / (lam[p] - z[p]);
          if (drop < 0 || s < step) {
            step = s;
            drop = p;
          }
        }
      if (drop < 0) {
        std::copy(z, z + size, lam);
        break;
      }
      int kept = 0;
      for (int p = 0; p < size; ++p) {
        const double v = lam[p] + step * (z[p] - lam[p]);
        if (p == drop || !(v > 0.0)) {
          banned[static_cast<size_t>(active[p])] = 0;  // may come back, as in Lawson-Hanson
          continue;
        }
        active[kept] = active[p];
        d[kept] = d[p];
        lam[kept] = v;
        ++kept;
      }
      size = kept;
    }
    y = wi;
    double mass = wi.norm();
    for (int p = 0; p < size; ++p) {
      y += lam[p] * d[p];
      mass += lam[p] * d[p].norm();
    }
    // |y| is exact up to rounding of the sum, a few ulps of its terms.
    if (y.norm() + 1e-14 * mass < radius) {
      if (proof) {
        proof->size = size;
        std::copy(active, active + size, proof->gen.begin());
        std::copy(lam, lam + size, proof->lam.begin());
      }
      return true;
    }
  }
  return false;
}

// The recorded cone point of excluded() re-evaluated on the rows of w (x: the point of conv W
// that generator index n stands for).
bool still_excluded(const Wrenches& w, Index i, const Vec6& x, double radius,
                    const WarmStart::Cone& proof) {
  const Index n = w.rows();
  const Vec6 wi = w.row(i).transpose();
  Vec6 y = wi;
  double mass = wi.norm();
  for (int p = 0; p < proof.size; ++p) {
    const int k = proof.gen[static_cast<size_t>(p)];
    const double lam = proof.lam[static_cast<size_t>(p)];
    if (k < 0 || k > n || !(lam >= 0.0)) return false;
    const Vec6 d = (k == n ? x : Vec6(w.row(k).transpose())) - wi;
    y += lam * d;
    mass += lam * d.norm();
  }
  return y.norm() + 1e-14 * mass < radius;
}

// Certifies the hyperplane through six rows as a facet of conv W (all of W beneath it, its
// vertices on it); `deepest` gets the least distance of a row (<= 0).
bool certified_facet(const Polytope6& poly, const Wrenches& w, const std::array<int, 6>& verts,
                     double check, double thin, Polytope6::Facet& f, double& deepest) {
  for (int v : verts)
    if (v < 0 || v >= w.rows()) return false;
  if (!canonical_plane(poly, verts, nullptr, check, thin, f)) return false;
  deepest = 0.0;
  for (Index i = 0; i < w.rows(); ++i) {
    const double di = poly.distance(f, static_cast<int>(i));
    if (!(di <= check)) return false;
    deepest = std::min(deepest, di);
  }
  for (int k = 0; k < 6; ++k)
    if (!(std::abs(poly.distance(f, verts[static_cast<size_t>(k)])) <= check)) return false;
  return true;
}

// For the kink test of the gradient: the least offset, up to `limit`, of a facet of the kept
// points' hull (or the bound) on a hyperplane other than the answer's that supports all of W.
double runner_up(const Polytope6& poly, const Wrenches& w, const Polytope6::Facet& bound,
                 const Polytope6::Facet& answer, double limit, double check) {
  const Eigen::Map<const Vec6> a(answer.normal);
  const auto other_plane = [&](const Polytope6::Facet& f) {
    return (Eigen::Map<const Vec6>(f.normal) - a).norm() > 1e-8;
  };
  double best = other_plane(bound) ? bound.offset : HUGE_VAL;
  for (const Polytope6::Facet& f : poly.facets()) {
    if (!f.alive || !(f.offset < std::min(best, limit)) || !other_plane(f)) continue;
    bool supports = true;
    for (Index i = 0; i < w.rows() && supports; ++i)
      supports = w.row(i).dot(Eigen::Map<const Vec6>(f.normal)) - f.offset <= check;
    if (supports) best = f.offset;
  }
  return best;
}

}  // namespace

bool outside_min_offset(Polytope6& poly, const Wrenches& w, const Vec6& x, double scale, double& q,
                        int& facets, const WarmStart* hint, WarmStart* record) {
  const Index n = w.rows();
  const double check = kCheckRel * scale;
  const double thin = thin_threshold(scale);
  const double nx = x.norm();
  if (!(nx > 1e3 * check)) return false;
  if (hint && (hint->kind != WarmStart::Kind::Outside || hint->rows != n ||
               hint->cones.size() != static_cast<size_t>(n)))
    hint = nullptr;

  // Step 1: the upper bound, from the hinted facet or by gift wrapping.
  std::array<int, 6> verts;
  Polytope6::Facet upper;
  double deepest = 0.0;
  bool found = hint && certified_facet(poly, w, hint->facet, check, thin, upper, deepest);
  if (found) verts = hint->facet;
  if (!found) {
    if (!wrap_facet(w, x, check, thin, verts)) return false;
    if (!certified_facet(poly, w, verts, check, thin, upper, deepest)) return false;
  }
  const double bound = upper.offset;
  const auto record_plane = [&](const Polytope6::Facet& plane) {
    std::copy(plane.normal, plane.normal + 6, record->answer_normal.begin());
    record->answer_offset = plane.offset;
  };
  if (record) {
    record->facet = verts;
    record_plane(upper);
    record->cones.assign(static_cast<size_t>(n), WarmStart::Cone{});
  }
  if (bound <= -nx + check) {  // the facet through the nearest point: Q^ = -dist(0, conv W)
    q = bound;
    facets = 1;
    return true;
  }
  // Q^ <= bound < 0 is proven; W must not be flat by quality_qhull's criterion (thin_threshold).
  if (!(bound < -check) || !(-deepest > thin)) return false;

  // Step 2: the points that may lie on a facet below the bound, the bound's vertices first.
  thread_local Wrenches kept;
  thread_local std::vector<int> index;
  index.assign(verts.begin(), verts.end());
  const double radius = -bound - check;
  for (Index i = 0; i < n; ++i) {
    if (std::find(verts.begin(), verts.end(), static_cast<int>(i)) != verts.end()) continue;
    if (hint) {
      const WarmStart::Cone& proof = hint->cones[static_cast<size_t>(i)];
      if (proof.size < 0) {  // kept last time: keep (a superset of the needed rows is safe)
        index.push_back(static_cast<int>(i));
        continue;
      }
      if (proof.size > 0 && still_excluded(w, i, x, radius, proof)) continue;
    }
    WarmStart::Cone* proof = record ? &record->cones[static_cast<size_t>(i)] : nullptr;
    if (!excluded(w, i, x, radius, proof)) {
      index.push_back(static_cast<int>(i));
      if (proof) proof->size = -1;
    }
  }
  const Index ns = static_cast<Index>(index.size());
  q = bound;
  facets = 1;
  if (ns == 6) return true;
  kept.resize(ns, 6);
  for (Index r = 0; r < ns; ++r) kept.row(r) = w.row(index[static_cast<size_t>(r)]);
  bool flat = true;  // all kept points on the bound's hyperplane: no other facet among them
  for (Index r = 6; r < ns && flat; ++r)
    flat = std::abs(poly.distance(upper, index[static_cast<size_t>(r)])) <= check;
  if (flat) return true;

  // Step 3: the certified hull of the kept points.
  int s[7] = {0, 1, 2, 3, 4, 5, 0};
  if (!(extend_simplex(kept, s, 6) > thin)) return false;
  double min_height = 0.0;
  if (!poly.reset(kept.data(), ns, s, kVisibleRel * scale, min_height) || !(min_height > thin))
    return false;
  if (!poly.build_hull()) return false;
  int nearest = -1;
  if (!certify_hull(poly, kept, check, nearest)) return false;
  const auto& all = poly.facets();
  int best = -1;
  Polytope6::Facet lower;
  for (int f = 0; f < static_cast<int>(all.size()); ++f) {
    if (!all[f].alive || !(all[f].offset < q)) continue;
    Polytope6::Facet c;
    if (!canonical_plane(poly, all[f].v, index.data(), check, thin, c)) return false;
    bool supports = c.offset < q;
    for (Index i = 0; i < n && supports; ++i)
      supports = w.row(i).dot(Eigen::Map<const Vec6>(c.normal)) - c.offset <= check;
    for (int k = 0; k < 6 && supports; ++k)
      supports = std::abs(poly.distance(c, c.v[static_cast<size_t>(k)])) <= check;
    if (supports) {
      q = c.offset;
      best = f;
      lower = c;
    }
  }
  if (best >= 0 && record) {
    for (int k = 0; k < 6; ++k) record->facet[k] = index[static_cast<size_t>(lower.v[k])];
    record_plane(lower);
  }
  if (record)
    record->runner_up =
        runner_up(poly, w, upper, best >= 0 ? lower : upper, q + 1e3 * check, check);
  facets = poly.alive();
  return true;
}

}  // namespace fgrasp::detail
