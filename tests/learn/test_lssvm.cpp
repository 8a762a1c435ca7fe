// LS-SVM against independent expectations: the full bordered KKT system solved by LU, a hand-derived
// 2-point closed form, column-by-column single-output fits, and brute-force refits for cross-validation.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <limits>
#include <random>

#include "core/detail/lapack.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/learn/lssvm.hpp"
#include "support/alloc_counter.hpp"
#include "support/case_count.hpp"
#include "support/matrix_compare.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using lspbd::test::near;

namespace {

// [[0, 1^T], [1, K + I/C]] [b; alpha] = [0; Y], by full-pivot LU: a different factorisation than the
// library's Cholesky of K + I/C and its eq. 5 Schur form.
struct KktSolution {
  VectorXd bias;
  MatrixXd alpha;
};
KktSolution solve_kkt(const MatrixXd& X, const MatrixXd& Y, double sigma, double C) {
  const Eigen::Index n = X.rows();
  MatrixXd A = MatrixXd::Zero(n + 1, n + 1);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      A(i + 1, j + 1) = std::exp(-(X.row(i) - X.row(j)).squaredNorm() / (sigma * sigma));
  A.block(1, 1, n, n).diagonal().array() += 1.0 / C;
  A.block(0, 1, 1, n).setOnes();
  A.block(1, 0, n, 1).setOnes();
  MatrixXd rhs = MatrixXd::Zero(n + 1, Y.cols());
  rhs.bottomRows(n) = Y;
  const MatrixXd sol = A.fullPivLu().solve(rhs);
  return {sol.row(0).transpose(), sol.bottomRows(n)};
}

// Plain eq. 4, one kernel evaluation at a time.
VectorXd predict_plain(const MatrixXd& X, const KktSolution& s, double sigma, const VectorXd& x) {
  VectorXd y = s.bias;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    y += s.alpha.row(i).transpose() * std::exp(-(X.row(i).transpose() - x).squaredNorm() / (sigma * sigma));
  return y;
}

MatrixXd random_matrix(std::mt19937& rng, Eigen::Index r, Eigen::Index c, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
  return m;
}

}  // namespace

TEST(Lssvm, TwoPointClosedForm) {
  // Derived by hand from eq. 5: with a = 1 + 1/C and k = exp(-d^2/sigma^2),
  // b = (y1 + y2)/2, alpha = (y1 - y2) / (2 (a - k)) [1, -1].
  MatrixXd X(2, 1);
  X << 0.0, 1.5;
  MatrixXd Y(2, 1);
  Y << 3.0, -1.0;
  const double sigma = 2.0, C = 4.0;
  const Lssvm m = Lssvm::fit(X, Y, {sigma, C});
  const double a = 1 + 1 / C, k = std::exp(-1.5 * 1.5 / (sigma * sigma));
  const double al = (3.0 - -1.0) / (2 * (a - k));
  EXPECT_NEAR(m.bias()(0), 1.0, 1e-14);
  EXPECT_NEAR(m.alpha()(0, 0), al, 1e-14);
  EXPECT_NEAR(m.alpha()(1, 0), -al, 1e-14);
  VectorXd out(1), x(1);
  x << 0.0;
  m.predict(x, out);
  EXPECT_NEAR(out(0), 1.0 + al * (1 - k), 1e-14);
}

TEST(Lssvm, OnePointIsRejected) {
  MatrixXd X(1, 2), Y(1, 1);
  X << 1, 2;
  Y << 3;
  try {
    (void)Lssvm::fit(X, Y, {1.0, 1.0});
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "LS-SVM: needs at least 2 samples, got 1");
  }
}

TEST(Lssvm, MatchesFullKktSystem) {
  std::mt19937 rng(7);
  const MatrixXd X = random_matrix(rng, 40, 3, 1.0);
  const MatrixXd Y = random_matrix(rng, 40, 2, 1.0);
  const Lssvm m = Lssvm::fit(X, Y, {0.8, 30.0});
  const KktSolution ref = solve_kkt(X, Y, 0.8, 30.0);
  EXPECT_TRUE(near(m.bias(), ref.bias, 1e-10));
  EXPECT_TRUE(near(m.alpha(), ref.alpha, 1e-9));
  const MatrixXd Xq = random_matrix(rng, 15, 3, 1.5);
  const MatrixXd P = m.predict(Xq);
  for (Eigen::Index i = 0; i < Xq.rows(); ++i)
    EXPECT_TRUE(near(P.row(i).transpose(), predict_plain(X, ref, 0.8, Xq.row(i).transpose()), 1e-10));
}

