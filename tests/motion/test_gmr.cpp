// GMM/GMR against independent expectations: parameters of a known mixture recovered from its samples,
// BIC choosing the true size, one-component GMR equal to ordinary least squares, and the real-time path.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <nlohmann/json.hpp>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/motion/gmr.hpp"
#include "support/alloc_counter.hpp"
#include "support/matrix_compare.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using lspbd::test::near;

namespace {
// Samples of a 2-D mixture with the given weights, means and (diagonal, rotated) covariances.
MatrixXd sample_mixture(std::mt19937& rng, int n, const std::vector<double>& w, const std::vector<Eigen::Vector2d>& mu,
                        const std::vector<Eigen::Matrix2d>& L) {
  std::discrete_distribution<int> pick(w.begin(), w.end());
  std::normal_distribution<double> z(0.0, 1.0);
  MatrixXd X(n, 2);
  for (int i = 0; i < n; ++i) {
    const int k = pick(rng);
    const Eigen::Vector2d e(z(rng), z(rng));
    X.row(i) = (mu[static_cast<size_t>(k)] + L[static_cast<size_t>(k)] * e).transpose();
  }
  return X;
}
}  // namespace

TEST(Gmm, RecoversAKnownMixture) {
  std::mt19937 rng(11);
  const std::vector<double> w = {0.5, 0.3, 0.2};
  const std::vector<Eigen::Vector2d> mu = {{0, 0}, {6, 1}, {2, 7}};
  Eigen::Matrix2d L0, L1, L2;
  L0 << 1.0, 0, 0.5, 0.6;
  L1 << 0.7, 0, -0.3, 1.2;
  L2 << 0.5, 0, 0, 0.5;
  const std::vector<Eigen::Matrix2d> L = {L0, L1, L2};
  const MatrixXd X = sample_mixture(rng, 6000, w, mu, L);
  GmmOptions o;
  o.components = 3;
  const Gmm g = fit_gmm(X, o);
  ASSERT_EQ(g.components(), 3);
  EXPECT_NEAR(g.weights.sum(), 1.0, 1e-12);
  for (int k = 0; k < 3; ++k) {  // match each true component to the nearest fitted mean
    int best = 0;
    for (int j = 1; j < 3; ++j)
      if ((g.means[static_cast<size_t>(j)] - mu[static_cast<size_t>(k)]).norm() <
          (g.means[static_cast<size_t>(best)] - mu[static_cast<size_t>(k)]).norm())
        best = j;
    EXPECT_LT((g.means[static_cast<size_t>(best)] - mu[static_cast<size_t>(k)]).norm(), 0.1) << "component " << k;
    EXPECT_NEAR(g.weights(best), w[static_cast<size_t>(k)], 0.02) << "component " << k;
    const Eigen::Matrix2d S = L[static_cast<size_t>(k)] * L[static_cast<size_t>(k)].transpose();
    EXPECT_LT((g.covariances[static_cast<size_t>(best)] - S).cwiseAbs().maxCoeff(), 0.12) << "component " << k;
  }
  EXPECT_NEAR(log_likelihood(g, X), g.log_likelihood, 1e-6 * std::abs(g.log_likelihood));
}

TEST(Gmm, BicChoosesTheTrueNumberOfComponents) {
  std::mt19937 rng(12);
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity() * 0.5;
  const MatrixXd X = sample_mixture(rng, 1500, {1, 1, 1}, {{0, 0}, {5, 0}, {0, 5}}, {I, I, I});
  const BicSelection s = select_gmm_by_bic(X, 1, 6);
  EXPECT_EQ(s.best.components(), 3);
  ASSERT_EQ(s.bic.size(), 6u);
  EXPECT_LT(s.bic[2], s.bic[0]);
  // The candidates run in parallel, each with its own seeds: one or three threads choose the same, bit for bit.
  for (const int threads : {1, 3}) {
    const BicSelection t = select_gmm_by_bic(X, 1, 6, {}, threads);
    EXPECT_EQ(t.bic, s.bic);
    EXPECT_EQ(t.best.log_likelihood, s.best.log_likelihood);
    EXPECT_EQ(t.best.means, s.best.means);
  }
}

TEST(Gmr, OneComponentIsLinearRegression) {
  // With K = 1 and no covariance floor, E[y | x] = mu_y + S_yx S_xx^-1 (x - mu_x): the OLS fit of y on
  // [x, 1], computed here by QR.
  std::mt19937 rng(13);
  std::normal_distribution<double> z(0.0, 1.0);
  const int n = 400;
  MatrixXd X(n, 2), Y(n, 2);
  for (int i = 0; i < n; ++i) {
    X.row(i) << 3 * z(rng), z(rng) + 1;
    Y.row(i) << 0.5 * X(i, 0) - X(i, 1) + 0.2 * z(rng) + 2, -0.3 * X(i, 0) + 0.1 * z(rng);
  }
  MatrixXd joint(n, 4);
  joint << X, Y;
  GmmOptions o;
  o.components = 1;
  o.covariance_floor = 0;
  Gmm g = fit_gmm(joint, o);
  GmrMotionModel m({"a", "b"}, VectorXd::Zero(2), test::test_summary(), g);
  MatrixXd X1(n, 3);
  X1 << X, VectorXd::Ones(n);
  const MatrixXd B = X1.colPivHouseholderQr().solve(Y);
  MatrixXd Q(3, 2);
  Q << 1, 2, -4, 0.5, 10, -3;
  MatrixXd Q1(3, 3);
  Q1 << Q, VectorXd::Ones(3);
  EXPECT_TRUE(near(m.evaluate_rows(Q), Q1 * B, 1e-9, 1e-9));
}

TEST(Gmr, EvaluateAllocatesNothingAndRoundTripsThroughJson) {
  std::mt19937 rng(14);
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  MatrixXd X = sample_mixture(rng, 600, {1, 1}, {{0, 0}, {4, 4}}, {I, I});
  MatrixXd joint(600, 4);
  joint << X, -X;  // xdot = -x
  GmmOptions o;
  o.components = 2;
  GmrMotionModel m({"a", "b"}, VectorXd::Zero(2), test::test_summary(), fit_gmm(joint, o));
  VectorXd x(2), out(2);
  x << 1.0, 2.0;
  if (test::alloc_counting_available()) {
    test::AllocCounter c;
    for (int i = 0; i < 100; ++i) m.evaluate(x, out);
    EXPECT_EQ(c.count(), 0u);
  }
  m.evaluate(x, out);
  EXPECT_TRUE(near(out, -x, 0.05, 0.05));  // the mixture learned xdot = -x
  const auto back = motion_model_from_json(m.to_json(), "test");
  VectorXd out2(2);
  back->evaluate(x, out2);
  EXPECT_TRUE(near(out2, out, 1e-12, 1e-12));
}

TEST(Gmm, RejectsBadInput) {
  MatrixXd X = MatrixXd::Random(3, 2);
  GmmOptions o;
  o.components = 4;
  EXPECT_THROW((void)fit_gmm(X, o), InvalidArgument);
  o.components = 1;
  X(0, 0) = NAN;
  EXPECT_THROW((void)fit_gmm(X, o), InvalidArgument);
  EXPECT_THROW((void)select_gmm_by_bic(MatrixXd::Random(10, 2), 3, 2), InvalidArgument);
}
