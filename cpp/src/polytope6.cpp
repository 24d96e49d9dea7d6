#include "polytope6.hpp"

#include <algorithm>
#include <cmath>

namespace fgrasp::detail {

namespace {
// The ridges of a facet as sorted, packed keys (12 bits per index): keys[j] names the ridge
// opposite v[j]. A sorting network, then prefix and suffix packings: no branches on the data.
void ridge_keys(const std::array<int, 6>& v, std::uint64_t* keys) {
  std::uint64_t s[6];  // vertex << 3 | position, so the sort also yields the positions
  for (int j = 0; j < 6; ++j) s[j] = static_cast<std::uint64_t>(v[j]) << 3 | j;
  const auto cswap = [&](int a, int b) {
    const std::uint64_t lo = std::min(s[a], s[b]), hi = std::max(s[a], s[b]);
    s[a] = lo;
    s[b] = hi;
  };
  // clang-format off: one line per layer of the 12-comparator network for 6 inputs
  cswap(0, 5); cswap(1, 3); cswap(2, 4);
  cswap(1, 2); cswap(3, 4);
  cswap(0, 3); cswap(2, 5);
  cswap(0, 1); cswap(2, 3); cswap(4, 5);
  cswap(1, 2); cswap(3, 4);
  // clang-format on
  std::uint64_t prefix[7], suffix[7];
  prefix[0] = 0;
  for (int t = 0; t < 6; ++t) prefix[t + 1] = prefix[t] << 12 | (s[t] >> 3);
  suffix[6] = 0;
  for (int t = 5, shift = 0; t >= 0; --t, shift += 12)
    suffix[t] = suffix[t + 1] | (s[t] >> 3) << shift;
  for (int t = 0; t < 6; ++t) keys[s[t] & 7] = prefix[t] << (12 * (5 - t)) | suffix[t + 1];
}
constexpr Index kMaxPoints = 4095;  // what the 12-bit ridge keys can name
}  // namespace

bool Polytope6::make_plane(Facet& f) const {
  // The normal spans the kernel of the 5 x 6 edge matrix; Gaussian elimination with full
  // pivoting is backward stable, and its pivots measure how thin the simplex is.
  const double* p0 = points_ + 6 * f.v[0];
  double a[5][6];
  for (int r = 0; r < 5; ++r) {
    const double* p = points_ + 6 * f.v[r + 1];
    for (int c = 0; c < 6; ++c) a[r][c] = p[c] - p0[c];
  }
  int col[6] = {0, 1, 2, 3, 4, 5};
  double first_pivot = 0.0;
  for (int r = 0; r < 5; ++r) {
    int pr = r, pc = r;
    double best = 0.0;
    for (int i = r; i < 5; ++i)
      for (int j = r; j < 6; ++j)
        if (std::abs(a[i][j]) > best) {
          best = std::abs(a[i][j]);
          pr = i;
          pc = j;
        }
    if (r == 0) first_pivot = best;
    if (!(best > kMinPivotRatio * first_pivot) || best == 0.0) return false;
    if (pr != r)
      for (int j = 0; j < 6; ++j) std::swap(a[r][j], a[pr][j]);
    if (pc != r) {
      for (int i = 0; i < 5; ++i) std::swap(a[i][r], a[i][pc]);
      std::swap(col[r], col[pc]);
    }
    for (int i = r + 1; i < 5; ++i) {
      const double m = a[i][r] / a[r][r];
      if (m == 0.0) continue;
      for (int j = r; j < 6; ++j) a[i][j] -= m * a[r][j];
    }
  }
  double y[6];
  y[5] = 1.0;
  for (int r = 4; r >= 0; --r) {
    double s = a[r][5];
    for (int j = r + 1; j < 5; ++j) s += a[r][j] * y[j];
    y[r] = -s / a[r][r];
  }
  double norm2 = 0.0;
  for (int c = 0; c < 6; ++c) norm2 += y[c] * y[c];
  const double inv = 1.0 / std::sqrt(norm2);
  for (int c = 0; c < 6; ++c) f.normal[col[c]] = y[c] * inv;
  // The offset as the mean over the six vertices: rounding spreads evenly over them.
  double off = 0.0, at_interior = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double* p = points_ + 6 * f.v[k];
    for (int c = 0; c < 6; ++c) off += f.normal[c] * p[c];
  }
  off /= 6.0;
  for (int c = 0; c < 6; ++c) at_interior += f.normal[c] * interior_[c];
  if (at_interior > off) {
    for (int c = 0; c < 6; ++c) f.normal[c] = -f.normal[c];
    off = -off;
    at_interior = -at_interior;
  }
  f.offset = off;
  // The interior point must lie clearly beneath every facet, or the orientation is a guess.
  return off - at_interior > eps_;
}

