// `arm ik`'s joints (sim::tool_path_ik) against independent checks: the arm's forward kinematics (KDL) of
// each row puts the tool on the path, the joints keep their limits and their speed, and with a ball where only
// the elbow would pass every link's capsule stays clear of it, measured by sampling each segment against the
// obstacle's signed distance (not the IK's own golden-section search).
#include <gtest/gtest.h>

#include "lspbd/io/demonstrations.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/sim/tool_path_ik.hpp"
#include "lspbd/task/task.hpp"

using namespace lspbd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
using Origins = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::kMaxJoints + 1>;

struct PathScene {
  Task task = load_task(std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml");
  robot::Arm arm = robot::Arm::from_urdf(std::filesystem::path(LSPBD_MODELS_DIR) / "iiwa14.urdf", "tool_tip");
  robot::TaskFrame frame = sim::task_frame(task);
  Trajectory path;
  PathScene() {
    TrainOptions o = task.model;
    const Demonstrations demos = task_demonstrations(task);
    const std::unique_ptr<MotionModel> model = train(demos, o);
    path = reproduce(*model, demos.demos.front().x.row(0).transpose()).trajectory;
  }
};

// The smallest clearance of link j's capsule (radius m) from a task-frame obstacle, at q: 400 points along it.
double sampled_clearance(const PathScene& s, const VectorXd& q, int j, const Obstacle& task_obstacle, double radius) {
  Origins o;
  s.arm.joint_origins(q, o);
  const Obstacle b = s.frame.to_base(task_obstacle);
  double best = INFINITY;
  for (int k = 0; k <= 400; ++k)
    best = std::min(best, signed_distance(b, Vector3d(o.col(j) + (o.col(j + 1) - o.col(j)) * (k / 400.0))) - radius);
  return best;
}
}  // namespace

TEST(ToolPathIk, JointsPutTheToolOnThePathWithinTheLimits) {
  const PathScene s;
  const sim::ToolPathIk r = sim::tool_path_ik(s.arm, s.path.x, s.frame, {}, s.path.t);
  ASSERT_EQ(r.q.rows(), s.path.x.rows());
  double worst = 0, worst_speed = 0;
  for (Eigen::Index i = 0; i < r.q.rows(); ++i) {
    const VectorXd q = r.q.row(i).transpose();
    const Eigen::Isometry3d tip = s.arm.forward(q);
    worst = std::max(worst, (tip.translation() - s.frame.to_base(s.path.x.row(i).transpose())).norm());
    EXPECT_TRUE(r.reachable[static_cast<size_t>(i)]) << "row " << i;
    EXPECT_TRUE(((q - s.arm.limits().lower).array() > 0).all() && ((s.arm.limits().upper - q).array() > 0).all());
    // Pointing down: the tool's z axis along the base's -z.
    EXPECT_GT(-tip.linear().col(2).z(), 1 - 1e-6) << "row " << i;
    if (i > 0) {
      const double dt = s.path.t(i) - s.path.t(i - 1);
      worst_speed = std::max(worst_speed, ((r.q.row(i) - r.q.row(i - 1)).transpose().cwiseAbs().array() /
                                           (dt * s.arm.limits().velocity.array()))
                                              .maxCoeff());
    }
  }
  std::cout << r.q.rows() << " samples: tool within " << 1000 * worst << " mm of the path, largest joint speed "
            << 100 * worst_speed << "% of its limit\n";
  EXPECT_LT(worst, 1e-6);  // m: the reach (1e-7 m), KDL's forward kinematics against the IK's
  EXPECT_LE(worst_speed, 0.95);
  for (const auto& [link, c] : r.link_clearance_min) EXPECT_TRUE(std::isinf(c)) << link << ": no obstacles";
}

TEST(ToolPathIk, ABallOnlyTheElbowWouldMeetIsKeptClear) {
  PathScene s;
  const sim::ToolPathIk free = sim::tool_path_ik(s.arm, s.path.x, s.frame, {}, s.path.t);
  // A ball of radius 50 mm centred 30 mm above (base z) where the elbow (joint 4's origin) is mid-path.
  Origins mid;
  s.arm.joint_origins(free.q.row(free.q.rows() / 2).transpose(), mid);
  const Obstacle ball{"shelf", Sphere{s.frame.to_task(Vector3d(mid.col(3)) + Vector3d(0, 0, 0.03)), 50}};
  const double radius = robot::LinkAvoidanceParams{}.radius;
  sim::ToolPathIkOptions off;
  off.avoid_links = false;
  const sim::ToolPathIk hit = sim::tool_path_ik(s.arm, s.path.x, s.frame, {ball}, s.path.t, std::nullopt, off);
  double hit_min = INFINITY;
  for (Eigen::Index i = 0; i < hit.q.rows(); ++i)
    for (int j = 0; j < 7; ++j)
      hit_min = std::min(hit_min, sampled_clearance(s, hit.q.row(i).transpose(), j, ball, radius));
  ASSERT_LT(hit_min, 0.0) << "the ball must be in a link's way without the avoidance";

  const sim::ToolPathIk r = sim::tool_path_ik(s.arm, s.path.x, s.frame, {ball}, s.path.t);
  std::vector<double> per_link(7, INFINITY);
  int reached = 0;
  for (Eigen::Index i = 0; i < r.q.rows(); ++i) {
    reached += r.reachable[static_cast<size_t>(i)];
    for (int j = 0; j < 7; ++j)
      per_link[static_cast<size_t>(j)] =
          std::min(per_link[static_cast<size_t>(j)], sampled_clearance(s, r.q.row(i).transpose(), j, ball, radius));
  }
  std::cout << "without avoidance the links enter the ball by " << -1000 * hit_min << " mm; with it, " << reached
            << " of " << r.q.rows() << " samples reached, slowed " << r.slowed_steps << " steps, clearance (mm):";
  for (int j = 0; j < 7; ++j) {
    std::cout << " " << r.link_clearance_min[static_cast<size_t>(j)].first << " "
              << 1000 * per_link[static_cast<size_t>(j)];
    EXPECT_GT(per_link[static_cast<size_t>(j)], 0.0) << "link " << j + 1;
    // The reported smallest clearance (task units, mm here) is the sampled one, to the sampling's 1 mm.
    EXPECT_NEAR(r.link_clearance_min[static_cast<size_t>(j)].second, 1000 * per_link[static_cast<size_t>(j)], 1.0);
  }
  std::cout << "\n";
  EXPECT_EQ(reached, r.q.rows());
}
