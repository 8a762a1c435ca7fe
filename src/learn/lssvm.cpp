#include "lspbd/learn/lssvm.hpp"

#include <unistd.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "core/detail/format.hpp"
#include "core/detail/huge_pages.hpp"
#include "core/detail/kernel_column.hpp"
#include "core/detail/kernel_row.hpp"
#include "core/detail/kernel_row_directional.hpp"
#include "core/detail/lapack.hpp"
#include "learn/detail/lssvm_checks.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/core/parse.hpp"

namespace lspbd {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace detail {

void check_params(const LssvmParams& p) {
  if (!(std::isfinite(p.sigma) && p.sigma > 0))
    throw InvalidArgument(cat("LS-SVM: sigma must be a finite number > 0, got ", p.sigma));
  if (!(std::isfinite(p.C) && p.C > 0)) throw InvalidArgument(cat("LS-SVM: C must be a finite number > 0, got ", p.C));
  if (p.sigma < 1 / kMaxMagnitude || p.sigma > kMaxMagnitude || p.C < 1 / kMaxMagnitude || p.C > kMaxMagnitude)
    throw InvalidArgument(
        cat("LS-SVM: sigma and C must lie between 1e-150 and 1e150, got sigma=", p.sigma, ", C=", p.C));
}

void check_data(const Eigen::Ref<const MatrixXd>& X, const Eigen::Ref<const MatrixXd>& Y) {
  if (X.rows() != Y.rows())
    throw InvalidArgument(cat("LS-SVM: X has ", X.rows(), " rows but Y has ", Y.rows(), " (one row per sample)"));
  if (X.rows() < 2) throw InvalidArgument(cat("LS-SVM: needs at least 2 samples, got ", X.rows()));
  if (X.cols() < 1 || Y.cols() < 1)
    throw InvalidArgument(cat("LS-SVM: X and Y need at least one column, got ", X.cols(), " and ", Y.cols()));
  for (Index i = 0; i < X.rows(); ++i) {
    if (!X.row(i).allFinite()) throw InvalidArgument(cat("LS-SVM: X row ", i, " has a NaN or infinite value"));
    if (!Y.row(i).allFinite()) throw InvalidArgument(cat("LS-SVM: Y row ", i, " has a NaN or infinite value"));
    if (X.row(i).cwiseAbs().maxCoeff() > kMaxMagnitude || Y.row(i).cwiseAbs().maxCoeff() > kMaxMagnitude)
      throw InvalidArgument(cat("LS-SVM: row ", i, " has a value beyond 1e150 in magnitude (rescale the data)"));
  }
}

}  // namespace detail
namespace {

using detail::cat;
using detail::check_data;
using detail::check_params;

// H = K + I/C, factorised in place. The matrix is symmetric positive definite in exact arithmetic;
// failure means 1/C is below round-off of K's spectrum (near-duplicate samples with a huge C).
constexpr double kMinRcond = 1e-13;  // below it a double-precision solve keeps no digit worth having

// Only the lower triangle: the Cholesky factorisation (and its norm for rcond) reads nothing else (the
// upper one is zeroed, not computed: half the exp calls of kernel_matrix). Columns are filled on `threads`
// threads (each column is one job, so the result does not depend on their number).
MatrixXd regularised_kernel(const Eigen::Ref<const MatrixXd>& X, double sigma, double ridge, int threads) {
  const Index n = X.rows();
  const double g = 1.0 / (sigma * sigma);
  MatrixXd H(n, n);
  detail::advise_huge_pages(H.data(), sizeof(double) * static_cast<size_t>(H.size()));
  parallel_for(static_cast<int>(n), threads, [&](int jj) {
    const Index j = jj;
    H.col(j).head(j).setZero();  // never read; defined all the same
    detail::kernel_column(X, j, X, j, g, H.col(j).tail(n - j));
    H(j, j) += ridge;
  });
  return H;
}

//! Limit: the share of the memory available when it starts (MemAvailable) that the exact LS-SVM fit and its
//! leave-one-out may take for their N x N matrices; LSPBD_MEMORY_LIMIT_GIB (GiB) sets the limit instead.
constexpr double kMemoryLimitShare = 0.8;

double memory_limit_bytes() {
  if (const char* env = std::getenv("LSPBD_MEMORY_LIMIT_GIB"))
    return parse_real(env, "LSPBD_MEMORY_LIMIT_GIB (GiB)", 1e-3, 1e6) * 1073741824.0;
  if (std::FILE* f = std::fopen("/proc/meminfo", "r")) {
    char line[256];
    double kib = -1;
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "MemAvailable: %lf kB", &kib) == 1) break;
    std::fclose(f);
    if (kib > 0) return kMemoryLimitShare * kib * 1024;
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? kMemoryLimitShare * static_cast<double>(pages) * static_cast<double>(page)
                               : 16.0 * 1073741824.0;
}

// Before allocating `copies` N x N matrices of doubles: a size the machine cannot hold is a message naming it
// and what to do, not std::bad_alloc (or the kernel's OOM killer) after minutes.
// Inside a parallel loop (model selection's grid, experiment draws) every worker holds its own matrices at
// once: the need is counted for all of them.
double kernel_memory_need(Index n, double copies) {
  return 8.0 * static_cast<double>(n) * static_cast<double>(n) * copies * parallel_workers();
}
bool kernel_memory_fits(Index n, double copies) { return kernel_memory_need(n, copies) <= memory_limit_bytes(); }

void check_kernel_memory(Index n, int copies) {
  const auto fixed = [](double v) { return std::round(v * 10) / 10; };  // GiB to 0.1
  const int workers = parallel_workers();
  const double gib = 1073741824.0, need = kernel_memory_need(n, copies);
  const double limit = memory_limit_bytes();
  if (need <= limit) return;
  const double nystrom = 8.0 * static_cast<double>(n) * 2000 * 2 / gib;
  const std::string each = workers == 1 ? "" : cat(" in each of ", workers, " parallel workers (--threads)");
  throw InputError(cat(
      "LS-SVM: the exact fit of ", n, " pairs needs ", copies == 1 ? std::string("a matrix") : cat(copies, " matrices"),
      " of ", n, " x ", n, each, " (", fixed(need / gib), " GiB), more than the memory limit of ", fixed(limit / gib),
      " GiB; use fewer pairs (lspbd train: --training-rate or --stride) or the approximate fit ",
      "(--approx nystrom:2000, about ", fixed(nystrom), " GiB), or set LSPBD_MEMORY_LIMIT_GIB to raise the limit"));
}

// Below this N one thread fills and factorises faster than two start (and the BLAS's threads wake).
constexpr Index kParallelFitMin = 768;

// H = K + I/C and its Cholesky factor L (H = L L^T) in H's lower triangle, in place: no second N x N matrix.
// The factorisation: LAPACK dpotrf on every core (OpenBLAS) for a large fit made outside lspbd's own
// parallel loops; Eigen's LLT on one core otherwise (small systems, and the fits a threaded grid search
// makes, which must not oversubscribe the cores nor depend on their number).
struct Factorised {
  MatrixXd H;
  double rcond = 0;
  bool lapack = false;