TEST(Lssvm, MultiOutputEqualsSingleOutputFits) {
  std::mt19937 rng(11);
  const MatrixXd X = random_matrix(rng, 60, 6, 1.0);
  const MatrixXd Y = random_matrix(rng, 60, 6, 2.0);
  const Lssvm multi = Lssvm::fit(X, Y, {1.7, 16.0});
  const MatrixXd Xq = random_matrix(rng, 20, 6, 1.0);
  const MatrixXd Pm = multi.predict(Xq);
  for (Eigen::Index j = 0; j < Y.cols(); ++j) {
    const Lssvm single = Lssvm::fit(X, Y.col(j), {1.7, 16.0});
    EXPECT_NEAR(single.bias()(0), multi.bias()(j), 1e-12);
    EXPECT_TRUE(near(single.alpha(), multi.alpha().col(j), 1e-11));
    EXPECT_TRUE(near(single.predict(Xq), Pm.col(j), 1e-11));
  }
}

// Seeded property test over sigma and C spanning 1e-3..1e3 of the data's scale: the solution satisfies
// both KKT equations (sum alpha = 0; (K + I/C) alpha + b = Y) and agrees with the LU solve.
TEST(Lssvm, PropertyKktConditionsHoldAcrossScales) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> log_u(-3.0, 3.0);
  std::uniform_int_distribution<int> n_u(2, 50), d_u(1, 6), m_u(1, 4);
  for (int trial = 0; trial < 200; ++trial) {
    const double scale = std::pow(10.0, log_u(rng));
    const Eigen::Index n = n_u(rng), d = d_u(rng), mo = m_u(rng);
    const MatrixXd X = random_matrix(rng, n, d, scale);
    const MatrixXd Y = random_matrix(rng, n, mo, 1.0);
    const double sigma = scale * std::pow(10.0, log_u(rng));
    const double C = std::pow(10.0, log_u(rng));
    SCOPED_TRACE(testing::Message() << "trial " << trial << " n=" << n << " sigma=" << sigma << " C=" << C);
    const Lssvm m = Lssvm::fit(X, Y, {sigma, C});
    const MatrixXd alpha = m.alpha();
    MatrixXd H(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) H(i, j) = std::exp(-(X.row(i) - X.row(j)).squaredNorm() / (sigma * sigma));
    H.diagonal().array() += 1.0 / C;
    // Round-off grows with the condition number; bound it by it, not by a loose constant.
    const double tol = 1e-13 * (1.0 + 1.0 / m.fit_info().rcond) * (1.0 + Y.cwiseAbs().maxCoeff());
    EXPECT_TRUE(near(alpha.colwise().sum().transpose(), VectorXd::Zero(mo), tol * n));
    MatrixXd fitted = H * alpha;
    fitted.rowwise() += m.bias().transpose();
    EXPECT_TRUE(near(fitted, Y, tol * n));
    const KktSolution ref = solve_kkt(X, Y, sigma, C);
    const MatrixXd P = m.predict(X);
    MatrixXd Pref(n, mo);
    for (Eigen::Index i = 0; i < n; ++i) Pref.row(i) = predict_plain(X, ref, sigma, X.row(i).transpose()).transpose();
    EXPECT_TRUE(near(P, Pref, tol * n));
  }
}

TEST(Lssvm, PredictAllocatesNothing) {
  if (!lspbd::test::alloc_counting_available()) GTEST_SKIP() << "malloc interposer off under sanitizers";
  std::mt19937 rng(3);
  const MatrixXd X = random_matrix(rng, 1000, 6, 1.0);  // several chunks, and a ragged last one
  const MatrixXd Y = random_matrix(rng, 1000, 6, 1.0);
  const Lssvm m = Lssvm::fit(X, Y, {1.0, 10.0});
  VectorXd x = VectorXd::Random(6), out(6);
  std::size_t count = 0;
  {
    lspbd::test::AllocCounter counter;
    for (int i = 0; i < 100; ++i) m.predict(x, out);
    count = counter.count();
  }
  EXPECT_EQ(count, 0u);
  // The counter itself works: a batch prediction allocates.
  lspbd::test::AllocCounter counter;
  const MatrixXd P = m.predict(X.topRows(3));
  EXPECT_GT(counter.count(), 0u);
  // Compiles only if the real-time overload is declared noexcept.
  using RealTimePredict = void (Lssvm::*)(const Eigen::Ref<const VectorXd>&, Eigen::Ref<VectorXd>) const noexcept;
  [[maybe_unused]] const RealTimePredict rt = &Lssvm::predict;
}

