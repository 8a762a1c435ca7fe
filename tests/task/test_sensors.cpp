// Obstacles only a depth camera reveals (`known: false`, `sensors`): the file keys, that an unknown obstacle
// never reaches the generator except through the camera, and that the stable model avoids the paper task's
// two obstacles seen by one 160 x 120 camera as it avoids them declared, judged against the true geometry.
#include <gtest/gtest.h>

#include "lspbd/core/error.hpp"
#include "lspbd/evaluate/metrics.hpp"
#include "lspbd/task/sensors.hpp"
#include "lspbd/task/task.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;
using Eigen::Vector3d;

namespace {
const std::filesystem::path kTask = std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml";

// The paper task's stable first-order model, learnt as the experiments learn it (sigma and C by its rule).
std::unique_ptr<MotionModel> stable_model(Task task) {
  task.model_kind = "stable-ds1";
  task.learn.sigma.reset();
  task.learn.C.reset();
  if (!task.learn.convergence_rate_factor) task.learn.convergence_rate_factor = 1.0;
  return learn_task_model(task, task_demonstrations(task));
}

// One camera 1.1 m above the workspace (along x', the obstacles' axes), looking down at the two obstacles.
perception::DepthCamera overhead() {
  perception::DepthCamera c;
  c.position = Vector3d(1100, -350, -450);
  c.look_at = Vector3d(0, -350, -450);
  c.up = Vector3d(0, 0, 1);
  c.noise = 2;
  c.dropout = 0.02;
  c.latency = 0.033;
  c.min_range = 200;
  c.max_range = 4000;
  return c;
}
}  // namespace

TEST(Sensors, TheTaskFileDeclaresCamerasAndUnknownObstacles) {
  lspbd::test::TempDir dir;
  std::filesystem::copy_file(kTask.parent_path() / "paper_demos.csv", dir.path() / "paper_demos.csv");
  const auto p = dir.write_text("task.yaml", R"(tool: {diameter: 120}
starts: {list: [[0, -600, -100]]}
demonstrations: {file: paper_demos.csv}
model: {type: ds2, sigma: 300, C: 16}
obstacles:
  - {name: post, type: cylinder, center: [0, -400, -300], axis: [1, 0, 0], radius: 20, height: 200, known: false}
  - {name: box, type: cuboid, center: [0, -71, -420], size: [200, 40, 80]}
sensors:
  - {type: depth_camera, position: [1100, -350, -450], look_at: [0, -350, -450], resolution: [160, 120], rate: 30}
  - {type: depth_camera, position: [0, 900, -450], look_at: [0, -350, -450], region: {min: [-200, -800, -900], max: [600, 200, 100]}, shadow: 150}
)");
  const Task t = load_task(p);
  ASSERT_EQ(t.camera_watch.size(), 2u);
  // The first camera watches the boundary (none given: unbounded), the second its own region, 150 deep.
  EXPECT_EQ(perception_defaults(t, size_t{0}).region.max, t.boundary.max);
  EXPECT_EQ(perception_defaults(t, size_t{0}).shadow_depth, 0.0);
  EXPECT_EQ(perception_defaults(t, size_t{1}).region.min, Eigen::Vector3d(-200, -800, -900));
  EXPECT_EQ(perception_defaults(t, size_t{1}).shadow_depth, 150.0);
  EXPECT_THROW((void)perception_defaults(t, size_t{2}), InvalidArgument);
  ASSERT_EQ(t.obstacle_known.size(), 2u);
  EXPECT_FALSE(t.obstacle_known[0]);
  EXPECT_TRUE(t.obstacle_known[1]);
  ASSERT_EQ(t.cameras.size(), 2u);
  EXPECT_EQ(t.cameras[0].width, 160);
  EXPECT_NEAR(t.cameras[0].fov_x, 87 * M_PI / 180, 1e-12);  // a D435's defaults
  EXPECT_EQ(t.cameras[0].noise, 2.0);
  ASSERT_EQ(known_obstacles(t).size(), 1u);
  EXPECT_EQ(known_obstacles(t)[0].name, "box");
  const auto bad = dir.write_text("bad.yaml", R"(tool: {diameter: 120}
starts: {list: [[0, -600, -100]]}
demonstrations: {file: paper_demos.csv}
model: {type: ds2, sigma: 300, C: 16}
sensors:
  - {type: depth_camera, position: [0, 0, 0], look_at: [0, 0, 0]}
)");
  try {
    (void)load_task(bad);
    FAIL() << "a camera looking at itself";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensors[0]"), std::string::npos) << e.what();
  }
}

