#include "lspbd/sim/tool_path_ik.hpp"

#include <cmath>
#include <limits>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/sim/simulation.hpp"

namespace lspbd::sim {
using detail::cat;

namespace {
// The control loop's tracking of one sample: `real` steps of dt at the path's own pace (x_from to x with the
// feed-forward velocity v), as the arm would run them; then, for the residual of the tracking (micrometres),
// `settle`'s steps (no null-space terms, half the error per step) until the tool is within `reach` or
// max_steps have run. Returns the tool's distance from x.
double track(robot::DiffIk& ik, robot::DiffIk& settle, const Eigen::Vector3d& x_from, const Eigen::Vector3d& x,
             const Eigen::Vector3d& v, int real, const Eigen::Matrix3d& R, const ToolPathIkOptions& o,
             Eigen::VectorXd& q, long& slowed) {
  Eigen::VectorXd q_ref = q, qdot(q.size());
  for (int s = 0; s < real; ++s) {
    const Eigen::Vector3d xs = x_from + (x - x_from) * ((s + 1.0) / real);
    slowed += ik.step(xs, v, R, o.dt, q, q_ref, qdot).link_slowed;
    q = q_ref;
  }
  double err = (settle.measure(q).translation() - x).norm();
  for (int s = 0; s < o.max_steps && err > o.reach; ++s) {
    (void)settle.step(x, Eigen::Vector3d::Zero(), R, o.dt, q, q_ref, qdot);
    q = q_ref;
    err = (settle.measure(q).translation() - x).norm();
  }
  return err;
}
}  // namespace

ToolPathIk tool_path_ik(const robot::Arm& arm, const Eigen::MatrixXd& X, const robot::TaskFrame& frame,
                        const std::vector<Obstacle>& obstacles, const std::optional<Eigen::VectorXd>& t,
                        const std::optional<Eigen::VectorXd>& start, const ToolPathIkOptions& o) {
  const Eigen::Index rows = X.rows();
  if (X.cols() != 3) throw InvalidArgument(cat("arm ik: the tool path needs 3 columns (x, y, z), got ", X.cols()));
  if (!X.allFinite()) throw InvalidArgument("arm ik: the tool path has a NaN or infinite coordinate");
  if ((t && t->size() != rows) || (start && start->size() != rows))
    throw InvalidArgument(cat("arm ik: the time and start columns need ", rows, " rows"));
  if (!(o.dt > 0) || !std::isfinite(o.dt) || o.max_steps < 1 || !(o.reach > 0))
    throw InvalidArgument(
        cat("arm ik: need dt > 0, max_steps >= 1 and reach > 0, got ", o.dt, ", ", o.max_steps, " and ", o.reach));
  const int n = arm.dof();
  // The arm's reach: its segments end to end. A point ten times as far is not this task's tool path (a wrong
  // unit or frame), and the IK would only wind the joints up chasing it.
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::kMaxJoints + 1> org;
  arm.joint_origins(preferred_posture(arm), org);
  double reach = 0;
  for (int j = 0; j < n; ++j) reach += (org.col(j + 1) - org.col(j)).norm();
  for (Eigen::Index i = 0; i < rows; ++i)
    if (const double d = (frame.to_base(X.row(i).transpose()) - org.col(0)).stableNorm(); !(d <= 10 * reach))
      throw InvalidArgument(cat("arm ik: row ", i + 1, " of the tool path is ", d,
                                " m from the arm's base, more than ten "
                                "times its reach (",
                                reach, " m): is the path in the task's unit and frame?"));
  const Eigen::Matrix3d R = tool_down();
  robot::DiffIk ik(arm, o.ik, preferred_posture(arm));
  robot::DiffIkParams sp = o.ik;
  sp.posture_gain = sp.limit_gain = 0;
  sp.position_gain = sp.orientation_gain = 0.5 / o.dt;
  robot::DiffIk settle(arm, sp, preferred_posture(arm));
  const bool avoid = o.avoid_links && !obstacles.empty();
  bool moving = false;
  for (const Obstacle& ob : obstacles) moving = moving || ob.velocity.squaredNorm() > 0;
  std::vector<Obstacle> now;
  const auto place = [&](double time) {
    obstacles_at(obstacles, time, now);
    std::vector<Obstacle> base;
    base.reserve(now.size());
    for (const Obstacle& ob : now) base.push_back(frame.to_base(ob));
    ik.set_obstacles(std::move(base), o.links);
  };
  if (avoid) place(0.0);
  ToolPathIk out;
  out.q.resize(rows, n);
  out.reachable.assign(static_cast<size_t>(rows), false);
  out.position_error.resize(rows);
  out.limit_margin.resize(rows);
  out.manipulability.resize(rows);
  out.link_clearance.setConstant(rows, std::numeric_limits<double>::infinity());
  for (int j = 0; j < n; ++j) out.link_clearance_min.emplace_back(arm.joint_link(j), INFINITY);
  Eigen::VectorXd q = preferred_posture(arm);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const bool new_run = i == 0 || (start && (*start)(i) != (*start)(i - 1));
    const Eigen::Vector3d p = frame.to_base(X.row(i).transpose());
    if (avoid && moving && t) place((*t)(i));
    // The path's pace: the steps of dt between the samples and their velocity (none at a run's first sample).
    int real = 1;
    Eigen::Vector3d from = p, v = Eigen::Vector3d::Zero();
    if (new_run) {
      q = tool_down_ik(arm, p, std::nullopt).q;
    } else {
      from = frame.to_base(X.row(i - 1).transpose());
      const double gap = t ? (*t)(i) - (*t)(i - 1) : 0.0;
      if (gap > 0 && std::isfinite(gap)) {
        real = static_cast<int>(std::clamp(std::round(gap / o.dt), 1.0, static_cast<double>(o.max_steps)));
        v = (p - from) / gap;
      }
    }
    const double err = track(ik, settle, from, p, v, real, R, o, q, out.slowed_steps);
    out.q.row(i) = q.transpose();
    const double margin = std::min((q - arm.limits().lower).minCoeff(), (arm.limits().upper - q).minCoeff());
    out.position_error(i) = err;
    out.limit_margin(i) = margin;
    out.manipulability(i) = arm.manipulability(q);
    out.reachable[static_cast<size_t>(i)] = err <= o.reach && margin >= 0;
    if (avoid) {
      const auto& clear = ik.measure_link_clearances(q);
      for (int j = 0; j < n; ++j) {
        const double c = clear[static_cast<size_t>(j)].clearance / frame.unit;
        out.link_clearance(i) = std::min(out.link_clearance(i), c);
        double& m = out.link_clearance_min[static_cast<size_t>(j)].second;
        m = std::min(m, c);
      }
    }
  }
  return out;
}

}  // namespace lspbd::sim
