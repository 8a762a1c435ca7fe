#include "lspbd/robot/controller.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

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
  const int n = arm.dof();
  if (params.contact.observer) observer_.emplace(arm, params.contact.estimator, dt_);
  const ContactParams& c = params.contact;
  if (c.max_acceleration.size() == 0)
    max_acc_ = JointVector::Constant(n, 30.0);
  else if (c.max_acceleration.size() == n && (c.max_acceleration.array() > 0).all() && c.max_acceleration.allFinite())
    max_acc_ = c.max_acceleration;
  else
    throw InvalidArgument(cat("arm controller: max_acceleration needs ", n, " values > 0"));
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(c.reflex_speed) || !(c.reflex_time >= 0) || !positive(c.compliance_damping) || !(c.resume_after >= 0))
    throw InvalidArgument(
        "arm controller: reflex speed and compliance damping must be > 0, reflex time and resume_after >= 0");
  if (!positive(c.return_speed) || !positive(c.return_acceleration) || !positive(c.return_tolerance) ||
      !(c.return_memory >= 0))
    throw InvalidArgument(
        "arm controller: the return's speed, acceleration and tolerance must be > 0, its memory >= 0");
  if (c.repeat_limit < 0 || !(c.repeat_window >= 0) || !(c.repeat_backoff >= 0) || !std::isfinite(c.repeat_window) ||
      !std::isfinite(c.repeat_backoff))
    throw InvalidArgument(
        cat("arm controller: repeat_limit, repeat_window and repeat_backoff must be finite and >= 0, got ",
            c.repeat_limit, ", ", c.repeat_window, " and ", c.repeat_backoff));
  // A model without a convergence guarantee may not reach the goal from where a reaction left the arm (the
  // paper's ds2 off its demonstrations' plane has no restoring velocity): it goes back to the path first.
  return_to_path_ = c.resume == ResumeFrom::Return || (c.resume == ResumeFrom::Auto && !(model.guaranteed_rate() > 0));
  reflex_dir_ = JointVector::Zero(n);
  qd_meas_ = JointVector::Zero(n);
  in_.measured_position = Eigen::VectorXd::Zero(model.dim());
  out_ = gen_.make_output();
  if (model.dim() != 3)
    throw InvalidArgument(cat("arm controller: the motion model has ", model.dim(), " dimensions, not 3"));
  if (model.type() == ModelType::PositionRecursion)
    throw InvalidArgument("arm controller: the position recursion steps at its training period; use a DS (ds1, ds2)");
  if (!(frame.unit > 0)) throw InvalidArgument("arm controller: the task unit must be > 0 m");
  links_on_ = params.avoid_links && options.modulation.enabled;
  if (links_on_) set_link_obstacles(options.obstacles);
}

Obstacle TaskFrame::to_base(const Obstacle& o) const {
  Obstacle b = o;
  const Eigen::Matrix3d R = pose.linear();
  b.velocity = R * (unit * o.velocity);
  std::visit(
      [&](auto& shape) {
        using S = std::decay_t<decltype(shape)>;
        shape.center = to_base(shape.center);
        if constexpr (std::is_same_v<S, Sphere>) shape.radius *= unit;
        if constexpr (std::is_same_v<S, Cylinder>)
          shape.axis = R * shape.axis, shape.radius *= unit, shape.height *= unit;
        if constexpr (std::is_same_v<S, Cuboid>) shape.rotation = R * shape.rotation, shape.size *= unit;
      },
      b.shape);
  return b;
}

void ArmController::set_link_obstacles(const std::vector<Obstacle>& task_obstacles) {
  std::vector<Obstacle> base;
  base.reserve(task_obstacles.size());
  for (const Obstacle& o : task_obstacles) base.push_back(frame_.to_base(o));
  ik_.set_obstacles(std::move(base), params_.links);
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

void ArmController::reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd) {
  reset(q);
  if (qd.size() != q.size())
    throw InvalidArgument(cat("arm controller: ", qd.size(), " joint velocities for ", q.size()));
  if (observer_) observer_->reset(q, qd);
  reacting_ = tool_contact_ = returning_ = have_return_ = false;
  pending_t_ = since_return_ = -1;
  clock_ = 0;
  reaction_count_ = 0;
}

