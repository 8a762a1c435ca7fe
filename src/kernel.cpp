#include "lspbd/kernel.hpp"

namespace lspbd {

Eigen::MatrixXd kernel_matrix(const Eigen::Ref<const Eigen::MatrixXd>& X, const GaussianKernel& kernel) {
  return kernel_matrix(X, X, kernel);
}

Eigen::MatrixXd kernel_matrix(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const GaussianKernel& kernel) {
  const double g = 1.0 / (kernel.sigma * kernel.sigma);
  Eigen::MatrixXd K(A.rows(), B.rows());
  // Differences, not |a|^2 - 2ab + |b|^2: the expanded form loses digits for nearby points.
  const Eigen::MatrixXd Bt = B.transpose();
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    K.row(i) = (-g * (Bt.colwise() - A.row(i).transpose()).colwise().squaredNorm().array()).exp().matrix();
  }
  return K;
}

}  // namespace lspbd
