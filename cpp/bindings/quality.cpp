#include <pybind11/stl.h>

#include "common.hpp"
#include "fgrasp/batch.hpp"
#include "fgrasp/tolerance.hpp"

namespace py = pybind11;
using namespace fgrasp;
using fgrasp::bindings::Array;
using fgrasp::bindings::method_from;
using fgrasp::bindings::python_interrupted;

namespace {

Want want_from(const std::string& name) {
  if (name == "quality") return Want::Quality;
  if (name == "signed") return Want::Signed;
  if (name == "force_closure") return Want::ForceClosure;
  throw std::invalid_argument("want: expected quality, signed or force_closure, got " + name);
}

WrenchOptions wrench_options(int edges, double torque_scale, const std::string& contact,
                             const std::string& soft_model, double torsion, bool torsion_per_mu,
                             bool circumscribed) {
  WrenchOptions options;
  options.edges = edges;
  options.torque_scale = torque_scale;
  options.contact = bindings::contact_from(contact, soft_model, torsion, torsion_per_mu);
  options.circumscribed = circumscribed;
  return options;
}

py::array_t<double> quality_batch_py(
    const Array& contacts, const Array& normals, const std::vector<double>& mus,
    const std::optional<Array>& centers, const std::optional<Array>& tangents, int edges,
    double torque_scale, const std::string& want, const std::string& method, bool mu_per_grasp,
    int threads, Index group, const std::string& contact, const std::string& soft_model,
    double torsion, bool torsion_per_mu, bool circumscribed) {
  const auto arrays = bindings::batch_arrays(contacts, normals, centers, tangents);
  const GraspBatchView view = arrays.view();
  BatchOptions options;
  options.wrench = wrench_options(edges, torque_scale, contact, soft_model, torsion, torsion_per_mu,
                                  circumscribed);
  options.threads = threads;
  options.method = method_from(method);
  options.mu_per_grasp = mu_per_grasp;
  options.group = group;
  const Want wanted = want_from(want);
  MatrixRM out;
  bool finished = false;
  {
    py::gil_scoped_release nogil;
    finished = quality_batch(view, mus, options, wanted, out, python_interrupted);
  }
  if (!finished) throw py::error_already_set();
  const std::vector<py::ssize_t> shape{out.rows(), out.cols()};
  return bindings::owning_array(std::move(out), shape);
}

// The options of the minimum-friction calls: the inscribed cones, one friction value per grasp.
BatchOptions search_options(int edges, double torque_scale, const std::string& method, int threads,
                            const std::string& contact, const std::string& soft_model,
                            double torsion, bool torsion_per_mu) {
  BatchOptions options;
  options.wrench =
      wrench_options(edges, torque_scale, contact, soft_model, torsion, torsion_per_mu, false);
  options.threads = threads;
  options.method = method_from(method);
  return options;
}

py::array_t<double> min_friction_step_py(
    const Array& contacts, const Array& normals, const std::vector<double>& mus,
    const std::vector<double>& closed_at, double half_width, const std::optional<Array>& centers,
    const std::optional<Array>& tangents, int edges, double torque_scale, const std::string& method,
    int threads, const std::string& contact, const std::string& soft_model, double torsion,
    bool torsion_per_mu) {
  const auto arrays = bindings::batch_arrays(contacts, normals, centers, tangents);
  const GraspBatchView view = arrays.view();
  const BatchOptions options = search_options(edges, torque_scale, method, threads, contact,
                                              soft_model, torsion, torsion_per_mu);
  MatrixRM out;
  bool finished = false;
  {
    py::gil_scoped_release nogil;
    finished =
        min_friction_step_batch(view, mus, closed_at, half_width, options, out, python_interrupted);
  }
  if (!finished) throw py::error_already_set();
  const std::vector<py::ssize_t> shape{out.rows(), 2};
  return bindings::owning_array(std::move(out), shape);
}

py::array_t<double> min_friction_search_py(
    const Array& contacts, const Array& normals, std::vector<double> lower,
    std::vector<double> upper, const std::vector<double>& width, double half_width,
    const std::optional<Array>& centers, const std::optional<Array>& tangents, int edges,
    double torque_scale, const std::string& method, int threads, const std::string& contact,
    const std::string& soft_model, double torsion, bool torsion_per_mu) {
  const auto arrays = bindings::batch_arrays(contacts, normals, centers, tangents);
  const GraspBatchView view = arrays.view();
  const BatchOptions options = search_options(edges, torque_scale, method, threads, contact,
                                              soft_model, torsion, torsion_per_mu);
  bool finished = false;
  {
    py::gil_scoped_release nogil;
    finished = min_friction_search_batch(view, lower, upper, width, half_width, options,
                                         python_interrupted);
  }
  if (!finished) throw py::error_already_set();
  MatrixRM out(static_cast<Index>(lower.size()), 2);
  for (size_t g = 0; g < lower.size(); ++g) {
    out(static_cast<Index>(g), 0) = lower[g];
    out(static_cast<Index>(g), 1) = upper[g];
  }
  const std::vector<py::ssize_t> shape{out.rows(), 2};
  return bindings::owning_array(std::move(out), shape);
}

py::array_t<double> nearest_point_py(const Array& contacts, const Array& normals,
                                     const std::vector<double>& mus,
                                     const std::optional<Array>& centers,
                                     const std::optional<Array>& tangents, int edges,
                                     double torque_scale, bool mu_per_grasp, int threads,
                                     const std::string& contact, const std::string& soft_model,
                                     double torsion, bool torsion_per_mu, bool circumscribed) {
  const auto arrays = bindings::batch_arrays(contacts, normals, centers, tangents);
  const GraspBatchView view = arrays.view();
  BatchOptions options;
  options.wrench = wrench_options(edges, torque_scale, contact, soft_model, torsion, torsion_per_mu,
                                  circumscribed);
  options.threads = threads;
  options.mu_per_grasp = mu_per_grasp;
  MatrixRM out;
  {
    py::gil_scoped_release nogil;
    nearest_point_batch(view, mus, options, out);
  }
  const std::vector<py::ssize_t> shape{out.rows(), out.cols()};
  return bindings::owning_array(std::move(out), shape);
}

py::array_t<double> wrenches_py(const Array& contacts, const Array& normals, double mu,
                                const std::optional<Array>& centers,
                                const std::optional<Array>& tangents, int edges,
                                double torque_scale, const std::string& contact,
                                const std::string& soft_model, double torsion, bool torsion_per_mu,
                                bool circumscribed) {
  const auto arrays = bindings::batch_arrays(contacts, normals, centers, tangents);
  const GraspBatchView view = arrays.view();
  const WrenchOptions options = wrench_options(edges, torque_scale, contact, soft_model, torsion,
                                               torsion_per_mu, circumscribed);
  Wrenches w;
  {
    py::gil_scoped_release nogil;
    w = wrench_points(view, mu, options);
  }
  const std::vector<py::ssize_t> shape{w.rows(), 6};
  return bindings::owning_array(std::move(w), shape);
}

}  // namespace

