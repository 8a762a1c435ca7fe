#pragma once
// The model kinds lspbd can learn, by name: the paper's three LS-SVM formalisms (position, ds1, ds2), the
// stabilised first-order DS (prior-ds1, stable-ds1) and GMR (gmr). Every user -- `lspbd train`, `lspbd
// models`, task files, the LASA benchmark, Python and the model-file reader -- asks this one list, so a new
// model is one source file (its kind) plus one line in src/motion/registry.cpp.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lspbd/io/demonstrations.hpp"
#include "lspbd/learn/clf.hpp"
#include "lspbd/learn/lssvm.hpp"
#include "lspbd/motion/motion_model.hpp"

namespace lspbd {

//! What a kind learns with. Unset sigma and C: the kind's own rule (a leave-one-demonstration-out grid);
//! kinds without a rule (position, ds1, ds2) need both unless a grid is given here.
struct LearnSettings {
  std::optional<double> sigma, C;
  std::optional<Eigen::VectorXd> goal;   //!< default: the mean of the demos' last positions
  int stride = 1;                        //!< keep every stride-th sample after differencing
  std::optional<NystromOptions> approx;  //!< LS-SVM kinds: a fixed-size (Nystrom) LS-SVM
  int threads = 0;                       //!< for a grid search; 0 = every core
  //! The leave-one-demonstration-out grid when sigma and C are unset: sigma = factor x the demos' extent.
  //! Empty: the kind's own grid (the LS-SVM formalisms have none and then need sigma and C).
  std::vector<double> sigma_factors, Cs;
  double floor_radius = 0;  //!< stable-ds1: r of the CLF's speed floor; 0 = the kind's rule
  //! stable-ds1/2: the CLF's decay rate gamma as this factor x the demos' median |xdot| / |x - goal| (V decays
  //! at least like exp(-gamma t), |x| like exp(-gamma t / 2)); unset: the kind's 0.1 (StableDsOptions).
  std::optional<double> convergence_rate_factor;
  //! stable-ds1/2: this CLF instead of fitting one (a model's lyapunov_function(), for leave-one-out folds that
  //! vary the residual only); unset: fitted.
  std::optional<Wsaqf> clf;
  int max_components = 10;  //!< gmr: BIC chooses among 1 .. max components
};

//! What training chose (sigma, C, components, ...) and what the fit measured (training pairs, rcond, ...).
struct LearnReport {
  std::vector<std::pair<std::string, double>> chosen;
  std::vector<std::pair<std::string, double>> fit;
  //! Wall time of each step, seconds ("selection", "fit", "clf"; the kinds that time them).
  std::vector<std::pair<std::string, double>> seconds;
};

//! The part of a model file every kind shares (MotionModel::to_json), read before the kind's own keys.
struct ModelHeader {
  ModelType type{};
  std::vector<std::string> names;
  Eigen::VectorXd goal;
  DemoSummary demos;
};

//! One model kind.
struct ModelKind {
  std::string name;         //!< the public name: `lspbd train --model-type`, task files, LASA methods
  std::string description;  //!< one line, for `lspbd models`
  ModelType type{};         //!< the formalism it encodes
  bool stable = false;      //!< converges to the goal from every start by construction
  //! Learns a model; the report (may be null) gets what training chose. Throws InvalidArgument / NumericalError.
  std::function<std::unique_ptr<MotionModel>(const Demonstrations&, const LearnSettings&, LearnReport*)> learn;
  std::string learner;  //!< the model file's "learner" key
  //! A model from its file's "model" object, the shared part already read; `where` prefixes messages.
  std::function<std::unique_ptr<MotionModel>(ModelHeader, const nlohmann::json&, const std::string& where)> load;
};

//! Every kind, in a fixed order (the LS-SVM formalisms first).
[[nodiscard]] const std::vector<ModelKind>& model_kinds();
//! The kind called `name`; throws InvalidArgument naming every accepted name.
[[nodiscard]] const ModelKind& model_kind(const std::string& name);
//! The kinds' names joined by ", " (for messages and help texts).
[[nodiscard]] std::string model_kind_names();
//! "position", "first order" or "second order".
[[nodiscard]] const char* order_name(ModelType type) noexcept;
//! model_kind(kind).learn(demos, settings, report), with the report optional.
[[nodiscard]] std::unique_ptr<MotionModel> learn_model(const std::string& kind, const Demonstrations& demos,
                                                       const LearnSettings& settings = {},
                                                       LearnReport* report = nullptr);

}  // namespace lspbd
