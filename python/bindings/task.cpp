#include "lspbd/task/task.hpp"

#include "bindings.hpp"
#include "lspbd/io/kinesthetic.hpp"

namespace lspbd::python {

void bind_task(py::module_& m) {
  py::class_<KinestheticGenerator>(m, "KinestheticGenerator", "Seeded kinesthetic demonstrations (see docs).")
      .def(py::init<>())
      .def_readwrite("paths", &KinestheticGenerator::paths)
      .def_readwrite("rate", &KinestheticGenerator::rate)
      .def_readwrite("speed", &KinestheticGenerator::speed)
      .def_readwrite("speed_variation", &KinestheticGenerator::speed_variation)
      .def_readwrite("ramp", &KinestheticGenerator::ramp)
      .def_readwrite("via_jitter", &KinestheticGenerator::via_jitter)
      .def_readwrite("noise", &KinestheticGenerator::noise)
      .def_readwrite("tremble", &KinestheticGenerator::tremble)
      .def_readwrite("tremble_duration", &KinestheticGenerator::tremble_duration)
      .def_readwrite("hold", &KinestheticGenerator::hold)
      .def_readwrite("seed", &KinestheticGenerator::seed);
  m.def("generate_demonstrations", &generate_demonstrations, py::arg("generator"), py::arg("seed"),
        py::arg("names") = std::vector<std::string>{"x", "y", "z"});

  py::class_<Limits>(m, "Limits")
      .def_readwrite("speed", &Limits::speed)
      .def_readwrite("acceleration", &Limits::acceleration);
  py::class_<DemoSource>(m, "DemoSource")
      .def_readonly("file", &DemoSource::file)
      .def_readonly("columns", &DemoSource::columns)
      .def_readonly("training_rate", &DemoSource::training_rate)
      .def_readonly("generator", &DemoSource::generator);
  py::class_<CameraWatch>(m, "CameraWatch", "What a camera's obstacle map watches (sensors[k].region, .shadow).")
      .def(py::init<>())
      .def_readwrite("region", &CameraWatch::region, "the box (task frame) whose returns may be obstacles")
      .def_readwrite("shadow", &CameraWatch::shadow,
                     "how deep an obstacle may reach behind what is seen (0: far side)");
  py::class_<Task>(m, "Task", "A task file (YAML): obstacles, boundary, tool, limits, starts, demos, model.")
      .def_readonly("name", &Task::name)
      .def_readonly("path", &Task::path)
      .def_property_readonly("X_BG", [](const Task& t) { return Eigen::Matrix4d(t.X_BG.matrix()); })
      .def_readonly("obstacles", &Task::obstacles, "the scene: every obstacle, known or not")
      .def_readwrite("obstacle_known", &Task::obstacle_known, "per obstacle: given to the controller (known)")
      .def_readwrite("cameras", &Task::cameras, "the task's depth cameras (sensors)")
      .def_readwrite("camera_watch", &Task::camera_watch, "per camera: the region its map watches, and its shadow")
      .def_readonly("boundary", &Task::boundary)
      .def_readonly("tool_diameter", &Task::tool_diameter)
      .def_readonly("limits", &Task::limits)
      .def_readonly("starts", &Task::starts)
      .def_readonly("demos", &Task::demos)
      .def_readwrite("model", &Task::model)
      .def_readwrite("reproduction", &Task::reproduction)
      .def_readonly("avoid_obstacles", &Task::avoid_obstacles,
                    "reproduction.avoid_obstacles (default True; task_reproduction() applies it)")
      .def_readonly("unit", &Task::unit, "the task file's length unit (mm)")
      .def_readonly("safety_margin", &Task::safety_margin, "reproduction.safety_margin (beyond the tool's radius)")
      .def_readwrite("draws", &Task::draws)
      .def_readwrite("start_window", &Task::start_window);
  m.def("avoidance_margin", &avoidance_margin, py::arg("task"), "The tool's radius plus the safety margin.");
  m.def("avoiding", &avoiding, py::arg("task"), py::arg("options"), "options avoiding the task's obstacles.");
  m.def("task_reproduction", &task_reproduction, py::arg("task"),
        "The task's reproduction options as its runs use them: avoiding its obstacles unless "
        "reproduction.avoid_obstacles is false (task.reproduction is the file's, without the avoidance).");
  m.def(
      "reproduce_task",
      [](const Task& task, const MotionModel& model, const Eigen::VectorXd& start,
         const std::optional<ReproductionOptions>& options) {
        const ReproductionOptions o = options ? *options : task_reproduction(task);
        py::gil_scoped_release release;
        return reproduce_task(task, model, start, o);
      },
      py::arg("task"), py::arg("model"), py::arg("start"), py::arg("options") = py::none(),
      "One reproduction among the task's obstacles, moving ones moving; options default to "
      "task_reproduction(task) (avoiding them).");
  m.def("collision_warnings", &collision_warnings, py::arg("runs"), py::arg("task"),
        "A line for each run whose tool entered an obstacle: the obstacle, the depth (task units) and the time.");
  m.def(
      "load_task", [](const std::filesystem::path& p) { return load_task(p); }, py::arg("path"));
  m.def("task_demonstrations", &task_demonstrations, py::arg("task"), py::arg("seed") = py::none(),
        "The task's demonstrations at the training rate (seed: a generated draw).");
  m.def("downsample", py::overload_cast<const Demonstrations&, int>(&downsample), py::arg("demos"), py::arg("factor"));
}

}  // namespace lspbd::python
