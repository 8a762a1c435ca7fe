#pragma once
// A task's sensors (task file key `sensors`) and what they give the reproduction: obstacles marked
// `known: false` are in the scene (the truth every metric is judged against) but reach the generator only as
// the depth cameras see them, through the obstacle map (perception/). docs/design.md, "Perception".
#include <vector>

#include "lspbd/perception/camera_feed.hpp"
#include "lspbd/perception/obstacle_map.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd {

//! The obstacles the controller is given: those the task declares known (their poses at t = 0).
[[nodiscard]] std::vector<Obstacle> known_obstacles(const Task& task);
//! The known ones of `now` (the task's obstacles in their order, moved: obstacles_at()) into `out`.
void known_obstacles(const Task& task, const std::vector<Obstacle>& now, std::vector<Obstacle>& out);
//! Whether the task has an obstacle only a sensor can reveal.
[[nodiscard]] bool has_unknown_obstacles(const Task& task) noexcept;

//! The obstacle map's settings for a task's camera: voxels of 1.5 pixel footprints at the workspace's
//! distance from the camera (the boundary's centre, else the goal), the boundary as the region.
[[nodiscard]] perception::ObstacleMapParams perception_defaults(const Task& task,
                                                                const perception::DepthCamera& camera);
//! The same for the task's camera k, over its own region when it has one (Task::camera_regions), the voxels
//! sized at that region's centre. Throws InvalidArgument for k out of range.
[[nodiscard]] perception::ObstacleMapParams perception_defaults(const Task& task, size_t k);

//! What the cameras saw during one sensed reproduction.
struct SensedRun {
  long frames = 0;         //!< frames captured (all cameras)
  long returns = 0;        //!< returns in them
  int most_obstacles = 0;  //!< the most perceived obstacles at once
  //! With reproduce_sensed(..., record = true): each frame's perceived boxes and occupied voxels, by arrival
  std::vector<perception::PerceptionRecord> records;
};

//! reproduce_task() for a task with sensors: each cycle the generator gets the known obstacles where they are
//! and the perceived ones (the map's boxes, moved on by their estimated velocities since their frame), a frame
//! being taken at each camera's rate of the true scene and usable after its latency. The clearance is
//! measured against the true scene. `seed` draws the cameras' noise. Without sensors: reproduce_task().
[[nodiscard]] Reproduction reproduce_sensed(const Task& task, const MotionModel& model,
                                            const Eigen::Ref<const Eigen::VectorXd>& start,
                                            const ReproductionOptions& options, unsigned seed = 1,
                                            SensedRun* report = nullptr, bool record = false);

}  // namespace lspbd