bool Polytope6::pencil_plane(Facet& nf, const Facet& vis, double dv, const Facet& hid,
                             double dh) const {
  // The new facet's hyperplane contains the ridge shared by `vis` and `hid`, so it lies in
  // their pencil; the member through p is dv * hid - dh * vis (dv > 0 >= dh up to eps). Both
  // weights are non-negative, so it is outward and errors do not grow from parent to child.
  double n2 = 0.0;
  for (int c = 0; c < 6; ++c) {
    nf.normal[c] = dv * hid.normal[c] - dh * vis.normal[c];
    n2 += nf.normal[c] * nf.normal[c];
  }
  const double norm = std::sqrt(n2);
  // A near-antiparallel pair (a very sharp ridge) cancels: eliminate from the vertices instead.
  if (!(norm > 0.25 * (dv + std::abs(dh)))) return make_plane(nf);
  const double inv = 1.0 / norm;
  double at_interior = 0.0;
  for (int c = 0; c < 6; ++c) {
    nf.normal[c] *= inv;
    at_interior += nf.normal[c] * interior_[c];
  }
  nf.offset = (dv * hid.offset - dh * vis.offset) * inv;
  if (!(nf.offset - at_interior > eps_)) return make_plane(nf);
  return true;
}

[[gnu::always_inline]] inline int Polytope6::allocate() {
  if (!free_.empty()) {
    const int id = free_.back();
    free_.pop_back();
    return id;
  }
  facets_.emplace_back();
  visible_mark_.push_back(0);
  dist_.push_back(0.0);
  outside_head_.push_back(-1);
  return static_cast<int>(facets_.size()) - 1;
}

bool Polytope6::reset(const double* points, Index count, const int* simplex, double eps,
                      double& min_height) {
  points_ = points;
  count_ = count;
  eps_ = eps;
  facets_.clear();
  free_.clear();
  visible_mark_.clear();
  dist_.clear();
  outside_head_.clear();
  vertices_.assign(simplex, simplex + 7);
  alive_ = 0;
  min_height = 0.0;
  if (count > kMaxPoints) return false;
  for (int c = 0; c < 6; ++c) {
    double s = 0.0;
    for (int k = 0; k < 7; ++k) s += points[6 * simplex[k] + c];
    interior_[c] = s / 7.0;
  }
  min_height = HUGE_VAL;
  // Facet k omits vertex k; its neighbour across the ridge opposite vertex j omits j too.
  for (int k = 0; k < 7; ++k) {
    Facet f;
    int slot = 0;
    int owner[6];
    for (int j = 0; j < 7; ++j)
      if (j != k) {
        owner[slot] = j;
        f.v[slot++] = simplex[j];
      }
    for (int s = 0; s < 6; ++s) f.nb[s] = owner[s];
    f.alive = true;
    f.mask = std::uint64_t{1} << 63;
    if (count < 64)
      for (int v : f.v) f.mask |= std::uint64_t{1} << v;
    if (!make_plane(f)) return false;
    const int id = allocate();
    facets_[id] = f;
    min_height = std::min(min_height, -distance(facets_[id], simplex[k]));
    ++alive_;
  }
  return true;
}

