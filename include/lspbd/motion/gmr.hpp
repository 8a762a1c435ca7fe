#pragma once
// Gaussian mixture regression (the paper's comparison class, Calinon's GMM + GMR): xdot = E[xdot | x] under a
// mixture over the joint [x, xdot] of the demonstrations (learn/gmm.hpp), as a first-order DS behind the
// MotionModel interface.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "lspbd/learn/gmm.hpp"
#include "lspbd/motion/motion_model.hpp"

namespace lspbd {

//! GMR as a first-order DS in the goal frame: the mixture is over [x - goal, xdot].
class GmrMotionModel final : public MotionModel {
 public:
  GmrMotionModel(std::vector<std::string> names, Eigen::VectorXd goal, DemoSummary summary, Gmm gmm);
  [[nodiscard]] const Gmm& gmm() const noexcept { return gmm_; }
  [[nodiscard]] nlohmann::json to_json() const override;

 protected:
  void compute(const Eigen::Ref<const Eigen::VectorXd>& s_G, Eigen::Ref<Eigen::VectorXd> out) const noexcept override;

 private:
  Gmm gmm_;
  // Per component, precomputed for the query: mu_x, L_xx^-1 (S_xx = L L^T), S_yx S_xx^-1, mu_y, and
  // log(w) - log det L - d/2 log(2 pi).
  std::vector<Eigen::VectorXd> mu_x_, mu_y_;
  std::vector<Eigen::MatrixXd> l_inv_, gain_;
  Eigen::VectorXd log_scale_;
};

//! How a GMR model is trained.
struct GmrTrainOptions {
  int min_components = 1;
  int max_components = 10;              //!< BIC chooses in [min, max]
  GmmOptions em{};                      //!< components is ignored (BIC chooses it)
  std::optional<Eigen::VectorXd> goal;  //!< default: the mean of the demos' last positions
  int stride = 1;
  int threads = 0;  //!< the BIC's candidate K in parallel (0: every core; the choice does not depend on it)
};

//! Fits the mixture to the ds1 training pairs of the demos (see training_pairs) and wraps it as a DS.
[[nodiscard]] std::unique_ptr<GmrMotionModel> train_gmr(const Demonstrations& demos, const GmrTrainOptions& options);

//! The GMR model from its JSON (the "gmm" part written by to_json); `where` prefixes messages.
[[nodiscard]] std::unique_ptr<GmrMotionModel> gmr_from_json(std::vector<std::string> names, Eigen::VectorXd goal,
                                                            DemoSummary summary, const nlohmann::json& gmm,
                                                            const std::string& where);

}  // namespace lspbd
