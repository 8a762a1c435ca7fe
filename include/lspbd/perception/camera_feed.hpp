#pragma once
// One depth camera's path from the scene to the controller, in scene time: a frame taken at the camera's rate,
// arriving after its latency, handed to the obstacle map's thread, and its obstacles given to each control
// cycle moved on by their estimated velocities. Used by the sensed reproduction (the task's solids cast
// exactly) and by the simulated arm (MuJoCo's ray casting, the arm seen too).
#include <Eigen/Core>
#include <deque>
#include <memory>
#include <random>
#include <vector>

#include "lspbd/perception/map_thread.hpp"

namespace lspbd::perception {

//! What the camera and its map did over a run.
struct FeedStats {
  long frames = 0;                //!< frames taken
  long returns = 0;               //!< returns in them
  int most_obstacles = 0;         //!< the most perceived obstacles at once
  double update_seconds_max = 0;  //!< the longest map update (wall time, on the map's thread)
};

//! One arrived frame's result, kept for drawing when recording.
struct PerceptionRecord {
  int camera = 0;      //!< which of the run's cameras (set by the run that has several)
  double time = 0;     //!< s: when the frame was taken
  double arrived = 0;  //!< s: when its obstacles reached the controller (time + latency)
  std::vector<Obstacle> obstacles;
  Eigen::Matrix<double, Eigen::Dynamic, 3> voxels;  //!< the map's occupied voxels' centres
  MapUpdate update{};                               //!< the frame's bookkeeping
};

class CameraFeed {
 public:
  //! Throws InvalidArgument for a bad camera or map parameters. `seed` draws the camera's noise.
  CameraFeed(const DepthCamera& camera, const ObstacleMapParams& params, unsigned seed, bool record = false);

  [[nodiscard]] const DepthCamera& camera() const noexcept { return camera_; }
  //! s: when the next frame is due (the first at 0, then every 1 / rate).
  [[nodiscard]] double next_frame() const noexcept { return next_; }
  //! Takes the frame due at next_frame() through `cast` (the scene as it is then), with the robot's own
  //! capsules and the declared obstacles then (the map drops their returns); it arrives after the latency.
  void take_frame(const RayCast& cast, std::vector<Capsule> self = {}, std::vector<Obstacle> known = {});
  //! Hands the frames that have arrived by t to the map (and waits for their update: in scene time the
  //! update overlaps nothing), then appends to `out` the newest perceived obstacles, each moved on by its
  //! velocity from its frame's time to t.
  void perceived_at(double t, std::vector<Obstacle>& out);
  [[nodiscard]] FeedStats stats() const;
  //! One record per arrived frame when recording (empty otherwise).
  [[nodiscard]] const std::vector<PerceptionRecord>& records() const noexcept { return records_; }

 private:
  struct InFlight {
    DepthFrame frame;
    std::vector<Capsule> self;
    std::vector<Obstacle> known;
  };
  DepthCamera camera_;
  std::unique_ptr<ObstacleMapThread> map_;
  std::mt19937_64 rng_;
  bool record_;
  double next_ = 0;
  long taken_ = 0;
  std::deque<InFlight> in_flight_;  // taken, not yet arrived
  Perceived seen_;
  FeedStats stats_;
  std::vector<PerceptionRecord> records_;
};

//! The records of a run's cameras in one list by arrival, each naming its camera (its index in `feeds`), their
//! times less `clock_start` (the scene's time when the run's own clock reads 0).
[[nodiscard]] std::vector<PerceptionRecord> records_of(const std::vector<CameraFeed>& feeds, double clock_start = 0);

}  // namespace lspbd::perception
