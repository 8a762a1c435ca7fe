#include "lspbd/robot/controller.hpp"

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd::robot {
using detail::cat;

ArmController::ArmController(const Arm& arm, const MotionModel& model, const ReproductionOptions& options,
                             const TaskFrame& frame, const ControllerParams& params,
                             const Eigen::Ref<const Eigen::VectorXd>& preferred, const Eigen::Matrix3d& R_tool)
    : gen_(model, options),
      ik_(arm, params.ik, preferred),
      admittance_(params.admittance),
      frame_(frame),
      params_(params),
      R_tool_(R_tool),
      dt_(gen_.options().dt),
      q_ref_(Eigen::VectorXd::Zero(arm.dof())),
      qdot_ref_(Eigen::VectorXd::Zero(arm.dof())) {
  in_.measured_position = Eigen::VectorXd::Zero(model.dim());
  out_ = gen_.make_output();
  if (model.dim() != 3)
    throw InvalidArgument(cat("arm controller: the motion model has ", model.dim(), " dimensions, not 3"));
  if (model.type() == ModelType::PositionRecursion)
    throw InvalidArgument("arm controller: the position recursion steps at its training period; use a DS (ds1, ds2)");
  if (!(frame.unit > 0)) throw InvalidArgument("arm controller: the task unit must be > 0 m");
}

void ArmController::reset(const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != ik_.arm().dof())
    throw InvalidArgument(cat("arm controller: ", q.size(), " joints for ", ik_.arm().dof()));
  q_ref_ = q;
  qdot_ref_.setZero();
  admittance_.reset();
  x_meas_ = x_ref_ = ik_.measure(q).translation();
  gen_.reset(frame_.to_task(x_meas_));
  out_ = gen_.make_output();
}

void ArmController::set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal_task) {
  if (goal_task.size() != 3) throw InvalidArgument(cat("arm controller: a goal of ", goal_task.size(), " entries, not 3"));
  in_.goal = goal_task;
}

void ArmController::set_obstacles(std::vector<Obstacle> obstacles) { in_.obstacles = std::move(obstacles); }

ControlStep ArmController::step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Vector3d& F) noexcept {
  ControlStep out;
  x_meas_ = ik_.measure(q).translation();  // the IK step below reuses this pose and its Jacobian
  // Force loop: the correction x_c yields along an excessive external force and decays without one.
  if (params_.force_loop) {
    out.force_active = F.norm() > params_.admittance.threshold;
    admittance_.step(F, dt_);
  }
  // The DS carries on from where the arm is, less the deliberate correction (else it would add up).
  in_.measured_position = frame_.to_task(x_meas_ - admittance_.offset());
  out.status = gen_.step(in_, out_);
  const Eigen::Vector3d x_task = out_.position, v_task = out_.velocity;
  x_ref_ = frame_.to_base(x_task) + admittance_.offset();
  const Eigen::Vector3d v_ref = frame_.pose.linear() * (frame_.unit * v_task) + admittance_.velocity();
  out.events = ik_.step_measured(x_ref_, v_ref, R_tool_, dt_, q, q_ref_, qdot_ref_);
  return out;
}

}  // namespace lspbd::robot
