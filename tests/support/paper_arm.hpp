#pragma once
// The simulated arm on the paper task, as the whole-arm tests set it up: the task, the iiwa14 with its tool
// site, the task's own model, and where the arm's joints are at a share of a run.
#include <filesystem>
#include <memory>

#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/robot/arm.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::test {

struct PaperArmScene {
  Task task = load_task(std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml");
  robot::Arm arm = robot::Arm::from_urdf(std::filesystem::path(LSPBD_MODELS_DIR) / "iiwa14.urdf", "tool_tip");
  std::unique_ptr<MotionModel> model;
  PaperArmScene() {
    TrainOptions o = task.model;
    model = train(task_demonstrations(task), o);
  }
};

using Origins = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::kMaxJoints + 1>;

//! Where the joints' origins (base frame, m; the tip last) are at `share` of a run's duration (its log's rows
//! every 10 ms).
inline Origins origins_at(const robot::Arm& arm, const sim::SimResult& run, double share) {
  const auto row = static_cast<Eigen::Index>(share * run.metrics.duration / 0.01);
  const Eigen::VectorXd q = run.log.values.row(row).segment(1, arm.dof()).transpose();
  Origins o;
  arm.joint_origins(q, o);
  return o;
}

}  // namespace lspbd::test
