// The generator's step control against the model's Lyapunov function (docs/design.md, "The guarantee at every
// executed step") and the demonstrator's pace (PaceLimits, "Moving like the demonstrator"): MotionGenerator's
// members that keep every executed step of a stable kind down V and within the demonstrated speed and
// acceleration. Allocation-free and throw-free, as step() is.
#include <algorithm>
#include <cmath>
#include <limits>

#include "lspbd/reproduce/generator.hpp"

namespace lspbd {
using Eigen::Index;
using Eigen::VectorXd;

namespace {
// Step control (docs/design.md, "The guarantee at every executed step"): a sub-step h is taken when
// V(x + h f) <= V(x) + kArmijo h grad V . f (sufficient decrease); otherwise h is halved. At most
// kMaxEvaluations model evaluations per cycle: a cycle that runs out ends short of dt (slower, never uphill).
constexpr double kArmijo = 1e-4;
constexpr int kMaxEvaluations = 64;
constexpr int kMaxHalvings = 30;
constexpr int kMaxProjections = 64;  // Newton steps onto V's sublevel set (V only: no model evaluation)
}  // namespace

void MotionGenerator::rk4_from_x(double h, Eigen::Ref<VectorXd> out) noexcept {
  // k1_ holds s f(x_); the other stages from the model, each scaled by the time scale s.
  const MotionModel& m = *model_;
  const VectorXd& g = opt_.goal;
  const double s = opt_.time_scale;
  tmp_ = x_ + 0.5 * h * k1_;
  m.evaluate(tmp_, g, k2_);
  k2_ *= s;
  tmp_ = x_ + 0.5 * h * k2_;
  m.evaluate(tmp_, g, k3_);
  k3_ *= s;
  tmp_ = x_ + h * k3_;
  m.evaluate(tmp_, g, k4_);
  k4_ *= s;
  out = x_ + (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
}

void MotionGenerator::advance_ds1_guarded() noexcept {
  // k1_ holds s f(x_). Sub-steps of h cover dt, each accepted on sufficient decrease of V; after an accepted
  // one h may grow back (doubling, at most to what is left of dt).
  const MotionModel& m = *model_;
  const VectorXd& g = opt_.goal;
  const double dt = opt_.dt, s = opt_.time_scale;
  double left = dt, h = dt, V = m.lyapunov(x_, g, grad_);
  int evaluations = 1, halvings = 0;
  while (left > 1e-12 * dt && evaluations < kMaxEvaluations && halvings <= kMaxHalvings) {
    h = std::min(h, left);
    if (opt_.integrator == Integrator::Euler) {
      trial_ = x_ + h * k1_;
    } else {  // RK4 from x_ over h
      rk4_from_x(h, trial_);
      evaluations += 3;
    }
    const double slope = grad_.dot(k1_);
    const double target = V + kArmijo * h * std::min(slope, 0.0);
    double V1 = m.lyapunov(trial_, g, grad2_);
    if (!(V1 <= target) && V > 0) {
      // Into a wall of V: first the step's part along the wall (f less its part along V's gradient where the step
      // landed, the wall's normal), then the trial projected back below the target, then a shorter step.
      const double into = grad2_.dot(k1_), gg = grad2_.squaredNorm();
      bool taken = false;
      if (into > 0 && gg > 0) {
        tmp_ = k1_ - (into / gg) * grad2_;
        const double along = grad_.dot(tmp_);
        if (along < 0) {
          trial_ = x_ + h * tmp_;
          V1 = m.lyapunov(trial_, g, grad2_);
          taken = V1 <= V + kArmijo * h * along;
          if (!taken) trial_ = x_ + h * k1_, V1 = m.lyapunov(trial_, g, grad2_);
        }
      }
      if (!taken && !(V1 = project_below(target, h * k1_.norm()), V1 <= target)) {
        h *= 0.5;
        ++halvings;
        continue;
      }
    }
    x_ = trial_;
    V = V1;
    grad_ = grad2_;
    left -= h;
    if (left <= 1e-12 * dt) break;
    m.evaluate(x_, g, k1_);
    k1_ *= s;
    ++evaluations;
    h = std::min(2.0 * h, dt);
  }
  // The budget ran out before dt was covered: the field is stiff here (it chatters across a crease of V, which the
  // ODE slides along). The rest of the cycle goes down V's gradient at the model's speed instead.
  if (left > 1e-3 * dt) (void)descend_gradient(left);
}

double MotionGenerator::project_below(double target, double length) noexcept {
  // trial_ (its V's gradient in grad2_) onto the sublevel set {V <= target}: Newton steps along grad V,
  // y -= (V(y) - target) grad V / |grad V|^2. Where the step ran into a steep wall of V (an asymmetric term
  // switching on), this slides it along the wall, as the ODE's CLF correction does, instead of shortening it
  // toward the wall forever. Accepted only within `length` of where the step went (no jump). Returns V there.
  const MotionModel& m = *model_;
  const VectorXd& g = opt_.goal;
  tmp_ = trial_;
  double V1 = m.lyapunov(trial_, g, grad2_);
  for (int k = 0; k < kMaxProjections && V1 > target; ++k) {
    const double gg = grad2_.squaredNorm();
    if (!(gg > 0)) break;
    trial_ -= ((V1 - target) / gg) * grad2_;
    V1 = m.lyapunov(trial_, g, grad2_);
  }
  if (!(V1 <= target) || !((trial_ - tmp_).norm() <= length)) {
    trial_ = tmp_;
    return std::numeric_limits<double>::infinity();
  }
  return V1;
}

bool MotionGenerator::descend_gradient(double time) noexcept {
  const MotionModel& m = *model_;
  const VectorXd& g = opt_.goal;
  const double V = m.lyapunov(x_, g, grad_), gn = grad_.norm();
  double speed = f0_.norm();
  if (opt_.pace_speed > 0) speed = std::min(speed, opt_.pace_speed);
  if (opt_.max_speed > 0) speed = std::min(speed, opt_.max_speed);
  if (!(V > 0) || !(gn > 0) || !(speed > 0)) return false;
  tmp_ = (-speed / gn) * grad_;
  double h = time;
  for (int k = 0; k <= kMaxHalvings; ++k, h *= 0.5) {
    trial_ = x_ + h * tmp_;
    if (m.lyapunov(trial_, g, grad2_) <= V - kArmijo * h * speed * gn) {
      x_ = trial_;
      return true;
    }
  }
  return false;
}

void MotionGenerator::advance_ds2_guarded() noexcept {
  // The model's own exact step (stable-ds2), split where its position step would climb V while the velocity
  // points down V: the continuous motion decreases V there, so must the executed one. Where the velocity
  // points up V (its error to f's flow not yet decayed), the continuous motion climbs too and the step stands.
  const MotionModel& m = *model_;
  const VectorXd& g = opt_.goal;
  const Index n = m.dim();
  const double dt = opt_.dt, s = opt_.time_scale;
  double left = dt, h = dt, V = m.lyapunov(x_, g, grad_);
  int evaluations = 0, halvings = 0;
  bool memo_valid = memo_valid_ && x_ == memo_x_ && g == memo_goal_;
  while (left > 1e-12 * dt && evaluations < kMaxEvaluations && halvings <= kMaxHalvings) {
    h = std::min(h, left);
    trial_state_.head(n) = x_;
    trial_state_.tail(n) = vs_ / s;
    (void)m.step(trial_state_, g, s * h, trial_next_, memo_, memo_valid);
    ++evaluations;
    const double slope = grad_.dot(vs_);
    trial_ = trial_next_.head(n);
    // Down V: sufficient decrease. Up V (the velocity not yet on f's flow): no more than twice the climb V's
    // slope predicts, so that a steep wall of V is never crossed in one step.
    const double target = slope < 0 ? V + kArmijo * h * slope : V + 2.0 * h * slope;
    double V1 = m.lyapunov(trial_, g, grad2_);
    bool projected = false;
    if (V > 0 && !(V1 <= target)) {
      V1 = project_below(target, h * vs_.norm());
      projected = V1 <= target;
      if (!projected) {
        h *= 0.5;
        ++halvings;
        memo_valid = false;  // the trial overwrote the memo with f at a position not taken
        continue;
      }
    }
    x_ = trial_;
    vs_ = s * trial_next_.tail(n);
    if (projected) {  // slid along the wall: the velocity loses its part into it, and the memo its position
      const double into = grad2_.dot(vs_), gg = grad2_.squaredNorm();
      if (into > 0 && gg > 0) vs_ -= (into / gg) * grad2_;
      memo_valid = false;
    }
    V = V1;
    grad_ = grad2_;
    left -= h;
    memo_valid = !projected;
    h = std::min(2.0 * h, dt);
  }
  memo_x_ = x_;
  memo_goal_ = g;
  memo_valid_ = memo_valid;
}

bool MotionGenerator::limit_pace(Eigen::Ref<VectorXd> u, const Eigen::Ref<const VectorXd>& v) noexcept {
  // u: the velocity asked for, v: the one executed before it. The executed one becomes s u, s in [0, 1] as large
  // as the pace allows: |s u| <= the pace's speed, |s u - v| <= its acceleration x dt. Scaling keeps the model's
  // direction (its path; and V's decrease, docs/design.md). Where no s keeps the acceleration (the path turns
  // faster than the demonstrator turned), the velocity turns toward u at the acceleration limit instead;
  // keep_descent() then makes sure that step still goes down V.
  const double uu = u.squaredNorm();
  if (!(uu > 0)) return false;
  double s_max = 1.0;
  if (opt_.pace_speed > 0) s_max = std::min(1.0, opt_.pace_speed / std::sqrt(uu));
  double s = s_max;
  if (opt_.pace_acceleration > 0) {
    // |s u - v|^2 <= r^2: s^2 uu - 2 s uv + vv - r^2 <= 0, an interval [lo, hi] of s when it has a root.
    const double r = opt_.pace_acceleration * opt_.dt, uv = u.dot(v), vv = v.squaredNorm();
    const double disc = uv * uv - uu * (vv - r * r);
    const double root = disc >= 0 ? std::sqrt(disc) : 0.0, lo = (uv - root) / uu, hi = (uv + root) / uu;
    if (!(disc >= 0 && hi >= 0 && lo <= s_max)) {
      k4_ = s_max * u - v;  // the change wanted, at most r of it
      u = v + (r / k4_.norm()) * k4_;
      if (opt_.pace_speed > 0 && u.norm() > opt_.pace_speed) u *= opt_.pace_speed / u.norm();
      return true;
    }
    s = std::clamp(s_max, std::max(lo, 0.0), hi);
  }
  if (s == 1.0) return false;
  u *= s;
  return true;
}

bool MotionGenerator::keep_descent() noexcept {
  // The executed step x_ (from xp_) after the limits: if it climbs V, it is replaced by a step along f at the
  // step's start (f0_, down V: grad V . f <= -rho), as long as the limits allow, then halved until V decreases.
  const MotionModel& m = *model_;
  const VectorXd& g = opt_.goal;
  const double V0 = m.lyapunov(xp_, g, grad_);
  if (!(V0 > 0) || m.lyapunov(x_, g, grad2_) < V0) return false;
  const double dt = opt_.dt, ff = f0_.squaredNorm();
  if (!(ff > 0)) {
    x_ = xp_;
    return true;
  }
  // The largest share of f0 within the pace's speed, nearest the current velocity otherwise.
  double s = 1.0;
  if (opt_.pace_speed > 0) s = std::min(s, opt_.pace_speed / std::sqrt(ff));
  if (opt_.max_speed > 0) s = std::min(s, opt_.max_speed / std::sqrt(ff));
  if (opt_.pace_acceleration > 0)
    s = std::min(s, std::max(v_.dot(f0_) / ff, 0.0) + opt_.pace_acceleration * dt / std::sqrt(ff));
  // First the limited step's end projected just below V0 (the least change of the step, so the limits stay
  // nearly kept: no jerk), then f itself, then shorter.
  trial_ = x_;
  if (project_below(V0 * (1 - 1e-9), (x_ - xp_).norm()) < V0) {
    x_ = trial_;
    return true;
  }
  for (int k = 0; k < 8; ++k, s *= 0.5) {
    x_ = xp_ + (dt * s) * f0_;
    if (m.lyapunov(x_, g, grad2_) < V0) return true;
  }
  x_ = xp_;  // f itself climbs V over such steps (a stiff field): down V's gradient instead, or hold
  (void)descend_gradient(dt * s * 256.0);
  return true;
}

}  // namespace lspbd