const char* to_string(OnContact c) noexcept {
  switch (c) {
    case OnContact::Ignore:
      return "ignore";
    case OnContact::Stop:
      return "stop";
    case OnContact::Reflex:
      return "reflex";
    case OnContact::Compliant:
      return "compliant";
  }
  return "?";
}

OnContact on_contact_from_string(const std::string& name, const std::string& where) {
  for (OnContact c : {OnContact::Ignore, OnContact::Stop, OnContact::Reflex, OnContact::Compliant})
    if (name == to_string(c)) return c;
  throw InvalidArgument(
      cat(where, ": '", name, "' is not a contact reaction; expected stop, reflex, compliant or ignore"));
}

const char* to_string(ResumeFrom r) noexcept {
  switch (r) {
    case ResumeFrom::Auto:
      return "auto";
    case ResumeFrom::Here:
      return "here";
    case ResumeFrom::Return:
      return "return";
    case ResumeFrom::Never:
      return "never";
  }
  return "?";
}

ResumeFrom resume_from_string(const std::string& name, const std::string& where) {
  for (ResumeFrom r : {ResumeFrom::Auto, ResumeFrom::Here, ResumeFrom::Return, ResumeFrom::Never})
    if (name == to_string(r)) return r;
  throw InvalidArgument(cat(
      where, ": '", name, "' is not where a motion carries on after a contact; expected auto, here, return or never"));
}

void ArmController::set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal_task) {
  if (goal_task.size() != 3)
    throw InvalidArgument(cat("arm controller: a goal of ", goal_task.size(), " entries, not 3"));
  in_.goal = goal_task;
}

void ArmController::set_obstacles(std::vector<Obstacle> obstacles) {
  if (links_on_) set_link_obstacles(obstacles);
  in_.obstacles = std::move(obstacles);
}

