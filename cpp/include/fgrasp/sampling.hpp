#pragma once
// Uniform random grasps from D(r) = B(r)^m x (S^2)^m x {0} (paper Sec. III-B).
#include <cstdint>

#include "fgrasp/types.hpp"

namespace fgrasp {

/// How unit normals are drawn. The paper says "uniform on S^2" without saying how; the two
/// readings give visibly different stable fractions (see the reproduction notes), so both exist.
enum class NormalLaw {
  Uniform,  ///< area-uniform on the sphere: z ~ U[-1, 1], phi ~ U[0, 2 pi)
  Angles,   ///< uniform spherical angles: theta ~ U[0, pi], phi ~ U[0, 2 pi) (denser at the poles)
};

/// `count` grasps with `contacts` contacts each: contact points uniform in the ball of radius
/// `radius`, unit normals by `law`, centre of mass at the origin. Returns contacts and normals as
/// (count, contacts * 3) row-major matrices (numpy's (count, contacts, 3) layout).
///
/// Grasp g is drawn from its own generator seeded by (seed, g), so the output is the same for any
/// thread count and any prefix of a larger sample is the smaller sample.
/// @throws std::invalid_argument if count is outside [0, kMaxSamples], contacts outside
///         [1, kMaxContacts] (tolerance.hpp) or radius is not finite and > 0.
void sample_generic(Index count, int contacts, double radius, NormalLaw law, std::uint64_t seed,
                    int threads, MatrixRM& contacts_out, MatrixRM& normals_out);

}  // namespace fgrasp
