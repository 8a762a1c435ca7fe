#pragma once
// LS-SVM regression (paper eq. 3-6): f(x) = sum_i alpha_i k(x_i, x) + b, with the Gaussian kernel of
// eq. 6 and the dual solution with bias of eq. 5. Multi-output: one Cholesky factorisation of K + I/C
// serves every output column (identical to fitting each output on its own).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "lspbd/core/kernel.hpp"

namespace lspbd {

//! Hyperparameters of an LS-SVM.
struct LssvmParams {
  double sigma = 1.0;  //!< Gaussian kernel width (eq. 6), in input units; > 0
  double C = 1.0;      //!< penalty of the training errors (eq. 3); > 0
  //! With the bias b of eq. 3-5 (the paper's model). false: f(x) = sum_i alpha_i k(x_i, x), alpha = (K + I/C)^-1 Y,
  //! which tends to 0 far from the data (what a residual on top of a prior needs).
  bool bias = true;
};

//! What a fit saw, for diagnostics.
struct LssvmFitInfo {
  double rcond = 0.0;          //!< reciprocal condition number estimate of K + I/C (1 = perfect, ~1e-16 = singular)
  Eigen::Index landmarks = 0;  //!< 0: the exact dual solution; m > 0: a Nystrom fit with m landmarks
};

//! The fixed-size LS-SVM (Suykens et al.): m landmarks, a Nystrom feature map, and the primal problem.
struct NystromOptions {
  Eigen::Index landmarks = 500;  //!< m; at most N
  unsigned seed = 1;             //!< for the k-means++ choice of the landmarks
};

//! Threads an exact fit may use when it runs outside lspbd's own parallel loops (the kernel fill and the
//! threaded LAPACK factorisation, from N = 768 on): 0 = OpenBLAS's own count (every core, or
//! OPENBLAS_NUM_THREADS), the default. Process-wide, as OpenBLAS's setting is: e.g. 1 in a controller
//! process whose other core must stay free. Fits inside lspbd's parallel loops always use one core each.
void set_fit_threads(int threads) noexcept;
//! The threads an exact fit made on this thread uses now (1 inside a parallel_for job, and without LAPACK).
[[nodiscard]] int fit_threads() noexcept;

//! A trained LS-SVM regressor. Immutable after fit; every const member is thread-safe.
class Lssvm {
 public:
  Lssvm() = default;

  //! Fits to the rows of X (N x d inputs) and Y (N x m outputs). Throws InvalidArgument on bad
  //! parameters or data, NumericalError when K + I/C cannot be factorised.
  [[nodiscard]] static Lssvm fit(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                 const LssvmParams& params);

  //! Fixed-size LS-SVM for large N: m landmarks chosen by k-means++ seeding on the inputs (D^2 sampling,
  //! seeded), the feature map phi(x) = S^-1/2 U^T k_m(x) from K_mm = U S U^T, and the primal problem of
  //! eq. 3 with bias in phi's space, solved in O(N m^2). The result is an ordinary model whose support set
  //! is the landmarks, so it predicts in O(m). Same errors as fit().
  [[nodiscard]] static Lssvm fit_nystrom(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                         const Eigen::Ref<const Eigen::MatrixXd>& Y, const LssvmParams& params,
                                         const NystromOptions& options = {});

  //! Builds a model from its parts (as read from a file). Validates sizes and values.
  [[nodiscard]] static Lssvm from_parts(const LssvmParams& params, Eigen::MatrixXd support, Eigen::MatrixXd alpha,
                                        Eigen::VectorXd bias, LssvmFitInfo info = {});

