// Whole-arm avoidance on the simulated arm: an obstacle that only the arm's links would meet (where the elbow
// passes mid-run, far from the tool's path) is kept clear by the null space of the tip task, with the defaults;
// without link avoidance the same run hits it. Judged by MuJoCo's contacts, not by the controller's own model.
#include <gtest/gtest.h>

#include <algorithm>

#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/robot/controller.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/task/task.hpp"
#include "support/paper_arm.hpp"

using namespace lspbd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

using Scene = test::PaperArmScene;
using test::Origins;

double tool_path_distance(const sim::SimResult& r, const Vector3d& p) {
  const auto& names = r.log.names;
  const auto x = std::find(names.begin(), names.end(), "tool_x") - names.begin();
  double best = INFINITY;
  for (Eigen::Index k = 0; k < r.log.values.rows(); ++k)
    best = std::min(best, (r.log.values.row(k).segment(x, 3).transpose() - p).norm());
  return best;
}

}  // namespace

TEST(LinkAvoidance, AnObstacleOnlyTheElbowWouldMeetIsKeptClear) {
  Scene s;
  // A ball of radius 50 mm centred 30 mm above (base z) where the elbow (joint 4's origin) passes mid-run.
  const robot::TaskFrame frame = sim::task_frame(s.task);
  const Origins mid = test::origins_at(s.arm, sim::simulate(s.arm, *s.model, s.task, {}), 0.5);
  const Vector3d above = frame.to_task(Vector3d(mid.col(3)) + Vector3d(0, 0, 0.03));
  s.task.obstacles.push_back({"shelf", Sphere{above, 50}});

  sim::SimOptions off;
  off.control.avoid_links = false;
  const sim::SimResult hit = sim::simulate(s.arm, *s.model, s.task, off);
  std::cout << "without link avoidance: " << hit.metrics.status << ", " << hit.metrics.contacts.size()
            << " contacts, peak " << hit.metrics.peak_contact_force << " N\n";
  ASSERT_FALSE(hit.metrics.contacts.empty()) << "the scene must put the ball in the elbow's way";
  EXPECT_GT(tool_path_distance(hit, above), 300.0) << "far from the tool's path: only the links meet it";

  const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, {});
  std::cout << "with: " << r.metrics.duration << " s, " << r.metrics.status << ", final error " << r.metrics.final_error
            << " mm, " << r.metrics.contacts.size() << " contacts, slowed " << r.metrics.link_slowed_steps
            << " ms; clearance";
  double smallest = INFINITY;
  for (const auto& [link, c] : r.metrics.link_clearance)
    std::cout << " " << link << " " << c, smallest = std::min(smallest, c);
  std::cout << " mm\n";
  EXPECT_TRUE(r.metrics.contacts.empty());
  EXPECT_TRUE(r.metrics.links_in_contact.empty());
  EXPECT_TRUE(r.metrics.reached_goal) << r.metrics.status << ", " << r.metrics.final_error << " mm";
  EXPECT_LE(r.metrics.final_error, 1.0);
  EXPECT_GT(r.metrics.joint_limit_margin, 0.0);
  EXPECT_GT(smallest, 0.0);  // the controller's capsules clear it too
  ASSERT_EQ(r.metrics.link_clearance.size(), 7u);
}

// More placements about the elbow and the forearm, each from where a joint passes at a share of the free run
// (offsets in the base frame, m): every one reached within 1 mm and never touched. And one the null space
// cannot clear (a ball on the forearm's path, near the wrist, which the self-motion barely moves): the arm
// slows and stops short of it, untouched, and says so.
TEST(LinkAvoidance, PlacementsAboutTheElbowAndWhereTheNullSpaceIsNotEnough) {
  Scene base;
  const robot::TaskFrame frame = sim::task_frame(base.task);
  const sim::SimResult free_run = sim::simulate(base.arm, *base.model, base.task, {});
  struct Case {
    double share;
    int joint;
    Vector3d offset;
    double radius;
    bool clears;
  };
  for (const Case c : {Case{0.7, 3, {0, 0, 0.02}, 60, true}, Case{0.45, 3, {0.03, -0.03, 0.05}, 45, true},
                       Case{0.55, 4, {0, 0, 0.09}, 40, true}, Case{0.5, 4, {0, 0, 0.05}, 50, false}}) {
    Scene s;
    const Origins o = test::origins_at(s.arm, free_run, c.share);
    const Vector3d at = frame.to_task(Vector3d(o.col(c.joint)) + c.offset);
    s.task.obstacles.push_back({"shelf", Sphere{at, c.radius}});
    sim::SimOptions opt;
    opt.t_max = 60;
    const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, opt);
    double smallest = INFINITY;
    for (const auto& [link, cl] : r.metrics.link_clearance) smallest = std::min(smallest, cl);
    std::cout << c.share << " of the run, joint " << c.joint + 1 << ", r " << c.radius << ": " << r.metrics.status
              << ", " << r.metrics.final_error << " mm, slowed " << r.metrics.link_slowed_steps << " ms, smallest "
              << smallest << " mm\n";
    EXPECT_TRUE(r.metrics.links_in_contact.empty()) << c.share;
    EXPECT_GT(smallest, 0.0) << c.share;
    EXPECT_GT(r.metrics.joint_limit_margin, 0.0) << c.share;
    if (c.clears) {
      EXPECT_TRUE(r.metrics.reached_goal) << c.share << ": " << r.metrics.status << ", " << r.metrics.final_error;
      EXPECT_LE(r.metrics.final_error, 1.0) << c.share;
    } else {
      EXPECT_FALSE(r.metrics.reached_goal);
      EXPECT_GT(r.metrics.link_slowed_steps, 1000) << "the stop is reported";
    }
  }
}
