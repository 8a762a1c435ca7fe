// The viewer's data for the depth cameras: what each frame gave the controller.
#include <cmath>
#include <nlohmann/json.hpp>

#include "lspbd/task/sensors.hpp"
#include "lspbd/task/view.hpp"

namespace lspbd {
using nlohmann::json;

namespace {
json v3(const Eigen::Vector3d& v) { return json::array({v(0), v(1), v(2)}); }
}  // namespace

void add_perception_log(json& scene, const Task& task, const std::vector<perception::PerceptionRecord>& records) {
  if (records.empty() || task.cameras.empty()) return;
  json cameras = json::array();
  for (const perception::DepthCamera& c : task.cameras)
    cameras.push_back({{"position", v3(c.position)},
                       {"look_at", v3(c.look_at)},
                       {"up", v3(c.up)},
                       {"fov_x_deg", c.fov_x * 180 / M_PI},
                       {"width", c.width},
                       {"height", c.height}});
  json frames = json::array();
  for (const perception::PerceptionRecord& r : records) {
    json boxes = json::array();
    for (const Obstacle& o : r.obstacles) {
      const auto* b = std::get_if<Cuboid>(&o.shape);
      if (!b) continue;  // the map gives boxes only
      json rot = json::array();
      for (int i = 0; i < 3; ++i) rot.push_back(v3(b->rotation.row(i).transpose()));
      boxes.push_back({{"name", o.name},
                       {"type", "cuboid"},
                       {"center", v3(b->center)},
                       {"size", v3(b->size)},
                       {"rotation", rot},
                       {"velocity", v3(o.velocity)}});
    }
    json voxels = json::array();
    for (Eigen::Index i = 0; i < r.voxels.rows(); ++i) voxels.push_back(v3(r.voxels.row(i).transpose()));
    frames.push_back(
        {{"camera", r.camera}, {"taken", r.time}, {"arrived", r.arrived}, {"obstacles", boxes}, {"voxels", voxels}});
  }
  scene["perception"] = {
      {"voxel", perception_defaults(task, size_t{0}).voxel}, {"cameras", cameras}, {"frames", frames}};
}

}  // namespace lspbd
