#include "fgrasp/sampling.hpp"
#include "common.hpp"
#include "fgrasp/tolerance.hpp"

namespace py = pybind11;
using namespace fgrasp;

namespace {
NormalLaw law_from(const std::string& normals) {
  if (normals == "uniform") return NormalLaw::Uniform;
  if (normals == "angles") return NormalLaw::Angles;
  throw std::invalid_argument("normals: expected \"uniform\" or \"angles\", got \"" + normals +
                              "\"");
}

py::tuple sample_generic_py(Index count, int contacts, double radius, const std::string& normals,
                            std::uint64_t seed, int threads) {
  const NormalLaw law = law_from(normals);
  MatrixRM c, n;
  {
    py::gil_scoped_release nogil;
    sample_generic(count, contacts, radius, law, seed, threads, c, n);
  }
  const std::vector<py::ssize_t> shape{count, contacts, 3};
  return py::make_tuple(bindings::owning_array(std::move(c), shape),
                        bindings::owning_array(std::move(n), shape));
}
}  // namespace

void define_sampling(py::module_& m) {
  m.attr("MAX_SAMPLES") = kMaxSamples;
  m.def("sample_generic", &sample_generic_py, py::arg("count"), py::arg("contacts"),
        py::arg("radius"), py::arg("normals"), py::arg("seed"), py::arg("threads"),
        "Grasps from D(r): (contacts, normals), each (count, contacts, 3).");
}
