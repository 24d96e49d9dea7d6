#pragma once
// Conversions shared by the binding files: numpy arrays in, GraspBatchView out, nothing else.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "fgrasp/batch.hpp"

namespace fgrasp::bindings {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline std::string shape_of(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

/// A numpy array of the given (C-order) shape over the buffer of the core's result `m`, without a
/// copy: the matrix moves to the heap, and a capsule, the array's base, deletes it with the array.
template <class Matrix>
py::array_t<double> owning_array(Matrix&& m, const std::vector<py::ssize_t>& shape) {
  using Owned = std::decay_t<Matrix>;
  if (m.size() == 0) return py::array_t<double>(shape);  // no buffer to hand over
  auto owned = std::make_unique<Owned>(std::forward<Matrix>(m));
  double* data = owned->data();
  py::capsule base(owned.get(), [](void* p) { delete static_cast<Owned*>(p); });
  owned.release();  // the capsule owns it now
  return py::array_t<double>(shape, data, base);
}

/// Batch arrays (N, m, 3) for contacts, normals and tangents, centers (N, 3) or (1, 3).
struct BatchArrays {
  Array contacts, normals;
  std::optional<Array> tangents, centers;

  GraspBatchView view() const {
    GraspBatchView v;
    v.count = contacts.shape(0);
    v.contacts_per_grasp = contacts.shape(1);
    v.contacts = contacts.data();
    v.normals = normals.data();
    v.tangents = tangents ? tangents->data() : nullptr;
    v.centers = centers ? centers->data() : nullptr;
    v.shared_center = centers && centers->shape(0) == 1;
    return v;
  }
};

inline BatchArrays batch_arrays(const Array& contacts, const Array& normals,
                                const std::optional<Array>& centers,
                                const std::optional<Array>& tangents) {
  auto need3 = [](const Array& a, const char* name) {
    if (a.ndim() != 3 || a.shape(2) != 3)
      throw std::invalid_argument(std::string(name) + ": expected shape (N, m, 3), got " +
                                  shape_of(a));
  };
  need3(contacts, "contacts");
  need3(normals, "normals");
  if (normals.shape(0) != contacts.shape(0) || normals.shape(1) != contacts.shape(1))
    throw std::invalid_argument("normals: shape " + shape_of(normals) +
                                " does not match contacts " + shape_of(contacts));
  if (tangents) {
    need3(*tangents, "tangents");
    if (tangents->shape(0) != contacts.shape(0) || tangents->shape(1) != contacts.shape(1))
      throw std::invalid_argument("tangents: shape " + shape_of(*tangents) +
                                  " does not match contacts " + shape_of(contacts));
  }
  if (centers && (centers->ndim() != 2 || centers->shape(1) != 3 ||
                  (centers->shape(0) != 1 && centers->shape(0) != contacts.shape(0))))
    throw std::invalid_argument("center: expected shape (3,) or (N, 3) with N = " +
                                std::to_string(contacts.shape(0)) + ", got " + shape_of(*centers));
  return {contacts, normals, tangents, centers};
}

// The contact model from the keywords of the Python API (torsion 0: none given).
// Polls for Ctrl-C between chunks of a batch that runs without the GIL.
inline bool python_interrupted(Index) {
  py::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

inline Method method_from(const std::string& name) {
  if (name == "auto") return Method::Auto;
  if (name == "qhull") return Method::Qhull;
  if (name == "fast") return Method::Fast;
  throw std::invalid_argument("method: expected \"auto\", \"qhull\" or \"fast\", got \"" + name +
                              "\"");
}

inline ContactModel contact_from(const std::string& contact, const std::string& soft_model,
                                 double torsion, bool torsion_per_mu) {
  ContactModel model;
  if (contact == "soft") model.type = ContactType::Soft;
  else if (contact != "point")
    throw std::invalid_argument("contact: expected \"point\" or \"soft\", got \"" + contact + "\"");
  if (soft_model == "elliptic") model.soft_model = SoftModel::Elliptic;
  else if (soft_model != "decoupled")
    throw std::invalid_argument("soft_model: expected \"decoupled\" or \"elliptic\", got \"" +
                                soft_model + "\"");
  model.torsion = torsion;
  model.torsion_per_mu = torsion_per_mu;
  return model;
}

}  // namespace fgrasp::bindings
