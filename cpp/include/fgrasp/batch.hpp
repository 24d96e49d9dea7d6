#pragma once
// Batch evaluation of N grasps x K friction values, in parallel with OpenMP.
#include <functional>
#include <vector>

#include "fgrasp/grasp.hpp"
#include "fgrasp/quality.hpp"

namespace fgrasp {

/// N grasps with m contacts each, as non-owning row-major arrays (numpy's layout).
struct GraspBatchView {
  const double* contacts = nullptr;  ///< (N, m, 3)
  const double* normals = nullptr;   ///< (N, m, 3)
  const double* tangents = nullptr;  ///< (N, m, 3) or null for default_tangent
  const double* centers = nullptr;   ///< (N, 3), (1, 3) shared by all, or null for the origin
  bool shared_center = false;        ///< centers holds one row for every grasp
  Index count = 0;                   ///< N
  Index contacts_per_grasp = 0;      ///< m
};

struct BatchOptions {
  WrenchOptions wrench;
  Method method = Method::Auto;
  int threads = 0;            ///< OpenMP threads; <= 0: OpenMP's default
  Index chunk = 2048;         ///< grasps between two calls of the interrupt poll
  bool mu_per_grasp = false;  ///< mus holds one value per grasp (N); out is then N x 1
  /// Grasps come in runs of this many near-identical ones (finite-difference stencils: the
  /// grasp, then its neighbours): within a run, each grasp's evaluation (per friction value)
  /// warm-starts from the certificates of the run's first (docs/algorithms/fast-quality.md, "Warm
  /// starts"). Only the time changes, and the result only where two facets tie within the
  /// certificate slack.
  Index group = 1;
};

/// Called from the calling thread between chunks with the number of grasps done so far; return
/// true to stop (the batch then returns false and the output is partial).
using InterruptPoll = std::function<bool(Index done)>;

/// Checks every grasp of the batch (finite values, non-zero normals, tangents not parallel), the
/// contact model and the limits of tolerance.hpp (edges, contacts per grasp, wrench rows).
/// @throws std::invalid_argument naming the argument and the first offending grasp and contact.
void validate(const GraspBatchView& batch, const std::vector<double>& mus,
              const WrenchOptions& options);

/// Q, Q^ or force closure (1 / 0), as `want` says, of every grasp at every friction value into
/// `out` (N x K, resized; N x 1 with mu_per_grasp). Each slot is computed independently, so the
/// result is bit-identical for any thread count. Validates first (see validate). Returns false
/// if `poll` asked to stop.
bool quality_batch(const GraspBatchView& batch, const std::vector<double>& mus,
                   const BatchOptions& options, Want want, MatrixRM& out,
                   const InterruptPoll& poll = {});

/// One round of a minimum-friction search: force closure of grasp g at mus[g] (one value per
/// grasp; options.mu_per_grasp is ignored), and where g is open there, a prediction of its
/// threshold in (mus[g], closed_at[g]) from the face of conv W nearest the origin, proved on both
/// sides at half_width from the predicted value (docs/algorithms/min-friction.md; closed_at[g] is
/// a friction value known to be force-closed, or inf). Row g of `out` (N x 2) gets the largest
/// friction value proven open and the least proven force-closed, NaN where none is: (NaN, mu)
/// for a closed test, (mu, NaN) or better for an open one. Both are as certified as
/// quality_batch's force closure, and the search over them as exact as bisection. No prediction
/// with Method::Qhull or half_width <= 0. Validates first (see validate); returns false if
/// `poll` asked to stop.
bool min_friction_step_batch(const GraspBatchView& batch, const std::vector<double>& mus,
                             const std::vector<double>& closed_at, double half_width,
                             const BatchOptions& options, MatrixRM& out,
                             const InterruptPoll& poll = {});

/// Rounds of a minimum-friction search (min_friction_step_batch at each bracket's midpoint)
/// until every bracket is at most width[g] wide or can no longer be halved in doubles (at most
/// kMaxSearchRounds rounds). On entry lower[g] is 0 or a friction value at which grasp g is
/// known open, and upper[g] one at which it is force-closed (0 <= lower <= upper); on return
/// both are updated, still proven. Each grasp is searched independently, so the result is
/// bit-identical for any thread count. Validates first (see validate); returns false if `poll`
/// asked to stop (the brackets of the grasps not yet searched are then unchanged).
inline constexpr int kMaxSearchRounds = 200;  // halvings: far below one ulp of any double
bool min_friction_search_batch(const GraspBatchView& batch, std::vector<double>& lower,
                               std::vector<double>& upper, const std::vector<double>& width,
                               double half_width, const BatchOptions& options,
                               const InterruptPoll& poll = {});

/// |x| for Wolfe's minimum-norm point x of conv W, for every grasp at every friction value into
/// `out` (N x K as quality_batch; only options.wrench, threads and mu_per_grasp are read). x is a
/// point of conv W, so |x| >= dist(0, conv W), with equality where the iteration converged; the
/// lower end of the signed quality_bounds outside force closure (docs/algorithms/contacts.md).
/// Validates first (see validate).
void nearest_point_batch(const GraspBatchView& batch, const std::vector<double>& mus,
                         const BatchOptions& options, MatrixRM& out);

/// Wrench points of grasp g of a batch at friction mu ((m * rows_per_contact) x 6, cone.hpp).
Wrenches wrench_points(const GraspBatchView& batch, Index g, double mu,
                       const WrenchOptions& options);

/// Wrench points of every grasp of a batch at friction mu, stacked grasp-major
/// ((N * m * rows_per_contact) x 6). Validates first (see validate).
/// @throws std::invalid_argument as validate.
Wrenches wrench_points(const GraspBatchView& batch, double mu, const WrenchOptions& options);

}  // namespace fgrasp
