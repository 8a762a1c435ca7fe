#include "lspbd/robot/diff_ik.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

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

void DiffIk::set_obstacles(std::vector<Obstacle> obstacles, const LinkAvoidanceParams& p) {
  if (!(p.radius >= 0) || !(p.margin >= 0) || !(p.influence > p.margin) || !std::isfinite(p.influence) ||
      !(p.gain >= 0) || !std::isfinite(p.gain) || !(p.approach_speed > 0) || !std::isfinite(p.approach_speed))
    throw InvalidArgument(
        cat("link avoidance: need radius, margin, gain >= 0, influence > margin and approach speed > 0 (finite), "
            "got radius ",
            p.radius, ", margin ", p.margin, ", influence ", p.influence, ", gain ", p.gain, ", approach speed ",
            p.approach_speed));
  bool radii_ok = p.radii.empty() || static_cast<int>(p.radii.size()) == arm_.dof();
  for (double r : p.radii) radii_ok = radii_ok && r >= 0 && std::isfinite(r);
  if (!radii_ok)
    throw InvalidArgument(
        cat("link avoidance: ", p.radii.size(), " link radii for ", arm_.dof(), " links (each >= 0 m), or none"));
  obstacles_ = std::move(obstacles);
  links_ = p;
}

// Each link's clearance at q, and for the links within the influence the closest point's gradient of the
// distance in joint space (J_p^T n): a link's segment runs from its joint's origin to the next one's.
void DiffIk::measure_links(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  const int n = static_cast<int>(q.size());
  near_count_ = 0;
  for (int j = 0; j < n; ++j) clear_[static_cast<size_t>(j)] = {std::numeric_limits<double>::infinity(), -1};
  if (obstacles_.empty()) return;
  arm_.joint_origins(q, origins_);
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d a = origins_.col(j), b = origins_.col(j + 1);
    LinkClearance& c = clear_[static_cast<size_t>(j)];
    const double radius = links_.radii.empty() ? links_.radius : links_.radii[static_cast<size_t>(j)];
    double best_t = 0;
    for (size_t k = 0; k < obstacles_.size(); ++k) {
      const Obstacle& o = obstacles_[k];
      // Beyond the influence by the obstacle's bounding sphere alone: that bound stands for its clearance.
      const Eigen::Vector3d c0 = reference_point(o), ab = b - a;
      const double u = ab.squaredNorm() > 0 ? std::clamp((c0 - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const double bound = (a + u * ab - c0).norm() - bounding_radius(o) - radius;
      if (bound >= links_.influence) {
        if (bound < c.clearance) c = {bound, static_cast<int>(k)};
        continue;
      }
      const SegmentDistance sd = segment_distance(o, a, b);
      if (sd.distance - radius < c.clearance) c = {sd.distance - radius, static_cast<int>(k)}, best_t = sd.t;
    }
    if (!(c.clearance < links_.influence)) continue;
    const Eigen::Vector3d p = a + best_t * (b - a);
    const Eigen::Vector3d normal = distance_gradient(obstacles_[static_cast<size_t>(c.obstacle)], p);
    arm_.point_jacobian(q, j, p, Jp_);
    Near& nr = near_[static_cast<size_t>(near_count_++)];
    nr.grad = Jp_.transpose().lazyProduct(normal);
    nr.d = c.clearance;
  }
}

const Eigen::Isometry3d& DiffIk::measure(const Eigen::Ref<const Eigen::VectorXd>& q_meas) noexcept {
  arm_.forward(q_meas, tip_);
  arm_.jacobian(q_meas, J_);
  return tip_;
}

// The near links move away within the null space N (added to v0), at up to `gain` rad/s as they near the
// margin: along the null-space part of their weighted distance gradients, or, where that vanishes (an obstacle
// in the arm's own plane: a saddle of the distance over the self-motion, where the links on either side of it
// pull opposite ways), along the null space's widest direction, one way for all of them.
void DiffIk::add_link_escape(const NullSpace& N, JointVector& v0) noexcept {
  if (near_count_ == 0) {
    escape_.resize(0);  // the next encounter starts afresh (no allocation: fixed capacity)
    return;
  }
  const Eigen::Index n = v0.size();
  JointVector G = JointVector::Zero(n);
  double w_max = 0;
  for (int k = 0; k < near_count_; ++k) {
    const Near& nr = near_[static_cast<size_t>(k)];
    const double w = std::clamp((links_.influence - nr.d) / (links_.influence - links_.margin), 0.0, 1.0);
    if (const double g = nr.grad.norm(); g > 1e-9) G += nr.grad * (w / g);
    w_max = std::max(w_max, w);
  }
  JointVector dir = N.lazyProduct(G);
  if (dir.norm() < 0.05 * G.norm()) {
    Eigen::Index widest = 0;
    (void)N.colwise().norm().maxCoeff(&widest);
    dir = N.col(widest);
    if (dir.dot(G) < 0) dir = -dir;
  }
  // Low-pass filtered (about 50 steps): on the saddle the gradient's sign flips from step to step, and an
  // escape that flipped with it would go nowhere; a consistent pull turns it round all the same.
  if (const double len = dir.norm(); len > 1e-9) dir /= len;
  if (escape_.size() == n) dir = N.lazyProduct(JointVector(0.98 * escape_ + 0.02 * dir));  // in this step's N
  escape_ = dir;
  if (const double len = dir.norm(); len > 1e-9) v0 += dir * (links_.gain * w_max * w_max * w_max / len);
}

// The fastest a link at clearance d may approach (negative, m/s): the velocity damper's bound.
double DiffIk::allowed_approach(double d) const noexcept {
  return -links_.approach_speed * std::max(0.0, d - links_.margin) / (links_.influence - links_.margin);
}

// The executed joint velocity: the tip task's share (ev.task_scale) and the null space's, slowed as the links'
// velocity damper requires.
JointVector DiffIk::damp_link_approach(const JointVector& v_task, const JointVector& v_null,
                                       DiffIkEvents& ev) const noexcept {
  // The velocity damper: the tip task is scaled so that no near link approaches faster than allowed
  // (what the null space cannot do, the task gives up: slower, down to a stop).
  for (int k = 0; k < near_count_; ++k) {
    const Near& nr = near_[static_cast<size_t>(k)];
    const double allowed = allowed_approach(nr.d);
    const double a = nr.grad.dot(v_task), b = nr.grad.dot(v_null);
    if (a < 0 && a * ev.task_scale + b < allowed) ev.task_scale = std::clamp((b - allowed) / -a, 0.0, ev.task_scale);
  }
  JointVector v = ev.task_scale * v_task + v_null;
  // The damper on the whole motion: where the null space's own motion (one link's escape, the limits' push)
  // would bring a link in too fast, all of it slows, to a stop at the margin.
  double whole = 1;
  for (int k = 0; k < near_count_; ++k) {
    const Near& nr = near_[static_cast<size_t>(k)];
    if (const double rate = nr.grad.dot(v), allowed = allowed_approach(nr.d); rate < allowed)
      whole = std::min(whole, allowed / rate);
  }
  if (whole < 1) v *= whole, ev.task_scale *= whole;
  ev.link_slowed = ev.task_scale < 1;
  return v;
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
  const JointVector v_task = Jpinv.lazyProduct(e);
  NMat N = -Jpinv.lazyProduct(J_);
  N.diagonal().array() += 1.0;
  // Links near an obstacle (measured at the arm as it is): how near the nearest is, 0 at the influence's edge
  // to 1 at the margin.
  measure_links(q_meas);
  double proximity = 0;
  for (int k = 0; k < near_count_; ++k)
    proximity = std::max(
        proximity, std::clamp((links_.influence - near_[static_cast<size_t>(k)].d) / (links_.influence - links_.margin),
                              0.0, 1.0));
  // Null space: toward the preferred posture, and away from the limits (a cubic push, strong near them). The
  // posture is let go of as a link nears an obstacle (gone a quarter of the way in): it would hold the
  // self-motion against the escape below.
  const double posture = std::max(0.0, 1 - 4 * proximity);
  JointVector v0(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double mid = 0.5 * (lim.lower(j) + lim.upper(j)), half = 0.5 * (lim.upper(j) - lim.lower(j));
    const double d = (q(j) - mid) / half;
    v0(j) = posture * params_.posture_gain * (preferred_(j) - q(j)) - params_.limit_gain * half * d * d * d;
  }
  add_link_escape(N, v0);
  const JointVector v_null = N.lazyProduct(v0);
  DiffIkEvents ev;
  JointVector v = damp_link_approach(v_task, v_null, ev);
  // Joint speed limits: scale the whole velocity (keeps the direction of motion).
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
