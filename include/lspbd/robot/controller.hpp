#pragma once
// One control step of the paper's system (Fig. 1), at 1 kHz: the force loop corrects the desired
// position, the MotionGenerator gives the next Cartesian reference from where the arm actually is, and
// the differential IK turns it into joint references within the joint and speed limits.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "lspbd/motion/motion_model.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/robot/admittance.hpp"
#include "lspbd/robot/diff_ik.hpp"

namespace lspbd::robot {

//! Where the task frame {x', y', z'} (the goal frame, in task units) sits in the arm's base frame.
struct TaskFrame {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  //!< X_BG with its translation in metres
  double unit = 0.001;                                     //!< metres per task unit (task files are in mm)

  [[nodiscard]] Eigen::Vector3d to_base(const Eigen::Vector3d& p_task) const noexcept { return pose * (unit * p_task); }
  [[nodiscard]] Eigen::Vector3d to_task(const Eigen::Vector3d& p_base) const noexcept {
    return pose.inverse() * p_base / unit;
  }
};

struct ControllerParams {
  DiffIkParams ik{};
  AdmittanceParams admittance{};
  bool force_loop = true;
};

//! What happened in one step.
struct ControlStep {
  Status status = Status::Running;  //!< the reproduction's
  DiffIkEvents events{};
  bool force_active = false;  //!< the external force exceeded the threshold
};

class ArmController {
 public:
  //! `model` must outlive the controller (the generator keeps a reference). `options` are the
  //! reproduction's in task units; its dt is the control period. `tool_orientation`: the locked orientation
  //! of the tip in the base frame. Throws InvalidArgument on sizes (a 3-D model is needed).
  ArmController(const Arm& arm, const MotionModel& model, const ReproductionOptions& options, const TaskFrame& frame,
                const ControllerParams& params, const Eigen::Ref<const Eigen::VectorXd>& preferred_posture,
                const Eigen::Matrix3d& tool_orientation);

  //! Starts from the measured joints q (the reproduction starts where the tip is).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q);
  //! The goal (task frame, 3 entries) from the next step on; the motion carries on toward it.
  void set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal_task);
  //! The obstacles (task frame) the generator reports the reference's clearance to, from the next step on.
  void set_obstacles(std::vector<Obstacle> obstacles);

  //! One period: measured joints q, measured external force at the wrist F (N, base frame). Updates the
  //! joint references. Allocates nothing, throws nothing.
  ControlStep step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Vector3d& F) noexcept;

  [[nodiscard]] const Eigen::VectorXd& q_ref() const noexcept { return q_ref_; }
  [[nodiscard]] const Eigen::VectorXd& qdot_ref() const noexcept { return qdot_ref_; }
  [[nodiscard]] const Eigen::Vector3d& reference() const noexcept { return x_ref_; }  //!< base frame, m (incl. x_c)
  [[nodiscard]] const Eigen::Vector3d& measured() const noexcept { return x_meas_; }  //!< base frame, m
  [[nodiscard]] const Admittance& admittance() const noexcept { return admittance_; }
  [[nodiscard]] const MotionGenerator& generator() const noexcept { return gen_; }
  //! The generator's output of the last step (reference, status, clearance to the obstacles).
  [[nodiscard]] const GeneratorOutput& generator_output() const noexcept { return out_; }
  [[nodiscard]] const TaskFrame& frame() const noexcept { return frame_; }
  [[nodiscard]] double dt() const noexcept { return dt_; }

 private:
  MotionGenerator gen_;
  DiffIk ik_;
  Admittance admittance_;
  TaskFrame frame_;
  ControllerParams params_;
  Eigen::Matrix3d R_tool_;
  double dt_;
  Eigen::VectorXd q_ref_, qdot_ref_;
  Eigen::Vector3d x_ref_ = Eigen::Vector3d::Zero(), x_meas_ = Eigen::Vector3d::Zero();
  GeneratorInput in_;  // this cycle's measured position (less the force loop's correction), goal, obstacles
  GeneratorOutput out_;
};

}  // namespace lspbd::robot
