#include "lspbd/io/demonstrations.hpp"

#include "bindings.hpp"
#include "lspbd/io/io.hpp"

namespace lspbd::python {

void bind_demonstrations(py::module_& m) {
  py::class_<Demonstration>(m, "Demonstration", "One demonstrated trajectory; rows are samples.")
      .def(py::init<>())
      .def(py::init([](Eigen::VectorXd t, Eigen::MatrixXd x, int id) {
             if (x.rows() != t.size())
               throw py::value_error("Demonstration: x has shape (" + std::to_string(x.rows()) + ", " +
                                     std::to_string(x.cols()) + "), expected (" + std::to_string(t.size()) +
                                     ", d): one row per sample time in t");
             Demonstration d;
             d.id = id;
             d.t = std::move(t);
             d.x = std::move(x);
             return d;
           }),
           py::arg("t"), py::arg("x"), py::arg("id") = 0, "From sample times t (N) and positions x (N x d).")
      .def_readwrite("id", &Demonstration::id)
      .def_readwrite("t", &Demonstration::t, "sample times, s (N)")
      .def_readwrite("x", &Demonstration::x, "positions (N x d)")
      .def_readwrite("xdot", &Demonstration::xdot, "recorded velocities (N x d) or empty")
      .def_readwrite("xddot", &Demonstration::xddot, "recorded accelerations (N x d) or empty")
      .def_property_readonly("samples", &Demonstration::samples);

  py::class_<Demonstrations>(m, "Demonstrations", "L demonstrations of one task, in the same coordinates.")
      .def(py::init<>())
      .def(py::init([](std::vector<std::string> names, std::vector<Demonstration> demos) {
             Demonstrations d{std::move(names), std::move(demos)};
             d.validate();
             return d;
           }),
           py::arg("names"), py::arg("demos"))
      .def_readwrite("names", &Demonstrations::names)
      .def_readwrite("demos", &Demonstrations::demos)
      .def_property_readonly("dim", &Demonstrations::dim)
      .def("mean_sampling_period", &Demonstrations::mean_sampling_period)
      .def("longest_duration", &Demonstrations::longest_duration)
      .def("mean_final_position", &Demonstrations::mean_final_position)
      .def("validate", &Demonstrations::validate, "Raises InvalidArgument when the set is not usable.")
      .def("__len__", [](const Demonstrations& d) { return d.demos.size(); });

  py::class_<Kinematics>(m, "Kinematics", "Aligned samples after differencing.")
      .def_readonly("t", &Kinematics::t)
      .def_readonly("x", &Kinematics::x)
      .def_readonly("xdot", &Kinematics::xdot)
      .def_readonly("xddot", &Kinematics::xddot);
  m.def("differentiate", &differentiate, py::arg("demo"), py::arg("order"), py::arg("stride") = 1,
        "Backward differences up to `order` (0-2), then every stride-th sample.");

  m.def(
      "read_demonstrations",
      [](const std::filesystem::path& path, std::vector<std::string> columns) {
        return read_demonstrations(path, DemoCsvOptions{std::move(columns)});
      },
      py::arg("path"), py::arg("columns") = std::vector<std::string>{},
      "Demonstrations from a CSV (demo,t,<positions>) or a LASA .mat file.");
  m.def("read_lasa_mat", &read_lasa_mat, py::arg("path"));
  m.def("write_demonstrations_csv", &write_demonstrations_csv, py::arg("path"), py::arg("demos"));
  m.def(
      "read_matrix_csv",
      [](const std::filesystem::path& p) {
        NamedMatrix t = read_matrix_csv(p);
        return py::make_tuple(t.names, t.values);
      },
      py::arg("path"), "(names, values) of a CSV with a header row.");
  m.def(
      "write_matrix_csv",
      [](const std::filesystem::path& p, std::vector<std::string> names, Eigen::MatrixXd values) {
        write_matrix_csv(p, NamedMatrix{std::move(names), std::move(values)});
      },
      py::arg("path"), py::arg("names"), py::arg("values"));
}

}  // namespace lspbd::python