// Inlined into cone(), its only caller: the table and the facets stay in registers there.
[[gnu::always_inline]] inline bool Polytope6::link(std::uint64_t key, int code) {
  const size_t mask = table_.size() - 1;
  size_t h = static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> table_shift_);
  // cone() sizes the table to 12 slots per horizon ridge, far more than it stores: a free slot
  // always comes within the table's size.
  for (size_t probe = 0; probe <= mask; ++probe, h = (h + 1) & mask) {
    Slot& slot = table_[h];
    if (slot.stamp != stamp_) {
      slot.stamp = stamp_;
      slot.key = key;
      slot.code = code;
      ++pending_;
      return true;
    }
    if (slot.key != key) continue;
    const int other = slot.code;
    if (other < 0) return false;  // a third facet on one ridge: the horizon is no sphere
    const int a = code >> 3, ja = code & 7, b = other >> 3, jb = other & 7;  // codes are >= 0
    facets_[a].nb[ja] = b;
    facets_[b].nb[jb] = a;
    slot.code = -1;
    --pending_;
    return true;
  }
  return false;
}

Polytope6::Insert Polytope6::cone(int p) {
  const auto fail = [&] {
    for (int f : visible_) visible_mark_[f] = 0;
    return Insert::Broken;
  };
  // The horizon ridges (f visible, across from v[k] a hidden facet) as codes 8 f + k, listed
  // without a branch on the marks: which neighbours are hidden is data, and a branch on it
  // mispredicts. Their count sizes the ridge table (5 new ridges per new facet, each seen twice).
  horizon_.resize(6 * visible_.size());
  size_t horizon = 0;
  for (int f : visible_)
    for (int k = 0; k < 6; ++k) {
      horizon_[horizon] = 8 * f + k;
      horizon += visible_mark_[facets_[f].nb[k]] ? 0 : 1;
    }
  size_t cap = 64;
  while (cap < 12 * horizon) cap *= 2;
  if (table_.size() < cap) {
    table_shift_ = 64;
    for (size_t c = cap; c > 1; c /= 2) --table_shift_;
    table_.assign(cap, Slot{0, 0, 0u});
    stamp_ = 0;
  }
  if (++stamp_ == 0) {  // wrapped: forget every old stamp
    for (Slot& slot : table_) slot.stamp = 0u;
    stamp_ = 1;
  }
  pending_ = 0;
  new_facets_.clear();
  if (static_cast<int>(facets_.size()) + static_cast<int>(horizon) > kMaxFacets) return fail();
  // New facets take slots that were free before this insertion, so the visible facets stay
  // readable until the end: the free list first, then slots appended at the end, all appended
  // here at once (one horizon ridge, one new facet) so that no facet moves during the loop.
  size_t reused = std::min(free_.size(), horizon);
  int appended = static_cast<int>(facets_.size());
  if (horizon > reused) {
    const size_t size = facets_.size() + (horizon - reused);
    facets_.resize(size);
    visible_mark_.resize(size, 0);
    dist_.resize(size, 0.0);
    outside_head_.resize(size, -1);
  }
  for (size_t r = 0; r < horizon; ++r) {  // one new facet per horizon ridge
    const int f = horizon_[r] >> 3, k = horizon_[r] & 7;
    const int g = facets_[f].nb[k];
    int id;
    if (reused > 0) {
      id = free_.back();
      free_.pop_back();
      --reused;
    } else {
      id = appended++;
    }
    Facet& nf = facets_[id];
    const Facet& vis = facets_[f];
    const Facet& hid = facets_[g];
    nf.v = vis.v;
    nf.v[k] = p;
    if (count_ < 64) nf.mask = (vis.mask & ~(std::uint64_t{1} << vis.v[k])) | std::uint64_t{1} << p;
    nf.nb = vis.nb;
    nf.nb[k] = g;
    nf.alive = true;
    // dist_[g] is p's distance from g, stored by the caller for every facet next to a
    // visible one (insert: all facets; build_hull: its walk), so not recomputed here.
    if (!pencil_plane(nf, vis, dist_[f], hid, dist_[g])) return fail();
    visible_mark_[id] = 0;
    outside_head_[id] = -1;
    new_facets_.push_back(id);
    int pointed = 0, back = 0;  // arithmetic, not branches: `here` is data
    for (int j = 0; j < 6; ++j) {
      const int here = facets_[g].nb[j] == f ? 1 : 0;
      pointed += here;
      back += here * j;
    }
    if (pointed != 1) return fail();
    facets_[g].nb[back] = id;
    std::uint64_t keys[6];
    if (count_ < 64) {
      // With fewer than 64 points a ridge is its vertex set as a bit mask (bit 63 marks the
      // kind of key, so a mask never equals a packed key): no sorting needed.
      const Facet& made = facets_[id];
      const std::uint64_t all = made.mask;
      for (int j = 0; j < 6; ++j) keys[j] = all & ~(std::uint64_t{1} << made.v[j]);
    } else {
      ridge_keys(facets_[id].v, keys);
    }
    bool linked = true;
#pragma GCC unroll 5
    for (int t = 0; t < 5; ++t) {
      const int j = t + (t >= k ? 1 : 0);  // the five new ridges: all but the one opposite p
      linked &= link(keys[j], 8 * id + j);
    }
    if (!linked) return fail();
  }
  // Every new ridge through p must border exactly two new facets.
  if (pending_ != 0) return fail();
  for (int f : visible_) {
    facets_[f].alive = false;
    visible_mark_[f] = 0;
    free_.push_back(f);
  }
  alive_ += static_cast<int>(new_facets_.size()) - static_cast<int>(visible_.size());
  vertices_.push_back(p);
  return Insert::Added;
}

