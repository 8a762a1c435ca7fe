#include "lspbd/motion/lssvm_model.hpp"

#include <nlohmann/json.hpp>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/learn/lssvm_file.hpp"
#include "lspbd/learn/model_selection.hpp"
#include "motion/detail/kinds.hpp"

namespace lspbd {
using detail::cat;
using Eigen::VectorXd;
using nlohmann::json;

LssvmMotionModel::LssvmMotionModel(ModelType type, std::vector<std::string> names, VectorXd goal, DemoSummary summary,
                                   Lssvm regressor)
    : MotionModel(type, std::move(names), std::move(goal), summary), regressor_(std::move(regressor)) {
  if (regressor_.input_dim() != state_dim() || regressor_.output_dim() != output_dim())
    throw InvalidArgument(cat("motion model: the LS-SVM maps ", regressor_.input_dim(), " -> ", regressor_.output_dim(),
                              " but a ", to_string(type), " model of ", dim(), " dimensions needs ", state_dim(),
                              " -> ", output_dim()));
}

void LssvmMotionModel::compute(const Eigen::Ref<const VectorXd>& s_G, Eigen::Ref<VectorXd> out) const noexcept {
  regressor_.predict(s_G, out);  // eq. 4 / eq. 7 for every output at once
}

void LssvmMotionModel::compute_with_derivative(const Eigen::Ref<const VectorXd>& s_G,
                                               const Eigen::Ref<const VectorXd>& direction, double /*fd_step*/,
                                               Eigen::Ref<VectorXd> out, Eigen::Ref<VectorXd> dout) const noexcept {
  regressor_.predict_with_directional_derivative(s_G, direction, out, dout);
}

json LssvmMotionModel::to_json() const {
  json j = MotionModel::to_json();
  j["learner"] = "lssvm";
  j["kind"] = to_string(type());  // the registry's name (files without it load by learner and model_type)
  j["lssvm"] = lssvm_to_json(regressor_);
  return j;
}


std::unique_ptr<LssvmMotionModel> train(const Demonstrations& demos, const TrainOptions& options) {
  const VectorXd goal = checked_training_goal(demos, options.goal, options.stride);
  const TrainingPairs pairs = training_pairs(demos, options.type, goal, options.stride);
  return std::make_unique<LssvmMotionModel>(
      options.type, demos.names, goal, summarise_demos(demos, goal, options.stride),
      options.approx ? Lssvm::fit_nystrom(pairs.X, pairs.Y, options.lssvm, *options.approx)
                     : Lssvm::fit(pairs.X, pairs.Y, options.lssvm));
}

namespace detail {
namespace {

// The paper's LS-SVM of one formalism. sigma and C as given, or (when a grid is given) the grid point with
// the lowest leave-one-demonstration-out error; the formalisms have no rule of their own.
std::unique_ptr<MotionModel> learn_lssvm(ModelType type, const Demonstrations& demos, const LearnSettings& s,
                                         LearnReport* report) {
  const char* name = to_string(type);
  require_sigma_and_C_together(s, name);
  TrainOptions o;
  o.type = type;
  o.goal = s.goal;
  o.stride = s.stride;
  o.approx = s.approx;
  if (s.sigma) {
    o.lssvm = {*s.sigma, *s.C};
  } else if (!s.sigma_factors.empty() && !s.Cs.empty()) {
    const VectorXd goal = checked_training_goal(demos, s.goal, s.stride);
    const TrainingPairs p = training_pairs(demos, type, goal, s.stride);
    GridSearchOptions g;
    for (double f : s.sigma_factors) g.sigmas.push_back(f * summarise_demos(demos, goal, s.stride).extent);
    g.Cs = s.Cs;
    g.threads = s.threads;
    const GridSearchResult r = select_by_block_cv(p.X, p.Y, p.block, g);
    o.lssvm = r.best;
    o.goal = goal;
    report->chosen = {{"sigma", r.best.sigma}, {"C", r.best.C}, {"lodo_rms", r.best_score}, {"on_edge", r.on_edge}};
  } else {
    throw InvalidArgument(cat(name, " needs --sigma and --C"));
  }
  auto model = train(demos, o);
  report->fit = {{"training_pairs", static_cast<double>(model->regressor().size())},
                 {"rcond", model->regressor().fit_info().rcond}};
  return model;
}

ModelKind lssvm_kind(ModelType type, std::string description) {
  ModelKind k;
  k.name = to_string(type);
  k.description = std::move(description);
  k.type = type;
  k.stable = false;
  k.learner = "lssvm";
  k.learn = [type](const Demonstrations& d, const LearnSettings& s, LearnReport* r) { return learn_lssvm(type, d, s, r); };
  k.load = [](ModelHeader h, const json& m, const std::string& where) -> std::unique_ptr<MotionModel> {
    Lssvm reg = lssvm_from_json(get_key(m, "lssvm", where), where + ": key 'lssvm'");
    try {
      return std::make_unique<LssvmMotionModel>(h.type, std::move(h.names), std::move(h.goal), h.demos,
                                                std::move(reg));
    } catch (const InvalidArgument& e) {
      throw InputError(cat(where, ": ", e.what()));
    }
  };
  return k;
}

}  // namespace

std::vector<ModelKind> lssvm_kinds() {
  return {lssvm_kind(ModelType::PositionRecursion, "LS-SVM position recursion x_{i+1} = f(x_i) (paper eq. 1)"),
          lssvm_kind(ModelType::FirstOrderDs, "LS-SVM first-order DS xdot = f(x) (paper eq. 2)"),
          lssvm_kind(ModelType::SecondOrderDs, "LS-SVM second-order DS [xdot, xddot] = f(x, xdot) (paper eq. 2, 7)")};
}

}  // namespace detail
}  // namespace lspbd
