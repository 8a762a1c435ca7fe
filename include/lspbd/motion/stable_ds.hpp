#pragma once
// Stabilised first-order DS behind the MotionModel interface (the LASA benchmark's lssvm-prior and
// lssvm-clf): a linear attractor prior f0(x) = A x (goal frame, A + A^T negative definite) with an LS-SVM
// without bias learning only the residual xdot - A x, so that far from the data f falls back to the
// attractor instead of drifting at the bias; and optionally a learned CLF that corrects, at run time,
// wherever f would not decrease V at the rate rho(x) (clf.hpp).
#include <Eigen/Core>
#include <memory>
#include <optional>

#include "lspbd/learn/clf.hpp"
#include "lspbd/learn/model_selection.hpp"
#include "lspbd/motion/motion_model.hpp"

namespace lspbd {

//! Least squares A for xdot = A x over the samples (on the directions they span: kUnspannedShare), then its
//! symmetric part's eigenvalues clamped to <= -margin (the skew part kept): x^T A x <= -margin |x|^2, so
//! |x| decays along f0 from anywhere.
[[nodiscard]] Eigen::MatrixXd fit_linear_attractor(const Eigen::Ref<const Eigen::MatrixXd>& X_G,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& Xdot, double margin);

class StableDsModel final : public MotionModel {
 public:
  //! A: d x d prior (zeros: none); residual: an LS-SVM from x (goal frame) to xdot - A x; clf optional.
  StableDsModel(std::vector<std::string> names, Eigen::VectorXd goal, DemoSummary summary, Eigen::MatrixXd A,
                Lssvm residual, std::optional<Wsaqf> clf = std::nullopt, ClfCorrection correction = {});

  [[nodiscard]] const Eigen::MatrixXd& attractor() const noexcept { return A_; }
  [[nodiscard]] const Lssvm& residual() const noexcept { return residual_; }
  [[nodiscard]] const std::optional<Wsaqf>& clf() const noexcept { return clf_; }
  [[nodiscard]] const ClfCorrection& correction() const noexcept { return correction_; }
  //! With the CLF: V decays at least like exp(-gamma t) and V grows quadratically, so |x| like exp(-gamma t / 2).
  [[nodiscard]] double guaranteed_rate() const noexcept override { return clf_ ? 0.5 * correction_.gamma : 0.0; }
  [[nodiscard]] nlohmann::json to_json() const override;
  //! The CLF, when the model has one.
  [[nodiscard]] bool has_lyapunov() const noexcept override { return clf_.has_value(); }
  [[nodiscard]] const Wsaqf* lyapunov_function() const noexcept override { return clf_ ? &*clf_ : nullptr; }

  //! f without the CLF correction (A x + residual), goal frame; for diagnostics.
  void uncorrected(const Eigen::Ref<const Eigen::VectorXd>& x_G, Eigen::Ref<Eigen::VectorXd> out) const noexcept;

 protected:
  void compute(const Eigen::Ref<const Eigen::VectorXd>& s_G, Eigen::Ref<Eigen::VectorXd> out) const noexcept override;
  double compute_lyapunov(const Eigen::Ref<const Eigen::VectorXd>& x_G,
                          Eigen::Ref<Eigen::VectorXd> grad) const noexcept override {
    return clf_->value_gradient(x_G, grad);
  }
  //! Analytic (fd_step unused): A d + the residual's derivative in the LS-SVM's one pass, then the CLF
  //! correction's derivative by the chain rule (correct_velocity_with_derivative).
  void compute_with_derivative(const Eigen::Ref<const Eigen::VectorXd>& s_G,
                               const Eigen::Ref<const Eigen::VectorXd>& direction, double fd_step,
                               Eigen::Ref<Eigen::VectorXd> out,
                               Eigen::Ref<Eigen::VectorXd> dout) const noexcept override;

 private:
  Eigen::MatrixXd A_;
  Lssvm residual_;
  std::optional<Wsaqf> clf_;
  ClfCorrection correction_;
};

//! The stated rules (no per-task tuning), from the training demonstrations only.
struct StableDsOptions {
  bool prior = true;  //!< fit the linear attractor (false: A = 0, a no-bias LS-SVM alone)
  bool clf = false;   //!< learn a WSAQF and correct with it
  //! The residual's sigma and C: leave-one-demonstration-out over this grid (sigmas in units of the
  //! demos' extent are multiplied by it), or fixed when set.
  std::optional<LssvmParams> lssvm;
  std::vector<double> sigma_factors = default_sigma_factors();
  std::vector<double> Cs = default_Cs();
  //! Condition the residual on r(goal) = 0 (the goal an equilibrium before the correction; docs/design.md,
  //! "The residual at the goal"); false: the plain LS-SVM fit, as before 2026-12-18.
  bool anchor_goal = true;
  double margin_factor = 0.1;  //!< attractor margin = factor * median |xdot| / |x| over the samples, 1/s
  ClfFitOptions clf_fit{};
  std::optional<Wsaqf> clf_given;       //!< with clf: this CLF instead of fitting one
  double gamma_factor = 0.1;            //!< gamma = factor * median |xdot| / |x|
  double v0_factor = 0.05;              //!< v0 = factor * median |xdot|
  double floor_radius = 0;              //!< r of the speed floor; 0 = 0.1 x the mean start distance from the goal
  std::optional<Eigen::VectorXd> goal;  //!< default: the mean of the demos' last positions
  int stride = 1;
  int threads = 0;  //!< for the grid search and the CLF fit's restarts (0: every core; results do not depend on it)
};

//! What training chose, for the report.
struct StableDsReport {
  LssvmParams lssvm;
  double lodo_rms = 0;  //!< of the residual at the chosen point (NaN when fixed)
  bool on_edge = false;
  double margin = 0;
  double violated_share = 0;  //!< CLF: share of training samples that increase V
  int clf_terms = 0;
  double selection_seconds = 0, fit_seconds = 0, clf_seconds = 0;  //!< wall time of each step
};

[[nodiscard]] std::unique_ptr<StableDsModel> train_stable_ds(const Demonstrations& demos,
                                                             const StableDsOptions& options,
                                                             StableDsReport* report = nullptr);

//! The model from its JSON (written by to_json); `where` prefixes messages.
[[nodiscard]] std::unique_ptr<StableDsModel> stable_ds_from_json(std::vector<std::string> names, Eigen::VectorXd goal,
                                                                 DemoSummary summary, const nlohmann::json& model,
                                                                 const std::string& where);

}  // namespace lspbd
