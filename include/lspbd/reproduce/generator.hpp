#pragma once
// The streaming reproduction a control loop calls every cycle, in the style of a real-time trajectory
// generator (Ruckig's update(input, output)): the input carries what was measured this cycle, the goal and
// the obstacles of this cycle; the output the reference, its derivatives and a status. Goal and obstacles
// may change every cycle. step() allocates nothing and throws nothing.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "lspbd/core/geometry.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/motion/velocity_field.hpp"
#include "lspbd/reproduce/modulation.hpp"
#include "lspbd/reproduce/options.hpp"

namespace lspbd {

//! One cycle's input. Empty vectors mean "no news": the generator keeps what it had.
struct GeneratorInput {
  //! The measured position (dim()), e.g. an arm displaced by a push: the DS carries on from there.
  //! Empty: open loop, the generator carries on from its own reference.
  Eigen::VectorXd measured_position;
  //! This cycle's goal (dim()); empty: keep the current one. A converged motion restarts toward a moved goal.
  Eigen::VectorXd goal;
  //! This cycle's obstacles (task frame; 3-D models only): their pose and velocity now. The output reports
  //! the reference's clearance; with ReproductionOptions::modulation on, the step avoids them. Empty: the
  //! options' static obstacles.
  std::vector<Obstacle> obstacles;
};

//! One cycle's output. Make it with MotionGenerator::make_output() (sized once, so step() never allocates).
struct GeneratorOutput {
  Eigen::VectorXd position;      //!< the reference, dim()
  Eigen::VectorXd velocity;      //!< its velocity: backward difference over the last step, units/s
  Eigen::VectorXd acceleration;  //!< backward difference of the velocity, units/s^2
  Status status = Status::Running;
  double time = 0;                 //!< s since reset()
  double error = 0;                //!< |reference - goal|, units
  bool in_velocity_field = false;  //!< inside the goal's sphere (eq. 9-10)
  //! Smallest signed distance from the reference to this cycle's obstacles, units (+inf: none, or not 3-D).
  double clearance = 0;
  //! Index of that distance into the obstacles in use: the input's, or the options' when it has none (-1: none).
  int nearest_obstacle = -1;
  //! With modulation on: the reference was inside an inflated obstacle at this step's start (an obstacle moved
  //! onto it faster than the motion may move, or a measured position inside one). The step moved it away
  //! along that obstacle's normal, at most at max_speed; never NaN.
  bool inside_obstacle = false;
  //! With modulation on: what the barrier behind it did to this step (keep_outside): Slid, the step ended
  //! inside an inflated obstacle and was moved onto its surface; Held, it was not taken.
  Barrier barrier = Barrier::Clear;
  //! Why part of this cycle's input was ignored ("" when all of it was used). A static string.
  const char* input_error = "";
  const char* fault_reason = "";  //!< for Status::Fault
};

//! A streaming reproduction. reset() starts it; each step advances one dt. The model must outlive it.
//!
//! The reported motion is the executed one, with the demonstrations' definitions: velocity() is the backward
//! difference of positions over the last step, acceleration() that of the velocity.
class MotionGenerator {
 public:
  MotionGenerator(const MotionModel& model, const ReproductionOptions& options);

  //! Starts at `start` (dim()) with velocity `start_velocity` (default rest). Throws InvalidArgument on sizes,
  //! and, with modulation on, for a start inside one of the options' obstacles inflated by the margin.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& start);
  void reset(const Eigen::Ref<const Eigen::VectorXd>& start, const Eigen::Ref<const Eigen::VectorXd>& start_velocity);

  //! An output sized for this generator's model.
  [[nodiscard]] GeneratorOutput make_output() const;
  //! One cycle of dt: applies the input (a bad part is ignored and named in output.input_error), advances,
  //! and fills the output. Returns the status after it; once finished, holds position.
  Status step(const GeneratorInput& input, GeneratorOutput& output) noexcept;
  //! One step of dt from the current state, toward the current goal.
  Status step() noexcept;
  //! One step from a measured position (a non-finite one is ignored).
  Status step(const Eigen::Ref<const Eigen::VectorXd>& measured_position) noexcept;

