#include "lspbd/reproduction.hpp"

#include <cmath>
#include <vector>

#include "detail/format.hpp"
#include "lspbd/error.hpp"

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

Status MotionGenerator::step() noexcept {
  if (status_ != Status::Running) {
    v_.setZero();
    a_.setZero();
    return status_;
  }
  xp_ = x_;
  advance_model();
  const double dt = opt_.dt;
  tmp_ = (x_ - xp_) / dt;  // the executed velocity: backward difference, as for the demonstrations
  a_ = (tmp_ - v_) / dt;
  if (opt_.max_acceleration > 0 && t_ < opt_.acceleration_limit_duration) {
    // Acceleration limit (soft start): shorten the velocity change to a_max dt, keep its direction, and
    // move by the limited velocity. The DS state follows the executed motion.
    const double a = a_.norm();
    if (a > opt_.max_acceleration) {
      a_ *= opt_.max_acceleration / a;
      tmp_ = v_ + dt * a_;
      x_ = xp_ + dt * tmp_;
      if (model_->type() == ModelType::SecondOrderDs) vs_ = tmp_;
    }
  }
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
  r.final_error = gen.error();
  r.steps = gen.steps();
  return r;
}

}  // namespace lspbd
