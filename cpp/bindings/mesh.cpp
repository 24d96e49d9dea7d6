// fgrasp._core.MeshCore: fgrasp::Mesh for the Python package's fgrasp.Mesh. Arrays in, the core
// call without the GIL, arrays out; every check and algorithm is in the core (cpp/src/mesh*.cpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <type_traits>
#include <utility>
#include <vector>

#include "common.hpp"
#include "fgrasp/mesh.hpp"

namespace py = pybind11;
using namespace fgrasp;
using fgrasp::bindings::Array;
using fgrasp::bindings::shape_of;

namespace {
using Indices = py::array_t<FaceIndex, py::array::c_style | py::array::forcecast>;

// (N, 3) float rows; N = -1 accepts any count (`rows` names it in the message).
Eigen::Map<const Points3> rows3(const Array& a, const char* name, Index n = -1,
                                const char* rows = "N") {
  if (a.ndim() != 2 || a.shape(1) != 3 || (n >= 0 && a.shape(0) != n))
    throw std::invalid_argument(std::string(name) + ": expected shape (" +
                                (n >= 0 ? std::to_string(n) : std::string(rows)) + ", 3), got " +
                                shape_of(a));
  return {a.data(), a.shape(0), 3};
}

// Integer arrays only (or what numpy turns into one): a cast would truncate float indices.
Indices integers(const py::object& object, const char* name) {
  const py::array a = py::array::ensure(object);
  if (!a) throw py::error_already_set();
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw std::invalid_argument(std::string(name) + ": expected integer indices, got dtype " +
                                py::str(a.dtype()).cast<std::string>());
  return Indices::ensure(a);
}

Eigen::Map<const FaceIndices> faces_arg(const py::object& a, Indices& keep) {
  keep = integers(a, "faces");
  if (keep.ndim() != 1)
    throw std::invalid_argument("faces: expected shape (N,), got " + shape_of(keep));
  return {keep.data(), keep.shape(0)};
}

// A result as a numpy array: float results hand their buffer over (bindings::owning_array),
// index and flag arrays are copied (they are small beside the points).
template <typename Matrix>
py::array to_numpy(Matrix&& m, bool vector = false) {
  using T = typename std::decay_t<Matrix>::Scalar;
  const std::vector<py::ssize_t> shape =
      vector ? std::vector<py::ssize_t>{m.size()} : std::vector<py::ssize_t>{m.rows(), m.cols()};
  if constexpr (std::is_same_v<T, double>) {
    return bindings::owning_array(std::forward<Matrix>(m), shape);
  } else {
    py::array_t<T> a(shape);
    std::copy(m.data(), m.data() + m.size(), a.mutable_data());
    return a;
  }
}

// A read-only view of an array the mesh owns; the mesh object stays alive while the view does.
template <typename Matrix>
py::array view(const Matrix& m, py::handle owner) {
  py::array a(py::dtype::of<typename Matrix::Scalar>(), {m.rows(), m.cols()}, m.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

Mesh make(const Array& vertices, const py::object& faces, const std::string& source) {
  const auto v = rows3(vertices, "vertices", -1, "V");
  const Indices f = integers(faces, "faces");
  if (f.ndim() != 2 || f.shape(1) < 3)
    throw std::invalid_argument("faces: expected shape (F, k) with k >= 3, got " + shape_of(f));
  const Eigen::Map<const Polygons> polygons(f.data(), f.shape(0), f.shape(1));
  py::gil_scoped_release nogil;
  return Mesh(v, polygons, source);
}

Mesh load(const std::string& path) {
  py::gil_scoped_release nogil;
  return Mesh::load(path);
}

py::array normals_at(const Mesh& m, const py::object& faces, const Array& barycentric,
                     bool smooth) {
  Indices keep;
  const auto f = faces_arg(faces, keep);
  const auto b = rows3(barycentric, "barycentric", f.size());
  Points3 n;
  {
    py::gil_scoped_release nogil;
    n = m.normals_at(f, b, smooth);
  }
  return to_numpy(std::move(n));
}

py::tuple sample(const Mesh& m, Index count, std::uint64_t seed, int threads) {
  SurfacePoints s;
  {
    py::gil_scoped_release nogil;
    s = m.sample(count, seed, threads);
  }
  return py::make_tuple(to_numpy(std::move(s.points)), to_numpy(s.faces, true),
                        to_numpy(std::move(s.barycentric)));
}

py::tuple closest(const Mesh& m, const Array& points, int threads) {
  const auto p = rows3(points, "points");
  ClosestPoints c;
  {
    py::gil_scoped_release nogil;
    c = m.closest(p, threads);
  }
  return py::make_tuple(to_numpy(std::move(c.points)), to_numpy(c.faces, true),
                        to_numpy(std::move(c.barycentric)), to_numpy(std::move(c.distances), true));
}

py::tuple raycast(const Mesh& m, const Array& origins, const Array& directions, int threads) {
  const auto o = rows3(origins, "origins");
  const auto d = rows3(directions, "directions", o.rows());
  RayHits h;
  {
    py::gil_scoped_release nogil;
    h = m.raycast(o, d, threads);
  }
  return py::make_tuple(to_numpy(h.hit, true), to_numpy(std::move(h.t), true),
                        to_numpy(std::move(h.points)), to_numpy(h.faces, true),
                        to_numpy(std::move(h.barycentric)));
}

py::tuple walk(const Mesh& m, const py::object& faces, const Array& barycentric,
               const Array& directions, const Array& lengths, int threads) {
  Indices keep;
  const auto f = faces_arg(faces, keep);
  const auto b = rows3(barycentric, "barycentric", f.size());
  const auto d = rows3(directions, "directions", f.size());
  if (lengths.ndim() != 1 || lengths.shape(0) != f.size())
    throw std::invalid_argument("lengths: expected shape (" + std::to_string(f.size()) +
                                ",), got " + shape_of(lengths));
  const Eigen::Map<const Eigen::VectorXd> l(lengths.data(), lengths.shape(0));
  WalkEnds w;
  {
    py::gil_scoped_release nogil;
    w = m.walk(f, b, d, l, threads);
  }
  return py::make_tuple(to_numpy(w.faces, true), to_numpy(std::move(w.barycentric)),
                        to_numpy(std::move(w.points)), to_numpy(std::move(w.directions)),
                        to_numpy(std::move(w.walked), true), to_numpy(w.stopped, true));
}
}  // namespace

void define_mesh(py::module_& m) {
  m.attr("MESH_BARYCENTRIC_TOL") = kBarycentricTol;
  py::class_<Mesh>(m, "MeshCore",
                   "A repaired, validated triangle mesh (fgrasp::Mesh); fgrasp.Mesh wraps it.")
      .def(py::init(&make), py::arg("vertices"), py::arg("faces"), py::arg("source") = "faces",
           "Builds and repairs a mesh from vertices (V, 3) float and faces (F, k >= 3) int. "
           "Raises ValueError naming the argument (or `source`, if not \"faces\") and the problem.")
      .def_static("load", &load, py::arg("path"),
                  "Reads an OFF, OBJ, PLY or STL file and repairs it. Raises ValueError naming the "
                  "path and the problem.")
      .def_property_readonly(
          "vertices",
          [](py::object self) { return view(self.cast<const Mesh&>().vertices(), self); },
          "(V, 3) float, read-only")
      .def_property_readonly(
          "faces", [](py::object self) { return view(self.cast<const Mesh&>().faces(), self); },
          "(F, 3) int64, read-only: counter-clockwise seen from outside")
      .def_property_readonly("warnings", &Mesh::warnings,
                             "Problems kept after the repair, each with what follows from it.")
      .def_property_readonly("repairs", &Mesh::repairs, "What the repair changed.")
      .def_property_readonly("is_closed", &Mesh::is_closed)
      .def_property_readonly("area", &Mesh::area)
      .def_property_readonly("volume", &Mesh::volume, "Enclosed volume; NaN for an open mesh.")
      .def_property_readonly(
          "center_of_mass",
          [](const Mesh& self) { return to_numpy(Eigen::VectorXd(self.center_of_mass()), true); },
          "(3,) the volume centroid of a closed mesh, else the area centroid")
      .def_property_readonly("max_radius", &Mesh::max_radius,
                             "Largest vertex distance from the centre of mass.")
      .def_property_readonly(
          "bounds", [](const Mesh& self) { return to_numpy(Points3(self.bounds())); },
          "(2, 3): the minimum and the maximum of the vertex coordinates")
      .def_property_readonly(
          "face_normals",
          [](py::object self) { return view(self.cast<const Mesh&>().face_normals(), self); },
          "(F, 3) unit, outward on a closed mesh, read-only")
      .def_property_readonly(
          "vertex_normals",
          [](py::object self) { return view(self.cast<const Mesh&>().vertex_normals(), self); },
          "(V, 3) unit, angle-weighted, read-only")
      .def("normals_at", &normals_at, py::arg("faces"), py::arg("barycentric"),
           py::arg("smooth") = true,
           "Outward unit normals (N, 3) at surface points: interpolated vertex normals (smooth) "
           "or face normals.")
      .def("sample", &sample, py::arg("count"), py::arg("seed"), py::arg("threads"),
           "Area-uniform surface points: (points (N, 3), faces (N,), barycentric (N, 3)); the "
           "same for any thread count.")
      .def("closest", &closest, py::arg("points"), py::arg("threads"),
           "Closest surface points: (points (N, 3), faces (N,), barycentric (N, 3), "
           "distances (N,)).")
      .def("raycast", &raycast, py::arg("origins"), py::arg("directions"), py::arg("threads"),
           "First hits origin + t * direction, t >= 0: (hit (N,) bool, t (N,), points (N, 3), "
           "faces (N,), barycentric (N, 3)); t inf, face -1 and NaN where a ray misses.")
      .def("walk", &walk, py::arg("faces"), py::arg("barycentric"), py::arg("directions"),
           py::arg("lengths"), py::arg("threads"),
           "Straightest-geodesic walks: (faces (N,), barycentric (N, 3), points (N, 3), "
           "directions (N, 3) the unit tangent carried to the end, walked (N,), stopped (N,) "
           "bool: True where a border cut the walk short).");
}
