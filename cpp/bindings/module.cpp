// The compiled module fgrasp._core: one define_*() per concept; the Python package wraps it.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void define_quality(py::module_& m);
void define_sampling(py::module_& m);
void define_mesh(py::module_& m);
void define_gradient(py::module_& m);
void define_gripper(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "fgrasp compiled core: grasp quality, sampling and meshes (use the fgrasp package)";
  m.attr("__version__") = FGRASP_VERSION;
  define_quality(m);
  define_sampling(m);
  define_mesh(m);
  define_gradient(m);
  define_gripper(m);
}
