#include "lspbd/motion/registry.hpp"

#include "bindings.hpp"

namespace lspbd::python {

void bind_registry(py::module_& m) {
  py::class_<ModelKind>(m, "ModelKind", "A model kind of the registry (`lspbd models`).")
      .def_readonly("name", &ModelKind::name)
      .def_readonly("description", &ModelKind::description)
      .def_property_readonly("order", [](const ModelKind& k) { return std::string(order_name(k.type)); })
      .def_readonly("type", &ModelKind::type)
      .def_readonly("stable", &ModelKind::stable)
      .def_readonly("learner", &ModelKind::learner)
      .def("__repr__", [](const ModelKind& k) { return "<ModelKind " + k.name + ">"; });
  m.def(
      "model_kinds", [] { return model_kinds(); }, "Every model kind: name, description, order, stable.");
  m.def(
      "learn",
      [](const std::string& kind, const Demonstrations& demos, std::optional<double> sigma, std::optional<double> C,
         std::optional<Eigen::VectorXd> goal, int stride, std::optional<double> convergence_rate_factor) {
        LearnSettings s;
        s.convergence_rate_factor = convergence_rate_factor;
        s.sigma = sigma;
        s.C = C;
        s.goal = std::move(goal);
        s.stride = stride;
        const ModelKind& k = model_kind(kind);  // a bad name fails before the GIL is released
        py::gil_scoped_release release;
        return std::shared_ptr<MotionModel>(k.learn(demos, s, nullptr));
      },
      py::arg("kind"), py::arg("demos"), py::kw_only(), py::arg("sigma") = py::none(), py::arg("C") = py::none(),
      py::arg("goal") = py::none(), py::arg("stride") = 1, py::arg("convergence_rate_factor") = py::none(),
      "learn('stable-ds1', demos): a model of any kind, as `lspbd train --model-type KIND` (whose default "
      "convergence_rate_factor is 1; unset here: the library's 0.1).");
}

}  // namespace lspbd::python
