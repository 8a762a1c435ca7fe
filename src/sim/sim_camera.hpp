#pragma once
// The task's depth cameras in the simulated scene: each pixel's ray cast by MuJoCo (mj_ray) through the arm,
// the tool, the table, the obstacles and an intruder, so that the arm occludes the scene and is seen too;
// the map drops the arm's own returns with its geoms as capsules.
#include <mujoco/mujoco.h>

#include <vector>

#include "lspbd/perception/camera_feed.hpp"
#include "lspbd/robot/controller.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::sim::camera {

//! The arm's geoms (contype 1: links, tool) as capsules in the task frame, as they are in d: a capsule as
//! itself, a cylinder or box in the capsule that holds it. For the map's self filter.
[[nodiscard]] std::vector<perception::Capsule> arm_capsules(const mjModel* m, const mjData* d,
                                                            const robot::TaskFrame& frame);

//! The task's cameras on the simulated scene. Times are the scene's (from the simulation's first step).
class SimCameras {
 public:
  //! One feed per task camera, with the task's perception defaults; `record` keeps each frame's result.
  SimCameras(const Task& task, const robot::TaskFrame& frame, unsigned seed, bool record);
  [[nodiscard]] bool empty() const noexcept { return feeds_.empty(); }
  //! Takes the frames due by t from the scene as d has it, and appends the obstacles perceived by then to
  //! `out`, which holds the declared obstacles (their returns are dropped, as the arm's).
  void at(double t, const mjModel* m, const mjData* d, std::vector<Obstacle>& out);
  [[nodiscard]] const std::vector<perception::CameraFeed>& feeds() const noexcept { return feeds_; }

 private:
  robot::TaskFrame frame_;
  std::vector<perception::CameraFeed> feeds_;
};

}  // namespace lspbd::sim::camera
