#pragma once
// The paper's comparison class (Calinon's GMM + GMR): a Gaussian mixture over the joint [x, xdot] of the
// demonstrations, fitted by EM from a k-means++ start with a covariance floor, its size chosen by BIC,
// and Gaussian mixture regression xdot = E[xdot | x] as a first-order DS behind the MotionModel interface.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "lspbd/motion_model.hpp"

namespace lspbd {

//! EM settings.
struct GmmOptions {
  int components = 3;  //!< K >= 1
  unsigned seed = 1;   //!< k-means++ seeding
  int restarts = 3;    //!< EM runs from different seeds; the highest likelihood is kept
  int max_iterations = 300;
  double tolerance = 1e-7;  //!< stop when the mean log-likelihood per sample improves by less
  //! Added to every covariance's diagonal after each M step, as a fraction of the data's mean variance
  //! per dimension: keeps components from collapsing onto a line of samples.
  double covariance_floor = 1e-4;
};

//! A Gaussian mixture in D dimensions.
struct Gmm {
  Eigen::VectorXd weights;                   //!< K priors, sum 1
  std::vector<Eigen::VectorXd> means;        //!< K means, D each
  std::vector<Eigen::MatrixXd> covariances;  //!< K covariances, D x D, positive definite
  double log_likelihood = 0;                 //!< total over the training samples
  int iterations = 0;                        //!< EM iterations of the kept run

  [[nodiscard]] int components() const noexcept { return static_cast<int>(weights.size()); }
  [[nodiscard]] Eigen::Index dim() const noexcept { return means.empty() ? 0 : means[0].size(); }
  //! Free parameters: K - 1 + K D + K D (D + 1) / 2.
  [[nodiscard]] double parameter_count() const noexcept;
};

//! EM on the rows of X (N x D). Throws InvalidArgument on bad options or data (N < K, non-finite values).
[[nodiscard]] Gmm fit_gmm(const Eigen::Ref<const Eigen::MatrixXd>& X, const GmmOptions& options);

//! Total log-likelihood of the rows of X under the mixture.
[[nodiscard]] double log_likelihood(const Gmm& gmm, const Eigen::Ref<const Eigen::MatrixXd>& X);

//! Bayesian information criterion: -2 log L + p ln N (lower is better).
[[nodiscard]] double bic(const Gmm& gmm, const Eigen::Ref<const Eigen::MatrixXd>& X);

//! The mixture of min_k..max_k components with the lowest BIC, and the BIC of each size tried.
struct BicSelection {
  Gmm best;
  std::vector<double> bic;  //!< bic[k - min_k]
  int min_k = 1;
};
[[nodiscard]] BicSelection select_gmm_by_bic(const Eigen::Ref<const Eigen::MatrixXd>& X, int min_k, int max_k,
                                             const GmmOptions& options = {});

//! The largest mixture a GMR model evaluates without allocating.
inline constexpr int kMaxGmrComponents = 64;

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
};

//! Fits the mixture to the ds1 training pairs of the demos (see training_pairs) and wraps it as a DS.
[[nodiscard]] std::unique_ptr<GmrMotionModel> train_gmr(const Demonstrations& demos, const GmrTrainOptions& options);

//! The GMR model from its JSON (the "gmm" part written by to_json); `where` prefixes messages.
[[nodiscard]] std::unique_ptr<GmrMotionModel> gmr_from_json(std::vector<std::string> names, Eigen::VectorXd goal,
                                                            DemoSummary summary, const nlohmann::json& gmm,
                                                            const std::string& where);

}  // namespace lspbd
