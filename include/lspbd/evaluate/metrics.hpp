#pragma once
// The paper's evaluation (section 3.2): convergence rate (eq. 11), success rate (eq. 12) and the velocity
// characteristic (|v| < 50 mm/s, |a| < 20 mm/s^2), plus final error, path length, duration and clearances.
#include <Eigen/Core>
#include <vector>

#include "lspbd/core/geometry.hpp"
#include "lspbd/core/statistics.hpp"
#include "lspbd/reproduce/reproduction.hpp"

namespace lspbd {

//! What a trajectory is judged against.
struct TaskSpace {
  std::vector<Obstacle> obstacles;  //!< poses at t = 0; a moving one is at centre + velocity * t
  Boundary boundary;
  double tool_radius = 0;          //!< obstacles are inflated by it
  double speed_limit = 50;         //!< units/s
  double acceleration_limit = 20;  //!< units/s^2
  double start_window = 2.0;       //!< s: the "after the start" figures skip it
  double resolution = 1.0;         //!< units: segments are checked at least this finely between samples
};

//! Metrics of one reproduction.
struct TrajectoryMetrics {
  Status status = Status::Running;
  bool converged = false;
  bool success = false;  //!< converged, never inside an inflated obstacle, never outside the boundary
  bool collided = false;
  bool left_boundary = false;
  double final_error = 0;
  double path_length = 0;
  double duration = 0;
  double max_speed = 0, max_acceleration = 0;                          //!< over the whole run
  double max_speed_after_start = 0, max_acceleration_after_start = 0;  //!< for t > start_window
  bool within_limits = false, within_limits_after_start = false;
  std::vector<double> clearance;  //!< per obstacle: smallest distance minus the tool radius (< 0: collision)
  double boundary_margin = 0;     //!< smallest distance inside the boundary (< 0: outside)
};

//! Judges a reproduction (positions taken as the task frame's x', y', z').
[[nodiscard]] TrajectoryMetrics evaluate(const Reproduction& r, const TaskSpace& space);

//! Rates over a set of reproductions.
struct AggregateMetrics {
  int count = 0;
  double convergence_rate = 0;  //!< con = n_c / N (eq. 11)
  double success_rate = 0;      //!< suc = n_s / N (eq. 12)
  double within_limits = 0;     //!< share within the speed and acceleration limits, whole run
  double within_limits_after_start = 0;
  double max_speed = 0, max_acceleration = 0, max_acceleration_after_start = 0;  //!< medians over trajectories
  double median_final_error = 0;
};
[[nodiscard]] AggregateMetrics aggregate(const std::vector<TrajectoryMetrics>& m);

}  // namespace lspbd