TEST(Lssvm, RejectsBadParametersWithMessages) {
  MatrixXd X = MatrixXd::Random(5, 2), Y = MatrixXd::Random(5, 1);
  auto message = [&](LssvmParams p, const MatrixXd& x, const MatrixXd& y) -> std::string {
    try {
      (void)Lssvm::fit(x, y, p);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message({0.0, 1.0}, X, Y), "LS-SVM: sigma must be a finite number > 0, got 0");
  EXPECT_EQ(message({1.0, -2.0}, X, Y), "LS-SVM: C must be a finite number > 0, got -2");
  EXPECT_EQ(message({NAN, 1.0}, X, Y), "LS-SVM: sigma must be a finite number > 0, got nan");
  EXPECT_EQ(message({1.0, 1.0}, X, MatrixXd::Random(4, 1)), "LS-SVM: X has 5 rows but Y has 4 (one row per sample)");
  MatrixXd Xn = X;
  Xn(3, 1) = INFINITY;
  EXPECT_EQ(message({1.0, 1.0}, Xn, Y), "LS-SVM: X row 3 has a NaN or infinite value");
}

TEST(Lssvm, FailedFactorisationNamesSigmaAndC) {
  // Identical samples make K rank one; with 1/C below round-off, K + I/C is numerically singular.
  MatrixXd X = MatrixXd::Ones(50, 2), Y = MatrixXd::Random(50, 1);
  try {
    (void)Lssvm::fit(X, Y, {1.0, 1e150});
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("sigma=1, C=1e+150"), std::string::npos) << e.what();
  }
  // The same through the threaded LAPACK factorisation (N >= 768): the same error, not a crash.
  MatrixXd Xl = MatrixXd::Ones(1000, 2), Yl = MatrixXd::Random(1000, 1);
  try {
    (void)Lssvm::fit(Xl, Yl, {1.0, 1e150});
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("sigma=1, C=1e+150 (N=1000)"), std::string::npos) << e.what();
  }
}

TEST(Lssvm, ValuesThatWouldOverflowAreRefused) {
  MatrixXd X = MatrixXd::Random(5, 2), Y = MatrixXd::Random(5, 1);
  EXPECT_THROW((void)Lssvm::fit(X, Y, {1e-200, 1.0}), InvalidArgument);  // sigma^2 underflows
  EXPECT_THROW((void)Lssvm::fit(X, Y, {1.0, 1e300}), InvalidArgument);   // 1/C underflows
  X(2, 1) = 1e200;                                                       // |a - b|^2 overflows
  try {
    (void)Lssvm::fit(X, Y, {1.0, 1.0});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "LS-SVM: row 2 has a value beyond 1e150 in magnitude (rescale the data)");
  }
}

TEST(CrossValidation, LeaveOneOutMatchesRefits) {
  std::mt19937 rng(5);
  const MatrixXd X = random_matrix(rng, 25, 2, 1.0);
  const MatrixXd Y = random_matrix(rng, 25, 3, 1.0);
  const LssvmParams p{0.9, 20.0};
  const MatrixXd R = loo_residuals(X, Y, p);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    MatrixXd Xi(X.rows() - 1, X.cols()), Yi(Y.rows() - 1, Y.cols());
    Xi << X.topRows(i), X.bottomRows(X.rows() - i - 1);
    Yi << Y.topRows(i), Y.bottomRows(Y.rows() - i - 1);
    const Lssvm mi = Lssvm::fit(Xi, Yi, p);
    const MatrixXd r = Y.row(i) - mi.predict(X.row(i));
    EXPECT_TRUE(near(R.row(i), r, 1e-9)) << "sample " << i;
  }
}

TEST(CrossValidation, LeaveOneBlockOutMatchesRefits) {
  std::mt19937 rng(9);
  const MatrixXd X = random_matrix(rng, 30, 3, 1.0);
  const MatrixXd Y = random_matrix(rng, 30, 2, 1.0);
  // Four blocks of uneven sizes, not contiguous (interleaved labels).
  std::vector<int> block(30);
  for (int i = 0; i < 30; ++i) block[static_cast<size_t>(i)] = (i * 7) % 4 + 10;
  const LssvmParams p{1.2, 8.0};
  const MatrixXd R = block_residuals(X, Y, block, p);
  for (int b = 10; b < 14; ++b) {
    std::vector<Eigen::Index> in, out;
    for (Eigen::Index i = 0; i < 30; ++i) (block[static_cast<size_t>(i)] == b ? out : in).push_back(i);
    const Lssvm mb = Lssvm::fit(X(in, Eigen::all), Y(in, Eigen::all), p);
    const MatrixXd r = Y(out, Eigen::all) - mb.predict(X(out, Eigen::all));
    EXPECT_TRUE(near(R(out, Eigen::all), r, 1e-9)) << "block " << b;
  }
  EXPECT_THROW((void)block_residuals(X, Y, std::vector<int>(30, 1), p), InvalidArgument);
}

TEST(CrossValidation, SingleSampleBlocksEqualLeaveOneOut) {
  std::mt19937 rng(13);
  const MatrixXd X = random_matrix(rng, 20, 2, 1.0);
  const MatrixXd Y = random_matrix(rng, 20, 1, 1.0);
  std::vector<int> block(20);
  for (int i = 0; i < 20; ++i) block[static_cast<size_t>(i)] = i;
  EXPECT_TRUE(near(block_residuals(X, Y, block, {0.7, 5.0}), loo_residuals(X, Y, {0.7, 5.0}), 1e-10));
}

