// The simulated arm with a depth camera: MuJoCo casts each pixel's ray through the arm and the scene, the
// obstacle map drops the arm's own returns, and the controller gets an unknown obstacle only as it is seen.
// Judged by MuJoCo's contacts and each link's clearance from the true ball.
#include <gtest/gtest.h>

#include "lspbd/robot/controller.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/task/sensors.hpp"
#include "lspbd/task/task.hpp"
#include "support/paper_arm.hpp"

using namespace lspbd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

using Scene = test::PaperArmScene;

// The base-frame box (m) as the smallest task-frame box that holds it.
Boundary task_box(const robot::TaskFrame& frame, const Vector3d& lo, const Vector3d& hi) {
  Boundary b;
  b.min.setConstant(INFINITY);
  b.max.setConstant(-INFINITY);
  for (int k = 0; k < 8; ++k) {
    const Vector3d c((k & 1) ? hi(0) : lo(0), (k & 2) ? hi(1) : lo(1), (k & 4) ? hi(2) : lo(2));
    const Vector3d p = frame.to_task(c);
    b.min = b.min.cwiseMin(p), b.max = b.max.cwiseMax(p);
  }
  return b;
}

}  // namespace

TEST(SensedSimulation, AnUnknownObstacleOnlyTheElbowWouldMeetIsNeverTouched) {
  Scene s;
  const robot::TaskFrame frame = sim::task_frame(s.task);
  // A ball of radius 50 mm centred 30 mm above (base z) where the elbow (joint 4's origin) passes mid-run.
  const sim::SimResult free_run = sim::simulate(s.arm, *s.model, s.task, {});
  const test::Origins o = test::origins_at(s.arm, free_run, 0.5);
  const Vector3d ball_base = Vector3d(o.col(3)) + Vector3d(0, 0, 0.03);
  s.task.obstacles.push_back({"shelf", Sphere{frame.to_task(ball_base), 50}});
  s.task.obstacle_known.assign(s.task.obstacles.size(), true);
  s.task.obstacle_known.back() = false;

  const sim::SimResult blind = sim::simulate(s.arm, *s.model, s.task, {});
  std::cout << "not declared, no camera: " << blind.metrics.contacts.size() << " contacts, peak "
            << blind.metrics.peak_contact_force << " N\n";
  ASSERT_FALSE(blind.metrics.contacts.empty()) << "the controller must not know the ball without a camera";

  // One camera 1.2 m from the ball, level with it, on either side or in front, watching the arm's space above
  // the table. An obstacle reaches at most 150 mm behind what is seen of it: over the arm's whole space, the
  // shadow to the region's far side would make a beam of it across where the links pass.
  for (const Vector3d& offset : {Vector3d(0, -1.2, 0.1), Vector3d(0, 1.2, 0.1), Vector3d(1.2, 0, 0.3)}) {
    perception::DepthCamera cam;
    cam.position = frame.to_task(ball_base + offset);
    cam.look_at = frame.to_task(ball_base);
    cam.up = frame.pose.linear().transpose() * Vector3d::UnitZ();
    cam.noise = 2, cam.dropout = 0.02, cam.latency = 0.033, cam.min_range = 200, cam.max_range = 4000;
    s.task.cameras = {cam};
    s.task.camera_watch = {{task_box(frame, Vector3d(-0.4, -1.0, 0.05), Vector3d(1.1, 1.0, 1.3)), 150}};
    sim::SimOptions opt;
    opt.record_perception = true;
    const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, opt);
    std::cout << "camera at the ball + (" << offset.transpose() << ") m: " << r.metrics.status << ", final error "
              << r.metrics.final_error << " mm, " << r.metrics.contacts.size() << " contacts, "
              << r.metrics.camera_frames << " frames, up to " << r.metrics.most_perceived
              << " perceived, longest update " << r.metrics.perception_update_ms_max << " ms; true clearance";
    double smallest = INFINITY;
    for (const auto& [link, c] : r.metrics.link_clearance)
      std::cout << " " << link << " " << c, smallest = std::min(smallest, c);
    std::cout << " mm\n";
    EXPECT_TRUE(r.metrics.contacts.empty());
    EXPECT_TRUE(r.metrics.links_in_contact.empty());
    EXPECT_GT(smallest, 0.0);
    EXPECT_TRUE(r.metrics.reached_goal) << r.metrics.status << ", " << r.metrics.final_error << " mm";
    ASSERT_FALSE(r.perception.empty());
    // The ball is among the perceived boxes (its centre inside one) at the last frame.
    bool held = false;
    for (const Obstacle& ob : r.perception.back().obstacles)
      held = held || signed_distance(ob, frame.to_task(ball_base)) < 0;
    EXPECT_TRUE(held);
  }
}
