#include "lspbd/reproduce/options.hpp"

#include <cmath>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "reproduce/detail/require.hpp"

namespace lspbd {
using detail::cat;
using detail::require;
using Eigen::Index;
using Eigen::VectorXd;

namespace {
constexpr double kMaxSteps = 1e7;  // a trajectory bigger than this is a mistake in dt or t_max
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

double suggested_field_radius(const MotionModel& model) noexcept { return 0.1 * model.demos().extent; }

double default_tol(const MotionModel& model, const ReproductionOptions& o) noexcept {
  return o.tol ? *o.tol : kDefaultTolShare * model.demos().extent;
}

double default_t_max(const MotionModel& model, const ReproductionOptions& o) noexcept {
  const DemoSummary& d = model.demos();
  const double s = o.time_scale > 0 ? o.time_scale : 1.0;  // the motion runs s times faster
  double t = 3.0 * d.longest_duration / s;
  // A guaranteed rate bounds the time to the goal: from twice the demos' reach down to tol, with the velocity
  // field's floor (eq. 10, min_rate) where it is slower. Longer than 3 x the demos when the rate is slow.
  double rate = model.guaranteed_rate();
  if (o.velocity_field.radius > 0 && o.velocity_field.min_rate > 0) rate = std::min(rate, o.velocity_field.min_rate);
  const double reach = 2.0 * d.extent;
  const double tol = default_tol(model, o);
  // Twice the rate's time: the executed motion may be slower than the ODE's bound (the pace's limits, steps that
  // slide along a wall of V, the field's floor).
  if (rate > 0 && tol > 0 && reach > tol) t = std::max(t, 2.0 * std::log(reach / tol) / (rate * s));
  return t;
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
            cat("time scale ", o.time_scale,
                ": a position-recursion model (eq. 1) steps by its training sampling "
                "period (",
                step,
                " s), so its speed cannot be scaled; set the time scale to 1 (--time-scale, or "
                "reproduction.time_scale in a task file), or train a DS model (lspbd train --model-type ds1 or ds2)"));
    r.dt = step;
  } else {
    // Time scaling runs the motion s times faster: the defaults follow t -> t / s, so that the default
    // reproduction takes the same steps along the same path, each dt / s long (s f(x) dt / s = f(x) dt).
    const double period = d.recorded_period > 0 ? d.recorded_period : d.sample_period;
    r.dt = o.dt.value_or(period / o.time_scale);
  }
  require(std::isfinite(r.dt) && r.dt > 0, cat("dt must be a finite number > 0, got ", r.dt));
  r.t_max = o.t_max.value_or(default_t_max(model, o));
  require(std::isfinite(r.t_max) && r.t_max > 0, cat("t_max must be a finite number > 0, got ", r.t_max));
  require(r.dt <= r.t_max, cat("dt (", r.dt, " s) is longer than t_max (", r.t_max,
                               " s): the reproduction would take no step; lower dt or raise t_max"));
  require(r.t_max / r.dt <= kMaxSteps, cat("t_max / dt = ", r.t_max / r.dt, " steps, more than the limit of ",
                                           kMaxSteps, "; raise dt or lower t_max"));
  r.tol = default_tol(model, o);
  require(std::isfinite(r.tol) && r.tol > 0,
          o.tol ? cat("tol must be a finite number > 0, got ", r.tol)
                : cat("the model's demonstrations have no reach (extent ", d.extent, "): give a tolerance"));
  r.time_scale = o.time_scale;
  r.goal = o.goal ? *o.goal : model.goal();
  require(r.goal.size() == model.dim(),
          cat("goal has ", r.goal.size(), " entries, the model has ", model.dim(), " dimensions"));
  require(r.goal.allFinite(), "goal has a NaN or infinite entry");
  r.stall_speed = o.stall_speed.value_or(0.01 * d.mean_speed * o.time_scale);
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
  const PaceLimits& p = o.pace;
  require(std::isfinite(p.speed_factor) && p.speed_factor > 0 && std::isfinite(p.acceleration_factor) &&
              p.acceleration_factor > 0,
          cat("pace: the speed and acceleration factors must be finite numbers > 0, got ", p.speed_factor, " and ",
              p.acceleration_factor));
  if (p.enabled && !position) {  // the position recursion steps by its fixed period (eq. 1): no pace to keep
    if (r.max_speed == 0) r.pace_speed = p.speed_factor * d.peak_speed * o.time_scale;
    if (r.max_acceleration == 0)
      r.pace_acceleration = p.acceleration_factor * d.acceleration_p99 * o.time_scale * o.time_scale;
  }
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
  // Eq. 10's floor on the field's rate is per second of the motion: s times faster with it.
  r.velocity_field.min_rate *= o.time_scale;
  r.integrator = o.integrator;
  require(r.integrator == Integrator::Euler || model.type() == ModelType::FirstOrderDs,
          "integrator: RK4 applies to the first-order DS only (the second-order DS integrates by eq. 8)");
  r.ds2_integration = o.ds2_integration;
  r.modulation = o.modulation;
  r.obstacles = o.obstacles;
  if (r.modulation.enabled) {
    const ModulationParams& m = r.modulation;
    require(model.dim() == 3, cat("modulation: obstacles are 3-D; the model has ", model.dim(), " dimensions"));
    require(std::isfinite(m.margin) && m.margin >= 0,
            cat("modulation margin (tool radius + safety distance) must be a finite number >= 0, got ", m.margin));
    require(std::isfinite(m.reactivity) && m.reactivity > 0,
            cat("modulation reactivity must be a finite number > 0, got ", m.reactivity));
    for (const Obstacle& ob : r.obstacles) {
      require(ob.velocity.allFinite(), cat("obstacle '", ob.name, "': its velocity has a NaN or infinite entry"));
      const double d = signed_distance(ob, Eigen::Vector3d(r.goal.head<3>()));
      require(!(d < m.margin), cat("goal is inside obstacle '", ob.name, "' inflated by the margin ", m.margin,
                                   " (distance ", d, "): move the goal or the obstacle, or lower the margin"));
    }
  }
  return r;
}

}  // namespace lspbd
