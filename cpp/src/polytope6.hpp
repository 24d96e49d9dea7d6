#pragma once
// Private to the fast quality path: an incremental simplicial polytope in R^6 (beneath-beyond),
// shared by the expanding-polytope solver (EPA) and the full hull used for the signed Q^.
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "fgrasp/types.hpp"

namespace fgrasp::detail {

/// A simplicial polytope whose vertices are rows of a point set (n x 6, row-major): the polytope
/// {x : <normal_f, x> <= offset_f} of 5-simplex facets with unit normals, oriented by an interior
/// point (the centroid of the starting simplex). Points within `eps` of a facet's hyperplane
/// count as beneath it and are never inserted, which keeps wrench sets with 7+ points on one
/// hyperplane well defined (docs/algorithms/fast-quality.md, "The polytope"). Every operation
/// succeeds or reports Broken (a thin simplex, a topology error, a size limit); the caller then
/// abandons the polytope and falls back to qhull.
class Polytope6 {
 public:
  struct Facet {
    std::array<int, 6> v;   ///< vertex (point) indices
    std::array<int, 6> nb;  ///< nb[k]: the facet across the ridge opposite v[k]
    double normal[6];
    double offset;       ///< lambda_f: <normal, x> = offset on the facet
    std::uint64_t mask;  ///< with fewer than 64 points: bit 63 and a bit per vertex
    bool alive;
  };
  enum class Insert { Added, Inside, Broken };

  /// Starts from the simplex of the 7 given points. Returns false if it is too thin
  /// (see kMinPivotRatio) or the arguments are out of range. `min_height` gets the smallest
  /// distance of a simplex vertex from the hyperplane of the opposite facet.
  bool reset(const double* points, Index count, const int* simplex, double eps, double& min_height);

  /// Adds point p: removes the facets it is beyond (by more than eps, found by scanning all
  /// facets) and cones the horizon.
  Insert insert(int p);

  /// Builds the hull of the starting simplex and all `count` points (Quickhull: every point
  /// outside is kept in the outside set of one facet, the furthest point of a facet is added
  /// next, its visible facets are found by walking from that facet). Returns false on Broken.
  bool build_hull();

  /// The hyperplane through the 6 given points, oriented and checked exactly as a facet of this
  /// polytope is (after reset): false if the simplex is too thin or the interior point is not
  /// clearly beneath it.
  bool plane_through(const std::array<int, 6>& v, Facet& out) const {
    out.v = v;
    out.nb.fill(-1);
    out.mask = 0;  // not a facet of this polytope: no ridge keys
    out.alive = false;
    return make_plane(out);
  }

  const std::vector<Facet>& facets() const { return facets_; }
  Index count() const { return count_; }
  const double* point(int p) const { return points_ + 6 * p; }
  int alive() const { return alive_; }
  const std::vector<int>& vertices() const { return vertices_; }

  /// <normal_f, point p> - offset_f.
  double distance(const Facet& f, int p) const {
    const double* x = points_ + 6 * p;
    double d = -f.offset;
    for (int c = 0; c < 6; ++c) d += f.normal[c] * x[c];
    return d;
  }

  /// Upper bound on facets (a guard against run-away hulls of large point sets).
  static constexpr int kMaxFacets = 200000;
  /// A new facet whose elimination pivots shrink below this ratio is too thin to orient
  /// reliably: its normal could tilt by more than the 1e-9 the results promise.
  static constexpr double kMinPivotRatio = 1e-8;

 private:
  bool make_plane(Facet& f) const;
  bool pencil_plane(Facet& nf, const Facet& visible, double d_visible, const Facet& hidden,
                    double d_hidden) const;
  int allocate();
  Insert cone(int p);  // visible_ and dist_ set: replaces the visible facets by the cone to p
  bool link(std::uint64_t key, int code);

  const double* points_ = nullptr;
  Index count_ = 0;
  double eps_ = 0.0;
  double interior_[6] = {};
  std::vector<Facet> facets_;
  std::vector<int> free_;
  std::vector<char> visible_mark_;
  std::vector<int> visible_;
  std::vector<double> dist_;  // distance of the point being added, per facet
  std::vector<int> new_facets_;
  std::vector<int> horizon_;  // cone(): the horizon ridges, 8 * visible facet + position
  // Ridge matching: open addressing keyed by the packed ridge, stamped per insertion.
  // One 16-byte slot per entry (key, code and stamp together: one cache line per probe).
  struct Slot {
    std::uint64_t key;
    int code;
    unsigned stamp;
  };
  std::vector<Slot> table_;
  unsigned stamp_ = 0;
  int table_shift_ = 58;
  int pending_ = 0;  // ridges seen once so far
  // Quickhull outside sets: a singly linked list of points per facet.
  std::vector<int> outside_head_, next_point_;
  std::vector<char> is_vertex_;  // build_hull's work buffers, kept to reuse their memory
  std::vector<int> orphans_;
  std::vector<int> vertices_;
  int alive_ = 0;
};

}  // namespace fgrasp::detail