TEST(Nystrom, WithEveryPointALandmarkItIsTheExactModel) {
  // With m = N the feature map spans the whole kernel space: the primal problem is the dual one.
  std::mt19937 rng(21);
  const MatrixXd X = random_matrix(rng, 60, 3, 1.0);
  const MatrixXd Y = random_matrix(rng, 60, 2, 1.0);
  const LssvmParams p{1.5, 20.0};
  const Lssvm exact = Lssvm::fit(X, Y, p);
  const Lssvm full = Lssvm::fit_nystrom(X, Y, p, {60, 3});
  EXPECT_EQ(full.fit_info().landmarks, 60);
  const MatrixXd Q = random_matrix(rng, 30, 3, 1.2);
  EXPECT_TRUE(near(full.predict(Q), exact.predict(Q), 1e-7, 1e-7));
}

TEST(Nystrom, FiveHundredLandmarksStayWithinOnePercentOfTheExactModelAtN4000) {
  // Samples along smooth 3-D curves with their velocities, as a second-order DS sees them (mm, mm/s).
  const Eigen::Index n = 4000;
  MatrixXd X(n, 6), Y(n, 6);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int c = static_cast<int>(i / 1000);
    const double t = 10.0 * static_cast<double>(i % 1000) / 1000.0, w = 0.3 + 0.05 * c, ph = 0.7 * c,
                 a = 300.0 + 40.0 * c;
    X.row(i) << a * std::cos(w * t + ph), a * std::sin(w * t + ph), 50.0 * t - 250.0, -a * w * std::sin(w * t + ph),
        a * w * std::cos(w * t + ph), 50.0;
    Y.row(i) << X(i, 3), X(i, 4), X(i, 5), -a * w * w * std::cos(w * t + ph), -a * w * w * std::sin(w * t + ph), 0.0;
  }
  const LssvmParams p{300.0, 16.0};
  const Lssvm exact = Lssvm::fit(X, Y, p);
  const Lssvm approx = Lssvm::fit_nystrom(X, Y, p, {500, 1});
  const MatrixXd Pe = exact.predict(X), Pa = approx.predict(X);
  const double output_rms = std::sqrt(Pe.squaredNorm() / static_cast<double>(Pe.size()));
  const double error_rms = std::sqrt((Pa - Pe).squaredNorm() / static_cast<double>(Pe.size()));
  RecordProperty("relative_error", std::to_string(error_rms / output_rms));
  EXPECT_LT(error_rms, 0.01 * output_rms);
  EXPECT_EQ(approx.size(), 500);
}

TEST(Nystrom, LandmarksAreSeededAndDistinct) {
  std::mt19937 rng(4);
  MatrixXd X = random_matrix(rng, 200, 2, 1.0);
  X.bottomRows(100) = X.topRows(100);  // every input twice
  const MatrixXd Y = random_matrix(rng, 200, 1, 1.0);
  const Lssvm a = Lssvm::fit_nystrom(X, Y, {1.0, 10.0}, {150, 7});
  const Lssvm b = Lssvm::fit_nystrom(X, Y, {1.0, 10.0}, {150, 7});
  EXPECT_EQ(a.support(), b.support());
  EXPECT_EQ(a.size(), 100);  // only 100 distinct inputs: duplicates are never picked twice
  EXPECT_THROW((void)Lssvm::fit_nystrom(X, Y, {1.0, 10.0}, {0, 1}), InvalidArgument);
}

TEST(LssvmNoBias, SolvesKPlusIdentityOverCByLu) {
  // Without the bias, eq. 5 reduces to (K + I/C) alpha = Y; solved here by LU on a hand-built K.
  std::mt19937 rng(31);
  const MatrixXd X = random_matrix(rng, 40, 2, 1.0);
  const MatrixXd Y = random_matrix(rng, 40, 2, 1.0);
  const double sigma = 0.8, C = 30.0;
  MatrixXd H(40, 40);
  for (Eigen::Index i = 0; i < 40; ++i)
    for (Eigen::Index j = 0; j < 40; ++j) H(i, j) = std::exp(-(X.row(i) - X.row(j)).squaredNorm() / (sigma * sigma));
  H.diagonal().array() += 1.0 / C;
  const MatrixXd alpha = H.fullPivLu().solve(Y);
  const Lssvm m = Lssvm::fit(X, Y, {sigma, C, false});
  EXPECT_TRUE(near(m.alpha(), alpha, 1e-9));
  EXPECT_TRUE(near(m.bias(), VectorXd::Zero(2), 0.0));
  // Far from the data the model tends to 0 (with a bias it would tend to b).
  VectorXd far(2), out(2);
  far << 50.0, -50.0;
  m.predict(far, out);
  EXPECT_LT(out.norm(), 1e-12);
}