ControlStep ArmController::step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                const Eigen::Ref<const Eigen::VectorXd>& tau, const Eigen::Vector3d& F) noexcept {
  if (!observer_) return step(q, F);
  observer_->update(q, qd, tau);
  clock_ += dt_;
  ControlStep out;
  out.contact = observer_->in_contact();
  // A contact the wrist sensor sees is at the tool: the force loop answers it (the observer sees it too).
  // The wrist sensor's reading trails the joint torques by a period: a detection waits confirm_time for it.
  // The wrist reads a force too when the arm is held elsewhere (the tool's inertia, a clamped link): the contact
  // is the tool's only when that force explains the external torques the observer measures (r along J^T F), else
  // the observer's own reaction answers it.
  bool at_tool = params_.force_loop && F.norm() > params_.admittance.threshold;
  if (at_tool && out.contact) {
    // The force at the tip, the flange or between (where on the tool it acts is unknown).
    const Eigen::Index n = q.size();
    const Eigen::Vector3d tip = ik_.measure(q).translation();
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints + 1> o;
    ik_.arm().joint_origins(q, o);
    const JointVector& r = observer_->residual();
    bool explained = false;
    PointJacobian J;
    for (const double s : {0.0, 0.5, 1.0}) {
      ik_.arm().point_jacobian(q, static_cast<int>(n) - 1, Eigen::Vector3d(tip + s * (o.col(n - 1) - tip)), J);
      // By direction: the observer's residual is a first-order filter of the external torque, so at a
      // contact's onset it has the wrist's pattern at a fraction of its size. The last joint is left out: a
      // force on the tool's side turns it about the tool's own axis, which no point on that axis explains.
      const JointVector e = J.transpose().lazyProduct(F);
      const auto rh = r.head(n - 1), eh = e.head(n - 1);
      explained = explained || rh.dot(eh) >= 0.9 * rh.norm() * eh.norm();
    }
    at_tool = explained;
  }
  const OnContact how = params_.contact.on_contact;
  if (!out.contact) {
    pending_t_ = -1, tool_contact_ = false;
  } else if (!reacting_) {
    if (pending_t_ < 0)
      pending_t_ = 0;
    else
      pending_t_ += dt_;
    tool_contact_ = tool_contact_ || at_tool;
  }
  if (!reacting_ && out.contact && !tool_contact_ && pending_t_ >= params_.contact.confirm_time - 1e-12 &&
      how != OnContact::Ignore) {
    reacting_ = true;
    react_t_ = quiet_t_ = 0;
    // The repeats: how many reactions began within the window, this one included.
    const ContactParams& cp = params_.contact;
    reaction_starts_[static_cast<size_t>(reaction_count_++ % static_cast<int>(reaction_starts_.size()))] = clock_;
    int recent = 0;
    for (int i = 0; i < std::min<int>(reaction_count_, static_cast<int>(reaction_starts_.size())); ++i)
      recent += clock_ - reaction_starts_[static_cast<size_t>(i)] <= cp.repeat_window;
    resume_wait_ = cp.resume_after + (cp.repeat_limit > 0 && recent >= cp.repeat_limit ? cp.repeat_backoff : 0.0);
    // The point to go back to: where the arm was at the episode's first detection (a contact during the
    // return keeps it: the arm left the path there).
    if (return_to_path_ && !have_return_) x_return_ = ik_.measure(q).translation(), have_return_ = true;
    returning_ = false;
    since_return_ = -1;
    // From the arm as it is: a reference that leads a blocked arm would keep pressing.
    q_ref_ = q;
    qdot_ref_ = qd;
    const JointVector& r = observer_->residual();
    const double rmax = r.cwiseAbs().maxCoeff();
    reflex_dir_ = rmax > 0 ? JointVector(r / rmax) : JointVector::Zero(r.size());
  }
  if (reacting_) {
    x_meas_ = ik_.measure(q).translation();
    qd_meas_ = qd;
    return react(q, out);
  }
  if (returning_) return go_back(q, out);
  // The point stays the one to go back to for return_memory after a return (see ContactParams).
  if (since_return_ >= 0 && (since_return_ += dt_) >= params_.contact.return_memory)
    have_return_ = false, since_return_ = -1;
  const ControlStep nominal = step(q, F);
  out.status = nominal.status;
  out.events = nominal.events;
  out.force_active = nominal.force_active;
  return out;
}

