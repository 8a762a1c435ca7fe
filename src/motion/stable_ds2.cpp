#include "lspbd/motion/stable_ds2.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/statistics.hpp"
#include "lspbd/motion/registry.hpp"
#include "motion/detail/kinds.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::VectorXd;
using nlohmann::json;

StableDs2Model::StableDs2Model(std::vector<std::string> names, VectorXd goal, DemoSummary summary,
                               std::unique_ptr<MotionModel> velocity_model, double gain, double fd_step)
    : MotionModel(ModelType::SecondOrderDs, std::move(names), std::move(goal), summary),
      f_(std::move(velocity_model)),
      gain_(gain),
      fd_step_(fd_step),
      zero_(VectorXd::Zero(dim())) {
  if (!f_ || f_->type() != ModelType::FirstOrderDs || f_->dim() != dim())
    throw InvalidArgument(cat("stable-ds2: the velocity model must be a first-order DS of ", dim(), " dimensions"));
  if (!(gain_ > 0) || !std::isfinite(gain_) || !(fd_step_ > 0) || !std::isfinite(fd_step_))
    throw InvalidArgument(
        cat("stable-ds2: the gain and the difference step must be finite and > 0, got ", gain_, " and ", fd_step_));
}

void StableDs2Model::compute(const Eigen::Ref<const VectorXd>& s_G, Eigen::Ref<VectorXd> out) const noexcept {
  const Index n = dim();
  alignas(64) double buf[kMaxStateDim];
  Eigen::Map<VectorXd> f(buf, n), jv(buf + n, n);
  const auto x = s_G.head(n);
  const auto v = s_G.tail(n);
  // f(x) and J_f(x) v together: analytic and in one pass for the stable-ds1 and ds1 kinds, a central
  // difference over fd_step along v for any other first-order model (MotionModel::compute_with_derivative).
  f_->evaluate_with_derivative(x, zero_, v, fd_step_, f, jv);
  out.head(n) = v;
  out.tail(n) = -gain_ * (v - f) + jv;
}

void StableDs2Model::compute_step(const Eigen::Ref<const VectorXd>& s_G, double dt, Eigen::Ref<VectorXd> next_G,
                                  Eigen::Ref<VectorXd> memo, bool memo_valid) const noexcept {
  const Index n = dim();
  alignas(64) double buf[kMaxStateDim];
  Eigen::Map<VectorXd> e(buf, n);
  const auto x = s_G.head(n);
  const auto v = s_G.tail(n);
  auto f = memo.head(n);
  if (!memo_valid) f_->evaluate(x, zero_, f);
  e = v - f;
  next_G.head(n) = x + dt * v;
  f_->evaluate(next_G.head(n), zero_, f);
  // e' = exp(-K dt) e exactly, and the velocity follows f's change over the step, whatever J_f is.
  next_G.tail(n) = f + std::exp(-gain_ * dt) * e;
}

json StableDs2Model::to_json() const {
  json j = MotionModel::to_json();
  j["learner"] = "stable-ds2";
  j["kind"] = "stable-ds2";
  j["gain"] = gain_;
  j["fd_step"] = fd_step_;
  j["velocity_model"] = f_->to_json();
  return j;
}

double stable_ds2_gain(const Demonstrations& demos, const Eigen::Ref<const VectorXd>& goal, double factor) {
  std::vector<double> rates;
  for (const auto& d : demos.demos) {
    const Kinematics k = differentiate(d, 1);
    for (Index i = 0; i < k.t.size(); ++i) {
      const double r = (k.x.row(i).transpose() - goal).norm(), s = k.xdot.row(i).norm();
      if (r > 0 && s > 0) rates.push_back(s / r);
    }
  }
  const double rate = median(rates);
  if (!(rate > 0)) throw InvalidArgument("stable-ds2: the demonstrations do not move toward the goal (no rate for K)");
  return factor * rate;
}

std::unique_ptr<StableDs2Model> stable_ds2_around(const Demonstrations& demos, std::unique_ptr<MotionModel> f,
                                                  LearnReport* report) {
  if (!f) throw InvalidArgument("stable-ds2: no velocity model");
  const double K = stable_ds2_gain(demos, f->goal());
  const double step = 1e-6 * std::max(f->demos().extent, 1e-300);
  if (report) report->chosen.emplace_back("gain", K);
  auto names = f->names();
  VectorXd goal = f->goal();
  const DemoSummary summary = f->demos();
  return std::make_unique<StableDs2Model>(std::move(names), std::move(goal), summary, std::move(f), K, step);
}

namespace {

std::unique_ptr<MotionModel> learn(const Demonstrations& demos, const LearnSettings& s, LearnReport* report) {
  return stable_ds2_around(demos, learn_model("stable-ds1", demos, s, report), report);
}

}  // namespace

ModelKind detail::stable_ds2_kind() {
  ModelKind k;
  k.name = "stable-ds2";
  k.description =
      "second-order DS whose velocity tracks stable-ds1 exactly (xddot = -K (xdot - f) + J_f xdot): "
      "converges from every start";
  k.type = ModelType::SecondOrderDs;
  k.stable = true;
  k.learner = "stable-ds2";
  k.learn = learn;
  k.load = [](ModelHeader h, const json& m, const std::string& where) -> std::unique_ptr<MotionModel> {
    const json& vm = detail::get_key(m, "velocity_model", where);
    const std::string vwhere = where + ": key 'velocity_model'";
    // A first-order model only: checked before reading it, so that no file can nest models without end.
    if (!vm.is_object() || detail::get_string(vm, "model_type", vwhere) != "ds1")
      throw InputError(cat(vwhere, ": the velocity model must be a first-order DS (model_type ds1)"));
    auto f = motion_model_from_json(vm, vwhere);
    try {
      return std::make_unique<StableDs2Model>(std::move(h.names), std::move(h.goal), h.demos, std::move(f),
                                              detail::get_number(m, "gain", where),
                                              detail::get_number(m, "fd_step", where));
    } catch (const InvalidArgument& e) {
      throw InputError(cat(where, ": ", e.what()));
    }
  };
  return k;
}

}  // namespace lspbd