Polytope6::Insert Polytope6::insert(int p) {
  visible_.clear();
  for (int f = 0; f < static_cast<int>(facets_.size()); ++f) {
    if (!facets_[f].alive) continue;
    const double d = distance(facets_[f], p);
    dist_[f] = d;
    if (d > eps_) {
      visible_.push_back(f);
      visible_mark_[f] = 1;
    }
  }
  if (visible_.empty()) return Insert::Inside;
  return cone(p);
}

bool Polytope6::build_hull() {
  next_point_.assign(count_, -1);
  std::vector<char>& is_vertex = is_vertex_;
  is_vertex.assign(count_, 0);
  for (int v : vertices_) is_vertex[v] = 1;
  // The first facet that q is beyond takes it (qhull's default too): any will do for
  // correctness, and most orphans are settled after a few distances.
  const auto assign = [&](int q, const int* candidates, size_t n) {
    int best = -1;
    for (size_t i = 0; i < n && best < 0; ++i)
      if (distance(facets_[candidates[i]], q) > eps_) best = candidates[i];
    if (best >= 0) {
      next_point_[q] = outside_head_[best];
      outside_head_[best] = q;
    }
  };
  {
    int first[7];
    for (int f = 0; f < 7; ++f) first[f] = f;
    for (int q = 0; q < static_cast<int>(count_); ++q)
      if (!is_vertex[q]) assign(q, first, 7);
  }
  std::vector<int>& orphans = orphans_;
  // Every pass makes one more point a vertex, and no vertex is ever outside again.
  for (Index pass = 0; pass <= count_; ++pass) {
    int seed = -1;
    for (int f = 0; f < static_cast<int>(facets_.size()) && seed < 0; ++f)
      if (facets_[f].alive && outside_head_[f] >= 0) seed = f;
    if (seed < 0) return true;
    // The furthest point of the seed facet's outside set is a vertex of the hull.
    int p = -1;
    double far = -HUGE_VAL;
    for (int q = outside_head_[seed]; q >= 0; q = next_point_[q]) {
      const double d = distance(facets_[seed], q);
      if (d > far) {
        far = d;
        p = q;
      }
    }
    // The facets p is beyond form a connected patch around the seed: walk it.
    visible_.clear();
    visible_.push_back(seed);
    visible_mark_[seed] = 1;
    dist_[seed] = far;
    for (size_t i = 0; i < visible_.size(); ++i) {
      for (int k = 0; k < 6; ++k) {
        const int g = facets_[visible_[i]].nb[k];
        if (visible_mark_[g]) continue;
        const double d = distance(facets_[g], p);
        dist_[g] = d;  // also for the hidden neighbours: cone() reads them
        if (d > eps_) {
          visible_mark_[g] = 1;
          visible_.push_back(g);
        }
      }
    }
    orphans.clear();
    for (int f : visible_) {
      for (int q = outside_head_[f]; q >= 0; q = next_point_[q])
        if (q != p) orphans.push_back(q);
      outside_head_[f] = -1;
    }
    if (cone(p) != Insert::Added) return false;
    // A point beyond a removed facet that is still outside is beyond one of the new ones.
    for (int q : orphans) assign(q, new_facets_.data(), new_facets_.size());
  }
  return false;
}

}  // namespace fgrasp::detail
