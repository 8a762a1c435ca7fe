#include "lspbd/reproduce/reproduction.hpp"

#include <cmath>
#include <vector>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::VectorXd;

namespace {
constexpr double kMaxSteps = 1e7;  // a trajectory bigger than this is a mistake in dt or t_max

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument(what);
}
}  // namespace

const char* to_string(Status status) noexcept {
  switch (status) {
    case Status::Running:
      return "running";
    case Status::Converged:
      return "converged";
    case Status::Stalled:
      return "stalled";
    case Status::Diverged:
      return "diverged";
    case Status::Timeout:
      return "timeout";
    case Status::Fault:
      return "fault";
  }
  return "?";
}

ResolvedOptions resolve(const MotionModel& model, const ReproductionOptions& o) {
  const DemoSummary& d = model.demos();
  const bool position = model.type() == ModelType::PositionRecursion;
  ResolvedOptions r{};
  require(std::isfinite(o.time_scale) && o.time_scale > 0,
          cat("time scale must be a finite number > 0, got ", o.time_scale));
  if (position) {
    const double step = model.recursion_step();
    require(!o.dt || std::abs(*o.dt - step) <= 1e-9 * step,
            cat("dt: the position recursion steps by its training sampling period (", step, " s); dt cannot be ",
                o.dt.value_or(0.0)));
    require(o.time_scale == 1.0,
            "time scale: the position recursion's timing is fixed by its teaching; use a DS model");
    r.dt = step;
  } else {
    r.dt = o.dt.value_or(d.sample_period);
  }
  require(std::isfinite(r.dt) && r.dt > 0, cat("dt must be a finite number > 0, got ", r.dt));
  r.t_max = o.t_max.value_or(3.0 * d.longest_duration);
  require(std::isfinite(r.t_max) && r.t_max > 0, cat("t_max must be a finite number > 0, got ", r.t_max));
  require(r.t_max / r.dt <= kMaxSteps, cat("t_max / dt = ", r.t_max / r.dt, " steps, more than the limit of ",
                                           kMaxSteps, "; raise dt or lower t_max"));
  r.tol = o.tol;
  require(std::isfinite(r.tol) && r.tol > 0, cat("tol must be a finite number > 0, got ", r.tol));
  r.time_scale = o.time_scale;
  r.goal = o.goal ? *o.goal : model.goal();
  require(r.goal.size() == model.dim(),
          cat("goal has ", r.goal.size(), " entries, the model has ", model.dim(), " dimensions"));
  require(r.goal.allFinite(), "goal has a NaN or infinite entry");
  r.stall_speed = o.stall_speed.value_or(0.01 * d.mean_speed);
  require(std::isfinite(r.stall_speed) && r.stall_speed >= 0, cat("stall speed must be >= 0, got ", r.stall_speed));
  r.stall_time = o.stall_time;
  require(std::isfinite(r.stall_time) && r.stall_time > 0, cat("stall time must be > 0, got ", r.stall_time));
  r.divergence_radius = o.divergence_radius.value_or(10.0 * std::max(d.extent, r.tol));
  require(std::isfinite(r.divergence_radius) && r.divergence_radius > r.tol,
          cat("divergence radius must be finite and > tol, got ", r.divergence_radius));
  r.max_acceleration = o.max_acceleration;
  require(std::isfinite(r.max_acceleration) && r.max_acceleration >= 0,
          cat("max acceleration must be a finite number >= 0, got ", r.max_acceleration));
  r.acceleration_limit_duration = o.acceleration_limit_duration;
  require(r.acceleration_limit_duration > 0,
          cat("acceleration limit duration must be > 0, got ", r.acceleration_limit_duration));
  r.max_speed = o.max_speed;
  require(std::isfinite(r.max_speed) && r.max_speed >= 0,
          cat("max speed must be a finite number >= 0, got ", r.max_speed));
  require(o.workspace_min.has_value() == o.workspace_max.has_value(), "workspace: give both its min and its max");
  if (o.workspace_min) {
    r.workspace = true;
    r.workspace_min = *o.workspace_min;
    r.workspace_max = *o.workspace_max;
    require(r.workspace_min.size() == model.dim() && r.workspace_max.size() == model.dim(),
            cat("workspace: min and max need ", model.dim(), " entries each"));
    require(r.workspace_min.allFinite() && r.workspace_max.allFinite() &&
                (r.workspace_max.array() > r.workspace_min.array()).all(),
            "workspace: max must be > min on every axis, both finite");
    require(((r.goal.array() >= r.workspace_min.array()) && (r.goal.array() <= r.workspace_max.array())).all(),
            "workspace: the goal is outside it");
  }
  r.velocity_field = o.velocity_field;
  r.integrator = o.integrator;
  require(r.integrator == Integrator::Euler || model.type() == ModelType::FirstOrderDs,
          "integrator: RK4 applies to the first-order DS only (the second-order DS integrates by eq. 8)");
  r.ds2_integration = o.ds2_integration;
  return r;
}

