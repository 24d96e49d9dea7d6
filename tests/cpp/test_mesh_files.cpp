// Mesh files: the four formats, bad files (each raising an error that names the path and the
// problem), and every mesh of CGAL's data set (Debian libcgal-dev's data.tar.gz, extracted into
// the directory FGRASP_CGAL_DATA names; skipped where it is unset) with its documented result.
// Nothing may reach stdout or stderr.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "fgrasp/mesh.hpp"

using namespace fgrasp;
namespace fs = std::filesystem;

namespace {
// Sends file descriptors 1 and 2 into a temporary file while it lives; size() is what arrived.
// Catch2 reports on stdout too, so no assertion runs while one is alive.
class Silence {
 public:
  Silence() : file_(std::tmpfile()) {
    std::fflush(nullptr);
    out_ = dup(1);
    err_ = dup(2);
    dup2(fileno(file_), 1);
    dup2(fileno(file_), 2);
  }
  ~Silence() {
    restore();
    std::fclose(file_);
  }
  long size() {
    restore();
    std::fseek(file_, 0, SEEK_END);
    return std::ftell(file_);
  }

 private:
  void restore() {
    if (out_ < 0) return;
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    dup2(out_, 1);
    dup2(err_, 2);
    close(out_);
    close(err_);
    out_ = err_ = -1;
  }
  std::FILE* file_;
  int out_ = -1, err_ = -1;
};

fs::path scratch() {
  const fs::path dir =
      fs::temp_directory_path() / ("fgrasp_mesh_files_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

fs::path write(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string load_error(const fs::path& path) {
  try {
    Mesh::load(path.string());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

// The unit right tetrahedron, outward, in each format.
const char* kOff =
    "OFF\n# a comment\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
const char* kObj =
    "# tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1//1 3//1 2//1\nf 1 2 4\n"
    "f 1 4 3\nf 2 3 4\n";
const char* kPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
    "0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

std::string binary_stl() {
  const float v[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::string s(80, ' ');
  const std::uint32_t n = 4;
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : f) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    for (int k = 0; k < 3; ++k) s.append(reinterpret_cast<const char*>(v[t[k]]), 12);
    s.append(2, '\0');
  }
  return s;
}
}  // namespace

TEST_CASE("OFF, OBJ, PLY and STL files load to the same mesh, silently") {
  const fs::path dir = scratch();
  std::vector<fs::path> paths;
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"t.off", kOff}, {"t.OBJ", kObj}, {"t.ply", kPly}, {"t.stl", binary_stl()}})
    paths.push_back(write(dir / name, text));
  std::vector<Mesh> meshes;
  long said = 0;
  {
    Silence quiet;
    for (const fs::path& p : paths) meshes.push_back(Mesh::load(p.string()));
    said = quiet.size();
  }
  REQUIRE(said == 0);
  for (const Mesh& m : meshes) {
    REQUIRE(m.is_closed());
    REQUIRE(m.faces().rows() == 4);
    REQUIRE(m.volume() == Approx(1.0 / 6));
    REQUIRE((m.center_of_mass() - Vec3(0.25, 0.25, 0.25)).norm() < 1e-12);
    REQUIRE(m.warnings().empty());
  }
  fs::remove_all(dir);
}

TEST_CASE("unreadable files raise invalid_argument naming the path and the problem") {
  const fs::path dir = scratch();
  const std::string d = dir.string() + "/";
  const std::map<std::string, std::string> expected = {
      {"empty.off", "the file is empty"},
      {"words.off", "cannot read it as OFF: line 1: expected the vertex and face counts"},
      {"letter.off", "cannot read it as OFF: line 4: 'x' is not a number"},
      {"nan.off", "cannot read it as OFF: line 3: 'nan' is not a finite coordinate"},
      {"range.off",
       "cannot read it as OFF: face 0 has vertex index 3, out of range for 3 vertices"},
      {"nan.obj", "cannot read it as OBJ: line 2: 'nan' is not a finite coordinate"},
      {"range.obj", "face 0 has vertex index 3, out of range for 3 vertices"},
      {"points.ply", "no faces in the file"},
      {"nofaces.off", "no faces in the file"},
      {"flat.off", "no face left after removing degenerate faces"},
      {"huge.stl", "vertex 2 has coordinates (1, inf, 0), not finite"},
      {"mesh.xyz", "unknown mesh format (expected .off, .obj, .ply or .stl)"},
      {"missing.off", "cannot open the file (no such file)"},
  };
  write(dir / "empty.off", "");
  write(dir / "words.off", "this is not a mesh\n");
  write(dir / "letter.off", "OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n");
  write(dir / "nan.off", "OFF 3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n");
  write(dir / "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  write(dir / "nan.obj", "v 0 0 0\nv nan 1 0\nv 0 1 0\nf 1 2 3\n");
  write(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  write(dir / "points.ply",
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n");
  write(dir / "nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  write(dir / "flat.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n");
  std::string stl = binary_stl();
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(&stl[80 + 4 + 12 + 2 * 12 + 4], &inf, 4);  // facet 0, its third vertex's y
  write(dir / "huge.stl", stl);
  write(dir / "mesh.xyz", kOff);
  std::map<std::string, std::string> got;
  long said = 0;
  {
    Silence quiet;
    for (const auto& entry : expected) got[entry.first] = load_error(dir / entry.first);
    said = quiet.size();
  }
  for (const auto& [name, problem] : expected) {
    INFO(got[name]);
    REQUIRE(got[name].rfind(d + name + ": " + problem, 0) == 0);
  }
  REQUIRE(said == 0);
  fs::remove_all(dir);
}

TEST_CASE("every mesh of CGAL's data loads with its documented result") {
  const char* root = std::getenv("FGRASP_CGAL_DATA");
  if (!root) {
    WARN("FGRASP_CGAL_DATA is not set: CGAL's meshes are not tested");
    return;
  }
  const fs::path dir = fs::path(root) / "data" / "meshes";
  REQUIRE(fs::is_directory(dir));
  struct Expected {
    bool closed;
    std::set<std::string> repairs, warnings;  // the start of each message, all of them
  };
  // docs/algorithms/meshes.md, "What CGAL's broken meshes give", lists these.
  const std::map<std::string, Expected> broken = {
      {"cube-ouvert.off", {false, {"removed 1 unreferenced vertex"}, {"open: 1 boundary loop (4"}}},
      {"open_cube.off", {false, {"reversed all faces"}, {"open: 1 boundary loop (4"}}},
      {"hedra_open.off", {false, {}, {"open: 1 boundary loop (4"}}},
      {"mesh_with_border.off", {false, {"reversed all faces"}, {"open: 1 boundary loop (80"}}},
      {"elephant-with-holes.off",
       {false,
        {"merged 65 duplicate vertices"},
        {"non-manifold: 65 vertices", "open: 106 boundary loops", "self-intersecting: 173"}}},
      {"blobby-shuffled.off", {true, {"reoriented 2017 faces"}, {}}},
      {"cube-shuffled.off", {true, {"reoriented 7 faces", "reversed all faces"}, {}}},
      {"cube4-shuffled.off", {true, {"reoriented 1 face", "triangulated 6 polygons"}, {}}},
      {"oblong-shuffled.off", {true, {"merged 2 duplicate vertices", "reoriented 397 faces"}, {}}},
      {"tet-shuffled.off", {true, {"reoriented 2 faces"}, {}}},
      {"cube_poly.off", {true, {"triangulated 5 polygons"}, {}}},
      {"cube_quad.off", {true, {"triangulated 6 polygons"}, {}}},
      {"torus_quad.off", {true, {"triangulated 25 polygons"}, {}}},
      {"polygon_mesh.off",
       {false,
        {},
        {"non-manifold: 2 vertices", "open: 14 boundary loops", "self-intersecting: 26"}}},
      {"degtri_sliding.off",
       {false,
        {"removed 4 zero-area faces"},
        {"open: 2 boundary loops", "self-intersecting: 3 pairs"}}},
      {"tetra_intersected_by_triangle.off",
       {false, {"reversed 4 faces"}, {"open: 1 boundary loop (3", "self-intersecting: 1 pair"}}},
      {"diplodocus.off",
       {false,
        {"merged 2 duplicate vertices"},
        {"non-manifold: 8 edges", "open: 2 boundary loops", "self-intersecting: 222"}}},
      {"cow.off",
       {true, {"merged 1 duplicate vertex"}, {"non-manifold: 1 vertex", "self-intersecting: 101"}}},
      {"pig.stl",
       {false,
        {},
        {"non-manifold: 421 vertices", "open: 21 boundary loops", "self-intersecting: 4000"}}},
  };
  auto matches = [](const std::vector<std::string>& got, const std::set<std::string>& want) {
    if (got.size() != want.size()) return false;
    for (const std::string& w : want)
      if (std::none_of(got.begin(), got.end(), [&](const auto& g) { return g.rfind(w, 0) == 0; }))
        return false;
    return true;
  };
  std::vector<fs::path> paths;
  for (const auto& entry : fs::directory_iterator(dir)) paths.push_back(entry.path());
  std::sort(paths.begin(), paths.end());
  std::map<std::string, Mesh> meshes;
  std::map<std::string, std::string> errors;
  long said = 0;
  {
    Silence quiet;
    for (const fs::path& p : paths) {
      try {
        meshes.emplace(p.filename().string(), Mesh::load(p.string()));
      } catch (const std::exception& e) {
        errors[p.filename().string()] = e.what();
      }
    }
    said = quiet.size();
  }
  REQUIRE(said == 0);
  // The one error: b9.ply is a point cloud ("element face 0").
  REQUIRE(errors.size() == 1);
  REQUIRE(errors["b9.ply"] == (dir / "b9.ply").string() + ": no faces in the file");
  REQUIRE(meshes.size() > 130);
  std::size_t checked = 0;
  for (const auto& [name, m] : meshes) {
    INFO(name);
    REQUIRE(m.area() > 0);
    REQUIRE(m.center_of_mass().allFinite());
    REQUIRE(std::isnan(m.volume()) != m.is_closed());
    const auto it = broken.find(name);
    if (it == broken.end()) continue;
    ++checked;
    REQUIRE(m.is_closed() == it->second.closed);
    INFO(Catch::Detail::stringify(m.repairs()) + " " + Catch::Detail::stringify(m.warnings()));
    REQUIRE(matches(m.repairs(), it->second.repairs));
    REQUIRE(matches(m.warnings(), it->second.warnings));
  }
  REQUIRE(checked == broken.size());
}
