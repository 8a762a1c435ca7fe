#pragma once
// Gaussian mixture models (the learning half of Calinon's GMM + GMR): EM from a k-means++ start with a
// covariance floor, and the number of components chosen by BIC. GMR itself is a motion model (motion/gmr.hpp).
#include <Eigen/Core>
#include <vector>

namespace lspbd {

//! The largest mixture a GMR model evaluates without allocating.
inline constexpr int kMaxGmrComponents = 64;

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
//! The candidate K are fitted on up to `threads` threads (0: every core), each with its own seeds, so the
//! choice does not depend on the count.
[[nodiscard]] BicSelection select_gmm_by_bic(const Eigen::Ref<const Eigen::MatrixXd>& X, int min_k, int max_k,
                                             const GmmOptions& options = {}, int threads = 0);

}  // namespace lspbd
