#pragma once
// The perception tests' camera and map: a camera 1.2 m from the workspace (mm), looking down at it at 30 Hz
// with 2 mm noise and 2% dropouts, and a map of 20 mm voxels.
#include "lspbd/perception/obstacle_map.hpp"

namespace lspbd::test {

inline perception::DepthCamera workspace_camera() {
  perception::DepthCamera c;
  c.position = Eigen::Vector3d(0, -1200, 600);
  c.look_at = Eigen::Vector3d(0, 0, 0);
  c.noise = 2;
  c.dropout = 0.02;
  c.max_range = 4000;
  return c;
}

inline perception::ObstacleMapParams workspace_map() {
  perception::ObstacleMapParams p;
  p.voxel = 20;
  return p;
}

}  // namespace lspbd::test