TEST(LssvmNoBias, BlockResidualsMatchRefitsByBothMethods) {
  std::mt19937 rng(37);
  const MatrixXd X = random_matrix(rng, 36, 2, 1.0);
  const MatrixXd Y = random_matrix(rng, 36, 2, 1.0);
  std::vector<int> block(36);
  for (int i = 0; i < 36; ++i) block[static_cast<size_t>(i)] = i / 9;
  for (bool bias : {true, false}) {
    const LssvmParams p{1.1, 12.0, bias};
    const MatrixXd closed = block_residuals(X, Y, block, p, BlockCvMethod::ClosedForm);
    const MatrixXd refit = block_residuals(X, Y, block, p, BlockCvMethod::Refit);
    EXPECT_TRUE(near(closed, refit, 1e-9)) << "bias " << bias;
    EXPECT_TRUE(near(block_residuals(X, Y, block, p), refit, 1e-9)) << "bias " << bias;
  }
  // Leave-one-out without bias against brute-force refits.
  const LssvmParams p{0.9, 7.0, false};
  const MatrixXd R = loo_residuals(X, Y, p);
  for (Eigen::Index i : {0, 17, 35}) {
    std::vector<Eigen::Index> in;
    for (Eigen::Index k = 0; k < 36; ++k)
      if (k != i) in.push_back(k);
    const Lssvm mi = Lssvm::fit(X(in, Eigen::all), Y(in, Eigen::all), p);
    EXPECT_TRUE(near(R.row(i), Y.row(i) - mi.predict(X.row(i)), 1e-9)) << "sample " << i;
  }
}

TEST(LssvmNoBias, NystromWithEveryLandmarkIsTheExactModel) {
  std::mt19937 rng(41);
  const MatrixXd X = random_matrix(rng, 50, 2, 1.0);
  const MatrixXd Y = random_matrix(rng, 50, 1, 1.0);
  const LssvmParams p{1.3, 15.0, false};
  const Lssvm exact = Lssvm::fit(X, Y, p);
  const Lssvm full = Lssvm::fit_nystrom(X, Y, p, {50, 2});
  EXPECT_EQ(full.bias()(0), 0.0);
  const MatrixXd Q = random_matrix(rng, 20, 2, 1.2);
  EXPECT_TRUE(near(full.predict(Q), exact.predict(Q), 1e-7, 1e-7));
}

