#include "fgrasp/batch.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "fast_quality.hpp"
#include "min_norm_point.hpp"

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
#ifdef _OPENMP
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
#endif
  const Index group = std::max<Index>(1, options.group);
  // Runs never straddle two chunks, so each is evaluated the same way whatever the chunking.
  const Index chunk = (std::max<Index>(1, options.chunk) + group - 1) / group * group;
  for (Index begin = 0; begin < n; begin += chunk) {
    const Index end = std::min(n, begin + chunk);
    const Index runs = (end - begin + group - 1) / group;
    std::exception_ptr error;
    // Every run is independent, so the schedule cannot change any result.
#pragma omp parallel for schedule(dynamic, group > 1 ? 1 : 8) num_threads(threads)
    for (Index r = 0; r < runs; ++r) {
      try {
        std::vector<WarmStart> warm(group > 1 ? static_cast<size_t>(k) : 0);
        const Index first = begin + r * group;
        for (Index g = first; g < std::min(end, first + group); ++g) {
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
      } catch (...) {
#pragma omp critical(fgrasp_batch_error)
        if (!error) error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
    if (poll && poll(end)) return false;
  }
  return true;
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
#ifdef _OPENMP
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
#endif
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 8) num_threads(threads)
  for (Index g = 0; g < n; ++g) {
    try {
      for (Index j = 0; j < k; ++j) {
        const double mu = mus[options.mu_per_grasp ? g : j];
        // No early stop: Wolfe's iteration to convergence (or its limit); a simplex around the
        // origin proves dist = 0.
        const detail::MinNormPoint x =
            detail::min_norm_point(wrench_points(b, g, mu, options.wrench), -HUGE_VAL);
        out(g, j) = x.kind == detail::MinNormPoint::Kind::Inside ? 0.0 : x.x.norm();
      }
    } catch (...) {
#pragma omp critical(fgrasp_batch_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace fgrasp
