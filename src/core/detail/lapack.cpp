#include "core/detail/lapack.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "core/detail/format.hpp"
#include "core/detail/huge_pages.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parallel.hpp"

#if LSPBD_HAVE_LAPACK
// Fortran LAPACK (column-major, arguments by pointer, a hidden length after the arguments for each string).
extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info, std::size_t uplo_len);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda, double* b,
             const int* ldb, int* info, std::size_t uplo_len);
void dpocon_(const char* uplo, const int* n, const double* a, const int* lda, const double* anorm, double* rcond,
             double* work, int* iwork, int* info, std::size_t uplo_len);
void dsyevd_(const char* jobz, const char* uplo, const int* n, double* a, const int* lda, double* w, double* work,
             const int* lwork, int* iwork, const int* liwork, int* info, std::size_t jobz_len, std::size_t uplo_len);
void spotrf_(const char* uplo, const int* n, float* a, const int* lda, int* info, std::size_t uplo_len);
void spotrs_(const char* uplo, const int* n, const int* nrhs, const float* a, const int* lda, float* b, const int* ldb,
             int* info, std::size_t uplo_len);
void spocon_(const char* uplo, const int* n, const float* a, const int* lda, const float* anorm, float* rcond,
             float* work, int* iwork, int* info, std::size_t uplo_len);
void dsymm_(const char* side, const char* uplo, const int* m, const int* n, const double* alpha, const double* a,
            const int* lda, const double* b, const int* ldb, const double* beta, double* c, const int* ldc,
            std::size_t side_len, std::size_t uplo_len);
int openblas_get_num_threads(void);
void openblas_set_num_threads(int num_threads);
}
#endif