  Factorised(const Eigen::Ref<const MatrixXd>& X, const LssvmParams& p) {
    const Index n = X.rows();
    lapack = detail::lapack_available() && n >= kParallelFitMin && !in_parallel_for();
    check_kernel_memory(n, 1);
    H = regularised_kernel(X, p.sigma, 1.0 / p.C, lapack ? detail::lapack_threads() : 1);
    factorise(p);
  }
  // From H = K + I/C already filled (lower triangle) outside a parallel loop.
  Factorised(MatrixXd filled, const LssvmParams& p) : H(std::move(filled)) {
    lapack = detail::lapack_available() && H.rows() >= kParallelFitMin && !in_parallel_for();
    factorise(p);
  }
  void factorise(const LssvmParams& p) {
    bool ok = false;
    if (lapack) {
      ok = detail::cholesky_lower_in_place(H, rcond);
    } else {
      Eigen::LLT<Eigen::Ref<MatrixXd>> llt(H);
      ok = llt.info() == Eigen::Success;
      if (ok) rcond = llt.rcond();
    }
    if (!ok)
      throw NumericalError(cat("LS-SVM: K + I/C is not positive definite for sigma=", p.sigma, ", C=", p.C,
                               " (N=", H.rows(), "); try a smaller C or a smaller sigma, or remove duplicate samples"));
    // Its smallest eigenvalue is at least 1/C, so this only trips for an extreme C: then the solution would
    // be round-off, not a model.
    if (!(rcond > kMinRcond))
      throw NumericalError(cat("LS-SVM: K + I/C is numerically singular for sigma=", p.sigma, ", C=", p.C,
                               " (N=", H.rows(), ", reciprocal condition ", rcond,
                               "); try a smaller C or a smaller sigma, or remove duplicate samples"));
  }
  [[nodiscard]] auto L() const { return H.triangularView<Eigen::Lower>(); }
  // H^-1 B.
  [[nodiscard]] MatrixXd solve(const Eigen::Ref<const MatrixXd>& B) const {
    MatrixXd Z = B;
    if (lapack) {
      detail::cholesky_solve_in_place(H, Z);
    } else {
      L().solveInPlace(Z);
      L().adjoint().solveInPlace(Z);
    }
    return Z;
  }
};

// The dual solution of eq. 5 for every output column at once: Z = H^-1 [Y 1], then
// b = 1^T H^-1 Y / 1^T H^-1 1 and alpha = H^-1 (Y - 1 b^T). Without bias: alpha = H^-1 Y, b = 0.
struct Dual {
  MatrixXd alpha;  // N x m
  VectorXd bias;   // m
  VectorXd u;      // H^-1 1 (empty without bias)
  double s = 0;    // 1^T H^-1 1
};

// Eq. 5 from Z = H^-1 [Y 1] (Z = H^-1 Y without bias).
Dual dual_from(MatrixXd Z, Index m, bool with_bias) {
  Dual d;
  if (!with_bias) {
    d.alpha = std::move(Z);
    d.bias = VectorXd::Zero(m);
    return d;
  }
  d.u = Z.col(m);
  d.s = d.u.sum();
  d.bias = Z.leftCols(m).colwise().sum().transpose() / d.s;  // eq. 5, b
  d.alpha = Z.leftCols(m) - d.u * d.bias.transpose();        // eq. 5, alpha
  return d;
}

// [Y 1] (Y alone without bias): the right-hand sides of eq. 5.
MatrixXd dual_rhs(const Eigen::Ref<const MatrixXd>& Y, bool with_bias) {
  MatrixXd rhs(Y.rows(), Y.cols() + (with_bias ? 1 : 0));
  rhs.leftCols(Y.cols()) = Y;
  if (with_bias) rhs.col(Y.cols()).setOnes();
  return rhs;
}

Dual solve_dual(const Factorised& f, const Eigen::Ref<const MatrixXd>& Y, bool with_bias) {
  return dual_from(f.solve(dual_rhs(Y, with_bias)), Y.cols(), with_bias);
}

}  // namespace

