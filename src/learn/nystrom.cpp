// The fixed-size LS-SVM (Suykens et al.): k-means++ landmarks, a Nystrom feature map and the primal
// normal equations, for N beyond what the exact N x N dual fits.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <vector>

#include "core/detail/format.hpp"
#include "learn/detail/kmeanspp.hpp"
#include "learn/detail/lssvm_checks.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/kernel.hpp"
#include "lspbd/learn/lssvm.hpp"

namespace lspbd {

using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

Lssvm Lssvm::fit_nystrom(const Eigen::Ref<const MatrixXd>& X, const Eigen::Ref<const MatrixXd>& Y,
                         const LssvmParams& params, const NystromOptions& options) {
  detail::check_params(params);
  detail::check_data(X, Y);
  if (options.landmarks < 1)
    throw InvalidArgument(cat("LS-SVM: Nystrom needs at least 1 landmark, got ", options.landmarks));
  const Index n = X.rows(), mo = Y.cols();
  const std::vector<Index> idx = detail::kmeanspp(X, std::min(options.landmarks, n), options.seed);
  const MatrixXd Z = X(idx, Eigen::all);  // m x d landmarks
  const GaussianKernel kernel{params.sigma};
  // K_mm = U S U^T; keep the directions above round-off (close landmarks make K_mm nearly singular).
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(kernel_matrix(Z, kernel));
  const VectorXd& S = eig.eigenvalues();
  const double floor = 1e-12 * S.maxCoeff();
  Index first = 0;
  while (first < S.size() && S(first) <= floor) ++first;
  const MatrixXd T = eig.eigenvectors().rightCols(S.size() - first) *
                     S.tail(S.size() - first).cwiseSqrt().cwiseInverse().asDiagonal();  // phi(x) = T^T k_m(x)
  const Index r = T.cols();
  // The primal normal equations in [w; b], with Phi = K_nm T (never formed: the N x m products come first):
  // [[Phi^T Phi + I/C, Phi^T 1], [1^T Phi, N]] [w; b] = [Phi^T Y; 1^T Y].
  MatrixXd G = MatrixXd::Zero(Z.rows(), Z.rows());
  MatrixXd KtY = MatrixXd::Zero(Z.rows(), mo);
  VectorXd Kt1 = VectorXd::Zero(Z.rows());
  constexpr Index kBlock = 4096;  // K_nm in row blocks: memory O(block x m), not O(N x m)
  for (Index start = 0; start < n; start += kBlock) {
    const Index rows = std::min(kBlock, n - start);
    const MatrixXd Kb = kernel_matrix(X.middleRows(start, rows), Z, kernel);
    G.selfadjointView<Eigen::Lower>().rankUpdate(Kb.transpose());
    KtY.noalias() += Kb.transpose() * Y.middleRows(start, rows);
    Kt1.noalias() += Kb.colwise().sum().transpose();
  }
  G = G.selfadjointView<Eigen::Lower>();
  MatrixXd A(r + 1, r + 1);
  A.topLeftCorner(r, r) = T.transpose() * G * T;
  A.topLeftCorner(r, r).diagonal().array() += 1.0 / params.C;
  A.topRightCorner(r, 1) = T.transpose() * Kt1;
  A.bottomLeftCorner(1, r) = A.topRightCorner(r, 1).transpose();
  A(r, r) = static_cast<double>(n);
  MatrixXd rhs(r + 1, mo);
  rhs.topRows(r) = T.transpose() * KtY;
  rhs.row(r) = Y.colwise().sum();
  if (!params.bias) {  // the primal without b: drop its row and column
    A.conservativeResize(r, r);
    rhs.conservativeResize(r, mo);
  }
  Eigen::LDLT<MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success)
    throw NumericalError(
        cat("LS-SVM: the Nystrom system could not be solved for sigma=", params.sigma, ", C=", params.C));
  const MatrixXd wb = ldlt.solve(rhs);
  Lssvm model;
  model.params_ = params;
  model.info_.rcond = ldlt.rcond();
  model.info_.landmarks = Z.rows();
  model.support_ = Z;
  model.alpha_ = T * wb.topRows(r);  // f(x) = w^T phi(x) + b = sum_j (T w)_j k(z_j, x) + b
  model.bias_ = params.bias ? VectorXd(wb.row(r).transpose()) : VectorXd::Zero(mo);
  if (!model.alpha_.allFinite() || !model.bias_.allFinite())
    throw NumericalError(cat("LS-SVM: the Nystrom solution overflowed for sigma=", params.sigma, ", C=", params.C));
  return model;
}

}  // namespace lspbd