void define_quality(py::module_& m) {
  m.attr("QUALITY_REL_TOL") = kQualityRelTol;
  m.attr("MAX_MAGNITUDE") = kMaxMagnitude;
  m.attr("MAX_EDGES") = kMaxEdges;
  m.attr("MAX_CONTACTS") = kMaxContacts;
  m.def("quality_batch", &quality_batch_py, py::arg("contacts"), py::arg("normals"), py::arg("mus"),
        py::arg("centers"), py::arg("tangents"), py::arg("edges"), py::arg("torque_scale"),
        py::arg("want"), py::arg("method"), py::arg("mu_per_grasp"), py::arg("threads"),
        py::arg("group") = 1, py::arg("contact") = "point", py::arg("soft_model") = "decoupled",
        py::arg("torsion") = 0.0, py::arg("torsion_per_mu") = false,
        py::arg("circumscribed") = false,
        "Q, signed Q^ or force closure (1/0) of N grasps (N, m, 3) at K friction values: (N, K), "
        "or at one value per grasp: (N, 1). Runs of `group` near-identical grasps warm-start "
        "from their first. The contact model: contact, soft_model, torsion (gamma, or rho of "
        "gamma = rho mu with torsion_per_mu; 0 for point contacts); circumscribed: the outer "
        "polytope of the true cones. "
        "Validated in C++; runs without the GIL and stops on Ctrl-C.");
  m.def("min_friction_step", &min_friction_step_py, py::arg("contacts"), py::arg("normals"),
        py::arg("mus"), py::arg("closed_at"), py::arg("half_width"), py::arg("centers"),
        py::arg("tangents"), py::arg("edges"), py::arg("torque_scale"), py::arg("method"),
        py::arg("threads"), py::arg("contact") = "point", py::arg("soft_model") = "decoupled",
        py::arg("torsion") = 0.0, py::arg("torsion_per_mu") = false,
        "One round of a minimum-friction search: force closure of grasp i at mus[i] and, where "
        "open, a prediction of its threshold below closed_at[i], proved at +-half_width. "
        "(N, 2): the largest friction proven open and the least proven force-closed (NaN: none).");
  m.def("min_friction_search", &min_friction_search_py, py::arg("contacts"), py::arg("normals"),
        py::arg("lower"), py::arg("upper"), py::arg("width"), py::arg("half_width"),
        py::arg("centers"), py::arg("tangents"), py::arg("edges"), py::arg("torque_scale"),
        py::arg("method"), py::arg("threads"), py::arg("contact") = "point",
        py::arg("soft_model") = "decoupled", py::arg("torsion") = 0.0,
        py::arg("torsion_per_mu") = false,
        "Rounds of min_friction_step at each bracket's midpoint until every bracket [lower, "
        "upper] (open at lower or lower = 0, closed at upper) is at most width wide: (N, 2), "
        "the final brackets.");
  m.def("nearest_point", &nearest_point_py, py::arg("contacts"), py::arg("normals"), py::arg("mus"),
        py::arg("centers"), py::arg("tangents"), py::arg("edges"), py::arg("torque_scale"),
        py::arg("mu_per_grasp"), py::arg("threads"), py::arg("contact") = "point",
        py::arg("soft_model") = "decoupled", py::arg("torsion") = 0.0,
        py::arg("torsion_per_mu") = false, py::arg("circumscribed") = false,
        "|x| of Wolfe's minimum-norm point x of conv W per grasp and friction value (N, K): an "
        "upper bound on dist(0, conv W), exact where the iteration converged.");
  m.def("wrenches", &wrenches_py, py::arg("contacts"), py::arg("normals"), py::arg("mu"),
        py::arg("centers"), py::arg("tangents"), py::arg("edges"), py::arg("torque_scale"),
        py::arg("contact") = "point", py::arg("soft_model") = "decoupled", py::arg("torsion") = 0.0,
        py::arg("torsion_per_mu") = false, py::arg("circumscribed") = false,
        "Wrench points of N grasps stacked: (N * m * rows per contact, 6), the contact model as "
        "in quality_batch.");
}
