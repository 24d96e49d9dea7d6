#include <pybind11/stl.h>

#include "common.hpp"
#include "fgrasp/gradient.hpp"

namespace py = pybind11;
using namespace fgrasp;
using fgrasp::bindings::Array;
using fgrasp::bindings::method_from;
using fgrasp::bindings::python_interrupted;

namespace {

py::array_t<double> vector_array(std::vector<double>&& v) {
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(v.size())};
  return bindings::owning_array(std::move(v), shape);
}

py::dict gradient_batch_py(const Array& contacts, const Array& normals,
                           const std::vector<double>& mus, const std::optional<Array>& centers,
                           const std::optional<Array>& tangents, int edges, double torque_scale,
                           const std::string& method, int threads, const std::string& contact,
                           const std::string& soft_model, double torsion, bool torsion_per_mu) {
  const auto arrays = bindings::batch_arrays(contacts, normals, centers, tangents);
  const GraspBatchView view = arrays.view();
  BatchOptions options;
  options.wrench.edges = edges;
  options.wrench.torque_scale = torque_scale;
  options.wrench.contact = bindings::contact_from(contact, soft_model, torsion, torsion_per_mu);
  options.threads = threads;
  options.method = method_from(method);
  GradientBatch out;
  bool finished = false;
  {
    py::gil_scoped_release nogil;
    finished = gradient_batch(view, mus, options, out, python_interrupted);
  }
  if (!finished) throw py::error_already_set();
  const py::ssize_t n = view.count, m = view.contacts_per_grasp;
  py::dict d;
  py::array_t<bool> kink(n);
  for (py::ssize_t g = 0; g < n; ++g) kink.mutable_at(g) = out.kink[static_cast<size_t>(g)] != 0;
  d["value"] = vector_array(std::move(out.value));
  d["contacts"] = bindings::owning_array(std::move(out.contacts), {n, m, 3});
  d["normals"] = bindings::owning_array(std::move(out.normals), {n, m, 3});
  d["tangents"] = bindings::owning_array(std::move(out.tangents), {n, m, 3});
  d["center"] = bindings::owning_array(std::move(out.center), {n, 3});
  d["mu"] = vector_array(std::move(out.mu));
  d["torque_scale"] = vector_array(std::move(out.torque_scale));
  d["normal"] = bindings::owning_array(std::move(out.normal), {n, 6});
  d["kink"] = kink;
  return d;
}

}  // namespace

void define_gradient(py::module_& m) {
  m.def(
      "gradient_batch", &gradient_batch_py, py::arg("contacts"), py::arg("normals"), py::arg("mus"),
      py::arg("centers"), py::arg("tangents"), py::arg("edges"), py::arg("torque_scale"),
      py::arg("method"), py::arg("threads"), py::arg("contact") = "point",
      py::arg("soft_model") = "decoupled", py::arg("torsion") = 0.0,
      py::arg("torsion_per_mu") = false,
      "Signed quality Q^ of N grasps (N, m, 3) at one friction value or one per grasp, with "
      "its derivatives with respect to contacts, normals, tangents, centre, mu and torque "
      "scale, the answering hyperplane's outward normal (N, 6) and the kink flags (N,). "
      "The contact model as in quality_batch. Validated in C++; runs without the GIL and stops on "
      "Ctrl-C.");
}
