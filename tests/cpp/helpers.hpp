#pragma once
// Seeded random grasps for the C++ tests, and what a bad call throws.
#include <random>
#include <stdexcept>
#include <string>

#include "fgrasp/grasp.hpp"

namespace fgrasp::test {

/// A grasp of m contacts uniform in the ball of radius r with area-uniform unit normals: D(r).
inline Grasp random_grasp(std::mt19937_64& rng, int m, double r = 2.0) {
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit;
  Grasp g;
  g.contacts.resize(m, 3);
  g.normals.resize(m, 3);
  for (int i = 0; i < m; ++i) {
    Vec3 d(gauss(rng), gauss(rng), gauss(rng));
    g.contacts.row(i) = (d.normalized() * r * std::cbrt(unit(rng))).transpose();
    Vec3 n(gauss(rng), gauss(rng), gauss(rng));
    g.normals.row(i) = n.normalized().transpose();
  }
  return g;
}

/// The message of the std::invalid_argument that f() throws, or "no exception".
template <class F>
std::string invalid_argument_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

}  // namespace fgrasp::test
