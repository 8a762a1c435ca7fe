#include "lspbd/robot/observer.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd::robot {
using detail::cat;

Eigen::VectorXd default_threshold_on(int dof) {
  Eigen::VectorXd on = Eigen::VectorXd::Constant(dof, 5.0);
  if (dof == 7) on << 6, 6, 3, 3, 1.5, 1.0, 0.6;
  return on;
}

namespace {
JointVector per_joint(const Eigen::VectorXd& v, int n, double fallback, const char* what) {
  if (v.size() == 0) return JointVector::Constant(n, fallback);
  if (v.size() != n || !v.allFinite() || (v.array() < 0).any())
    throw InvalidArgument(cat("observer: ", what, " needs ", n, " values >= 0, got ", v.size()));
  return v;
}
}  // namespace

MomentumObserver::MomentumObserver(const Arm& arm, const ObserverParams& p, double dt) : arm_(arm), p_(p), dt_(dt) {
  const int n = arm.dof();
  if (!(std::isfinite(dt) && dt > 0) || !(std::isfinite(p.gain) && p.gain > 0 && p.gain * dt < 1))
    throw InvalidArgument(cat("observer: the gain must be in (0, 1/dt) = (0, ", 1 / dt, ") 1/s, got ", p.gain));
  armature_ = per_joint(p.armature, n, 0, "armature");
  viscous_ = per_joint(p.viscous, n, 0, "viscous friction");
  on_ = p.threshold_on.size() ? per_joint(p.threshold_on, n, 0, "threshold_on") : JointVector(default_threshold_on(n));
  off_ = p.threshold_off.size() ? per_joint(p.threshold_off, n, 0, "threshold_off") : JointVector(0.5 * on_);
  if ((off_.array() > on_.array()).any()) throw InvalidArgument("observer: threshold_off must not exceed threshold_on");
  M_.setZero(n, n);
  M_prev_.setZero(n, n);
  h_.setZero(n);
  p0_.setZero(n);
  integral_.setZero(n);
  r_.setZero(n);
  drive_prev_.setZero(n);
}

void MomentumObserver::reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  arm_.dynamics(q, qd, M_, h_);
  M_.diagonal() += armature_;
  p0_.noalias() = M_.lazyProduct(qd);
  integral_.setZero();
  r_.setZero();
  drive_prev_ = -h_;
  M_prev_ = M_;
  started_ = true;
  contact_ = false;
  joint_ = -1;
}

void MomentumObserver::update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                              const Eigen::Ref<const Eigen::VectorXd>& tau) noexcept {
  if (!started_) {
    reset(q, qd);
    return;
  }
  arm_.dynamics(q, qd, M_, h_);
  M_.diagonal() += armature_;
  // p_k+1 - p_k = dt (tau - D qd - C qd - g)_k + (M_k+1 - M_k) qd_k+1: the step's own C^T qd term
  // (dM/dt = C + C^T), exact for a semi-implicit Euler integrator such as MuJoCo's.
  JointVector dM_qd = (M_ - M_prev_).lazyProduct(qd);
  integral_ += dt_ * (tau - viscous_.cwiseProduct(qd) + drive_prev_ + r_) + dM_qd;
  JointVector p = M_.lazyProduct(qd);
  r_ = p_.gain * (p - p0_ - integral_);
  drive_prev_ = -h_;
  M_prev_ = M_;
  // Detection with hysteresis, then isolation: the last joint with a significant residual.
  const Eigen::Index n = r_.size();
  if (!contact_) {
    for (Eigen::Index j = 0; j < n; ++j) contact_ = contact_ || std::abs(r_(j)) > on_(j);
  } else {
    bool quiet = true;
    for (Eigen::Index j = 0; j < n; ++j) quiet = quiet && std::abs(r_(j)) < off_(j);
    contact_ = !quiet;
  }
  if (contact_) {
    int last = -1;
    for (Eigen::Index j = 0; j < n; ++j)
      if (std::abs(r_(j)) > off_(j)) last = static_cast<int>(j);
    if (last >= 0) joint_ = std::max(joint_, last);
  } else {
    joint_ = -1;
  }
}

