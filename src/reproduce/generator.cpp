#include "lspbd/reproduce/generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "reproduce/detail/require.hpp"

namespace lspbd {
using detail::cat;
using detail::require;
using Eigen::Index;
using Eigen::VectorXd;

MotionGenerator::MotionGenerator(const MotionModel& model, const ReproductionOptions& options)
    : model_(&model),
      opt_(resolve(model, options)),
      field_(opt_.velocity_field, model.dim()),
      closing_rate_(model.guaranteed_rate() * opt_.time_scale) {
  const Index n = model.dim();
  for (VectorXd* v : {&x_, &v_, &a_, &xp_, &vs_, &k1_, &k2_, &k3_, &k4_, &tmp_, &f0_, &grad_, &grad2_, &trial_})
    v->setZero(n);
  trial_state_.setZero(model.state_dim());
  trial_next_.setZero(model.state_dim());
  guarded_ = model.has_lyapunov() && model.type() != ModelType::PositionRecursion;
  state_.setZero(model.state_dim());
  f_.setZero(model.output_dim());
  memo_.setZero(model.state_dim());
  memo_x_.setZero(n);
  memo_goal_.setZero(n);
}

void MotionGenerator::reset(const Eigen::Ref<const VectorXd>& start) { reset(start, VectorXd::Zero(model_->dim())); }

void MotionGenerator::reset(const Eigen::Ref<const VectorXd>& start, const Eigen::Ref<const VectorXd>& start_velocity) {
  require(start.size() == model_->dim(),
          cat("start has ", start.size(), " entries, the model has ", model_->dim(), " dimensions"));
  require(start_velocity.size() == model_->dim(),
          cat("start velocity has ", start_velocity.size(), " entries, the model has ", model_->dim(), " dimensions"));
  require(start.allFinite() && start_velocity.allFinite(), "start has a NaN or infinite entry");
  x_ = start;
  start_clamped_ = false;
  fault_reason_ = "";
  if (opt_.workspace) {
    x_ = x_.cwiseMax(opt_.workspace_min).cwiseMin(opt_.workspace_max);
    start_clamped_ = x_ != start;
  }
  if (opt_.modulation.enabled) {
    for (const Obstacle& ob : opt_.obstacles) {
      const double d = signed_distance(ob, Eigen::Vector3d(x_.head<3>()));
      require(!(d < opt_.modulation.margin),
              cat("start is inside obstacle '", ob.name, "' inflated by the margin ", opt_.modulation.margin,
                  " (distance ", d, "): start outside it, or lower the margin"));
    }
  }
  modulation_ = {};
  barrier_ = Barrier::Clear;
  v_ = start_velocity;
  vs_ = start_velocity;
  a_.setZero();
  t_ = 0;
  slow_for_ = 0;
  steps_ = 0;
  memo_valid_ = false;
  field_.reset();
  status_ = Status::Running;
  if (error() < opt_.tol) status_ = Status::Converged;
}

void MotionGenerator::advance_model() noexcept {
  const MotionModel& m = *model_;
  const VectorXd& g = opt_.goal;
  const double dt = opt_.dt, s = opt_.time_scale;
  const Index n = m.dim();
  switch (m.type()) {
    case ModelType::PositionRecursion: {
      m.evaluate(x_, g, f_);  // eq. 1: the next position
      tmp_ = (f_ - x_) / dt;  // its velocity, for the field's entry
      if (field_.update(x_, tmp_, g)) {
        field_.advance(x_, tmp_, g, dt);
      } else {
        x_ = f_;
      }
      break;
    }
    case ModelType::FirstOrderDs: {
      m.evaluate(x_, g, k1_);  // eq. 2
      k1_ *= s;
      f0_ = k1_;
      if (field_.update(x_, k1_, g)) {
        field_.advance(x_, tmp_, g, dt);
      } else if (guarded_) {
        advance_ds1_guarded();
      } else if (opt_.integrator == Integrator::Euler) {
        x_ += dt * k1_;
      } else {
        rk4_from_x(dt, trial_);
        x_ = trial_;
      }
      break;
    }
    case ModelType::SecondOrderDs: {
      // The model sees the unscaled velocity; its outputs scale by s and s^2 (time scaling).
      state_.head(n) = x_;
      state_.tail(n) = vs_ / s;
      if (m.has_step()) {  // the model's own exact step (stable-ds2), over the model's time s dt
        if (field_.update(x_, vs_, g)) {
          field_.advance(x_, vs_, g, dt);
        } else if (guarded_) {
          advance_ds2_guarded();
        } else {
          // The model's memo holds f at the last step's next position: reusable if the arm is still there.
          const bool memo_valid = memo_valid_ && x_ == memo_x_ && g == memo_goal_;
          (void)m.step(state_, g, s * dt, f_, memo_, memo_valid);
          x_ = f_.head(n);
          vs_ = s * f_.tail(n);
          memo_x_ = x_;
          memo_goal_ = g;
          memo_valid_ = true;
        }
        break;
      }
      m.evaluate(state_, g, f_);   // eq. 7: [f_xdot, f_xddot]
      k1_ = s * f_.head(n);        // velocity
      k2_ = (s * s) * f_.tail(n);  // acceleration
      const bool model_velocity = opt_.ds2_integration == Ds2Integration::ModelVelocity;
      if (field_.update(x_, model_velocity ? k1_ : vs_, g)) {
        field_.advance(x_, vs_, g, dt);
      } else if (model_velocity) {  // eq. 8 with the model's velocity
        x_ += dt * k1_ + (0.5 * dt * dt) * k2_;
        vs_ = k1_ + dt * k2_;
      } else {  // eq. 8 with the state's velocity
        x_ += dt * vs_ + (0.5 * dt * dt) * k2_;
        vs_ += dt * k2_;
      }
      break;
    }
  }
}

void MotionGenerator::classify() noexcept {
  if (!x_.allFinite() || !v_.allFinite()) {
    status_ = Status::Diverged;
    return;
  }
  const double err = error();
  if (err < opt_.tol) {
    status_ = Status::Converged;
  } else if (err > opt_.divergence_radius) {
    status_ = Status::Diverged;
  } else {
    // Inside the field the motion converges by construction, however slowly it ends; so does a model with a
    // guaranteed rate (its V decreases at that rate: it is slow only near the goal). Only the obstacles'
    // modulation or a workspace wall can hold such a model: then it is stalled when it also closes in at less
    // than 2% of its rate (a saddle behind an obstacle, a wall), not when it is merely near the goal.
    const double speed = v_.norm();
    bool slow = !field_.active() && speed < opt_.stall_speed;
    if (slow && closing_rate_ > 0)
      slow = (opt_.modulation.enabled || opt_.workspace) && speed < 0.02 * closing_rate_ * err;
    if (slow) {
      slow_for_ += opt_.dt;
      if (slow_for_ >= opt_.stall_time - 1e-12) status_ = Status::Stalled;
    } else {
      slow_for_ = 0;
    }
    if (status_ == Status::Running && t_ >= opt_.t_max - 1e-9 * opt_.dt) status_ = Status::Timeout;
  }
}

bool MotionGenerator::limit_motion() noexcept {
  // tmp_ holds the velocity the model asks for over this step; shorten it to the limits: the speed, the
  // approach to each workspace wall, then the change of velocity (acceleration), keeping its direction.
  // Walls are braked for with a_max / sqrt(n) per axis, so that braking toward every wall at once still
  // fits the acceleration budget; a final pass restores any wall cap the direction-keeping clamp broke and
  // shrinks the other axes' change to stay within a_max. Each step thus keeps all three limits.
  const double dt = opt_.dt;
  const Index n = tmp_.size();
  bool changed = false;
  if (opt_.max_speed > 0) {
    const double v = tmp_.norm();
    if (v > opt_.max_speed) {
      tmp_ *= opt_.max_speed / v;
      changed = true;
    }
  }
  const bool limit_acc = opt_.max_acceleration > 0 && t_ < opt_.acceleration_limit_duration;
  const double a_wall = limit_acc ? opt_.max_acceleration / std::sqrt(static_cast<double>(n)) : 0.0;
  // The fastest approach that can still brake to rest at a wall d away, at a_wall per step. Braking from v
  // in steps of a_wall dt covers at most v^2 / (2 a) + v dt / 2 + a dt^2 / 8 (this step included), whose
  // inverse is sqrt(2 a d) - a dt / 2; if v takes it, the next step's cap is at least v - a dt: the bound holds
  // step after step, and no step crosses the wall. Without an acceleration limit: reach it in one step.
  auto cap = [&](double d) {
    d = std::max(d, 0.0);
    return a_wall > 0 ? std::max(0.0, std::sqrt(2.0 * a_wall * d) - 0.5 * a_wall * dt) : d / dt;
  };
  auto wall_caps = [&](bool mark) {
    for (Index j = 0; j < n; ++j) {
      const double before = tmp_(j);
      if (tmp_(j) > 0) tmp_(j) = std::min(tmp_(j), cap(opt_.workspace_max(j) - xp_(j)));
      if (tmp_(j) < 0) tmp_(j) = std::max(tmp_(j), -cap(xp_(j) - opt_.workspace_min(j)));
      if (tmp_(j) != before) {
        changed = true;
        if (mark) k4_(j) = 1.0;  // this axis is pinned to its cap
      }
    }
  };
  if (opt_.workspace) wall_caps(false);
  if (limit_acc) {
    a_ = (tmp_ - v_) / dt;
    const double a = a_.norm();
    if (a > opt_.max_acceleration) {
      tmp_ = v_ + (dt * opt_.max_acceleration / a) * a_;
      changed = true;
    }
    if (opt_.workspace) {
      k4_.setZero();
      wall_caps(true);
      // Pinned axes take what they need (at most a_wall each); the free axes share what is left.
      const double budget = dt * opt_.max_acceleration;
      double pinned = 0, free = 0;
      for (Index j = 0; j < n; ++j) (k4_(j) > 0 ? pinned : free) += (tmp_(j) - v_(j)) * (tmp_(j) - v_(j));
      if (pinned + free > budget * budget && free > 0) {
        const double f = std::sqrt(std::max(budget * budget - pinned, 0.0) / free);
        for (Index j = 0; j < n; ++j)
          if (k4_(j) == 0) tmp_(j) = v_(j) + f * (tmp_(j) - v_(j));
      }
    }
  }
  if (!changed) return false;  // the model's own step stands, bit for bit
  x_ = xp_ + dt * tmp_;
  if (opt_.workspace) x_ = x_.cwiseMax(opt_.workspace_min).cwiseMin(opt_.workspace_max);  // against round-off
  return true;
}

Status MotionGenerator::step() noexcept { return advance(opt_.obstacles); }

Status MotionGenerator::advance(const std::vector<Obstacle>& obstacles) noexcept {
  if (status_ != Status::Running) {
    modulation_ = {};
    barrier_ = Barrier::Clear;
    v_.setZero();
    a_.setZero();
    return status_;
  }
  xp_ = x_;
  advance_model();
  if (!x_.allFinite() || !vs_.allFinite()) {
    // A broken model (or one queried far outside what it can represent): stop here and hold, never emit it.
    x_ = xp_;
    vs_.setZero();
    v_.setZero();
    a_.setZero();
    status_ = Status::Fault;
    fault_reason_ = "the model returned a non-finite value; holding position";
    return status_;
  }
  const double dt = opt_.dt;
  tmp_ = (x_ - xp_) / dt;  // the executed velocity: backward difference, as for the demonstrations
  bool changed = false, modulated = false;
  if (opt_.modulation.enabled && x_.size() == 3 && !obstacles.empty()) {
    // Every formalism through the velocity its step implies (ds1: the model's, or RK4's mean; ds2: eq. 8's
    // step f_v + f_a dt / 2; the position recursion: its jump / dt), taken from the step's start.
    const Eigen::Vector3d asked = tmp_.head<3>();
    modulation_ = modulate(xp_.head<3>(), tmp_.head<3>(), obstacles, opt_.modulation, opt_.max_speed);
    if (tmp_.head<3>() != asked) {
      x_ = xp_ + dt * tmp_;
      changed = modulated = true;
    }
  } else {
    modulation_ = {};
  }
  const bool limited = opt_.max_speed > 0 || opt_.workspace || opt_.max_acceleration > 0;
  if (limited && limit_motion()) changed = true;
  const bool paced = opt_.pace_speed > 0 || opt_.pace_acceleration > 0;
  // A model with its own step (stable-ds2) moves this cycle by the velocity it ended the last with: the pace
  // limits the velocity it ends this one with (the next cycle's motion) against this cycle's.
  const bool own_step = model_->has_step() && model_->type() == ModelType::SecondOrderDs;
  if (paced && own_step && !modulated) {
    (void)limit_pace(vs_, tmp_);
  } else if (paced && limit_pace(tmp_, v_)) {
    x_ = xp_ + dt * tmp_;
    changed = true;
  }
  if (changed && guarded_ && !modulated && !opt_.workspace && !field_.active() &&
      model_->type() == ModelType::FirstOrderDs && keep_descent())
    changed = true;
  // Last, after every limit: whatever the model and the limits made of the step, it ends outside the inflated
  // obstacles (slid along a surface, or not taken when wedged).
  barrier_ = Barrier::Clear;
  if (opt_.modulation.enabled && x_.size() == 3 && !obstacles.empty()) {
    barrier_ = keep_outside(xp_.head<3>(), x_.head<3>(), obstacles, opt_.modulation.margin, dt);
    if (barrier_ != Barrier::Clear) changed = modulated = true;
  }
  if (changed) {
    tmp_ = (x_ - xp_) / dt;
    // The DS state follows the executed motion under the limits. Not under the modulation: fed back, its
    // tangential gain lambda_e > 1 would multiply the state velocity every cycle; ds2 keeps its own velocity.
    if (model_->type() == ModelType::SecondOrderDs && !modulated) vs_ = tmp_;
  }
  a_ = (tmp_ - v_) / dt;
  v_ = tmp_;
  t_ += dt;
  ++steps_;
  classify();
  return status_;
}

Status MotionGenerator::step(const Eigen::Ref<const VectorXd>& measured_position) noexcept {
  // A measurement of the wrong size or with a NaN is ignored: assigning it would resize the state.
  if (status_ == Status::Running && measured_position.size() == x_.size() && measured_position.allFinite())
    x_ = measured_position;
  return step();
}

GeneratorOutput MotionGenerator::make_output() const {
  GeneratorOutput out;
  out.position.resize(model_->dim());
  out.velocity.resize(model_->dim());
  out.acceleration.resize(model_->dim());
  fill(out, {});
  return out;
}

void MotionGenerator::fill(GeneratorOutput& out, const std::vector<Obstacle>& obstacles) const noexcept {
  out.inside_obstacle = modulation_.inside;
  out.barrier = barrier_;
  out.position = x_;  // sized by make_output(): no allocation
  out.velocity = v_;
  out.acceleration = a_;
  out.status = status_;
  out.time = t_;
  out.error = error();
  out.in_velocity_field = field_.active();
  out.fault_reason = fault_reason_;
  out.clearance = std::numeric_limits<double>::infinity();
  out.nearest_obstacle = -1;
  if (x_.size() != 3) return;
  const Eigen::Vector3d p = x_.head<3>();
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const double d = signed_distance(obstacles[i], p);
    if (d < out.clearance) out.clearance = d, out.nearest_obstacle = static_cast<int>(i);
  }
}