// Unknown obstacles and no camera: the generator never hears of them, so the run is the one of the task without
// them, step for step; only the record's clearance (the truth) sees them.
TEST(Sensors, AnUnknownObstacleReachesTheGeneratorOnlyThroughTheCamera) {
  Task blind = load_task(kTask);
  blind.obstacle_known.assign(blind.obstacles.size(), false);
  Task empty = blind;
  empty.obstacles.clear();
  empty.obstacle_known.clear();
  const auto model = stable_model(blind);
  const Vector3d start(0, -600, -520);
  const Reproduction a = reproduce_task(blind, *model, start, task_reproduction(blind));
  const Reproduction b = reproduce_task(empty, *model, start, task_reproduction(empty));
  ASSERT_EQ(a.trajectory.x.rows(), b.trajectory.x.rows());
  EXPECT_EQ((a.trajectory.x - b.trajectory.x).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(std::isfinite(a.clearance)) << "the clearance is measured against the true scene";
  EXPECT_FALSE(std::isfinite(b.clearance));
}

// Both obstacles unknown, one overhead camera: from starts along the paper's line every run converges and
// keeps the tool (radius 60 mm) outside the true obstacles, as the run with them declared does.
TEST(Sensors, TheStableModelAvoidsObstaclesItOnlySees) {
  Task declared = load_task(kTask);
  Task seen = declared;
  seen.obstacle_known.assign(seen.obstacles.size(), false);
  seen.cameras = {overhead()};
  const auto model = stable_model(declared);
  const double radius = 0.5 * declared.tool_diameter;
  int converged = 0, clear = 0, runs = 0;
  for (size_t i = 0; i < declared.starts.size(); i += 7) {
    const Vector3d start = declared.starts[i];
    SensedRun report;
    const Reproduction r = reproduce_sensed(seen, *model, start, task_reproduction(seen), 1, &report);
    const Reproduction d = reproduce_task(declared, *model, start, task_reproduction(declared));
    std::cout << "start " << start.transpose() << ": seen " << to_string(r.status) << ", clearance "
              << r.clearance - radius << " mm (" << report.frames << " frames, up to " << report.most_obstacles
              << " obstacles); declared " << to_string(d.status) << ", " << d.clearance - radius << " mm\n";
    ++runs;
    converged += r.status == Status::Converged;
    clear += r.clearance - radius >= 0;
    EXPECT_GT(report.frames, 0);
  }
  EXPECT_EQ(converged, runs);
  EXPECT_EQ(clear, runs);
}

// An unknown ball (radius 30 mm) crossing the path at 40 mm/s, seen by the overhead camera: the tool never
// enters it (judged against where the ball truly is); without avoidance the same motion runs into it.
TEST(Sensors, AnUnknownBallCrossingThePathIsNeverEntered) {
  Task task = load_task(kTask);
  task.obstacles = {{"ball", Sphere{Vector3d(0, -206.6, -383.4), 30}, Vector3d(0, -24, 32)}};
  task.obstacle_known = {false};
  task.cameras = {overhead()};
  const auto model = stable_model(task);
  const double radius = 0.5 * task.tool_diameter;
  const Vector3d start(0, -600, -300);
  ReproductionOptions plain = task.reproduction;
  plain.modulation.enabled = false;
  const Reproduction hit = reproduce_among(*model, start, plain, task.obstacles);
  ASSERT_LT(hit.clearance - radius, 0.0) << "the ball must cross the model's own path";
  SensedRun report;
  const Reproduction r = reproduce_sensed(task, *model, start, task_reproduction(task), 1, &report);
  std::cout << "without avoidance: " << hit.clearance - radius << " mm; seen: " << to_string(r.status) << ", "
            << r.clearance - radius << " mm at " << r.clearance_time << " s (" << report.frames << " frames)\n";
  EXPECT_EQ(r.status, Status::Converged);
  EXPECT_GE(r.clearance - radius, 0.0);
}