void set_fit_threads(int threads) noexcept { detail::set_lapack_threads(threads); }
// One inside a worker: OpenBLAS's count is process-wide, so workers never call it (Eigen's one-core paths).
int fit_threads() noexcept { return in_parallel_for() ? 1 : detail::lapack_threads(); }

namespace {
// From this N on, a fit made outside lspbd's parallel loops solves eq. 5 in mixed precision (single precision
// factor, refined in double: detail::refined_cholesky_solve), when the float factor fits in memory beside H:
// about half the time of the double factorisation, which is most of a large fit (7,000 pairs: dpotrf 1.3 s,
// spotrf 0.6 s on 2 cores). The answer is the double one's to round-off; below it, or when refinement would
// not converge (cond > 1e5, i.e. a large C), the double factorisation as before.
constexpr Index kMixedPrecisionMin = 2000;

// Eq. 5 for every output at once: Z = H^-1 [Y 1] and its reciprocal condition number.
Dual fit_dual(const Eigen::Ref<const MatrixXd>& X, const Eigen::Ref<const MatrixXd>& Y, const LssvmParams& params,
              double& rcond) {
  const Index n = X.rows();
  if (detail::lapack_available() && n >= kMixedPrecisionMin && !in_parallel_for() && kernel_memory_fits(n, 1.5)) {
    MatrixXd H = regularised_kernel(X, params.sigma, 1.0 / params.C, detail::lapack_threads());
    MatrixXd Z = dual_rhs(Y, params.bias);
    if (detail::refined_cholesky_solve(H, Z, rcond)) return dual_from(std::move(Z), Y.cols(), params.bias);
    const Factorised f(std::move(H), params);
    rcond = f.rcond;
    return solve_dual(f, Y, params.bias);
  }
  const Factorised f(X, params);
  rcond = f.rcond;
  return solve_dual(f, Y, params.bias);
}

}  // namespace

