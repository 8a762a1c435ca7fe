#pragma once
// The obstacle map on a thread of its own, beside the 1 kHz control loop: a camera's frames go in at the
// camera's rate, and the control cycle takes the newest obstacles without ever waiting for an update (a
// try-lock on the published result; a cycle that finds it locked keeps the obstacles it has).
#include <Eigen/Core>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "lspbd/perception/obstacle_map.hpp"

namespace lspbd::perception {

//! One update's result: the obstacles perceived in a frame, as the map gives them at the frame's time.
struct Perceived {
  long frame = -1;  //!< the frame's number from ObstacleMapThread::submit() (-1: none yet)
  double time = 0;  //!< s: when the frame was taken
  std::vector<Obstacle> obstacles;
};

//! Appends `seen`'s obstacles to `out`, each moved on by its estimated velocity from the frame's time to t.
//! Allocates nothing while out's capacity holds them (past it, out grows); throws nothing.
void extrapolate(const Perceived& seen, double t, std::vector<Obstacle>& out) noexcept;

//! What the map's thread reports, for logs and benchmarks.
struct MapThreadStats {
  long submitted = 0;             //!< frames handed in
  long updated = 0;               //!< frames the map took in
  long dropped = 0;               //!< frames replaced by a newer one before the map reached them
  double update_seconds = 0;      //!< wall time of the last update
  double update_seconds_max = 0;  //!< the longest update
  MapUpdate last{};               //!< the last update's bookkeeping
};

class ObstacleMapThread {
 public:
  //! Starts the thread. `capacity`: obstacles a take() target should reserve (take() reserves it on first
  //! use). Throws InvalidArgument for bad map parameters or camera.
  ObstacleMapThread(const ObstacleMapParams& params, const DepthCamera& camera, size_t capacity = 64);
  ~ObstacleMapThread();  //!< stops and joins the thread
  ObstacleMapThread(const ObstacleMapThread&) = delete;
  ObstacleMapThread& operator=(const ObstacleMapThread&) = delete;

  //! Hands a frame, with the robot's own capsules and the declared obstacles where they were when it was
  //! taken (ObstacleMap::set_self, set_known), to the map's thread, and returns its number. Never waits for an update:
  //! a frame the map has not started on is replaced (the newest frame wins, as on a camera driver's queue of one).
  //! Frames must come in time order.
  long submit(DepthFrame frame, std::vector<Capsule> self, std::vector<Obstacle> known = {});
  //! The newest result into `out` when it is newer than out.frame; false (out untouched) when there is none,
  //! or the map's thread is publishing at this instant. Never waits, never throws; allocates nothing into a
  //! make_target() result while the obstacles fit its capacity (past it, it grows: none is ever left out).
  bool take(Perceived& out) noexcept;
  //! An empty result with the capacity reserved: the control cycle's target for take(), made before it runs.
  [[nodiscard]] Perceived make_target() const;
  //! Blocks until frame `frame` (a submit() number) is in the map or was dropped. For runs in simulated time,
  //! where the scene waits for the update that real time would overlap.
  void wait(long frame);
  //! The occupied voxels' centres at the newest result (task frame), for drawing. Allocates.
  [[nodiscard]] Eigen::Matrix<double, Eigen::Dynamic, 3> voxel_centres();
  [[nodiscard]] MapThreadStats stats();

 private:
  struct Job {
    long number = -1;
    DepthFrame frame;
    std::vector<Capsule> self;
    std::vector<Obstacle> known;
  };
  ObstacleMap map_;
  DepthCamera camera_;
  size_t capacity_;
  std::mutex jobs_m_;  // guards job_, done_, stop_ and stats_
  std::condition_variable jobs_cv_, done_cv_;
  std::optional<Job> job_;
  long next_ = 0, done_ = -1;
  bool stop_ = false;
  MapThreadStats stats_;
  std::mutex out_m_;  // guards published_ and voxels_ (held only while they are copied)
  Perceived published_;
  Eigen::Matrix<double, Eigen::Dynamic, 3> voxels_;
  std::thread thread_;

  void run();
};

}  // namespace lspbd::perception
