#pragma once
// Reproducing a motion from a new start (paper Phase 2): reproduce() runs a MotionGenerator (generator.hpp)
// to its end and records the trajectory.
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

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
  //! Smallest signed distance from the recorded positions to the obstacles over the run, units (+inf: none):
  //! reproduce(), the options' static obstacles; reproduce_among(), each obstacle where it is at that time.
  double clearance = std::numeric_limits<double>::infinity();
  int clearance_obstacle = -1;   //!< the obstacle of that smallest distance (index into the obstacles; -1: none)
  std::string nearest_obstacle;  //!< its name
  double clearance_time = 0;     //!< s: when it was smallest
  //! Steps the obstacle barrier changed (keep_outside: slid along an inflated surface, or held), with modulation on.
  long barrier_steps = 0;
};

//! Runs a reproduction from `start` to its end (converged, stalled, diverged or timeout).
[[nodiscard]] Reproduction reproduce(const MotionModel& model, const Eigen::Ref<const Eigen::VectorXd>& start,
                                     const ReproductionOptions& options = {});

//! Gives the generator each cycle's obstacles: called before each step with the step's start time (s), it
//! fills `obstacles` (task frame, where they are then; empty: the options' static ones).
using ObstacleFeed = std::function<void(double t, std::vector<Obstacle>& obstacles)>;

//! reproduce_among() whose generator sees, each cycle, the obstacles `feed` gives (e.g. the ones a camera
//! perceives) while the clearance is measured against `truth` (their poses at t = 0, moving at their
//! velocities): what a run among obstacles it must sense is judged by.
[[nodiscard]] Reproduction reproduce_fed(const MotionModel& model, const Eigen::Ref<const Eigen::VectorXd>& start,
                                         const ReproductionOptions& options, const std::vector<Obstacle>& truth,
                                         const ObstacleFeed& feed);

//! reproduce() among obstacles that move at constant velocity: `obstacles` are their poses at t = 0, the
//! obstacle at time t is at its centre + velocity * t (obstacles_at). Each cycle's GeneratorInput carries
//! them at the step's start, so with options.modulation on the motion avoids them where they are; the
//! clearance is measured at each recorded time against the obstacles at that time. Static obstacles
//! (velocity 0) give reproduce()'s motion with options.obstacles = obstacles.
[[nodiscard]] Reproduction reproduce_among(const MotionModel& model, const Eigen::Ref<const Eigen::VectorXd>& start,
                                           const ReproductionOptions& options, const std::vector<Obstacle>& obstacles);

//! One reproduction's summary as the CLI's summary JSON has it: status, final error, steps, duration, peaks;
//! with a finite clearance also "clearance", "min_clearance" = clearance - tool_radius (the tool's), its time
//! "min_clearance_time", "nearest_obstacle" (its name), "collided" (min_clearance < 0) and "barrier_steps".
[[nodiscard]] nlohmann::json summary_json(const Reproduction& r, double tool_radius = 0);

}  // namespace lspbd