ControlStep ArmController::react(const Eigen::Ref<const Eigen::VectorXd>& q, ControlStep out) noexcept {
  const ContactParams& c = params_.contact;
  const JointLimits& lim = ik_.arm().limits();
  const Eigen::Index n = q.size();
  const JointVector& r = observer_->residual();
  react_t_ += dt_;
  out.reacting = true;
  out.status = Status::Running;
  // The joint velocity the reaction asks for.
  JointVector target = JointVector::Zero(n);
  if (c.on_contact == OnContact::Reflex && react_t_ < c.reflex_time) {
    target = c.reflex_speed * reflex_dir_;
  } else if (c.on_contact == OnContact::Compliant && observer_->in_contact()) {
    // Joint-space admittance on the external torque: qdot_j = (|r_j| - r_off,j) sign(r_j) / D. It needs no
    // isolation: for a force F at any point c of the arm, r = J_c^T F, so the point moves at J_c qdot, whose
    // component along F is F^T J_c J_c^T F / D >= 0 (less the deadband): it gives way whatever link is touched.
    for (Eigen::Index j = 0; j < n; ++j) {
      const double a = std::abs(r(j)), off = observer_->threshold_off()(j);
      target(j) = a > off ? std::copysign(a - off, r(j)) / c.compliance_damping : 0.0;
    }
  }
  // Stop and reflex yield first: a joint that the contact drives (its external torque and its motion agree)
  // follows the arm, as compliant does, instead of being braked against the contact; it brakes once the
  // contact no longer drives it. (Braked, a pushed joint pressed back: stop's peak was above the run without
  // any reaction.)
  const bool may_yield = c.on_contact != OnContact::Compliant && observer_->in_contact();
  auto yielding = [&](Eigen::Index j) { return may_yield && r(j) * qd_meas_(j) > 0; };
  // Limits: acceleration, then speed (scaled, direction kept), then position (held inside the margin).
  JointVector qdot = qdot_ref_;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (yielding(j)) {
      qdot(j) = qd_meas_(j);
      continue;
    }
    const double dv = target(j) - qdot(j), dv_max = max_acc_(j) * dt_;
    if (std::abs(dv) > dv_max) out.accel_clamped = true;
    qdot(j) += std::clamp(dv, -dv_max, dv_max);
  }
  double scale = 1;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double vmax = params_.ik.speed_share * lim.velocity(j);
    if (std::abs(qdot(j)) > vmax) scale = std::min(scale, vmax / std::abs(qdot(j)));
  }
  if (scale < 1) qdot *= scale, out.events.speed_clamped = true;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double lo = lim.lower(j) + params_.ik.limit_margin, hi = lim.upper(j) - params_.ik.limit_margin;
    // Compliant: from the arm as it is, so the position loop does not hold it against the contact (only its
    // damping acts, toward qdot); stop and reflex: from the reference, which they hold.
    const bool follow = c.on_contact == OnContact::Compliant || yielding(j);
    const double base = follow ? q(j) : q_ref_(j);
    double next = base + qdot(j) * dt_;
    next = std::clamp(next, q(j) - params_.ik.max_lag, q(j) + params_.ik.max_lag);
    if (next > hi || next < lo) {
      next = std::clamp(next, lo, hi);
      out.events.limit_clamped = true;
      out.events.limit_joints |= 1u << j;
    }
    qdot_ref_(j) = (next - base) / dt_;
    q_ref_(j) = next;
  }
  x_ref_ = x_meas_;
  // Resume: the contact gone and the arm at rest for resume_after; the DS carries on from where it is.
  const bool at_rest = qdot_ref_.cwiseAbs().maxCoeff() < 1e-3;
  quiet_t_ = (!observer_->in_contact() && at_rest) ? quiet_t_ + dt_ : 0.0;
  if (quiet_t_ >= resume_wait_ && c.resume == ResumeFrom::Never) {
    out.status = Status::Stalled;  // held where the reaction left it: the motion ends here
  } else if (quiet_t_ >= resume_wait_) {
    reacting_ = false;
    admittance_.reset();
    qdot_ref_.setZero();
    // No reset (it allocates and may throw): the generator steps from the measured position every cycle,
    // so the DS carries on from where the arm is (or, returning, from where it was); its clock stood still.
    if (have_return_) returning_ = true, p_ret_ = x_meas_, v_ret_.setZero();
  }
  return out;
}

ControlStep ArmController::go_back(const Eigen::Ref<const Eigen::VectorXd>& q, ControlStep out) noexcept {
  const ContactParams& c = params_.contact;
  out.returning = true;
  out.status = Status::Running;
  x_meas_ = ik_.measure(q).translation();
  // A reference that moves in a straight line to the point at most return_speed, accelerating and braking at
  // return_acceleration (the braking distance v^2 / 2a), tracked by the same differential IK as the motion.
  const Eigen::Vector3d d = x_return_ - p_ret_;
  const double dist = d.norm(), a = c.return_acceleration;
  const double speed = std::min(c.return_speed, std::sqrt(2 * a * dist));
  Eigen::Vector3d v = dist > 0 ? Eigen::Vector3d(d * (speed / dist)) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d dv = v - v_ret_;
  if (dv.norm() > a * dt_) v = v_ret_ + dv * (a * dt_ / dv.norm());
  if (dist <= v.norm() * dt_ || dist < 1e-9) {
    p_ret_ = x_return_, v_ret_.setZero();
  } else {
    p_ret_ += v * dt_, v_ret_ = v;
  }
  x_ref_ = p_ret_;
  out.events = ik_.step_measured(p_ret_, v_ret_, R_tool_, dt_, q, q_ref_, qdot_ref_);
  // Back: the DS carries on from the next cycle, from the point where the contact was detected.
  if (p_ret_ == x_return_ && (x_meas_ - x_return_).norm() < c.return_tolerance) {
    returning_ = false;
    since_return_ = 0;
    qdot_ref_.setZero();
  }
  return out;
}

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
