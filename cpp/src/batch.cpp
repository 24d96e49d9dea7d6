#include "fgrasp/batch.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fast_quality.hpp"
#include "min_norm_point.hpp"
#include "parallel.hpp"
#include "threshold.hpp"

namespace fgrasp {

namespace {
const double* center_of(const GraspBatchView& b, Index g) {
  if (!b.centers) return nullptr;
  return b.shared_center ? b.centers : b.centers + 3 * g;
}

Vec3 center_vec(const GraspBatchView& b, Index g) {
  const double* c = center_of(b, g);
  return c ? Vec3(c[0], c[1], c[2]) : Vec3::Zero();
}

// The wrenches of grasp g into out ((m * edges) x 6, row-major); the batch is validated.
void fill_grasp(const GraspBatchView& b, Index g, double mu, const WrenchOptions& options,
                double* out) {
  const Index m = b.contacts_per_grasp;
  detail::fill_wrenches(b.contacts + 3 * g * m, b.normals + 3 * g * m,
                        b.tangents ? b.tangents + 3 * g * m : nullptr, center_vec(b, g), m, mu,
                        options, out);
}
}  // namespace

void validate(const GraspBatchView& b, const std::vector<double>& mus,
              const WrenchOptions& options) {
  validate(options);
  for (double mu : mus) validate_mu(mu);
  if (b.count < 0) throw std::invalid_argument("contacts: negative batch size");
  if (b.count > 0 && b.contacts_per_grasp < 1)
    throw std::invalid_argument("contacts: a grasp needs at least one contact");
  detail::validate_contact_count(b.contacts_per_grasp);
  validate_rows(b.contacts_per_grasp, options);
  const Index m = b.contacts_per_grasp;
  for (Index g = 0; g < b.count; ++g) {
    const double* z = center_of(b, g);
    if (!(b.shared_center && g > 0)) detail::validate_center(z, g);
    for (Index i = 0; i < m; ++i) {
      const Index row = 3 * (g * m + i);
      detail::validate_contact(b.contacts + row, b.normals + row,
                               b.tangents ? b.tangents + row : nullptr, z, options.torque_scale, g,
                               i);
    }
  }
}

Wrenches wrench_points(const GraspBatchView& b, Index g, double mu, const WrenchOptions& options) {
  Wrenches w(b.contacts_per_grasp * rows_per_contact(options.contact, options.edges), 6);
  fill_grasp(b, g, mu, options, w.data());
  return w;
}

Wrenches wrench_points(const GraspBatchView& b, double mu, const WrenchOptions& options) {
  validate(b, {mu}, options);
  const Index rows = b.contacts_per_grasp * rows_per_contact(options.contact, options.edges);
  Wrenches w(b.count * rows, 6);
  for (Index g = 0; g < b.count; ++g) fill_grasp(b, g, mu, options, w.data() + 6 * g * rows);
  return w;
}

bool quality_batch(const GraspBatchView& b, const std::vector<double>& mus,
                   const BatchOptions& options, Want want, MatrixRM& out,
                   const InterruptPoll& poll) {
  validate(b, mus, options.wrench);
  const Index n = b.count;
  if (options.mu_per_grasp && static_cast<Index>(mus.size()) != n) {
    std::ostringstream s;
    s << "mu: expected one friction value per grasp (" << n << "), got " << mus.size();
    throw std::invalid_argument(s.str());
  }
  const Index k = options.mu_per_grasp ? 1 : static_cast<Index>(mus.size());
  out.setZero(n, k);
  if (n == 0 || k == 0) return true;
  const Index group = std::max<Index>(1, options.group);
  // Runs never straddle two chunks, so each is evaluated the same way whatever the chunking.
  const Index runs = (n + group - 1) / group;
  const Index chunk_runs = (std::max<Index>(1, options.chunk) + group - 1) / group;
  const InterruptPoll poll_runs = [&](Index done) {
    return poll && poll(std::min(n, done * group));
  };
  return detail::parallel_chunks(
      runs, chunk_runs, options.threads, group > 1 ? 1 : 8, poll_runs, [&](Index r) {
        std::vector<WarmStart> warm(group > 1 ? static_cast<size_t>(k) : 0);
        const Index first = r * group;
        for (Index g = first; g < std::min(n, first + group); ++g) {
          for (Index j = 0; j < k; ++j) {
            const double mu = mus[options.mu_per_grasp ? g : j];
            // The pair test and the two-contact shortcut hold for point contacts only: soft
            // contacts resist torque about the line between two contacts.
            const ContactLayout layout =
                options.wrench.contact.type == ContactType::Point
                    ? ContactLayout{b.contacts + 3 * g * b.contacts_per_grasp, b.contacts_per_grasp,
                                    options.wrench.edges}
                    : ContactLayout{};
            WarmStart* run = warm.empty() ? nullptr : &warm[static_cast<size_t>(j)];
            const QualityResult q =
                evaluate(wrench_points(b, g, mu, options.wrench), options.method, want, layout,
                         g == first ? nullptr : run, g == first ? run : nullptr);
            out(g, j) = want == Want::Signed    ? q.signed_quality
                        : want == Want::Quality ? q.quality
                                                : (q.force_closed ? 1.0 : 0.0);
          }
        }
      });
}

namespace {
// One round of the minimum-friction search for grasp g (min_friction_step_batch): the largest
// friction proven open and the least proven force-closed, NaN where none is.
std::pair<double, double> min_friction_step(const GraspBatchView& b, Index g, double mu,
                                            double closed_at, double half_width, bool predict,
                                            const BatchOptions& options) {
  double open = NAN, closed = NAN;
  const ContactLayout layout = options.wrench.contact.type == ContactType::Point
                                   ? ContactLayout{b.contacts + 3 * g * b.contacts_per_grasp,
                                                   b.contacts_per_grasp, options.wrench.edges}
                                   : ContactLayout{};
  // The contacts' frames once, for the several wrench sets of this grasp.
  const Index m = b.contacts_per_grasp;
  const std::vector<detail::ContactFrame> frames = detail::contact_frames(
      b.contacts + 3 * g * m, b.normals + 3 * g * m, b.tangents ? b.tangents + 3 * g * m : nullptr,
      center_vec(b, g), m, options.wrench);
  const Index rows = m * rows_per_contact(options.wrench.contact, options.wrench.edges);
  const auto wrenches_at = [&](double at) {
    Wrenches x(rows, 6);
    detail::assemble_wrenches(frames, at, options.wrench, x.data());
    return x;
  };
  const Wrenches w = wrenches_at(mu);
  WarmStart record;
  const QualityResult q =
      evaluate(w, options.method, Want::ForceClosure, layout, nullptr, predict ? &record : nullptr);
  if (q.force_closed) return {open, mu};
  open = mu;
  if (!predict) return {open, closed};
  // Where a prediction's closed test comes out open, predict again from there: each step
  // starts nearer the threshold (at most kChain steps per call).
  constexpr int kChain = 3;
  double at = mu;
  Wrenches here = w;
  for (int step = 0; step < kChain; ++step) {
    // Wolfe's iteration stopped at the first separating point; run on to the nearest one (a
    // few steps from its active set), whose face is the one the origin meets next. No active
    // set: the contact-pair test answered, and predict_threshold needs no face.
    detail::MinNormPoint near;
    if (record.near_size > 0)
      near = detail::min_norm_point(here, -HUGE_VAL, record.near_points.data(), record.near_size);
    const bool face = near.kind != detail::MinNormPoint::Kind::Inside && near.size == 6;
    if (record.near_size > 0 && !face) break;
    const detail::ThresholdBracket r =
        detail::predict_threshold(here, at, face ? near.simplex : nullptr, closed_at, half_width,
                                  options.method, layout, wrenches_at, &record);
    if (!std::isnan(r.open)) open = std::max(open, r.open);
    if (!std::isnan(r.closed)) closed = r.closed;
    if (!std::isnan(r.closed) || std::isnan(r.open) || !(r.open > at)) break;
    at = r.open;
    here = wrenches_at(at);
  }
  return {open, closed};
}

void check_per_grasp(Index n, size_t a, size_t b, const char* what) {
  if (static_cast<Index>(a) != n || static_cast<Index>(b) != n) {
    std::ostringstream s;
    s << what << ": expected one value per grasp (" << n << "), got " << a << " and " << b;
    throw std::invalid_argument(s.str());
  }
}
}  // namespace

bool min_friction_step_batch(const GraspBatchView& b, const std::vector<double>& mus,
                             const std::vector<double>& closed_at, double half_width,
                             const BatchOptions& options, MatrixRM& out,
                             const InterruptPoll& poll) {
  validate(b, mus, options.wrench);
  const Index n = b.count;
  check_per_grasp(n, mus.size(), closed_at.size(), "mu and closed_at");
  for (double c : closed_at)
    if (std::isnan(c)) throw std::invalid_argument("closed_at: NaN");
  if (std::isnan(half_width)) throw std::invalid_argument("half_width: NaN");
  out.setConstant(n, 2, NAN);
  if (n == 0) return true;
  const bool predict = options.method != Method::Qhull && half_width > 0.0;
  return detail::parallel_chunks(n, options.chunk, options.threads, 8, poll, [&](Index g) {
    const size_t ug = static_cast<size_t>(g);
    const auto [open, closed] =
        min_friction_step(b, g, mus[ug], closed_at[ug], half_width, predict, options);
    out(g, 0) = open;
    out(g, 1) = closed;
  });
}

bool min_friction_search_batch(const GraspBatchView& b, std::vector<double>& lower,
                               std::vector<double>& upper, const std::vector<double>& width,
                               double half_width, const BatchOptions& options,
                               const InterruptPoll& poll) {
  validate(b, upper, options.wrench);
  const Index n = b.count;
  check_per_grasp(n, lower.size(), upper.size(), "lower and upper");
  check_per_grasp(n, width.size(), width.size(), "width");
  for (Index g = 0; g < n; ++g) {
    const size_t ug = static_cast<size_t>(g);
    if (!(lower[ug] >= 0.0 && lower[ug] <= upper[ug]))
      throw std::invalid_argument("lower: expected 0 <= lower <= upper for every grasp");
    if (std::isnan(width[ug])) throw std::invalid_argument("width: NaN");
  }
  if (std::isnan(half_width)) throw std::invalid_argument("half_width: NaN");
  const bool predict = options.method != Method::Qhull && half_width > 0.0;
  return detail::parallel_chunks(n, options.chunk, options.threads, 1, poll, [&](Index g) {
    const size_t ug = static_cast<size_t>(g);
    double lo = lower[ug], hi = upper[ug];
    // Until the bracket is `width` wide or can no longer be halved in doubles.
    for (int round = 0; round < kMaxSearchRounds; ++round) {
      const double mid = 0.5 * (lo + hi);
      if (!(hi - lo > width[ug]) || !(mid > lo && mid < hi)) break;
      const auto [open, closed] = min_friction_step(b, g, mid, hi, half_width, predict, options);
      if (!std::isnan(open)) lo = std::max(lo, open);
      if (!std::isnan(closed)) hi = std::min(hi, closed);
    }
    lower[ug] = lo;
    upper[ug] = hi;
  });
}

void nearest_point_batch(const GraspBatchView& b, const std::vector<double>& mus,
                         const BatchOptions& options, MatrixRM& out) {
  validate(b, mus, options.wrench);
  const Index n = b.count;
  if (options.mu_per_grasp && static_cast<Index>(mus.size()) != n) {
    std::ostringstream s;
    s << "mu: expected one friction value per grasp (" << n << "), got " << mus.size();
    throw std::invalid_argument(s.str());
  }
  const Index k = options.mu_per_grasp ? 1 : static_cast<Index>(mus.size());
  out.setZero(n, k);
  detail::parallel_chunks(n, options.chunk, options.threads, 8, {}, [&](Index g) {
    for (Index j = 0; j < k; ++j) {
      const double mu = mus[options.mu_per_grasp ? g : j];
      // No early stop: Wolfe's iteration to convergence (or its limit); a simplex around the
      // origin proves dist = 0.
      const detail::MinNormPoint x =
          detail::min_norm_point(wrench_points(b, g, mu, options.wrench), -HUGE_VAL);
      out(g, j) = x.kind == detail::MinNormPoint::Kind::Inside ? 0.0 : x.x.norm();
    }
  });
}

}  // namespace fgrasp
