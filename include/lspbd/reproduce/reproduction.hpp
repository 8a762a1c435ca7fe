#pragma once
// Reproducing a motion from a new start (paper Phase 2): reproduce() runs a MotionGenerator (generator.hpp)
// to its end and records the trajectory.
#include <Eigen/Core>
#include <string>

#include "lspbd/reproduce/generator.hpp"
#include "lspbd/reproduce/options.hpp"

namespace lspbd {

//! A recorded reproduction: row k is the state at t(k); row 0 is the start.
struct Trajectory {
  Eigen::VectorXd t;
  Eigen::MatrixXd x, xdot, xddot;
};

//! The outcome of one reproduction.
struct Reproduction {
  Trajectory trajectory;
  Status status = Status::Running;
  double final_error = 0;  //!< |x - goal| at the end, units
  long steps = 0;
  double max_speed = 0;         //!< units/s
  double max_acceleration = 0;  //!< units/s^2
  bool entered_velocity_field = false;
  std::string fault_reason;  //!< for Status::Fault
};

//! Runs a reproduction from `start` to its end (converged, stalled, diverged or timeout).
[[nodiscard]] Reproduction reproduce(const MotionModel& model, const Eigen::Ref<const Eigen::VectorXd>& start,
                                     const ReproductionOptions& options = {});

}  // namespace lspbd
