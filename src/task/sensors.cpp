#include "lspbd/task/sensors.hpp"

#include <algorithm>
#include <cmath>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/perception/camera_feed.hpp"
#include "task/detail/read_sensors.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Vector3d;

namespace detail {

std::vector<perception::DepthCamera> read_sensors(const Reader& rd, const YAML::Node& n,
                                                  std::vector<CameraWatch>& watch) {
  if (!n.IsSequence()) rd.fail(n, "sensors", "expected a list of sensors");
  std::vector<perception::DepthCamera> cams;
  for (size_t i = 0; i < n.size(); ++i) {
    const YAML::Node s = n[i];
    const std::string path = cat("sensors[", i, "]");
    rd.keys(s, path,
            {"type", "position", "look_at", "up", "resolution", "fov", "rate", "noise", "noise_quadratic", "dropout",
             "latency", "range", "region", "shadow"});
    const std::string type = rd.string(s, path, "type");
    if (type != "depth_camera")
      rd.fail(s["type"], path + ".type", "'" + type + "' is not a sensor type (depth_camera)");
    perception::DepthCamera c;
    c.position = rd.vec3(s["position"], path + ".position");
    c.look_at = rd.vec3(s["look_at"], path + ".look_at");
    if (s["up"]) c.up = rd.vec3(s["up"], path + ".up");
    if (const auto r = s["resolution"]) {
      if (!r.IsSequence() || r.size() != 2) rd.fail(r, path + ".resolution", "expected [width, height] in pixels");
      const double w = rd.to_number(r[0], path + ".resolution"), h = rd.to_number(r[1], path + ".resolution");
      // Limit: a depth camera's largest image (1280 x 1024); each frame is ray cast in full.
      if (!(w >= 1 && w <= 1280 && h >= 1 && h <= 1024 && w == std::floor(w) && h == std::floor(h)))
        rd.fail(r, path + ".resolution", cat("expected whole pixels, at most 1280 x 1024, got ", w, " x ", h));
      c.width = static_cast<int>(w), c.height = static_cast<int>(h);
    }
    c.fov_x = rd.positive(s, path, "fov", 87.0) * M_PI / 180.0;
    c.rate = rd.positive(s, path, "rate", 30.0);
    if (c.rate > 120) rd.fail(s["rate"], path + ".rate", cat("at most 120 Hz (a depth camera's), got ", c.rate));
    c.noise = rd.non_negative(s, path, "noise", 2.0);
    c.noise_quadratic = rd.non_negative(s, path, "noise_quadratic", 0.0);
    c.dropout = rd.non_negative(s, path, "dropout", 0.02);
    c.latency = rd.non_negative(s, path, "latency", 0.033);
    c.min_range = 200, c.max_range = 4000;
    if (const auto r = s["range"]) {
      if (!r.IsSequence() || r.size() != 2) rd.fail(r, path + ".range", "expected [min, max] in task units");
      c.min_range = rd.to_number(r[0], path + ".range"), c.max_range = rd.to_number(r[1], path + ".range");
    }
    CameraWatch w;
    if (const auto r = s["region"]) {
      rd.keys(r, path + ".region", {"min", "max"});
      w.region.min = rd.vec3(r["min"], path + ".region.min");
      w.region.max = rd.vec3(r["max"], path + ".region.max");
      if (!(w.region.min.array() < w.region.max.array()).all())
        rd.fail(r, path + ".region", "expected min < max on every axis (the box the camera watches, task frame)");
    }
    w.shadow = rd.non_negative(s, path, "shadow", 0.0);
    watch.push_back(w);
    try {
      perception::validate(c);
    } catch (const InvalidArgument& e) {
      rd.fail(s, path, e.what());
    }
    cams.push_back(c);
  }
  return cams;
}

}  // namespace detail

void known_obstacles(const Task& task, const std::vector<Obstacle>& now, std::vector<Obstacle>& out) {
  out.clear();
  for (size_t i = 0; i < now.size(); ++i)
    if (i >= task.obstacle_known.size() || task.obstacle_known[i]) out.push_back(now[i]);
}

std::vector<Obstacle> known_obstacles(const Task& task) {
  std::vector<Obstacle> out;
  known_obstacles(task, task.obstacles, out);
  return out;
}

