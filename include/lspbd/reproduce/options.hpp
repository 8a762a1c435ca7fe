#pragma once
// How a reproduction runs (paper Phase 2): its statuses, integrators and options, and their resolution
// against a model's demonstrations.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "lspbd/core/geometry.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/motion/velocity_field.hpp"
#include "lspbd/reproduce/modulation.hpp"

namespace lspbd {

//! Where a reproduction is, or how it ended.
enum class Status {
  Running,    //!< not finished
  Converged,  //!< |x - goal| < tol
  //! speed below stall_speed for stall_time away from the goal (the paper's "local convergence"); for a model with
  //! a guaranteed rate only under modulation or a workspace box, at under 2% of that rate (docs/design.md)
  Stalled,
  Diverged,  //!< |x - goal| beyond divergence_radius
  Timeout,   //!< t reached t_max
  Fault,     //!< the model gave a non-finite value: the generator stopped and holds position (fault_reason())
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

//! The share of the demonstrations' reach (DemoSummary::extent) that the default convergence tolerance is:
//! 0.5 mm on a 500 mm reach, 0.0005 m on the same reach in metres.
inline constexpr double kDefaultTolShare = 1e-3;

//! The demonstrator's pace as the default limits of a reproduction (DS models whose file records the pace,
//! DemoSummary::peak_speed and acceleration_p99): where max_speed or max_acceleration is 0, the executed speed
//! stays within speed_factor x the demonstrations' peak speed and its change within acceleration_factor x their
//! 99th-percentile acceleration, from rest at the start. The limit scales the model's step, keeping its
//! direction, so the reproduction follows the model's own path, only slower where the model would outrun the
//! demonstrator (docs/design.md, "Moving like the demonstrator").
struct PaceLimits {
  bool enabled = true;
  double speed_factor = 1.0;
  double acceleration_factor = 1.0;
};

//! Options of a reproduction. Unset optionals take defaults from the model's demonstrations.
struct ReproductionOptions {
  std::optional<double> dt;     //!< step, s; default the demos' mean sampling period (position: its fixed step)
  std::optional<double> t_max;  //!< s; default: default_t_max()
  //! Convergence tolerance, position units; default kDefaultTolShare x the demonstrations' reach.
  std::optional<double> tol;
  VelocityFieldParams velocity_field{};  //!< eq. 9-10; radius 0 = off
  //! > 1 runs faster, < 1 slower (DS models only): ds1 integrates s f(x); ds2 integrates eq. 8 (or the model's own
  //! step, MotionModel::step) with s dt and feeds the model the unscaled velocity xdot / s. The defaults of dt and
  //! t_max are divided by s and those of stall_speed and the velocity field's min_rate multiplied by it, so that by
  //! default the motion takes the same steps along the same path in 1/s of the time.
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
  //! Limits from the demonstrator's pace where max_speed / max_acceleration are 0 (on by default).
  PaceLimits pace{};
  //! Workspace box (both or neither, dim() entries): the reference never leaves it. The speed toward a wall
  //! is capped so that, with max_acceleration set, the motion can brake to rest before it; a start outside
  //! is moved onto the box.
  std::optional<Eigen::VectorXd> workspace_min, workspace_max;
  std::optional<double> stall_speed;        //!< units/s; default 1% of the demos' mean speed
  double stall_time = 1.0;                  //!< s
  std::optional<double> divergence_radius;  //!< units; default 10 x the demos' largest distance from the goal
  //! Obstacle avoidance by modulation of the velocity the model asks for (modulation.hpp; 3-D models), applied
  //! before the limits above. Off by default.
  ModulationParams modulation{};
  //! Static obstacles (task frame), avoided when modulation is on and a cycle's input brings none; reproduce()
  //! avoids these. A goal inside one (inflated by the margin) is refused here, a start inside one by reset().
  std::vector<Obstacle> obstacles;
};

//! Options with every default resolved and checked.
struct ResolvedOptions {
  double dt, t_max, tol, time_scale, stall_speed, stall_time, divergence_radius, max_acceleration,
      acceleration_limit_duration, max_speed;
  //! The pace's limits (0: none), applied after the explicit ones by scaling the step (PaceLimits).
  double pace_speed = 0, pace_acceleration = 0;
  bool workspace = false;
  Eigen::VectorXd workspace_min, workspace_max;
  Eigen::VectorXd goal;
  VelocityFieldParams velocity_field;
  Integrator integrator;
  Ds2Integration ds2_integration;
  ModulationParams modulation;
  std::vector<Obstacle> obstacles;
};

//! The velocity field's radius a command uses when the user gives none (eq. 9-10): a tenth of the demos'
//! largest distance from the goal, so that every reproduction ends on the field's exponential approach
//! (|k| >= min_rate: bounded time) instead of creeping toward the goal where the learned speed fades.
[[nodiscard]] double suggested_field_radius(const MotionModel& model) noexcept;

//! The tolerance a reproduction uses: the given one, or kDefaultTolShare x the demonstrations' reach.
[[nodiscard]] double default_tol(const MotionModel& model, const ReproductionOptions& options) noexcept;
//! Resolves defaults against the model and validates (InvalidArgument naming the option).
//! The default time limit, s: 3 x the longest demo, or, when longer, the time the model's guaranteed rate
//! (MotionModel::guaranteed_rate; with the velocity field's min_rate where that is slower) takes, twice over, to
//! bring a start at twice the demos' reach within tol: 2 ln(2 reach / tol) / rate.
[[nodiscard]] double default_t_max(const MotionModel& model, const ReproductionOptions& options) noexcept;
[[nodiscard]] ResolvedOptions resolve(const MotionModel& model, const ReproductionOptions& options);

}  // namespace lspbd