Lssvm Lssvm::fit(const Eigen::Ref<const MatrixXd>& X, const Eigen::Ref<const MatrixXd>& Y, const LssvmParams& params) {
  check_params(params);
  check_data(X, Y);
  double rcond = 0;
  Dual d = fit_dual(X, Y, params, rcond);
  if (!d.alpha.allFinite() || !d.bias.allFinite())
    throw NumericalError(
        cat("LS-SVM: the solution overflowed for sigma=", params.sigma, ", C=", params.C, " (rescale the data)"));
  Lssvm model;
  model.params_ = params;
  model.info_.rcond = rcond;
  model.support_ = X;
  model.alpha_ = std::move(d.alpha);
  model.bias_ = std::move(d.bias);
  return model;
}

Lssvm Lssvm::from_parts(const LssvmParams& params, MatrixXd support, MatrixXd alpha, VectorXd bias, LssvmFitInfo info) {
  check_params(params);
  if (support.rows() < 1 || support.cols() < 1) throw InvalidArgument("LS-SVM: the support set is empty");
  if (alpha.rows() != support.rows())
    throw InvalidArgument(
        cat("LS-SVM: alpha has ", alpha.rows(), " rows but there are ", support.rows(), " support samples"));
  if (alpha.cols() != bias.size() || bias.size() < 1)
    throw InvalidArgument(cat("LS-SVM: alpha has ", alpha.cols(), " columns but bias has ", bias.size(), " entries"));
  if (!support.allFinite() || !alpha.allFinite() || !bias.allFinite())
    throw InvalidArgument("LS-SVM: the model has a NaN or infinite value");
  Lssvm model;
  model.params_ = params;
  model.info_ = info;
  model.support_ = std::move(support);
  model.alpha_ = std::move(alpha);
  model.bias_ = std::move(bias);
  return model;
}

void Lssvm::predict(const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> out) const noexcept {
  assert(x.size() == input_dim() && out.size() == output_dim());
  // Eq. 4 fused in one pass over the samples (core/detail/kernel_row.hpp): no kernel row is stored, nothing is
  // allocated, no shared scratch, so it is thread-safe and real-time safe. Both Refs are contiguous.
  out = bias_;
  detail::kernel_row_dot(support_.data(), size(), input_dim(), x.data(), 1.0 / (params_.sigma * params_.sigma),
                         alpha_.data(), output_dim(), out.data());
}

void Lssvm::predict_with_directional_derivative(const Eigen::Ref<const VectorXd>& x,
                                                const Eigen::Ref<const VectorXd>& v, Eigen::Ref<VectorXd> out,
                                                Eigen::Ref<VectorXd> dout) const noexcept {
  assert(x.size() == input_dim() && v.size() == input_dim() && out.size() == output_dim() &&
         dout.size() == output_dim());
  const double g = 1.0 / (params_.sigma * params_.sigma);
  out = bias_;
  dout.setZero();
  detail::kernel_row_dot_directional(support_.data(), size(), input_dim(), x.data(), v.data(), g, alpha_.data(),
                                     output_dim(), out.data(), dout.data());
  dout *= 2 * g;  // the kernel row summed sum_i alpha_i k_i (x_i - x) . v; d k_i = 2 g k_i (x_i - x) . v
}

MatrixXd Lssvm::predict(const Eigen::Ref<const MatrixXd>& X) const {
  if (empty()) throw InvalidArgument("LS-SVM: predict on a model that was never fitted");
  if (X.cols() != input_dim())
    throw InvalidArgument(cat("LS-SVM: query has ", X.cols(), " columns but the model has ", input_dim(), " inputs"));
  MatrixXd Yt(output_dim(), X.rows());
  VectorXd x(input_dim());
  for (Index i = 0; i < X.rows(); ++i) {
    x = X.row(i).transpose();
    predict(x, Yt.col(i));
  }
  return Yt.transpose();
}

