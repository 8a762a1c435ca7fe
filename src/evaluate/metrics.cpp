#include "lspbd/evaluate/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace lspbd {

namespace {
double boundary_margin(const Boundary& b, const Eigen::Vector3d& p) {
  return std::min((p - b.min).minCoeff(), (b.max - p).minCoeff());
}
}  // namespace

TrajectoryMetrics evaluate(const Reproduction& r, const TaskSpace& s) {
  TrajectoryMetrics m;
  const Trajectory& tr = r.trajectory;
  const Eigen::Index rows = tr.t.size();
  m.status = r.status;
  m.converged = r.status == Status::Converged;
  m.final_error = r.final_error;
  m.duration = rows ? tr.t(rows - 1) : 0.0;
  m.clearance.assign(s.obstacles.size(), INFINITY);
  m.boundary_margin = INFINITY;
  auto point = [&](Eigen::Index k) -> Eigen::Vector3d {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    p.head(std::min<Eigen::Index>(3, tr.x.cols())) =
        tr.x.row(k).head(std::min<Eigen::Index>(3, tr.x.cols())).transpose();
    return p;
  };
  // A moving obstacle is at centre + velocity * t: the distance of p to it is that of p - velocity * t to its
  // pose at t = 0 (a static one: p itself).
  auto check = [&](const Eigen::Vector3d& p, double t) {
    for (size_t o = 0; o < s.obstacles.size(); ++o)
      m.clearance[o] = std::min(m.clearance[o],
                                signed_distance(s.obstacles[o], p - t * s.obstacles[o].velocity) - s.tool_radius);
    m.boundary_margin = std::min(m.boundary_margin, boundary_margin(s.boundary, p));
  };
  for (Eigen::Index k = 0; k < rows; ++k) {
    const Eigen::Vector3d p = point(k);
    if (!p.allFinite()) break;
    if (k > 0) {
      // Between samples too: a position recursion can jump over an obstacle in one step.
      const Eigen::Vector3d q = point(k - 1);
      const double len = (p - q).norm();
      m.path_length += len;
      const int pieces = static_cast<int>(std::ceil(len / s.resolution));
      for (int i = 1; i < pieces; ++i) {
        const double u = static_cast<double>(i) / pieces;
        check(q + (p - q) * u, tr.t(k - 1) + u * (tr.t(k) - tr.t(k - 1)));
      }
    }
    check(p, tr.t(k));
    const double v = tr.xdot.row(k).norm(), a = tr.xddot.row(k).norm();
    m.max_speed = std::max(m.max_speed, v);
    m.max_acceleration = std::max(m.max_acceleration, a);
    if (tr.t(k) > s.start_window) {
      m.max_speed_after_start = std::max(m.max_speed_after_start, v);
      m.max_acceleration_after_start = std::max(m.max_acceleration_after_start, a);
    }
  }
  for (double c : m.clearance) m.collided = m.collided || c < 0;
  m.left_boundary = m.boundary_margin < 0;
  m.success = m.converged && !m.collided && !m.left_boundary;
  // A limit is kept when it is not exceeded (a clamp to it lands on it, up to round-off).
  const double vmax = s.speed_limit * (1 + 1e-9), amax = s.acceleration_limit * (1 + 1e-9);
  m.within_limits = m.max_speed <= vmax && m.max_acceleration <= amax;
  m.within_limits_after_start = m.max_speed_after_start <= vmax && m.max_acceleration_after_start <= amax;
  return m;
}

AggregateMetrics aggregate(const std::vector<TrajectoryMetrics>& ms) {
  AggregateMetrics a;
  a.count = static_cast<int>(ms.size());
  if (ms.empty()) return a;
  std::vector<double> speed, acc, acc_after, err;
  int nc = 0, ns = 0, nl = 0, nla = 0;
  for (const auto& m : ms) {
    nc += m.converged;
    ns += m.success;
    nl += m.within_limits;
    nla += m.within_limits_after_start;
    speed.push_back(m.max_speed);
    acc.push_back(m.max_acceleration);
    acc_after.push_back(m.max_acceleration_after_start);
    err.push_back(m.final_error);
  }
  const double n = static_cast<double>(ms.size());
  a.convergence_rate = nc / n;  // eq. 11
  a.success_rate = ns / n;      // eq. 12
  a.within_limits = nl / n;
  a.within_limits_after_start = nla / n;
  a.max_speed = median(speed);
  a.max_acceleration = median(acc);
  a.max_acceleration_after_start = median(acc_after);
  a.median_final_error = median(err);
  return a;
}

}  // namespace lspbd