bool has_unknown_obstacles(const Task& task) noexcept {
  for (size_t i = 0; i < task.obstacles.size() && i < task.obstacle_known.size(); ++i)
    if (!task.obstacle_known[i]) return true;
  return false;
}

namespace {
bool bounded(const Boundary& b) noexcept { return (b.min.array() > -1e300).all() && (b.max.array() < 1e300).all(); }

perception::ObstacleMapParams defaults_for(const Boundary& region, const perception::DepthCamera& camera) {
  perception::ObstacleMapParams p;
  const Vector3d centre = bounded(region) ? Vector3d(0.5 * (region.min + region.max)) : Vector3d::Zero();
  const double pixel = (centre - camera.position).norm() * camera.fov_x / camera.width;
  p.voxel = 1.5 * pixel;
  if (bounded(region)) p.region = region;
  return p;
}
}  // namespace

perception::ObstacleMapParams perception_defaults(const Task& task, const perception::DepthCamera& camera) {
  return defaults_for(task.boundary, camera);
}

perception::ObstacleMapParams perception_defaults(const Task& task, size_t k) {
  if (k >= task.cameras.size())
    throw InvalidArgument(
        cat("perception: no camera ", k, ": the task has ", task.cameras.size(), " (sensors, from 0)"));
  const CameraWatch w = k < task.camera_watch.size() ? task.camera_watch[k] : CameraWatch{};
  perception::ObstacleMapParams p = defaults_for(bounded(w.region) ? w.region : task.boundary, task.cameras[k]);
  p.shadow_depth = w.shadow;
  return p;
}

namespace {
// The cameras' side of a sensed reproduction: each camera's frames of the true scene, cast exactly.
struct Perceiver {
  const Task& task;
  std::vector<perception::CameraFeed> feeds;
  std::vector<Obstacle> truth_now, known_then;

  Perceiver(const Task& task, unsigned seed, bool record) : task(task) {
    feeds.reserve(task.cameras.size());
    for (size_t k = 0; k < task.cameras.size(); ++k)
      feeds.emplace_back(task.cameras[k], perception_defaults(task, k), seed + static_cast<unsigned>(k), record);
  }
  // The perceived obstacles at time t (task frame), moved on by their velocities since their frame.
  void at(double t, const std::vector<Obstacle>& truth, std::vector<Obstacle>& out) {
    for (perception::CameraFeed& f : feeds) {
      while (t + 1e-12 >= f.next_frame()) {
        obstacles_at(truth, f.next_frame(), truth_now);
        known_obstacles(task, truth_now, known_then);  // the map drops what is declared
        f.take_frame(perception::solids_cast(truth_now), {}, known_then);
      }
      f.perceived_at(t, out);
    }
  }
  SensedRun report() const {
    SensedRun r;
    for (const perception::CameraFeed& f : feeds) {
      const perception::FeedStats s = f.stats();
      r.frames += s.frames, r.returns += s.returns;
      r.most_obstacles = std::max(r.most_obstacles, s.most_obstacles);
    }
    r.records = perception::records_of(feeds);
    return r;
  }
};
}  // namespace

Reproduction reproduce_sensed(const Task& task, const MotionModel& model,
                              const Eigen::Ref<const Eigen::VectorXd>& start, const ReproductionOptions& options,
                              unsigned seed, SensedRun* report, bool record) {
  const std::vector<Obstacle> known = known_obstacles(task);
  Perceiver perceiver(task, seed, record);
  std::vector<Obstacle> known_now;
  const ObstacleFeed feed = [&](double t, std::vector<Obstacle>& out) {
    obstacles_at(known, t, known_now);
    out = known_now;
    if (options.modulation.enabled) perceiver.at(t, task.obstacles, out);
  };
  ReproductionOptions o = options;
  o.obstacles = known;  // the start and goal checks: only what the controller knows
  for (Obstacle& ob : o.obstacles) ob.velocity.setZero();
  Reproduction r = reproduce_fed(model, start, o, task.obstacles, feed);
  if (report) *report = perceiver.report();
  return r;
}

}  // namespace lspbd