namespace {

using Members = std::map<int, std::vector<Index>>;

Members block_members(const Eigen::Ref<const MatrixXd>& X, const std::vector<int>& block) {
  if (static_cast<Index>(block.size()) != X.rows())
    throw InvalidArgument(cat("LS-SVM: ", block.size(), " block labels for ", X.rows(), " samples"));
  Members members;
  for (Index i = 0; i < X.rows(); ++i) members[block[static_cast<size_t>(i)]].push_back(i);
  if (members.size() < 2)
    throw InvalidArgument("LS-SVM: leave-one-block-out needs at least 2 blocks (e.g. 2 demonstrations)");
  return members;
}

// The residuals of every block B, ((A^-1)_BB)^-1 alpha_B, with A = [[0, 1^T], [1, H]] and its lower-right
// block H^-1 - u u^T / s (Schur complement of H; u = H^-1 1, s = 1^T u; H^-1 alone without bias).
// h_inverse_block(idx) gives (H^-1) restricted to the rows and columns idx.
template <class HInverseBlock>
MatrixXd residuals_from_blocks(const Members& members, const Dual& d, Index n, HInverseBlock&& h_inverse_block,
                               const LssvmParams& params) {
  MatrixXd R(n, d.alpha.cols());
  for (const auto& [label, idx] : members) {
    MatrixXd M = h_inverse_block(idx);
    if (d.u.size() > 0) {
      const VectorXd ub = d.u(idx);
      M.noalias() -= ub * ub.transpose() / d.s;
    }
    const MatrixXd aB = d.alpha(idx, Eigen::all);
    Eigen::LDLT<MatrixXd> ldlt(M);
    if (ldlt.info() != Eigen::Success)
      throw NumericalError(
          cat("LS-SVM: leave-one-block-out failed for block ", label, " at sigma=", params.sigma, ", C=", params.C));
    const MatrixXd rB = ldlt.solve(aB);
    R(idx, Eigen::all) = rB;
  }
  return R;
}

MatrixXd lower_inverse(const Factorised& f) {
  const Index n = f.H.rows();
  MatrixXd Linv = MatrixXd::Identity(n, n);
  f.L().solveInPlace(Linv);
  return Linv;
}

}  // namespace

MatrixXd loo_residuals(const Eigen::Ref<const MatrixXd>& X, const Eigen::Ref<const MatrixXd>& Y,
                       const LssvmParams& params) {
  check_params(params);
  check_data(X, Y);
  check_kernel_memory(X.rows(), 2);  // H's factor and its inverse
  const Factorised f(X, params);
  const Dual d = solve_dual(f, Y, params.bias);
  const MatrixXd Linv = lower_inverse(f);
  // (A^-1)_ii for the alpha block: (H^-1)_ii - u_i^2 / s, and (H^-1)_ii = |Linv(:, i)|^2.
  VectorXd diag = Linv.colwise().squaredNorm().transpose();
  if (params.bias) diag.array() -= d.u.array().square() / d.s;
  return d.alpha.array().colwise() / diag.array();
}

MatrixXd block_residuals(const Eigen::Ref<const MatrixXd>& X, const Eigen::Ref<const MatrixXd>& Y,
                         const std::vector<int>& block, const LssvmParams& params, BlockCvMethod method) {
  check_params(params);
  check_data(X, Y);
  const Members members = block_members(X, block);
  // Flops: the closed form costs a factorisation, the inverse factor and one product per block,
  // about N^3/3 + N^3/3 + sum_B N b^2; refitting costs sum_B (N - b)^3 / 3. Few large blocks (one per
  // demonstration) favour refits; many small ones the closed form.
  const double n = static_cast<double>(X.rows());
  double closed = 2 * n * n * n / 3, refit = 0;
  for (const auto& [label, idx] : members) {
    const double b = static_cast<double>(idx.size());
    closed += n * b * b;
    refit += (n - b) * (n - b) * (n - b) / 3;
  }
  if (method == BlockCvMethod::Refit || (method == BlockCvMethod::Auto && refit < closed)) {
    MatrixXd R(Y.rows(), Y.cols());
    for (const auto& [label, out] : members) {
      std::vector<Index> in;
      in.reserve(static_cast<size_t>(X.rows()) - out.size());
      for (Index i = 0; i < X.rows(); ++i)
        if (block[static_cast<size_t>(i)] != label) in.push_back(i);
      if (in.size() < 2)
        throw InvalidArgument(cat("LS-SVM: leaving out block ", label, " leaves fewer than 2 samples to fit"));
      const Lssvm m = Lssvm::fit(X(in, Eigen::all), Y(in, Eigen::all), params);
      R(out, Eigen::all) = Y(out, Eigen::all) - m.predict(X(out, Eigen::all));
    }
    return R;
  }
  check_kernel_memory(X.rows(), 2);  // H's factor and its inverse
  const Factorised f(X, params);
  const Dual d = solve_dual(f, Y, params.bias);
  const MatrixXd Linv = lower_inverse(f);
  // (H^-1)_BB = Linv(:, B)^T Linv(:, B) with H = L L^T.
  return residuals_from_blocks(
      members, d, X.rows(),
      [&](const std::vector<Index>& idx) {
        const MatrixXd cols = Linv(Eigen::all, idx);
        return MatrixXd(cols.transpose() * cols);
      },
      params);
}