namespace {
using Origins = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints + 1>;
// Relative residual of the best force normal to link m's segment (from joint m's origin to the next) at a
// point along it: min over s of |(J_p^T B f - r)_{0..m}|^2 / |r_{0..m}|^2, B a basis normal to the segment.
double normal_force_fit(const Arm& arm, const Eigen::Ref<const Eigen::VectorXd>& q, const Origins& o, int m,
                        const JointVector& r) {
  const Eigen::Vector3d a = o.col(m), b = o.col(m + 1), d = (b - a).normalized();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = d.unitOrthogonal();
  B.col(1) = d.cross(B.col(0));
  const auto rm = r.head(m + 1);
  const double rr = rm.squaredNorm();
  if (!(rr > 0)) return INFINITY;
  PointJacobian J;
  double best = INFINITY;
  constexpr int kPoints = 11;
  for (int i = 0; i < kPoints; ++i) {
    arm.point_jacobian(q, m, a + (b - a) * (i / (kPoints - 1.0)), J);
    const Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxJoints, 2> A = J.leftCols(m + 1).transpose() * B;
    const Eigen::Vector2d f = (A.transpose() * A + 1e-9 * Eigen::Matrix2d::Identity()).ldlt().solve(A.transpose() * rm);
    best = std::min(best, (A * f - rm).squaredNorm() / rr);
  }
  return best;
}
}  // namespace

TouchedLink MomentumObserver::touched(const Eigen::Ref<const Eigen::VectorXd>& q) const noexcept {
  const int k = joint_, n = static_cast<int>(r_.size());
  if (k < 0 || k + 1 >= n) return {k, -1};
  Origins o;
  arm_.joint_origins(q, o);
  Jacobian Jt;
  arm_.jacobian(q, Jt);
  const Eigen::Vector3d seg = o.col(k + 2) - o.col(k + 1), axis = Jt.block<3, 1>(3, k + 1);
  if (!(seg.norm() > 0) || std::abs(axis.dot(seg.normalized())) < 0.99) return {k, -1};
  // A fit that leaves at most kExplained of |r|^2 carries the force (the dynamics model's own error is about
  // 1e-5); one that leaves 4 x less than the other is the better. With as few torques as unknowns (links 2
  // and 3: two torques for a normal force and its place) both are exact and the torques cannot tell.
  constexpr double kExplained = 1e-3;
  const double fk = normal_force_fit(arm_, q, o, k, r_), fn = normal_force_fit(arm_, q, o, k + 1, r_);
  if (fk <= kExplained && fn <= kExplained) return {k, k + 1};
  if (fn < 0.25 * fk) return {k + 1, -1};
  if (fk < 0.25 * fn) return {k, -1};
  return fn < fk ? TouchedLink{k + 1, k} : TouchedLink{k, k + 1};
}

Eigen::Vector3d MomentumObserver::contact_force(const Eigen::Ref<const Eigen::VectorXd>& q) const noexcept {
  PointJacobian J;
  return contact_force(q, J);
}

Eigen::Vector3d MomentumObserver::contact_force(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                PointJacobian& J) const noexcept {
  if (joint_ < 0) {
    J.setZero(3, r_.size());
    return Eigen::Vector3d::Zero();
  }
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints + 1> o;
  arm_.joint_origins(q, o);
  const Eigen::Vector3d point = 0.5 * (o.col(joint_) + o.col(joint_ + 1));
  arm_.point_jacobian(q, joint_, point, J);
  // Least squares |J^T F - r|, lightly damped (a link near the base moves the point along few directions).
  Eigen::Matrix3d A = J.lazyProduct(J.transpose());
  A.diagonal().array() += 1e-4;
  const Eigen::Vector3d b = J.lazyProduct(r_);
  return A.llt().solve(b);
}

}  // namespace lspbd::robot