  [[nodiscard]] Status status() const noexcept { return status_; }
  [[nodiscard]] double time() const noexcept { return t_; }
  [[nodiscard]] long steps() const noexcept { return steps_; }
  [[nodiscard]] const Eigen::VectorXd& position() const noexcept { return x_; }
  [[nodiscard]] const Eigen::VectorXd& velocity() const noexcept { return v_; }
  [[nodiscard]] const Eigen::VectorXd& acceleration() const noexcept { return a_; }
  [[nodiscard]] const Eigen::VectorXd& goal() const noexcept { return opt_.goal; }  //!< the current goal
  [[nodiscard]] double error() const noexcept { return (x_ - opt_.goal).norm(); }   //!< |x - goal|
  [[nodiscard]] const VelocityField& velocity_field() const noexcept { return field_; }
  [[nodiscard]] const ResolvedOptions& options() const noexcept { return opt_; }
  [[nodiscard]] const MotionModel& model() const noexcept { return *model_; }
  //! Why the generator stopped with Status::Fault ("" otherwise). A static string.
  [[nodiscard]] const char* fault_reason() const noexcept { return fault_reason_; }
  //! What the modulation found at the last step's start (gamma +inf and nearest -1 when off or no obstacles).
  [[nodiscard]] const ModulationResult& modulation() const noexcept { return modulation_; }
  //! What the obstacle barrier did to the last step (GeneratorOutput::barrier).
  [[nodiscard]] Barrier barrier() const noexcept { return barrier_; }
  //! True when reset() moved the start onto the workspace box.
  [[nodiscard]] bool start_clamped() const noexcept { return start_clamped_; }

  //! A new goal from the next step on (dim(), finite, inside the workspace box): "" when taken, else why it
  //! was refused (the goal is kept). What a GeneratorInput's goal does, between steps.
  const char* set_goal(const Eigen::VectorXd& goal) noexcept;
  //! The obstacles step() and step(measured_position) avoid from the next step on (the options' static ones
  //! until then); a GeneratorInput with obstacles still overrides them for its cycle. Allocates: between
  //! cycles, not inside a real-time one (pass them in the GeneratorInput there).
  void set_obstacles(std::vector<Obstacle> obstacles) { opt_.obstacles = std::move(obstacles); }

 private:
  void fill(GeneratorOutput& out, const std::vector<Obstacle>& obstacles) const noexcept;
  Status advance(const std::vector<Obstacle>& obstacles) noexcept;  // one step, avoiding these obstacles
  void advance_model() noexcept;
  void rk4_from_x(double h, Eigen::Ref<Eigen::VectorXd> out) noexcept;  // x_ + RK4 over h, k1_ given
  void advance_ds1_guarded() noexcept;  // step control: every sub-step decreases the model's V (Armijo)
  void advance_ds2_guarded() noexcept;  // the same on the model's own step
  void classify() noexcept;
  bool limit_motion() noexcept;  // true when it changed the step
  //! The demonstrator's pace (PaceLimits) on the velocity u asked after v; true when it changed u.
  bool limit_pace(Eigen::Ref<Eigen::VectorXd> u, const Eigen::Ref<const Eigen::VectorXd>& v) noexcept;
  bool keep_descent() noexcept;                 // the executed step does not raise V (ds1 with a Lyapunov function)
  bool descend_gradient(double time) noexcept;  // from x_ down grad V for up to `time` at the model's speed
  double project_below(double target, double length) noexcept;  // trial_ onto {V <= target}; V there or +inf

  const MotionModel* model_;
  ResolvedOptions opt_;
  VelocityField field_;
  Status status_ = Status::Running;
  double t_ = 0, slow_for_ = 0;
  double closing_rate_ = 0;  //!< the model's guaranteed rate x the time scale (0: none); see classify()
  long steps_ = 0;
  const char* fault_reason_ = "";
  bool start_clamped_ = false;
  ModulationResult modulation_{};
  Barrier barrier_ = Barrier::Clear;
  Eigen::VectorXd x_, v_, a_;                  // executed position, velocity, acceleration
  Eigen::VectorXd xp_, vs_;                    // previous position; the DS state velocity (ds2)
  Eigen::VectorXd state_, f_;                  // model input and output
  Eigen::VectorXd memo_, memo_x_, memo_goal_;  // MotionModel::step's memo, and where and toward what it was made
  bool memo_valid_ = false;
  Eigen::VectorXd k1_, k2_, k3_, k4_, tmp_;    // RK4 stages
  Eigen::VectorXd f0_, grad_, grad2_, trial_;  // f at the step's start (scaled); V's gradients; a trial position
  Eigen::VectorXd trial_state_, trial_next_;   // ds2's sub-step state
  bool guarded_ = false;                       // the model has V and the generator checks its steps against it
};

}  // namespace lspbd