// A fit large enough for the threaded LAPACK factorisation, against the bordered KKT system by LU, and the
// same fit made inside lspbd's parallel loop (where it takes Eigen's one-core LLT instead).
TEST(Lssvm, LargeFitMatchesKktByEitherFactorisation) {
  std::mt19937 rng(17);
  const MatrixXd X = random_matrix(rng, 900, 3, 1.0);
  const MatrixXd Y = random_matrix(rng, 900, 2, 1.0);
  const LssvmParams p{0.8, 50.0};
  const Lssvm top = Lssvm::fit(X, Y, p);
  Lssvm inner;
  lspbd::parallel_for(1, 1, [&](int) { inner = Lssvm::fit(X, Y, p); });
  const KktSolution kkt = solve_kkt(X, Y, p.sigma, p.C);
  const double scale = kkt.alpha.cwiseAbs().maxCoeff();
  EXPECT_LT((top.alpha() - kkt.alpha).cwiseAbs().maxCoeff(), 1e-9 * scale);
  EXPECT_LT((inner.alpha() - kkt.alpha).cwiseAbs().maxCoeff(), 1e-9 * scale);
  EXPECT_LT((top.bias() - kkt.bias).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((inner.bias() - kkt.bias).cwiseAbs().maxCoeff(), 1e-9);
  // Both estimate the same condition number (LAPACK's dpocon and Eigen's LLT::rcond: the same estimator).
  EXPECT_NEAR(top.fit_info().rcond / inner.fit_info().rcond, 1.0, 0.05);
}

// Above 2,000 pairs the top-level fit solves in single precision refined in double; inside a parallel loop
// it takes Eigen's double LLT. Both must give the same model to round-off, at a small C (refined) and at a
// C so large that refinement would not converge (cond(K + I/C) up to 1 + N C; the double factorisation).
TEST(Lssvm, MixedPrecisionFitIsTheDoubleFitToRoundOff) {
  std::mt19937 rng(23);
  const MatrixXd X = random_matrix(rng, 2400, 3, 1.0);
  const MatrixXd Y = random_matrix(rng, 2400, 2, 1.0);
  for (const LssvmParams p : {LssvmParams{0.8, 1.0}, LssvmParams{0.8, 1e3}, LssvmParams{0.8, 1.0, false}}) {
    const Lssvm top = Lssvm::fit(X, Y, p);
    Lssvm inner;
    lspbd::parallel_for(1, 1, [&](int) { inner = Lssvm::fit(X, Y, p); });
    const double scale = inner.alpha().cwiseAbs().maxCoeff();
    EXPECT_LT((top.alpha() - inner.alpha()).cwiseAbs().maxCoeff(), 1e-10 * scale) << "C " << p.C;
    EXPECT_LT((top.bias() - inner.bias()).cwiseAbs().maxCoeff(), 1e-10 * (1 + inner.bias().norm())) << "C " << p.C;
    EXPECT_NEAR(top.fit_info().rcond / inner.fit_info().rcond, 1.0, 0.05) << "C " << p.C;
  }
}

// The mixed-precision solve itself: it takes a well-conditioned H (and leaves H alone), it matches the
// double factorisation (dpotrf + dpotrs) to double round-off, and it declines an ill-conditioned one,
// leaving B as it was.
TEST(Lssvm, RefinedCholeskySolveMatchesDoubleAndDeclinesIllConditioned) {
  if (!detail::lapack_available()) GTEST_SKIP() << "built without LAPACK";
  std::mt19937 rng(5);
  const MatrixXd X = random_matrix(rng, 600, 2, 1.0);
  MatrixXd K(600, 600);
  for (Eigen::Index i = 0; i < 600; ++i)
    for (Eigen::Index j = 0; j < 600; ++j) K(i, j) = std::exp(-(X.row(i) - X.row(j)).squaredNorm());
  const MatrixXd B0 = random_matrix(rng, 600, 3, 1.0);
  for (const double ridge : {1.0, 1e-2}) {
    const MatrixXd H = K + ridge * MatrixXd::Identity(600, 600);
    MatrixXd B = B0, F = H, Bd = B0;
    double rc = 0, rcd = 0;
    ASSERT_TRUE(detail::refined_cholesky_solve(H, B, rc)) << "ridge " << ridge;
    EXPECT_EQ(H, K + ridge * MatrixXd::Identity(600, 600));
    ASSERT_TRUE(detail::cholesky_lower_in_place(F, rcd));
    detail::cholesky_solve_in_place(F, Bd);
    EXPECT_LT((B - Bd).cwiseAbs().maxCoeff(), 1e-12 * Bd.cwiseAbs().maxCoeff() / rcd) << "ridge " << ridge;
    EXPECT_LT((H * B - B0).cwiseAbs().maxCoeff(),
              1e-12 * H.cwiseAbs().colwise().sum().maxCoeff() * B.cwiseAbs().maxCoeff());
    EXPECT_NEAR(rc / rcd, 1.0, 0.05);
  }
  const MatrixXd H = K + 1e-9 * MatrixXd::Identity(600, 600);  // cond about 1e11
  MatrixXd B = B0;
  double rc = -1;
  EXPECT_FALSE(detail::refined_cholesky_solve(H, B, rc));
  EXPECT_EQ(B, B0);
  EXPECT_EQ(rc, -1);
}

// One eigendecomposition per sigma for every C: against refits (one block per demonstration) and the
// leave-one-out closed form (one block per sample), with and without bias, by LAPACK at the top level and
// by Eigen's solver inside lspbd's parallel loop.
TEST(CrossValidation, OneEigendecompositionServesEveryC) {
  std::mt19937 rng(23);
  const MatrixXd X = random_matrix(rng, 120, 2, 1.0);
  const MatrixXd Y = random_matrix(rng, 120, 3, 1.0);
  std::vector<int> demo(120), sample(120);
  for (int i = 0; i < 120; ++i) demo[i] = i / 30, sample[i] = i;
  const std::vector<double> Cs = {0.01, 1.0, 100.0, 1e4};
  for (bool bias : {true, false})
    for (bool inner : {false, true}) {
      BlockResidualsForEachC by_demo, by_sample;
      auto run = [&] {
        by_demo = block_residuals_for_each_C(X, Y, demo, 0.7, Cs, bias, 2);
        by_sample = block_residuals_for_each_C(X, Y, sample, 0.7, Cs, bias, 1);
      };
      if (inner) {
        lspbd::parallel_for(1, 1, [&](int) { run(); });
      } else {
        run();
      }
      for (size_t k = 0; k < Cs.size(); ++k) {
        const LssvmParams p{0.7, Cs[k], bias};
        ASSERT_TRUE(by_demo.errors[k].empty()) << by_demo.errors[k];
        const MatrixXd refit = block_residuals(X, Y, demo, p, BlockCvMethod::Refit);
        EXPECT_LT((by_demo.residuals[k] - refit).cwiseAbs().maxCoeff(), 1e-8 * refit.cwiseAbs().maxCoeff())
            << "C=" << Cs[k] << " bias=" << bias << " inner=" << inner;
        const MatrixXd loo = loo_residuals(X, Y, p);
        EXPECT_LT((by_sample.residuals[k] - loo).cwiseAbs().maxCoeff(), 1e-8 * loo.cwiseAbs().maxCoeff())
            << "C=" << Cs[k] << " bias=" << bias << " inner=" << inner;
      }
    }
}

TEST(CrossValidation, OneEigendecompositionReportsASingularC) {
  std::mt19937 rng(29);
  MatrixXd X = random_matrix(rng, 40, 2, 1.0);
  X.row(1) = X.row(0);  // a duplicate: K is singular, so K + I/C is too for a huge C
  const MatrixXd Y = random_matrix(rng, 40, 1, 1.0);
  std::vector<int> demo(40);
  for (int i = 0; i < 40; ++i) demo[i] = i / 10;
  const BlockResidualsForEachC r = block_residuals_for_each_C(X, Y, demo, 1.0, {1.0, 1e15}, true, 1);
  EXPECT_TRUE(r.errors[0].empty());
  EXPECT_EQ(r.residuals[0].rows(), 40);
  EXPECT_NE(r.errors[1].find("numerically singular for sigma=1, C=1e+15"), std::string::npos) << r.errors[1];
  EXPECT_EQ(r.residuals[1].size(), 0);
}

TEST(Lssvm, FitThreadsCanBeLimitedAndRestored) {
  std::mt19937 rng(31);
  const MatrixXd X = random_matrix(rng, 800, 2, 1.0);
  const MatrixXd Y = random_matrix(rng, 800, 1, 1.0);
  const int initial = fit_threads();
  EXPECT_GE(initial, 1);
  set_fit_threads(1);
  EXPECT_EQ(fit_threads(), 1);
  const Lssvm one = Lssvm::fit(X, Y, {0.8, 50.0});
  set_fit_threads(0);
  EXPECT_EQ(fit_threads(), initial);
  const Lssvm all = Lssvm::fit(X, Y, {0.8, 50.0});
  // The thread count changes how the factorisation's sums are split, not what they are.
  EXPECT_LT((one.alpha() - all.alpha()).cwiseAbs().maxCoeff(), 1e-9 * all.alpha().cwiseAbs().maxCoeff());
}

TEST(Lssvm, DirectionalDerivativeIsTheKernelsClosedFormAndACentralDifference) {
  // Every kernel variant: input dimensions 2, 3, 4, 6 (compile-time) and 5 (run-time), output counts 1 to 9
  // (register paths up to 6, then chunks), N not a multiple of four (the remainder loop), with and without
  // bias, and the fixed-size model.
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int cases = lspbd::test::case_count(40);
  for (int t = 0; t < cases; ++t) {
    const Eigen::Index d = std::vector<Eigen::Index>{2, 3, 4, 5, 6}[static_cast<size_t>(t % 5)];
    const Eigen::Index m = 1 + t % 9, n = 37 + 10 * (t % 7);
    const MatrixXd X = random_matrix(rng, n, d, 1.0), Y = random_matrix(rng, n, m, 1.0);
    const LssvmParams p{0.8 + 0.1 * (t % 4), 50.0, t % 2 == 0};
    const Lssvm model = t % 3 == 2 ? Lssvm::fit_nystrom(X, Y, p, {n / 2, 1}) : Lssvm::fit(X, Y, p);
    const double g = 1.0 / (p.sigma * p.sigma);
    for (int q = 0; q < 10; ++q) {
      VectorXd x(d), v(d);
      for (Eigen::Index r = 0; r < d; ++r) x(r) = 1.5 * u(rng), v(r) = u(rng);
      VectorXd out(m), dout(m), ref(m);
      model.predict_with_directional_derivative(x, v, out, dout);
      model.predict(x, ref);
      EXPECT_TRUE(near(out, ref, 1e-13, 1e-12)) << "value, case " << t;
      // The closed form term by term: d/dh k_i(x + h v) = -2 g k_i (x - x_i) . v; and the scale of the sum,
      // sum |alpha_i k_i| (|x - x_i| |v| 2 g), that bounds its round-off.
      VectorXd exact = VectorXd::Zero(m), scale = VectorXd::Zero(m);
      const MatrixXd& S = model.support();
      for (Eigen::Index i = 0; i < model.size(); ++i) {
        const VectorXd diff = x - S.row(i).transpose();
        const double k = std::exp(-g * diff.squaredNorm());
        exact += model.alpha().row(i).transpose() * (-2 * g * k * diff.dot(v));
        scale += model.alpha().row(i).transpose().cwiseAbs() * (2 * g * k * diff.norm() * v.norm());
      }
      for (Eigen::Index c = 0; c < m; ++c)
        EXPECT_NEAR(dout(c), exact(c), 1e-13 * scale(c)) << "case " << t << ", output " << c;
      // A central difference of predict over a step h |v| = 1e-4 sigma. Its truncation error is h^2 / 6 times
      // f's third derivative along v, at most 3.9 g^1.5 |v|^3 sum |alpha_i| (max |d^3/dz^3 exp(-z^2)| = 3.9),
      // so 1e-8 / 6 * 3.9 sqrt(g) |v| sum |alpha_i|; its round-off about 4 eps (sum |alpha_i| + |b|) / 2h. The
      // tolerance is their sum, times two.
      const double h = 1e-4 * p.sigma / v.norm();
      VectorXd fp(m), fm(m);
      model.predict(VectorXd(x + h * v), fp);
      model.predict(VectorXd(x - h * v), fm);
      const VectorXd cd = (fp - fm) / (2 * h);
      const VectorXd alpha_sum = model.alpha().cwiseAbs().colwise().sum().transpose();
      const double eps = std::numeric_limits<double>::epsilon();
      for (Eigen::Index c = 0; c < m; ++c) {
        const double truncation = 1e-8 / 6 * 3.9 * std::sqrt(g) * v.norm() * alpha_sum(c);
        const double round_off = 4 * eps * (alpha_sum(c) + std::abs(model.bias()(c))) / (2 * h);
        EXPECT_NEAR(dout(c), cd(c), 2 * (truncation + round_off)) << "case " << t << ", output " << c;
      }
    }
  }
  // Along a zero direction the derivative is exactly zero; and the query allocates nothing.
  std::mt19937 r2(32);
  const MatrixXd X = random_matrix(r2, 1000, 6, 1.0), Y = random_matrix(r2, 1000, 6, 1.0);
  const Lssvm m = Lssvm::fit(X, Y, {1.0, 10.0});
  VectorXd x = VectorXd::Random(6), v = VectorXd::Zero(6), out(6), dout(6);
  m.predict_with_directional_derivative(x, v, out, dout);
  EXPECT_EQ(dout, VectorXd::Zero(6));
  if (lspbd::test::alloc_counting_available()) {
    v.setRandom();
    lspbd::test::AllocCounter counter;
    for (int i = 0; i < 100; ++i) m.predict_with_directional_derivative(x, v, out, dout);
    EXPECT_EQ(counter.count(), 0u);
  }
  using RealTime = void (Lssvm::*)(const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&,
                                   Eigen::Ref<VectorXd>, Eigen::Ref<VectorXd>) const noexcept;
  [[maybe_unused]] const RealTime rt = &Lssvm::predict_with_directional_derivative;
}

// The exact fit's N x N matrix is checked against the memory limit before it is allocated (8 N^2 bytes per
// matrix): a fit beyond it is an InputError naming the size and the approximate fit, not std::bad_alloc.
TEST(Lssvm, AFitBeyondTheMemoryLimitIsRefusedBeforeAllocating) {
  struct Limit {  // LSPBD_MEMORY_LIMIT_GIB = 0.001 (1,073,742 bytes) for the test's duration
    Limit() { ::setenv("LSPBD_MEMORY_LIMIT_GIB", "0.001", 1); }
    ~Limit() { ::unsetenv("LSPBD_MEMORY_LIMIT_GIB"); }
  } limit;
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  auto data = [&](int n) {
    MatrixXd X(n, 2), Y(n, 1);
    for (int i = 0; i < n; ++i) X(i, 0) = nd(rng), X(i, 1) = nd(rng), Y(i, 0) = nd(rng);
    return std::make_pair(X, Y);
  };
  const LssvmParams p{1.0, 10.0, true};
  const auto [X366, Y366] = data(366);  // 8 * 366^2 = 1,071,648 bytes: within
  EXPECT_NO_THROW((void)Lssvm::fit(X366, Y366, p));
  const auto [X367, Y367] = data(367);  // 8 * 367^2 = 1,077,512 bytes: beyond
  try {
    (void)Lssvm::fit(X367, Y367, p);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the exact fit of 367 pairs needs a matrix of 367 x 367"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--approx nystrom:"), std::string::npos) << e.what();
  }
  // Leave-one-out holds two such matrices: 8 * 2 * 260^2 = 1,081,600 bytes is beyond, 259^2 within.
  const auto [X260, Y260] = data(260);
  EXPECT_THROW((void)loo_residuals(X260, Y260, p), InputError);
  const auto [X259, Y259] = data(259);
  EXPECT_NO_THROW((void)loo_residuals(X259, Y259, p));
}