BlockResidualsForEachC block_residuals_for_each_C(const Eigen::Ref<const MatrixXd>& X,
                                                  const Eigen::Ref<const MatrixXd>& Y, const std::vector<int>& block,
                                                  double sigma, const std::vector<double>& Cs, bool bias, int threads) {
  for (double C : Cs) check_params({sigma, C, bias});
  check_data(X, Y);
  const Members members = block_members(X, block);
  const Index n = X.rows(), m = Y.cols();
  // K = Q diag(lambda) Q^T once; then H(C)^-1 = Q diag(1 / (lambda + 1/C)) Q^T for every C.
  check_kernel_memory(n, 3);  // Q, the eigensolver's work space and H^-1's blocks
  MatrixXd Q = regularised_kernel(X, sigma, 0.0, fit_threads());
  VectorXd lambda;
  if (detail::lapack_available() && !in_parallel_for()) {
    if (!detail::symmetric_eigen_in_place(Q, lambda))
      throw NumericalError(cat("LS-SVM: the eigendecomposition of K did not converge for sigma=", sigma));
  } else {
    Eigen::SelfAdjointEigenSolver<MatrixXd> eig(Q);  // reads the lower triangle
    if (eig.info() != Eigen::Success)
      throw NumericalError(cat("LS-SVM: the eigendecomposition of K did not converge for sigma=", sigma));
    lambda = eig.eigenvalues();
    Q = eig.eigenvectors();
  }
  const MatrixXd QtR = Q.transpose() * dual_rhs(Y, bias);
  BlockResidualsForEachC out;
  out.residuals.resize(Cs.size());
  out.errors.resize(Cs.size());
  parallel_for(static_cast<int>(Cs.size()), threads, [&](int k) {
    const LssvmParams params{sigma, Cs[static_cast<size_t>(k)], bias};
    const VectorXd shifted = lambda.array() + 1.0 / params.C;  // the spectrum of H = K + I/C
    // K is positive semi-definite, so H's spectrum is >= 1/C up to round-off of K's.
    const double rcond = shifted.minCoeff() / shifted.maxCoeff();
    if (!(rcond > kMinRcond)) {
      out.errors[static_cast<size_t>(k)] =
          cat("LS-SVM: K + I/C is numerically singular for sigma=", sigma, ", C=", params.C, " (N=", n,
              ", reciprocal condition ", rcond, "); try a smaller C or a smaller sigma, or remove duplicate samples");
      return;
    }
    const VectorXd inv = shifted.cwiseInverse();
    const Dual d = dual_from(Q * (inv.asDiagonal() * QtR), m, bias);
    const VectorXd root = inv.cwiseSqrt();
    try {
      out.residuals[static_cast<size_t>(k)] = residuals_from_blocks(
          members, d, n,
          [&](const std::vector<Index>& idx) {  // (H^-1)_BB = W W^T with W = Q(B, :) diag(inv)^1/2
            const MatrixXd W = Q(idx, Eigen::all) * root.asDiagonal();
            MatrixXd M = MatrixXd::Zero(W.rows(), W.rows());
            M.selfadjointView<Eigen::Lower>().rankUpdate(W);
            return MatrixXd(M.selfadjointView<Eigen::Lower>());
          },
          params);
    } catch (const NumericalError& e) {
      out.errors[static_cast<size_t>(k)] = e.what();
    }
  });
  return out;
}

double rms(const Eigen::Ref<const MatrixXd>& residuals) noexcept {
  if (residuals.size() == 0) return 0.0;
  return std::sqrt(residuals.squaredNorm() / static_cast<double>(residuals.size()));
}

}  // namespace lspbd