MotionGenerator::MotionGenerator(const MotionModel& model, const ReproductionOptions& options)
    : model_(&model), opt_(resolve(model, options)), field_(opt_.velocity_field, model.dim()) {
  const Index n = model.dim();
  for (VectorXd* v : {&x_, &v_, &a_, &xp_, &vs_, &k1_, &k2_, &k3_, &k4_, &tmp_}) v->setZero(n);
  state_.setZero(model.state_dim());
  f_.setZero(model.output_dim());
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
  v_ = start_velocity;
  vs_ = start_velocity;
  a_.setZero();
  t_ = 0;
  slow_for_ = 0;
  steps_ = 0;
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
      if (field_.update(x_, k1_, g)) {
        field_.advance(x_, tmp_, g, dt);
      } else if (opt_.integrator == Integrator::Euler) {
        x_ += dt * k1_;
      } else {
        tmp_ = x_ + 0.5 * dt * k1_;
        m.evaluate(tmp_, g, k2_);
        k2_ *= s;
        tmp_ = x_ + 0.5 * dt * k2_;
        m.evaluate(tmp_, g, k3_);
        k3_ *= s;
        tmp_ = x_ + dt * k3_;
        m.evaluate(tmp_, g, k4_);
        k4_ *= s;
        x_ += (dt / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
      }
      break;
    }
    case ModelType::SecondOrderDs: {
      // The model sees the unscaled velocity; its outputs scale by s and s^2 (time scaling).
      state_.head(n) = x_;
      state_.tail(n) = vs_ / s;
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
    // Inside the field the motion converges by construction, however slowly it ends.
    if (!field_.active() && v_.norm() < opt_.stall_speed) {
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

Status MotionGenerator::step() noexcept {
  if (status_ != Status::Running) {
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
  const bool limited = opt_.max_speed > 0 || opt_.workspace || opt_.max_acceleration > 0;
  if (limited && limit_motion()) {
    tmp_ = (x_ - xp_) / dt;
    if (model_->type() == ModelType::SecondOrderDs) vs_ = tmp_;  // the DS state follows the executed motion
  }
  a_ = (tmp_ - v_) / dt;
  v_ = tmp_;
  t_ += dt;
  ++steps_;
  classify();
  return status_;
}

Status MotionGenerator::step(const Eigen::Ref<const VectorXd>& measured_position) noexcept {
  if (status_ == Status::Running && measured_position.allFinite()) x_ = measured_position;
  return step();
}

Reproduction reproduce(const MotionModel& model, const Eigen::Ref<const VectorXd>& start,
                       const ReproductionOptions& options) {
  MotionGenerator gen(model, options);
  gen.reset(start);
  const Index n = model.dim();
  std::vector<double> t, x, v, a;
  auto record = [&] {
    t.push_back(gen.time());
    x.insert(x.end(), gen.position().data(), gen.position().data() + n);
    v.insert(v.end(), gen.velocity().data(), gen.velocity().data() + n);
    a.insert(a.end(), gen.acceleration().data(), gen.acceleration().data() + n);
  };
  record();
  Reproduction r;
  while (gen.status() == Status::Running) {
    gen.step();
    record();
    r.max_speed = std::max(r.max_speed, gen.velocity().norm());
    r.max_acceleration = std::max(r.max_acceleration, gen.acceleration().norm());
    r.entered_velocity_field = r.entered_velocity_field || gen.velocity_field().active();
  }
  const auto rows = static_cast<Index>(t.size());
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  r.trajectory.t = Eigen::Map<const VectorXd>(t.data(), rows);
  r.trajectory.x = Eigen::Map<const RowMajor>(x.data(), rows, n);
  r.trajectory.xdot = Eigen::Map<const RowMajor>(v.data(), rows, n);
  r.trajectory.xddot = Eigen::Map<const RowMajor>(a.data(), rows, n);
  r.status = gen.status();
  r.fault_reason = gen.fault_reason();
  r.final_error = gen.error();
  r.steps = gen.steps();
  return r;
}

}  // namespace lspbd
