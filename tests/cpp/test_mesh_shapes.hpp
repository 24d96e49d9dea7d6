#pragma once
// Tessellated shapes for the mesh tests, generated so that their analytic values are known:
// spheres (subdivided icosahedra), boxes, open prisms (cylinders) and flat grids.
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "fgrasp/mesh.hpp"

namespace fgrasp::test {

struct Shape {
  Points3 vertices;
  Polygons faces;
};

/// Two triangles (p, q, r), (p, r, s) for the quad p q r s, counter-clockwise.
inline void quad(std::vector<std::array<FaceIndex, 3>>& f, FaceIndex p, FaceIndex q, FaceIndex r,
                 FaceIndex s) {
  f.push_back({p, q, r});
  f.push_back({p, r, s});
}

/// The quads of a columns x rows grid of vertices at(i, j), i, j from 0 (i + 1 may wrap).
template <typename At>
std::vector<std::array<FaceIndex, 3>> quads(int columns, int rows, At at) {
  std::vector<std::array<FaceIndex, 3>> f;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i)
      quad(f, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
  return f;
}

inline Shape shape_of(const std::vector<Vec3>& v, const std::vector<std::array<FaceIndex, 3>>& f) {
  Shape s;
  s.vertices.resize(static_cast<Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) s.vertices.row(static_cast<Index>(i)) = v[i].transpose();
  s.faces.resize(static_cast<Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i)
    for (int k = 0; k < 3; ++k) s.faces(static_cast<Index>(i), k) = f[i][k];
  return s;
}

/// An icosahedron subdivided `level` times, vertices on the sphere of `radius` about `center`,
/// outward: 20 * 4^level faces.
inline Shape icosphere(int level, double radius = 1.0, const Vec3& center = Vec3::Zero()) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<FaceIndex, 3>> f = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<FaceIndex, FaceIndex>, FaceIndex> middle;
    auto mid = [&](FaceIndex a, FaceIndex b) {
      const auto key = std::minmax(a, b);
      const auto it = middle.find(key);
      if (it != middle.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return middle[key] = static_cast<FaceIndex>(v.size() - 1);
    };
    std::vector<std::array<FaceIndex, 3>> g;
    for (const auto& [a, b, c] : f) {
      const FaceIndex ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f.swap(g);
  }
  for (auto& p : v) p = center + radius * p;
  return shape_of(v, f);
}

/// The box [0, size] shifted by `origin`, each side cut into n x n squares of two triangles,
/// outward; `skip` >= 0 leaves out that side (0..5: -x, +x, -y, +y, -z, +z), making it open.
inline Shape box(const Vec3& size, int n = 1, const Vec3& origin = Vec3::Zero(), int skip = -1) {
  std::map<std::tuple<int, int, int>, FaceIndex> index;
  std::vector<Vec3> v;
  auto vertex = [&](int i, int j, int k) {
    const auto key = std::make_tuple(i, j, k);
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    v.push_back(origin + Vec3(size.x() * i / n, size.y() * j / n, size.z() * k / n));
    return index[key] = static_cast<FaceIndex>(v.size() - 1);
  };
  std::vector<std::array<FaceIndex, 3>> f;
  for (int side = 0; side < 6; ++side) {
    if (side == skip) continue;
    const int axis = side / 2, u = (axis + 1) % 3, w = (axis + 2) % 3;
    const bool high = side % 2;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        auto at = [&](int da, int db) {
          int c[3];
          c[axis] = high ? n : 0;
          c[u] = a + da;
          c[w] = b + db;
          return vertex(c[0], c[1], c[2]);
        };
        // (u, w, axis) is right-handed: counter-clockwise in (u, w) faces +axis.
        if (high) quad(f, at(0, 0), at(1, 0), at(1, 1), at(0, 1));
        else quad(f, at(0, 0), at(0, 1), at(1, 1), at(1, 0));
      }
  }
  return shape_of(v, f);
}

/// The open prism of `sides` flat sides inscribed in the cylinder x^2 + y^2 = radius^2,
/// 0 <= z <= height, in `rows` rows of two triangles per side, outward; no caps.
inline Shape tube(int sides, int rows, double radius, double height) {
  std::vector<Vec3> v;
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i < sides; ++i) {
      const double a = 2 * M_PI * i / sides;
      v.emplace_back(radius * std::cos(a), radius * std::sin(a), height * j / rows);
    }
  return shape_of(v, quads(sides, rows, [&](int i, int j) {
                    return static_cast<FaceIndex>(j * sides + (i % sides));
                  }));
}

/// The flat square [0, n]^2 in z = 0, unit squares cut by their (0,0)-(1,1) diagonals, facing +z.
inline Shape grid(int n) {
  std::vector<Vec3> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.emplace_back(i, j, 0);
  return shape_of(
      v, quads(n, n, [&](int i, int j) { return static_cast<FaceIndex>(j * (n + 1) + i); }));
}

inline Mesh mesh_of(const Shape& s) { return Mesh(s.vertices, s.faces); }

}  // namespace fgrasp::test
