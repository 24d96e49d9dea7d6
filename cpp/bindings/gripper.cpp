// fgrasp._core.pad_contacts: fgrasp::pad_contacts for fgrasp.gripper.ParallelJaw. Arrays in, the
// core call without the GIL, arrays out; the checks and the sweep are in cpp/src/gripper.cpp.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <string>

#include "common.hpp"
#include "fgrasp/gripper.hpp"

namespace py = pybind11;
using namespace fgrasp;
using fgrasp::bindings::Array;
using fgrasp::bindings::shape_of;

namespace {
py::tuple pad_contacts_py(const Mesh& mesh, const Array& poses, double opening, double depth_start,
                          double depth_end, double pad_width, int approach, int closing,
                          double squeeze, const std::string& rule, int threads) {
  if (poses.ndim() != 3 || poses.shape(1) != 4 || poses.shape(2) != 4)
    throw std::invalid_argument("poses: expected shape (N, 4, 4), got " + shape_of(poses));
  const Index n = poses.shape(0);
  const Eigen::Map<const Poses> p(poses.data(), n, 16);
  const ParallelJawGeometry g{opening,  depth_start, depth_end, pad_width,
                              approach, closing,     squeeze};
  const PadRule r = pad_rule(rule);
  PadContacts c;
  {
    py::gil_scoped_release nogil;
    c = pad_contacts(mesh, p, g, r, threads);
  }
  py::array_t<bool> valid(n);
  std::copy(c.valid.data(), c.valid.data() + n, valid.mutable_data());
  const std::vector<py::ssize_t> pads{n, 2, 3};
  return py::make_tuple(bindings::owning_array(std::move(c.contacts), pads),
                        bindings::owning_array(std::move(c.normals), pads),
                        bindings::owning_array(std::move(c.surface_normals), pads), valid,
                        bindings::owning_array(std::move(c.width), {n}));
}
}  // namespace

void define_gripper(py::module_& m) {
  m.def("pad_contacts", &pad_contacts_py, py::arg("mesh"), py::arg("poses"), py::arg("opening"),
        py::arg("depth_start"), py::arg("depth_end"), py::arg("pad_width"), py::arg("approach"),
        py::arg("closing"), py::arg("squeeze"), py::arg("rule"), py::arg("threads"),
        "Parallel-jaw pads closed on a mesh by the exact sweep, for poses (N, 4, 4): (contacts "
        "(N, 2, 3), normals (N, 2, 3), surface_normals (N, 2, 3), valid (N,) bool, width (N,)); "
        "NaN where invalid.");
}