namespace lspbd::detail {

#if LSPBD_HAVE_LAPACK

namespace {
int lapack_int(Eigen::Index n) {
  if (n > std::numeric_limits<int>::max())
    throw InvalidArgument(cat("LS-SVM: ", n, " samples are beyond LAPACK's 32-bit sizes"));
  return static_cast<int>(n);
}
// OpenBLAS's thread count is process-wide (0.3.21 has no per-thread setting), so a call from a parallel_for
// job would run on every core under each worker: callers take Eigen's one-core path there instead.
void check_not_in_worker(const char* what) {
  if (in_parallel_for())
    throw Error(cat("internal: LAPACK ", what, " called inside a parallel_for job (it would oversubscribe the cores)"));
}
}  // namespace

bool lapack_available() noexcept { return true; }
int lapack_threads() noexcept { return std::max(1, openblas_get_num_threads()); }

void set_lapack_threads(int threads) noexcept {
  static const int initial = lapack_threads();  // OpenBLAS's own choice: every core, or OPENBLAS_NUM_THREADS
  openblas_set_num_threads(threads > 0 ? threads : initial);
}

namespace {
// The 1-norm (= the inf-norm) of the symmetric H from its lower triangle: column j's sum is its part on and
// below the diagonal plus row j's part left of it.
double lower_one_norm(const Eigen::MatrixXd& H) {
  const Eigen::Index n = H.rows();
  Eigen::VectorXd colsum = Eigen::VectorXd::Zero(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto below = H.col(j).tail(n - j - 1).cwiseAbs();
    colsum(j) += std::abs(H(j, j)) + below.sum();
    colsum.tail(n - j - 1) += below;
  }
  return colsum.maxCoeff();
}
}  // namespace

bool cholesky_lower_in_place(Eigen::MatrixXd& H, double& rcond) {
  assert(H.rows() == H.cols());
  check_not_in_worker("dpotrf");
  const int n = lapack_int(H.rows());
  const double anorm = lower_one_norm(H);
  int info = 0;
  dpotrf_("L", &n, H.data(), &n, &info, 1);
  if (info != 0) return false;
  std::vector<double> work(3 * static_cast<std::size_t>(n));
  std::vector<int> iwork(static_cast<std::size_t>(n));
  dpocon_("L", &n, H.data(), &n, &anorm, &rcond, work.data(), iwork.data(), &info, 1);
  return info == 0;
}

void cholesky_solve_in_place(const Eigen::MatrixXd& factor, Eigen::MatrixXd& B) {
  assert(factor.rows() == B.rows());
  check_not_in_worker("dpotrs");
  const int n = lapack_int(factor.rows()), nrhs = lapack_int(B.cols());
  int info = 0;
  dpotrs_("L", &n, &nrhs, factor.data(), &n, B.data(), &n, &info, 1);
  assert(info == 0);
}

bool refined_cholesky_solve(const Eigen::MatrixXd& H, Eigen::MatrixXd& B, double& rcond) {
  assert(H.rows() == H.cols() && H.rows() == B.rows());
  check_not_in_worker("spotrf");
  constexpr float kMinRcond = 1e-5f;  // cond <= 1e5: each step gains at least 2 digits (eps_single 6e-8)
  constexpr int kMaxSteps = 10;
  const int n = lapack_int(H.rows()), m = lapack_int(B.cols());
  if (n == 0 || m == 0) return false;
  const double anorm = lower_one_norm(H);
  Eigen::MatrixXf S(n, n);  // only its lower triangle is written and read
  advise_huge_pages(S.data(), sizeof(float) * static_cast<std::size_t>(S.size()));
  for (Eigen::Index j = 0; j < n; ++j) S.col(j).tail(n - j) = H.col(j).tail(n - j).cast<float>();
  int info = 0;
  spotrf_("L", &n, S.data(), &n, &info, 1);
  if (info != 0) return false;
  const float anorm_s = static_cast<float>(anorm);
  float rcond_s = 0;
  {
    std::vector<float> work(3 * static_cast<std::size_t>(n));
    std::vector<int> iwork(static_cast<std::size_t>(n));
    spocon_("L", &n, S.data(), &n, &anorm_s, &rcond_s, work.data(), iwork.data(), &info, 1);
  }
  if (info != 0 || !(rcond_s >= kMinRcond)) return false;
  auto solve_single = [&](const Eigen::MatrixXd& rhs) {
    Eigen::MatrixXf r = rhs.cast<float>();
    spotrs_("L", &n, &m, S.data(), &n, r.data(), &n, &info, 1);
    return r.cast<double>().eval();
  };
  Eigen::MatrixXd X = solve_single(B), R(n, m);
  const double tol = anorm * std::numeric_limits<double>::epsilon() * std::sqrt(static_cast<double>(n));
  const double minus_one = -1, one = 1;
  for (int step = 0; step < kMaxSteps; ++step) {
    R = B;
    dsymm_("L", "L", &n, &m, &minus_one, H.data(), &n, X.data(), &n, &one, R.data(), &n, 1, 1);  // B - H X
    if (!R.allFinite() || !X.allFinite()) return false;
    bool done = true;
    for (int j = 0; j < m && done; ++j)
      done = R.col(j).lpNorm<Eigen::Infinity>() <= X.col(j).lpNorm<Eigen::Infinity>() * tol;
    if (done) {
      B = std::move(X);
      rcond = rcond_s;
      return true;
    }
    X += solve_single(R);
  }
  return false;
}

bool symmetric_eigen_in_place(Eigen::MatrixXd& A, Eigen::VectorXd& w) {
  assert(A.rows() == A.cols());
  check_not_in_worker("dsyevd");
  const int n = lapack_int(A.rows());
  w.resize(n);
  int info = 0, lwork = -1, liwork = -1, iwork_size = 0;
  double work_size = 0;
  dsyevd_("V", "L", &n, A.data(), &n, w.data(), &work_size, &lwork, &iwork_size, &liwork, &info, 1, 1);  // sizes
  if (info != 0) return false;
  lwork = static_cast<int>(work_size) + 1;
  liwork = iwork_size;
  std::vector<double> work(static_cast<std::size_t>(lwork));
  std::vector<int> iwork(static_cast<std::size_t>(std::max(1, liwork)));
  dsyevd_("V", "L", &n, A.data(), &n, w.data(), work.data(), &lwork, iwork.data(), &liwork, &info, 1, 1);
  return info == 0;
}

#else

bool lapack_available() noexcept { return false; }
int lapack_threads() noexcept { return 1; }
void set_lapack_threads(int) noexcept {}
bool cholesky_lower_in_place(Eigen::MatrixXd&, double&) { throw Error("lspbd was built without LAPACK"); }
bool refined_cholesky_solve(const Eigen::MatrixXd&, Eigen::MatrixXd&, double&) { return false; }
void cholesky_solve_in_place(const Eigen::MatrixXd&, Eigen::MatrixXd&) {
  throw Error("lspbd was built without LAPACK");
}

#endif

}  // namespace lspbd::detail
