#include "lspbd/core/kernel.hpp"

#include "core/detail/kernel_column.hpp"

namespace lspbd {

Eigen::MatrixXd kernel_matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, const GaussianKernel& kernel) {
  return kernel_matrix(X, X, kernel);
}

Eigen::MatrixXd kernel_matrix(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const GaussianKernel& kernel) {
  const double g = 1.0 / (kernel.sigma * kernel.sigma);
  Eigen::MatrixXd K(A.rows(), B.rows());
  for (Eigen::Index j = 0; j < B.rows(); ++j) detail::kernel_column(A, 0, B, j, g, K.col(j));
  return K;
}

}  // namespace lspbd
