#pragma once
// Obstacles from depth returns: a voxel occupancy map that the camera's returns fill and its views clear,
// its occupied voxels grouped into clusters (voxels at most cluster_gap empty voxels apart), each cluster a
// box aligned with the camera's axes (its shadow along the view) that the modulation and the arm's link
// avoidance use as any declared obstacle, with a velocity from the cluster's motion between frames.
//
// Why not OctoMap: its log-odds ray casting updates every voxel along every ray (19,200 rays of ~50 voxels
// per frame at 160 x 120), where the clearing here projects each occupied voxel into the depth image once
// (the few hundred a workspace holds); and it gives no clusters, velocities or shapes, which the generator
// needs. docs/design.md ("Perception") has the measurements.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "lspbd/core/geometry.hpp"
#include "lspbd/perception/depth_camera.hpp"

namespace lspbd::perception {

struct ObstacleMapParams {
  double voxel = 0;  //!< task units: the voxels' edge (> 0)
  //! Returns outside this box (task frame) are not obstacles: the workspace, without the table or the floor
  //! it stands on (a surface seen at a grazing angle breaks into returns a voxel apart, many small clusters)
  Boundary region{};
  //! returns a voxel and its 26 neighbours need in one frame for it to count as seen (stray returns are noise)
  int min_returns = 3;
  int min_cluster_voxels = 3;   //!< smaller clusters are dropped as outliers
  int min_cluster_returns = 8;  //!< returns a new cluster needs in its first frame (a tracked one keeps on)
  //! empty voxels allowed between two voxels of one cluster: a face seen at a grazing angle has its rows of
  //! returns more than a voxel apart (0: 26-connected voxels only)
  int cluster_gap = 1;
  //! s: a voxel that a view passes through (its pixel sees farther, or nothing, for this long) is forgotten;
  //! one behind a nearer return is kept while it is hidden; one outside the view or the camera's range is
  //! kept `hold` after it was last seen at most
  double forget_after = 0.1;
  double hold = 2.0;
  //! task units added to each self capsule's radius (0: three std-devs of the camera's depth noise at the
  //! return's range, plus a tenth of a voxel)
  double self_margin = 0;
  //! s: the velocity is the slope of the cluster's centre (the mean of its returns) over this much of its track
  double velocity_window = 0.5;
  //! s: a tracked cluster's box is the union of its boxes over this much of its track, each moved on by the
  //! track's velocity: a box that changed with each frame's returns would jolt the modulation
  double box_memory = 0.2;
  //! task units: how deep an obstacle may reach behind what the camera sees of it (the box takes in this much
  //! of its shadow along the view); 0: to the region's far side (a post seen from above reaches the table).
  //! Over a region as large as the arm's reach, the far side makes one beam of every obstacle an oblique
  //! camera sees.
  double shadow_depth = 0;
  double max_speed =
      0;  //!< task units/s: the fastest a cluster may move to match the last frame's (0: 20 voxels/frame)
};

//! One frame's bookkeeping, for reports and tests.
struct MapUpdate {
  long returns = 0;           //!< returns in the frame
  long self_returns = 0;      //!< dropped as the robot's own (inside a self capsule)
  long known_returns = 0;     //!< dropped as on a declared obstacle (set_known)
  long outside_returns = 0;   //!< dropped outside the region
  long isolated_returns = 0;  //!< in voxels with fewer than min_returns
  long cleared = 0;           //!< voxels forgotten this frame
  int clusters = 0;           //!< obstacles out
};

class ObstacleMap {
 public:
  //! Throws InvalidArgument naming a bad parameter.
  explicit ObstacleMap(const ObstacleMapParams& params);

  //! The robot's own capsules (links and tool, task frame) for the next update: returns inside them are not
  //! obstacles.
  void set_self(std::vector<Capsule> self) { self_ = std::move(self); }
  //! The declared obstacles (task frame, where they are at the next frame): their returns are not obstacles
  //! again (a box of their seen part and shadow, larger than them, would stand beside each).
  void set_known(std::vector<Obstacle> known) { known_ = std::move(known); }
  //! One frame from `camera` (its pose and intrinsics: the frame's depth image clears what it sees through).
  MapUpdate update(const DepthFrame& frame, const DepthCamera& camera);
  //! The clusters as obstacles (task frame, with their velocities), named "seen 1", "seen 2", ... by track.
  [[nodiscard]] const std::vector<Obstacle>& obstacles() const noexcept { return obstacles_; }
  [[nodiscard]] size_t occupied() const noexcept { return voxels_.size(); }
  //! The occupied voxels' centres (task frame), for drawing.
  [[nodiscard]] Eigen::Matrix<double, Eigen::Dynamic, 3> voxel_centres() const;
  void clear() noexcept;

 private:
  struct Voxel {
    double last_seen = 0;                           // s: last frame with min_returns in it
    double seen_free = -1;                          // s: since when its pixel sees through it (-1: not)
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();  // its returns in the last frame that saw it
    int returns = 0;
  };
  struct Sample {
    double time = 0;
    Eigen::Vector3d centre, lo, hi;  // the mean of its returns (task frame), and its box (the camera's axes)
  };
  struct Track {
    int id = 0;
    std::vector<Sample> history;  // over velocity_window (and box_memory)
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  };
  ObstacleMapParams p_;
  std::vector<Capsule> self_;
  std::vector<Obstacle> known_;
  Eigen::Matrix3d box_axes_ = Eigen::Matrix3d::Identity();  // the camera's axes: boxes' lo, hi are in them
  std::unordered_map<std::uint64_t, Voxel> voxels_;
  std::vector<Track> tracks_;
  std::vector<Obstacle> obstacles_;
  int next_id_ = 1;

  [[nodiscard]] std::uint64_t key(const Eigen::Vector3d& p) const noexcept;
  //! The key of the voxel (dx, dy, dz) voxels from the one of `key` (21 bits per index).
  [[nodiscard]] static std::uint64_t offset(std::uint64_t key, int dx, int dy, int dz) noexcept;
  [[nodiscard]] Eigen::Vector3d centre(std::uint64_t key) const noexcept;
  void clear_seen_through(const DepthFrame& frame, const DepthCamera& camera, MapUpdate& u);
  struct Found {  // one frame's cluster: its box (the camera's axes), the mean of its returns, their count
    Eigen::Vector3d lo, hi, at;
    long seen = 0;
  };
  [[nodiscard]] std::vector<Found> find_clusters(const DepthCamera& camera, double time);
  void track(const std::vector<Found>& found, double time, MapUpdate& u);
};

}  // namespace lspbd::perception
