#pragma once
// Reproducing a motion from a new start (paper Phase 2): a streaming MotionGenerator that a 1 kHz control
// loop can call, and reproduce(), which runs one to its end and records the trajectory.
#include <Eigen/Core>
#include <optional>
#include <string>

#include "lspbd/motion/motion_model.hpp"
#include "lspbd/motion/velocity_field.hpp"

namespace lspbd {

//! Where a reproduction is, or how it ended.
enum class Status {
  Running,    //!< not finished
  Converged,  //!< |x - goal| < tol
  Stalled,    //!< speed below stall_speed for stall_time away from the goal (the paper's "local convergence")
  Diverged,   //!< |x - goal| beyond divergence_radius
  Timeout,    //!< t reached t_max
  Fault,      //!< the model gave a non-finite value: the generator stopped and holds position (fault_reason())
};
[[nodiscard]] const char* to_string(Status status) noexcept;

//! First-order DS integrator.
enum class Integrator { Euler, Rk4 };

//! Which velocity eq. 8 integrates with, for the second-order DS.
enum class Ds2Integration {
  ModelVelocity,  //!< x += f_xdot dt + f_xddot dt^2 / 2, xdot = f_xdot + f_xddot dt (eq. 8 "in the light of the output
                  //!< equations")
  StateVelocity,  //!< x += xdot dt + f_xddot dt^2 / 2, xdot += f_xddot dt (the state's own velocity)
};

//! Options of a reproduction. Unset optionals take defaults from the model's demonstrations.
struct ReproductionOptions {
  std::optional<double> dt;     //!< step, s; default the demos' mean sampling period (position: its fixed step)
  std::optional<double> t_max;  //!< s; default 3 x the longest demo
  double tol = 1.0;             //!< convergence tolerance, position units
  VelocityFieldParams velocity_field{};  //!< eq. 9-10; radius 0 = off
  //! > 1 runs faster, < 1 slower (DS models only): ds1 integrates s f(x); ds2 integrates eq. 8 with s dt
  //! and feeds the model the unscaled velocity xdot / s.
  double time_scale = 1.0;
  std::optional<Eigen::VectorXd> goal;  //!< default: the model's trained goal
  Integrator integrator = Integrator::Euler;
  Ds2Integration ds2_integration = Ds2Integration::ModelVelocity;
  //! Acceleration limit, units/s^2 (0 = off): the executed velocity changes by at most this times dt per
  //! step. Applied for the first acceleration_limit_duration seconds: a short one is a soft start.
  double max_acceleration = 0.0;
  double acceleration_limit_duration = 1e300;  //!< s
  //! Speed limit, units/s (0 = off): the executed velocity is shortened to it.
  double max_speed = 0.0;
  //! Workspace box (both or neither, dim() entries): the reference never leaves it. The speed toward a wall
  //! is capped so that, with max_acceleration set, the motion can brake to rest before it; a start outside
  //! is moved onto the box.
  std::optional<Eigen::VectorXd> workspace_min, workspace_max;
  std::optional<double> stall_speed;        //!< units/s; default 1% of the demos' mean speed
  double stall_time = 1.0;                  //!< s
  std::optional<double> divergence_radius;  //!< units; default 10 x the demos' largest distance from the goal
};

//! Options with every default resolved and checked.
struct ResolvedOptions {
  double dt, t_max, tol, time_scale, stall_speed, stall_time, divergence_radius, max_acceleration,
      acceleration_limit_duration, max_speed;
  bool workspace = false;
  Eigen::VectorXd workspace_min, workspace_max;
  Eigen::VectorXd goal;
  VelocityFieldParams velocity_field;
  Integrator integrator;
  Ds2Integration ds2_integration;
};

//! Resolves defaults against the model and validates (InvalidArgument naming the option).
[[nodiscard]] ResolvedOptions resolve(const MotionModel& model, const ReproductionOptions& options);

//! A streaming reproduction. reset() starts it; each step() advances one dt. The model must outlive it.
//! step() allocates nothing and throws nothing.
//!
//! The reported motion is the executed one, with the demonstrations' definitions: velocity() is the backward
//! difference of positions over the last step, acceleration() that of the velocity.
class MotionGenerator {
 public:
  MotionGenerator(const MotionModel& model, const ReproductionOptions& options);

  //! Starts at `start` (dim()) with velocity `start_velocity` (default rest). Throws InvalidArgument on sizes.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& start);
  void reset(const Eigen::Ref<const Eigen::VectorXd>& start, const Eigen::Ref<const Eigen::VectorXd>& start_velocity);

  //! One step of dt from the current state. Returns the status after it; once finished, holds position.
  Status step() noexcept;
  //! One step from a measured position (e.g. an arm displaced by a push): the DS carries on from there.
  Status step(const Eigen::Ref<const Eigen::VectorXd>& measured_position) noexcept;

  [[nodiscard]] Status status() const noexcept { return status_; }
  [[nodiscard]] double time() const noexcept { return t_; }
  [[nodiscard]] long steps() const noexcept { return steps_; }
  [[nodiscard]] const Eigen::VectorXd& position() const noexcept { return x_; }
  [[nodiscard]] const Eigen::VectorXd& velocity() const noexcept { return v_; }
  [[nodiscard]] const Eigen::VectorXd& acceleration() const noexcept { return a_; }
  [[nodiscard]] double error() const noexcept { return (x_ - opt_.goal).norm(); }  //!< |x - goal|
  [[nodiscard]] const VelocityField& velocity_field() const noexcept { return field_; }
  [[nodiscard]] const ResolvedOptions& options() const noexcept { return opt_; }
  [[nodiscard]] const MotionModel& model() const noexcept { return *model_; }
  //! Why the generator stopped with Status::Fault ("" otherwise). A static string.
  [[nodiscard]] const char* fault_reason() const noexcept { return fault_reason_; }
  //! True when reset() moved the start onto the workspace box.
  [[nodiscard]] bool start_clamped() const noexcept { return start_clamped_; }

 private:
  void advance_model() noexcept;
  void classify() noexcept;
  bool limit_motion() noexcept;  // true when it changed the step

  const MotionModel* model_;
  ResolvedOptions opt_;
  VelocityField field_;
  Status status_ = Status::Running;
  double t_ = 0, slow_for_ = 0;
  long steps_ = 0;
  const char* fault_reason_ = "";
  bool start_clamped_ = false;
  Eigen::VectorXd x_, v_, a_;                // executed position, velocity, acceleration
  Eigen::VectorXd xp_, vs_;                  // previous position; the DS state velocity (ds2)
  Eigen::VectorXd state_, f_;                // model input and output
  Eigen::VectorXd k1_, k2_, k3_, k4_, tmp_;  // RK4 stages
};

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
