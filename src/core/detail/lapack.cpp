#include "core/detail/lapack.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "core/detail/format.hpp"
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

bool cholesky_lower_in_place(Eigen::MatrixXd& H, double& rcond) {
  assert(H.rows() == H.cols());
  check_not_in_worker("dpotrf");
  const int n = lapack_int(H.rows());
  // The 1-norm of the symmetric H from its lower triangle: column j's sum is its part on and below the
  // diagonal plus row j's part left of it.
  Eigen::VectorXd colsum = Eigen::VectorXd::Zero(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto below = H.col(j).tail(n - j - 1).cwiseAbs();
    colsum(j) += std::abs(H(j, j)) + below.sum();
    colsum.tail(n - j - 1) += below;
  }
  const double anorm = colsum.maxCoeff();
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
void cholesky_solve_in_place(const Eigen::MatrixXd&, Eigen::MatrixXd&) {
  throw Error("lspbd was built without LAPACK");
}

#endif

}  // namespace lspbd::detail
