#include "bindings.hpp"
#include "lspbd/sim/run.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/sim/tool_path_ik.hpp"
#include "lspbd/task/sensors.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::python {

void bind_arm(py::module_& m) {
  py::class_<sim::ToolPathIk>(m, "ToolPathIk", "Joints for a tool path (lspbd arm ik's table, as arrays).")
      .def_readonly("q", &sim::ToolPathIk::q, "rad, one row per sample")
      .def_readonly("reachable", &sim::ToolPathIk::reachable)
      .def_readonly("position_error", &sim::ToolPathIk::position_error, "m")
      .def_readonly("limit_margin", &sim::ToolPathIk::limit_margin, "rad: the smallest distance from a limit")
      .def_readonly("manipulability", &sim::ToolPathIk::manipulability)
      .def_readonly("link_clearance", &sim::ToolPathIk::link_clearance,
                    "task units, per sample: the smallest over the links (inf: no obstacles or no avoidance)")
      .def_readonly("link_clearance_min", &sim::ToolPathIk::link_clearance_min,
                    "(link, smallest clearance over the path in task units) per link")
      .def_readonly("slowed_steps", &sim::ToolPathIk::slowed_steps);
  m.def(
      "arm_ik",
      [](const Task& task, const Eigen::MatrixXd& x, const std::optional<Eigen::VectorXd>& t,
         const std::optional<Eigen::VectorXd>& start, bool avoid_links,
         const std::optional<std::filesystem::path>& urdf) {
        const robot::Arm arm = sim::load_arm(urdf.value_or(std::filesystem::path()));
        sim::ToolPathIkOptions o;
        o.avoid_links = avoid_links;
        py::gil_scoped_release release;
        return sim::tool_path_ik(arm, x, sim::task_frame(task), known_obstacles(task), t, start, o);
      },
      py::arg("task"), py::arg("x"), py::arg("t") = py::none(), py::arg("start") = py::none(),
      py::arg("avoid_links") = true, py::arg("urdf") = py::none(),
      "lspbd arm ik: joints for the tool at each row of x (task frame), pointing down, tracked by the control "
      "loop's differential IK; t (s) sets the pace and moves moving obstacles; every link kept clear of the task's "
      "obstacles unless avoid_links is False. urdf: default models/iiwa14.urdf.");
}

}  // namespace lspbd::python
