#pragma once
// The Gaussian kernel of the paper, eq. 6: k(a, b) = exp(-|a - b|^2 / sigma^2).
// Note sigma^2, not 2 sigma^2: sigma values from the paper can be used as they are.
#include <Eigen/Core>

namespace lspbd {

//! Gaussian kernel with width sigma (same unit as the inputs).
struct GaussianKernel {
  double sigma = 1.0;  //!< kernel width, in input units; > 0

  //! k(a, b), eq. 6.
  [[nodiscard]] double operator()(const Eigen::Ref<const Eigen::VectorXd>& a,
                                  const Eigen::Ref<const Eigen::VectorXd>& b) const noexcept {
    return std::exp(-(a - b).squaredNorm() / (sigma * sigma));
  }
};

//! The N x N kernel matrix of the rows of X (N x d), eq. 6.
[[nodiscard]] Eigen::MatrixXd kernel_matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, const GaussianKernel& kernel);

//! The M x N cross-kernel matrix between the rows of A (M x d) and B (N x d).
[[nodiscard]] Eigen::MatrixXd kernel_matrix(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                            const Eigen::Ref<const Eigen::MatrixXd>& B, const GaussianKernel& kernel);

}  // namespace lspbd
