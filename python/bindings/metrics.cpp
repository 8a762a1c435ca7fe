#include "lspbd/evaluate/metrics.hpp"

#include "bindings.hpp"

namespace lspbd::python {

void bind_metrics(py::module_& m) {
  py::class_<TaskSpace>(m, "TaskSpace", "What a trajectory is judged against.")
      .def(py::init<>())
      .def_readwrite("obstacles", &TaskSpace::obstacles)
      .def_readwrite("boundary", &TaskSpace::boundary)
      .def_readwrite("tool_radius", &TaskSpace::tool_radius)
      .def_readwrite("speed_limit", &TaskSpace::speed_limit)
      .def_readwrite("acceleration_limit", &TaskSpace::acceleration_limit)
      .def_readwrite("start_window", &TaskSpace::start_window)
      .def_readwrite("resolution", &TaskSpace::resolution);
  py::class_<TrajectoryMetrics>(m, "TrajectoryMetrics")
      .def_readonly("status", &TrajectoryMetrics::status)
      .def_readonly("converged", &TrajectoryMetrics::converged)
      .def_readonly("success", &TrajectoryMetrics::success)
      .def_readonly("collided", &TrajectoryMetrics::collided)
      .def_readonly("left_boundary", &TrajectoryMetrics::left_boundary)
      .def_readonly("final_error", &TrajectoryMetrics::final_error)
      .def_readonly("path_length", &TrajectoryMetrics::path_length)
      .def_readonly("duration", &TrajectoryMetrics::duration)
      .def_readonly("max_speed", &TrajectoryMetrics::max_speed)
      .def_readonly("max_acceleration", &TrajectoryMetrics::max_acceleration)
      .def_readonly("max_speed_after_start", &TrajectoryMetrics::max_speed_after_start)
      .def_readonly("max_acceleration_after_start", &TrajectoryMetrics::max_acceleration_after_start)
      .def_readonly("within_limits", &TrajectoryMetrics::within_limits)
      .def_readonly("within_limits_after_start", &TrajectoryMetrics::within_limits_after_start)
      .def_readonly("clearance", &TrajectoryMetrics::clearance)
      .def_readonly("boundary_margin", &TrajectoryMetrics::boundary_margin);
  py::class_<AggregateMetrics>(m, "AggregateMetrics")
      .def_readonly("count", &AggregateMetrics::count)
      .def_readonly("convergence_rate", &AggregateMetrics::convergence_rate, "con = n_c / N (eq. 11)")
      .def_readonly("success_rate", &AggregateMetrics::success_rate, "suc = n_s / N (eq. 12)")
      .def_readonly("within_limits", &AggregateMetrics::within_limits)
      .def_readonly("within_limits_after_start", &AggregateMetrics::within_limits_after_start)
      .def_readonly("max_speed", &AggregateMetrics::max_speed)
      .def_readonly("max_acceleration", &AggregateMetrics::max_acceleration)
      .def_readonly("max_acceleration_after_start", &AggregateMetrics::max_acceleration_after_start)
      .def_readonly("median_final_error", &AggregateMetrics::median_final_error);
  m.def("evaluate", &evaluate, py::arg("reproduction"), py::arg("space"));
  m.def("aggregate", &aggregate, py::arg("metrics"));
}

}  // namespace lspbd::python
