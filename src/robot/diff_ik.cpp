#include "lspbd/robot/diff_ik.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd::robot {
using detail::cat;

DiffIk::DiffIk(const Arm& arm, const DiffIkParams& p, const Eigen::Ref<const Eigen::VectorXd>& preferred)
    : arm_(arm), params_(p), J_(6, arm.dof()) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(p.position_gain) || !positive(p.orientation_gain) || !(p.damping >= 0) ||
      !positive(p.manipulability_floor) || !(p.posture_gain >= 0) || !(p.limit_gain >= 0) || !(p.limit_margin >= 0) ||
      !(p.speed_share > 0 && p.speed_share <= 1) || !(p.max_lag > 0))
    throw InvalidArgument(
        "diff IK: gains and the manipulability floor must be > 0, damping, margins >= 0, speed share in (0, 1]");
  if (preferred.size() != arm.dof())
    throw InvalidArgument(
        cat("diff IK: the preferred posture has ", preferred.size(), " values for ", arm.dof(), " joints"));
  if (!arm.within_limits(preferred))
    throw InvalidArgument("diff IK: the preferred posture is outside the joint limits");
  preferred_ = preferred;
}

const Eigen::Isometry3d& DiffIk::measure(const Eigen::Ref<const Eigen::VectorXd>& q_meas) noexcept {
  arm_.forward(q_meas, tip_);
  arm_.jacobian(q_meas, J_);
  return tip_;
}

DiffIkEvents DiffIk::step_measured(const Eigen::Vector3d& x_ref, const Eigen::Vector3d& v_ref,
                                   const Eigen::Matrix3d& R_ref, double dt,
                                   const Eigen::Ref<const Eigen::VectorXd>& q_meas, Eigen::Ref<Eigen::VectorXd> q,
                                   Eigen::Ref<Eigen::VectorXd> qdot) noexcept {
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using NMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;
  using NxSix = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxJoints, 6>;
  const Eigen::Index n = q.size();
  const JointLimits& lim = arm_.limits();
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = v_ref + params_.position_gain * (x_ref - tip_.translation());
  e.tail<3>() = params_.orientation_gain * orientation_error(R_ref, tip_.linear());
  // Damped least squares with the damping rising as the arm nears a singularity (Nakamura & Hanafusa).
  // Small products: coefficient-wise (lazyProduct), never Eigen's GEMM, whose blocking space is on the heap.
  Mat6 A = J_.lazyProduct(J_.transpose());
  const double w = std::sqrt(std::max(0.0, A.determinant()));
  const double ratio = w / params_.manipulability_floor;
  const double lambda2 = ratio < 1 ? params_.damping * params_.damping * (1 - ratio * ratio) : 0.0;
  A.diagonal().array() += lambda2 + 1e-12;
  const Eigen::LLT<Mat6> llt(A);
  const Mat6 Ainv = llt.solve(Mat6::Identity());
  NxSix Jpinv = J_.transpose().lazyProduct(Ainv);
  JointVector v = Jpinv.lazyProduct(e);
  // Null space: toward the preferred posture, and away from the limits (a cubic push, strong near them).
  JointVector v0(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double mid = 0.5 * (lim.lower(j) + lim.upper(j)), half = 0.5 * (lim.upper(j) - lim.lower(j));
    const double d = (q(j) - mid) / half;
    v0(j) = params_.posture_gain * (preferred_(j) - q(j)) - params_.limit_gain * half * d * d * d;
  }
  NMat N = -Jpinv.lazyProduct(J_);
  N.diagonal().array() += 1.0;
  v += N.lazyProduct(v0);
  // Joint speed limits: scale the whole velocity (keeps the direction of motion).
  DiffIkEvents ev;
  double scale = 1;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double vmax = params_.speed_share * lim.velocity(j);
    if (std::abs(v(j)) > vmax) scale = std::min(scale, vmax / std::abs(v(j)));
  }
  if (scale < 1) {
    v *= scale;
    ev.speed_clamped = true;
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const double lo = lim.lower(j) + params_.limit_margin, hi = lim.upper(j) - params_.limit_margin;
    double next = q(j) + v(j) * dt;
    next = std::min(std::max(next, q_meas(j) - params_.max_lag), q_meas(j) + params_.max_lag);
    const double step_max = params_.speed_share * lim.velocity(j) * dt;  // the lag clamp must not outrun either
    next = std::min(std::max(next, q(j) - step_max), q(j) + step_max);
    if (next > hi || next < lo) {
      next = std::min(std::max(next, lo), hi);
      ev.limit_clamped = true;
      ev.limit_joints |= 1u << j;
    }
    qdot(j) = (next - q(j)) / dt;
    q(j) = next;
  }
  return ev;
}

}  // namespace lspbd::robot