// Inside a parallel loop (model selection's grid, experiment draws) every worker holds its matrices at
// once: the check counts them all. Two workers: 2 * 8 * 259^2 = 1,073,296 bytes is within the limit,
// 2 * 8 * 260^2 = 1,081,600 beyond, though one fit of 260 alone (540,800 bytes) would fit.
TEST(Lssvm, TheMemoryCheckCountsEveryParallelWorker) {
  struct Limit {
    Limit() { ::setenv("LSPBD_MEMORY_LIMIT_GIB", "0.001", 1); }
    ~Limit() { ::unsetenv("LSPBD_MEMORY_LIMIT_GIB"); }
  } limit;
  const LssvmParams p{1.0, 10.0, true};
  auto fits = [&](int n) {
    const MatrixXd X = MatrixXd::Random(n, 2), Y = MatrixXd::Random(n, 1);
    parallel_for(2, 2, [&](int) { (void)Lssvm::fit(X, Y, p); });
  };
  EXPECT_NO_THROW(fits(259));
  try {
    fits(260);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a matrix of 260 x 260 in each of 2 parallel workers (--threads)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW((void)Lssvm::fit(MatrixXd::Random(260, 2), MatrixXd::Random(260, 1), p));  // one worker
}

TEST(Lssvm, AMemoryLimitThatIsNotANumberIsNamed) {
  ::setenv("LSPBD_MEMORY_LIMIT_GIB", "lots", 1);
  const MatrixXd X = MatrixXd::Random(10, 2), Y = MatrixXd::Random(10, 1);
  try {
    (void)Lssvm::fit(X, Y, {1.0, 10.0, true});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("LSPBD_MEMORY_LIMIT_GIB"), std::string::npos) << e.what();
  }
  ::unsetenv("LSPBD_MEMORY_LIMIT_GIB");
}
