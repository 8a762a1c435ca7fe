#include "lspbd/motion/velocity_field.hpp"

#include "bindings.hpp"

namespace lspbd::python {

void bind_velocity_field(py::module_& m) {
  py::enum_<VelocityFieldMode>(m, "VelocityFieldMode", "How eq. 10 is read.")
      .value("Radial", VelocityFieldMode::Radial)
      .value("PerAxis", VelocityFieldMode::PerAxis);
  py::class_<VelocityFieldParams>(m, "VelocityFieldParams")
      .def(py::init([](double radius, VelocityFieldMode mode, double min_rate) {
             return VelocityFieldParams{radius, mode, min_rate};
           }),
           py::arg("radius") = 0.0, py::arg("mode") = VelocityFieldMode::Radial, py::arg("min_rate") = 0.5)
      .def_readwrite("radius", &VelocityFieldParams::radius, "R, position units; 0 = off")
      .def_readwrite("mode", &VelocityFieldParams::mode)
      .def_readwrite("min_rate", &VelocityFieldParams::min_rate, "smallest |k|, 1/s");
  py::class_<VelocityField>(m, "VelocityField", "The velocity field near the goal (eq. 9-10).")
      .def(py::init<const VelocityFieldParams&, Eigen::Index>(), py::arg("params"), py::arg("dim"))
      .def_property_readonly("enabled", &VelocityField::enabled)
      .def_property_readonly("active", &VelocityField::active)
      .def_property_readonly("fell_back", &VelocityField::fell_back)
      .def_property_readonly("gains", &VelocityField::gains)
      .def("reset", &VelocityField::reset)
      .def("update", &VelocityField::update, py::arg("x"), py::arg("v_in"), py::arg("goal"),
           "Enter if inside the sphere (fixes k, eq. 10); returns active.")
      .def(
          "velocity",
          [](const VelocityField& f, const Eigen::VectorXd& x, const Eigen::VectorXd& goal) {
            Eigen::VectorXd v(x.size());
            f.velocity(x, goal, v);
            return v;
          },
          py::arg("x"), py::arg("goal"), "V = k (x - goal) (eq. 9).");
}

}  // namespace lspbd::python
