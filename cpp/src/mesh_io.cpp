// Mesh files through CGAL's polygon-soup readers, which report problems on std::cerr and
// std::cout: here they talk into a buffer, and what they said becomes the error message.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/exceptions.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "mesh_repair.hpp"

namespace fgrasp::detail {

namespace {
using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;

// Sends std::cout and std::cerr into a buffer while it lives. The two streams are process-wide,
// so one capture at a time: concurrent loads wait for each other (reading is not the hot path).
class CapturedStreams {
 public:
  CapturedStreams() : lock_(mutex()) {
    out_ = std::cout.rdbuf(buffer_.rdbuf());
    err_ = std::cerr.rdbuf(buffer_.rdbuf());
  }
  ~CapturedStreams() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
  }
  CapturedStreams(const CapturedStreams&) = delete;
  CapturedStreams& operator=(const CapturedStreams&) = delete;

  /// The error lines said so far, joined by "; " (progress notes such as "Parsing ASCII file..."
  /// are left out).
  std::string errors() const {
    std::istringstream lines(buffer_.str());
    std::string line, joined;
    while (std::getline(lines, line)) {
      line.erase(0, line.find_first_not_of(" \t"));
      std::string lower = line;
      std::transform(lower.begin(), lower.end(), lower.begin(),
                     [](unsigned char c) { return std::tolower(c); });
      if (lower.find("error") == std::string::npos && lower.find("warning") == std::string::npos)
        continue;
      joined += (joined.empty() ? "" : "; ") + line;
    }
    return joined;
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::ostringstream buffer_;
  std::streambuf* out_ = nullptr;
  std::streambuf* err_ = nullptr;
};

// What is wrong with a text file CGAL could not read, which its readers often do not say: the
// first value that is not a number or not finite, or (OFF) a face index out of range. Empty if
// nothing is found (binary files are not looked into).
std::string diagnose(const std::string& path, const std::string& ext) {
  std::ifstream in(path);
  std::string line;
  std::size_t number = 0;
  auto tokens_of = [](const std::string& text) {
    std::istringstream words(text.substr(0, text.find('#')));
    std::vector<std::string> tokens;
    for (std::string t; words >> t;) tokens.push_back(t);
    return tokens;
  };
  auto parse = [](const std::string& t, double& x) {
    char* end = nullptr;
    x = std::strtod(t.c_str(), &end);
    return end != t.c_str() && *end == '\0';
  };
  auto bad_value = [&](const std::string& t) -> std::string {
    double x;
    if (!parse(t, x)) return "line " + std::to_string(number) + ": '" + t + "' is not a number";
    if (!std::isfinite(x))
      return "line " + std::to_string(number) + ": '" + t + "' is not a finite coordinate";
    return "";
  };
  // OFF: header, counts, then vertex lines and face lines.
  std::size_t vertices = 0, faces = 0, seen = 0;
  int off_state = 0;            // 0 header, 1 counts, 2 vertices, 3 faces
  bool in_body = ext != "ply";  // PLY: after end_header
  while (std::getline(in, line)) {
    ++number;
    std::vector<std::string> t = tokens_of(line);
    if (t.empty()) continue;
    if (ext == "off") {
      if (off_state == 0 && t[0].size() >= 3 && t[0].compare(t[0].size() - 3, 3, "OFF") == 0) {
        off_state = 1;
        t.erase(t.begin());
        if (t.empty()) continue;
      }
      if (off_state <= 1) {
        double nv, nf;
        if (t.size() < 2 || !parse(t[0], nv) || !parse(t[1], nf))
          return "line " + std::to_string(number) + ": expected the vertex and face counts";
        vertices = static_cast<std::size_t>(nv);
        faces = static_cast<std::size_t>(nf);
        off_state = vertices ? 2 : 3;
        continue;
      }
      if (off_state == 2) {
        for (std::size_t k = 0; k < std::min<std::size_t>(3, t.size()); ++k)
          if (std::string why = bad_value(t[k]); !why.empty()) return why;
        if (++seen == vertices) {
          off_state = 3;
          seen = 0;
        }
        continue;
      }
      double k;
      if (seen++ >= faces || !parse(t[0], k)) continue;
      for (std::size_t j = 1; j < t.size() && j <= static_cast<std::size_t>(k); ++j) {
        double index;
        if (!parse(t[j], index))
          return "line " + std::to_string(number) + ": '" + t[j] + "' is not a vertex index";
        if (index < 0 || index >= static_cast<double>(vertices))
          return "face " + std::to_string(seen - 1) + " has vertex index " + t[j] +
                 ", out of range for " + std::to_string(vertices) + " vertices";
      }
      continue;
    }
    if (ext == "ply") {
      if (!in_body) {
        in_body = t[0] == "end_header";
        if (t[0] == "format" && t.size() > 1 && t[1] != "ascii") return "";
        continue;
      }
      for (const auto& v : t)
        if (std::string why = bad_value(v); !why.empty()) return why;
      continue;
    }
    // OBJ "v x y z", "vn ...", "vt ..."; ASCII STL "vertex x y z", "facet normal nx ny nz".
    std::size_t first = 0;
    if (t[0] == "v" || t[0] == "vn" || t[0] == "vt" || t[0] == "vertex") first = 1;
    else if (t[0] == "facet" && t.size() > 1 && t[1] == "normal") first = 2;
    else continue;
    for (std::size_t k = first; k < t.size(); ++k)
      if (std::string why = bad_value(t[k]); !why.empty()) return why;
  }
  return "";
}

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext.empty() ? ext : ext.substr(1);
}
}  // namespace

Soup read_soup(const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext != "off" && ext != "obj" && ext != "ply" && ext != "stl")
    throw std::invalid_argument(path + ": unknown mesh format (expected .off, .obj, .ply or .stl)");
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw std::invalid_argument(path + ": cannot open the file (no such file)");
  if (std::filesystem::file_size(path, error) == 0)
    throw std::invalid_argument(path + ": the file is empty");
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool read = false;
  std::string said;
  {
    CapturedStreams capture;
    try {
      read = CGAL::IO::read_polygon_soup(path, points, polygons, CGAL::parameters::verbose(true));
    } catch (const CGAL::Failure_exception& e) {
      said = e.message().empty() ? e.expression() : e.message();
    } catch (const std::ios_base::failure& e) {
      said = e.what();
    }
    if (said.empty()) said = capture.errors();
  }
  std::string format = ext;
  std::transform(format.begin(), format.end(), format.begin(),
                 [](unsigned char c) { return std::toupper(c); });
  if (!read) {
    if (points.empty() && polygons.empty() && said.find("empty") != std::string::npos)
      throw std::invalid_argument(path + ": no vertices or faces in the file");
    const std::string why = diagnose(path, ext);
    throw std::invalid_argument(path + ": cannot read it as " + format +
                                (why.empty() ? "" : ": " + why) +
                                (said.empty() ? "" : " (" + said + ")"));
  }
  if (points.empty()) throw std::invalid_argument(path + ": no vertices in the file");
  if (polygons.empty()) throw std::invalid_argument(path + ": no faces in the file");
  Soup soup;
  soup.points.reserve(points.size());
  for (const Point& p : points) soup.points.push_back({p.x(), p.y(), p.z()});
  soup.polygons = std::move(polygons);
  return soup;
}

}  // namespace fgrasp::detail