  //! f(x) for one input x (size input_dim()) into out (size output_dim()). Allocates nothing and
  //! throws nothing: the real-time path. Sizes are the caller's responsibility (asserted in debug).
  void predict(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const noexcept;

  //! f(x) into out and its directional derivative along v, d/dh f(x + h v) at h = 0 = J_f(x) v, into dout
  //! (size output_dim()), in one pass over the samples: the Gaussian kernel's derivative is
  //! -2 / sigma^2 k_i (x - x_i) . v, so value and derivative share the exp. Exact up to round-off; for the
  //! fixed-size model too (its support set is the landmarks). No allocation, no throw, as predict.
  void predict_with_directional_derivative(const Eigen::Ref<const Eigen::VectorXd>& x,
                                           const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> out,
                                           Eigen::Ref<Eigen::VectorXd> dout) const noexcept;

  //! f at every row of X (M x d); returns M x m. Throws InvalidArgument on a size mismatch.
  [[nodiscard]] Eigen::MatrixXd predict(const Eigen::Ref<const Eigen::MatrixXd>& X) const;

  [[nodiscard]] Eigen::Index input_dim() const noexcept { return support_.cols(); }
  [[nodiscard]] Eigen::Index output_dim() const noexcept { return alpha_.cols(); }
  [[nodiscard]] Eigen::Index size() const noexcept { return support_.rows(); }  //!< N, training samples
  [[nodiscard]] bool empty() const noexcept { return support_.rows() == 0; }
  [[nodiscard]] const LssvmParams& params() const noexcept { return params_; }
  [[nodiscard]] const LssvmFitInfo& fit_info() const noexcept { return info_; }

  //! Training inputs, N x d (one row a sample).
  [[nodiscard]] const Eigen::MatrixXd& support() const noexcept { return support_; }
  //! Dual coefficients, N x m (eq. 5).
  [[nodiscard]] const Eigen::MatrixXd& alpha() const noexcept { return alpha_; }
  //! Bias per output, m (eq. 5).
  [[nodiscard]] const Eigen::VectorXd& bias() const noexcept { return bias_; }

 private:
  LssvmParams params_;
  LssvmFitInfo info_;
  Eigen::MatrixXd support_;  // N x d, column-major: each input dimension contiguous along the samples
  Eigen::MatrixXd alpha_;    // N x m, column-major: each output's coefficients contiguous
  Eigen::VectorXd bias_;     // m
};

//! Closed-form leave-one-out residuals y_i - f^(-i)(x_i), N x m, without refitting: r_i = alpha_i / (A^-1)_ii
//! with A the bordered KKT matrix [[0, 1^T], [1, K + I/C]] (A = K + I/C without bias). Misleading on densely sampled
//! demonstrations (neighbours are near-duplicates): prefer block_residuals with a block per demonstration.
[[nodiscard]] Eigen::MatrixXd loo_residuals(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                            const Eigen::Ref<const Eigen::MatrixXd>& Y, const LssvmParams& params);

//! Closed-form leave-one-block-out residuals, N x m: the residuals of block B are ((A^-1)_BB)^-1 alpha_B,
//! equal to y_B - f^(-B)(x_B) of the model refitted without B. block[i] names the block of sample i
//! (any integers; blocks need not be contiguous). At least two blocks are needed.
//! Both ways give the same residuals (to round-off); Auto takes the one with fewer flops: refits for a few
//! large blocks (one per demonstration), the closed form for many small ones.
enum class BlockCvMethod { Auto, ClosedForm, Refit };
[[nodiscard]] Eigen::MatrixXd block_residuals(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                              const Eigen::Ref<const Eigen::MatrixXd>& Y, const std::vector<int>& block,
                                              const LssvmParams& params, BlockCvMethod method = BlockCvMethod::Auto);

//! Leave-one-block-out residuals at one sigma for several C from one eigendecomposition K = Q diag(lambda) Q^T:
//! (K + I/C)^-1 = Q diag(1 / (lambda + 1/C)) Q^T serves every C. The eigendecomposition costs about 14
//! Cholesky factorisations of K (measured: bench/README.md), then each C costs about sum_B N b^2 / 2 flops
//! plus N^2 (m + 1): it pays over many C values, and at once for leave-one-out (one block per sample).
//! residuals[k] is for Cs[k] (as block_residuals returns it) or empty with the reason in errors[k] when
//! that C is numerically singular. The C values run on `threads` threads (0 = every core).
struct BlockResidualsForEachC {
  std::vector<Eigen::MatrixXd> residuals;
  std::vector<std::string> errors;
};
[[nodiscard]] BlockResidualsForEachC block_residuals_for_each_C(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                                                const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                                                const std::vector<int>& block, double sigma,
                                                                const std::vector<double>& Cs, bool bias = true,
                                                                int threads = 0);

//! Root mean square of every entry of a residual matrix.
[[nodiscard]] double rms(const Eigen::Ref<const Eigen::MatrixXd>& residuals) noexcept;

}  // namespace lspbd
