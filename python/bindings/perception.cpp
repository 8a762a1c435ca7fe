#include "bindings.hpp"
#include "lspbd/perception/obstacle_map.hpp"
#include "lspbd/task/sensors.hpp"

namespace lspbd::python {

void bind_perception(py::module_& m) {
  using perception::DepthCamera;
  py::class_<DepthCamera>(m, "DepthCamera", "A pinhole depth camera in the task frame (task units).")
      .def(py::init<>())
      .def_readwrite("position", &DepthCamera::position)
      .def_readwrite("look_at", &DepthCamera::look_at)
      .def_readwrite("up", &DepthCamera::up)
      .def_readwrite("width", &DepthCamera::width)
      .def_readwrite("height", &DepthCamera::height)
      .def_readwrite("fov_x", &DepthCamera::fov_x, "rad")
      .def_readwrite("rate", &DepthCamera::rate, "Hz")
      .def_readwrite("min_range", &DepthCamera::min_range)
      .def_readwrite("max_range", &DepthCamera::max_range)
      .def_readwrite("noise", &DepthCamera::noise)
      .def_readwrite("noise_quadratic", &DepthCamera::noise_quadratic)
      .def_readwrite("dropout", &DepthCamera::dropout)
      .def_readwrite("latency", &DepthCamera::latency, "s");
  py::class_<perception::DepthFrame>(m, "DepthFrame", "One frame: depth (height x width, NaN: no return), points.")
      .def_readonly("time", &perception::DepthFrame::time)
      .def_readonly("depth", &perception::DepthFrame::depth)
      .def_readonly("points", &perception::DepthFrame::points, "returns, task frame, one row each");
  m.def(
      "capture",
      [](const DepthCamera& camera, const std::vector<Obstacle>& scene, double time, unsigned seed) {
        std::mt19937_64 rng(seed);
        return perception::capture(camera, scene, time, rng);
      },
      py::arg("camera"), py::arg("scene"), py::arg("time") = 0.0, py::arg("seed") = 1,
      "Ray-casts the scene (moving obstacles where they are at `time`) with the camera's noise and dropouts.");
  using perception::ObstacleMapParams;
  py::class_<ObstacleMapParams>(m, "ObstacleMapParams")
      .def(py::init<>())
      .def_readwrite("voxel", &ObstacleMapParams::voxel)
      .def_readwrite("region", &ObstacleMapParams::region)
      .def_readwrite("min_returns", &ObstacleMapParams::min_returns)
      .def_readwrite("min_cluster_voxels", &ObstacleMapParams::min_cluster_voxels)
      .def_readwrite("min_cluster_returns", &ObstacleMapParams::min_cluster_returns)
      .def_readwrite("cluster_gap", &ObstacleMapParams::cluster_gap)
      .def_readwrite("forget_after", &ObstacleMapParams::forget_after)
      .def_readwrite("hold", &ObstacleMapParams::hold)
      .def_readwrite("velocity_window", &ObstacleMapParams::velocity_window)
      .def_readwrite("max_speed", &ObstacleMapParams::max_speed)
      .def_readwrite("shadow_depth", &ObstacleMapParams::shadow_depth);
  py::class_<perception::ObstacleMap>(m, "ObstacleMap", "Depth frames in, obstacles (boxes with velocities) out.")
      .def(py::init<const ObstacleMapParams&>(), py::arg("params"))
      .def(
          "update",
          [](perception::ObstacleMap& map, const perception::DepthFrame& f, const DepthCamera& c) {
            (void)map.update(f, c);
          },
          py::arg("frame"), py::arg("camera"))
      .def("set_known", &perception::ObstacleMap::set_known, py::arg("obstacles"),
           "the declared obstacles where they are at the next frame: their returns are not obstacles again")
      .def_property_readonly("obstacles", &perception::ObstacleMap::obstacles)
      .def("voxel_centres", &perception::ObstacleMap::voxel_centres, "the occupied voxels' centres, task frame");
  m.def("perception_defaults", py::overload_cast<const Task&, const perception::DepthCamera&>(&perception_defaults),
        py::arg("task"), py::arg("camera"),
        "The obstacle map's settings for a task's camera (voxel from the pixel footprint, the boundary as region).");
  m.def("perception_defaults", py::overload_cast<const Task&, size_t>(&perception_defaults), py::arg("task"),
        py::arg("index"),
        "The obstacle map's settings for the task's camera `index`, over its own region (sensors[k].region) if any.");
  m.def("known_obstacles", py::overload_cast<const Task&>(&known_obstacles), py::arg("task"),
        "The obstacles the controller is given.");
  py::class_<perception::PerceptionRecord>(m, "PerceptionRecord",
                                           "One camera frame's result: the perceived boxes and occupied voxels.")
      .def_readonly("camera", &perception::PerceptionRecord::camera, "which of the task's cameras")
      .def_readonly("time", &perception::PerceptionRecord::time, "s: when the frame was taken")
      .def_readonly("arrived", &perception::PerceptionRecord::arrived, "s: when its boxes reached the controller")
      .def_readonly("obstacles", &perception::PerceptionRecord::obstacles, "the perceived boxes (Cuboid obstacles)")
      .def_readonly("voxels", &perception::PerceptionRecord::voxels, "occupied voxels' centres, task frame (n x 3)");
  py::class_<SensedRun>(m, "SensedRun", "What the cameras saw during one sensed reproduction.")
      .def_readonly("frames", &SensedRun::frames)
      .def_readonly("returns", &SensedRun::returns)
      .def_readonly("most_obstacles", &SensedRun::most_obstacles)
      .def_readonly("records", &SensedRun::records, "each frame's PerceptionRecord, by arrival");
  m.def(
      "perceive",
      [](const Task& task, const MotionModel& model, const Eigen::VectorXd& start,
         const std::optional<ReproductionOptions>& options, unsigned seed) {
        const ReproductionOptions o = options ? *options : task_reproduction(task);
        SensedRun report;
        Reproduction r;
        {
          py::gil_scoped_release release;
          r = reproduce_sensed(task, model, start, o, seed, &report, true);
        }
        return py::make_tuple(r, report);
      },
      py::arg("task"), py::arg("model"), py::arg("start"), py::arg("options") = py::none(), py::arg("seed") = 1,
      "reproduce_sensed() with what the cameras saw: (Reproduction, SensedRun), its records giving each frame's "
      "perceived boxes and occupied voxels as arrays.");
  m.def(
      "reproduce_sensed",
      [](const Task& task, const MotionModel& model, const Eigen::VectorXd& start,
         const std::optional<ReproductionOptions>& options, unsigned seed) {
        const ReproductionOptions o = options ? *options : task_reproduction(task);
        py::gil_scoped_release release;
        return reproduce_sensed(task, model, start, o, seed);
      },
      py::arg("task"), py::arg("model"), py::arg("start"), py::arg("options") = py::none(), py::arg("seed") = 1,
      "reproduce_task() for a task with sensors: unknown obstacles only as the cameras see them.");
}

}  // namespace lspbd::python