const char* MotionGenerator::set_goal(const VectorXd& goal) noexcept {
  if (goal.size() != model_->dim()) return "goal: not one entry per dimension of the model; kept the previous goal";
  if (!goal.allFinite()) return "goal: a NaN or infinite entry; kept the previous goal";
  if (opt_.workspace &&
      ((goal.array() < opt_.workspace_min.array()) || (goal.array() > opt_.workspace_max.array())).any())
    return "goal: outside the workspace box; kept the previous goal";
  if (goal == opt_.goal) return "";
  opt_.goal = goal;  // same size: no allocation
  // The field's gain was fixed at the entry toward the old goal (eq. 10): it re-enters toward the new one.
  field_.reset();
  if (status_ == Status::Converged && error() >= opt_.tol) {
    status_ = Status::Running;
    slow_for_ = 0;
  }
  return "";
}

Status MotionGenerator::step(const GeneratorInput& in, GeneratorOutput& out) noexcept {
  const Index n = model_->dim();
  out.input_error = "";
  if (out.position.size() != n || out.velocity.size() != n || out.acceleration.size() != n) {
    out.input_error = "output: not sized for this model (make it with make_output()); nothing stepped";
    out.status = status_;
    return status_;
  }
  if (in.goal.size() != 0) out.input_error = set_goal(in.goal);
  if (in.measured_position.size() != 0) {
    if (in.measured_position.size() != n || !in.measured_position.allFinite())
      out.input_error = "measured position: wrong size or not finite; stepped from the reference instead";
    else if (status_ == Status::Running)
      x_ = in.measured_position;
  }
  const std::vector<Obstacle>& obstacles = in.obstacles.empty() ? opt_.obstacles : in.obstacles;
  advance(obstacles);
  fill(out, obstacles);
  return status_;
}

}  // namespace lspbd
