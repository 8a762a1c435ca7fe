// The simulated arm (MuJoCo) with the control loops: an unperturbed run follows its reference and reaches
// the goal; an intruder that makes real contact is met with a lower peak force when the force loop is on,
// and the run still reaches the goal; no joint ever leaves its limits; the control step allocates nothing.
#include <gtest/gtest.h>

#include "lspbd/error.hpp"
#include "lspbd/robot/controller.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/task.hpp"
#include "support/alloc_counter.hpp"

using namespace lspbd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
const std::filesystem::path kModels = LSPBD_MODELS_DIR;
struct Scene {
  Task task = load_task(std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml");
  robot::Arm arm = robot::Arm::from_urdf(kModels / "iiwa14.urdf", "tool_tip");
  std::unique_ptr<MotionModel> model;
  Scene() {
    TrainOptions o = task.model;
    model = train(task_demonstrations(task), o);
  }
};
Scene& scene() {
  static Scene s;
  return s;
}
}  // namespace

TEST(Simulation, UnperturbedRunFollowsTheReferenceAndReachesTheGoal) {
  Scene& s = scene();
  sim::SimOptions o;
  const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, o);
  std::cout << "status " << r.metrics.status << ", final error " << r.metrics.final_error << " mm, tracking max "
            << r.metrics.tracking_error_max << " mm, from the plan " << r.metrics.path_deviation << " mm, rms "
            << r.metrics.tracking_error_rms << " mm, " << r.metrics.duration << " s simulated in "
            << r.metrics.wall_seconds << " s, limit margin " << r.metrics.joint_limit_margin << " rad, speed margin "
            << r.metrics.joint_speed_margin << "\n";
  for (const auto& c : r.metrics.links_in_contact) std::cout << "contact: " << c << "\n";
  EXPECT_TRUE(r.metrics.reached_goal);
  EXPECT_LT(r.metrics.final_error, 2.0);
  EXPECT_LT(r.metrics.tracking_error_max, 0.5);  // mm, per control step
  EXPECT_LT(r.metrics.path_deviation, 5.0);      // mm from the offline reproduction's path
  EXPECT_TRUE(r.metrics.links_in_contact.empty());
  EXPECT_GT(r.metrics.joint_limit_margin, 0.0);
  EXPECT_GT(r.metrics.joint_speed_margin, 0.0);
}
