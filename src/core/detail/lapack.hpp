#pragma once
// The exact fit's Cholesky factorisation through LAPACK (OpenBLAS: blocked, and threaded over every core),
// when lspbd was built with it (LSPBD_USE_OPENBLAS, the default). Eigen's LLT runs on one core only: its
// blocked algorithm updates the trailing matrix with kernels Eigen does not parallelise.
#include <Eigen/Core>

namespace lspbd::detail {

//! Built with LAPACK.
[[nodiscard]] bool lapack_available() noexcept;
//! The threads the BLAS will use for one call (OpenBLAS honours OPENBLAS_NUM_THREADS); 1 without LAPACK.
[[nodiscard]] int lapack_threads() noexcept;
//! Sets them for the whole process (OpenBLAS has one setting); 0 restores the count it started with.
void set_lapack_threads(int threads) noexcept;
//! H = L L^T from H's lower triangle, L written over it (dpotrf), and the reciprocal condition number of H
//! in the 1-norm (dpocon, as Eigen's LLT::rcond). False when H is not positive definite.
[[nodiscard]] bool cholesky_lower_in_place(Eigen::MatrixXd& H, double& rcond);
//! A = Q diag(w) Q^T from A's lower triangle: eigenvalues w ascending, eigenvectors written over A (dsyevd,
//! divide and conquer). False when LAPACK reports a failure to converge.
[[nodiscard]] bool symmetric_eigen_in_place(Eigen::MatrixXd& A, Eigen::VectorXd& w);
//! B = H^-1 B with H's factor L in the lower triangle of `factor` (dpotrs).
void cholesky_solve_in_place(const Eigen::MatrixXd& factor, Eigen::MatrixXd& B);
//! B = H^-1 B from H's lower triangle (H itself untouched) by mixed precision: H's Cholesky factor in single
//! precision (spotrf, twice as fast as dpotrf), then iterative refinement with residuals in double (Moler
//! 1967; LAPACK's dsposv does the same) until each column's residual is at double precision's level,
//! ||b - H x||_inf <= ||x||_inf ||H||_inf eps sqrt(n). rcond is the single factor's 1-norm estimate (spocon).
//! False, with B unchanged, when it cannot be trusted to converge: H not positive definite in single
//! precision, its condition number above 1e5 (refinement gains about log10(1 / (cond eps_single)) digits
//! per step), or no convergence in 10 steps. The caller then factorises in double.
[[nodiscard]] bool refined_cholesky_solve(const Eigen::MatrixXd& H, Eigen::MatrixXd& B, double& rcond);

}  // namespace lspbd::detail
