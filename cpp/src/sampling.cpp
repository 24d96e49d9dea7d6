#include "fgrasp/sampling.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "fgrasp/tolerance.hpp"

namespace fgrasp {

namespace {
// SplitMix64 (Steele, Lea, Flood 2014): a tiny generator whose states can be derived from
// (seed, index) directly, which is what makes the sample independent of the thread count.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return (next() >> 11) * 0x1.0p-53; }  // [0, 1) with 53 random bits
};

Vec3 on_sphere(SplitMix64& rng) {
  const double z = 2.0 * rng.uniform() - 1.0;
  const double phi = 2.0 * M_PI * rng.uniform();
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

Vec3 by_angles(SplitMix64& rng) {
  const double theta = M_PI * rng.uniform();
  const double phi = 2.0 * M_PI * rng.uniform();
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}
}  // namespace

void sample_generic(Index count, int contacts, double radius, NormalLaw law, std::uint64_t seed,
                    int threads, MatrixRM& contacts_out, MatrixRM& normals_out) {
  if (count < 0 || count > kMaxSamples) {
    std::ostringstream s;
    s << "count: expected an integer in [0, " << kMaxSamples << "], got " << count;
    throw std::invalid_argument(s.str());
  }
  if (contacts < 1 || contacts > kMaxContacts) {
    std::ostringstream s;
    s << "contacts: expected an integer in [1, " << kMaxContacts << "], got " << contacts;
    throw std::invalid_argument(s.str());
  }
  if (!std::isfinite(radius) || radius <= 0.0) {
    std::ostringstream s;
    s << "radius: must be finite and > 0, got " << radius;
    throw std::invalid_argument(s.str());
  }
  contacts_out.resize(count, 3 * contacts);
  normals_out.resize(count, 3 * contacts);
#ifdef _OPENMP
  const int t = threads > 0 ? threads : omp_get_max_threads();
#endif
#pragma omp parallel for schedule(static) num_threads(t)
  for (Index g = 0; g < count; ++g) {
    SplitMix64 rng{SplitMix64{seed ^ SplitMix64{static_cast<std::uint64_t>(g)}.next()}.next()};
    for (int i = 0; i < contacts; ++i) {
      // Uniform in the ball: an area-uniform direction at radius r * U^(1/3).
      const Vec3 c = on_sphere(rng) * (radius * std::cbrt(rng.uniform()));
      const Vec3 n = law == NormalLaw::Uniform ? on_sphere(rng) : by_angles(rng);
      contacts_out.row(g).segment<3>(3 * i) = c.transpose();
      normals_out.row(g).segment<3>(3 * i) = n.transpose();
    }
  }
}

}  // namespace fgrasp
