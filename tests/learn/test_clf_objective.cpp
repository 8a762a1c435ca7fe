// The CLF fit's objective and its analytic gradient (src/learn/detail/clf_objective.hpp), against a central
// difference of the objective at random parameters, data and term counts; and the L-BFGS fit against the
// Nelder-Mead one it replaced, on the same data.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "learn/detail/clf_objective.hpp"
#include "lspbd/learn/clf.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
// Samples along a path into the origin that first swings away from it (its radius grows, then shrinks), as
// the LASA shapes do: a plain quadratic V is violated on the way out.
void swing(int n, Eigen::Index d, std::mt19937& rng, MatrixXd& X, MatrixXd& U) {
  std::normal_distribution<double> z(0.0, 1.0);
  X.resize(n, d);
  U.resize(n, d);
  auto at = [](double s) {
    const double r = (1 - s) * (1 + 1.5 * std::sin(3.141592653589793 * s));
    return Eigen::Vector2d(r * std::cos(2 * s), r * std::sin(2 * s));
  };
  for (int i = 0; i < n; ++i) {
    const double s = 0.95 * i / n, ds = 1e-6;
    VectorXd x = VectorXd::Zero(d), v = VectorXd::Zero(d);
    x.head(2) = at(s);
    v.head(2) = (at(s + ds) - at(s - ds)) / (2 * ds);
    for (Eigen::Index j = 2; j < d; ++j) x(j) = 0.3 * z(rng), v(j) = -0.1 * x(j);
    X.row(i) = x.transpose();
    U.row(i) = v.normalized().transpose();
  }
}
}  // namespace

TEST(ClfObjective, AnalyticGradientMatchesACentralDifference) {
  std::mt19937 rng(11);
  std::normal_distribution<double> z(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const Eigen::Index d = 2 + trial % 2;
    const detail::ClfLayout lay{d, trial % 4};
    MatrixXd X, U;
    swing(80, d, rng, X, U);
    VectorXd th(lay.size());
    for (Eigen::Index i = 0; i < th.size(); ++i) th(i) = z(rng);
    VectorXd g;
    const double w = 1e-4;
    (void)detail::clf_objective(th, lay, X, U, w, &g);
    ASSERT_EQ(g.size(), th.size());
    // The objective is C1 except where a term switches on at a sample; a step of 1e-6 crosses such a point
    // rarely, so the comparison is per component with a tolerance for the difference's error (h^2 terms and
    // rounding, ~1e-8 here) and counts the components where a switch was crossed.
    const double h = 1e-6;
    int mismatched = 0;
    for (Eigen::Index i = 0; i < th.size(); ++i) {
      VectorXd tp = th, tm = th;
      tp(i) += h;
      tm(i) -= h;
      const double fd =
          (detail::clf_objective(tp, lay, X, U, w, nullptr) - detail::clf_objective(tm, lay, X, U, w, nullptr)) /
          (2 * h);
      mismatched += std::abs(fd - g(i)) > 1e-6 * (1 + std::abs(fd));
      ++checked;
    }
    EXPECT_LE(mismatched, 1) << "trial " << trial << ": d " << d << ", terms " << lay.terms;
  }
  EXPECT_GT(checked, 1000);
}

// The value Nelder-Mead minimises is computed across the samples at once (clf_value); the per-sample loop
// of clf_objective is the second method it must agree with, at random parameters, dimensions and terms.
TEST(ClfObjective, TheVectorisedValueIsThePerSampleOne) {
  std::mt19937 rng(5);
  std::normal_distribution<double> z(0.0, 1.0);
  detail::ClfValueWork ws;  // reused across sizes, as a fit reuses it across evaluations
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Index d = 1 + trial % 6;  // the stack path (<= 4) and the dynamic one
    const detail::ClfLayout lay{d, trial % 4};
    MatrixXd X, U;
    if (d >= 2) {
      swing(50 + trial, d, rng, X, U);
    } else {
      X = MatrixXd::Random(60, 1), U = -X.array().sign().matrix();
    }
    if (trial % 7 == 0) X.row(3).setZero(), U.row(3).setZero();  // grad V = 0 at the goal: no term
    VectorXd th(lay.size());
    for (Eigen::Index i = 0; i < th.size(); ++i) th(i) = z(rng);
    const double w = trial % 2 ? 1e-4 : 0.3;
    const double loop = detail::clf_objective(th, lay, X, U, w, nullptr);
    const double vec = detail::clf_value(th, lay, X, U, w, ws);
    EXPECT_NEAR(vec, loop, 1e-12 * (1 + std::abs(loop))) << "trial " << trial << ": d " << d << ", terms " << lay.terms;
  }
}

TEST(ClfObjective, LbfgsFitsAtLeastAsWellAsNelderMead) {
  std::mt19937 rng(3);
  MatrixXd X, U;
  swing(300, 2, rng, X, U);
  ClfFitOptions o;
  o.max_terms = 2;
  o.solver = ClfSolver::NelderMead;
  const ClfFit nm = fit_clf(X, U, o);
  o.solver = ClfSolver::Lbfgs;
  const ClfFit lb = fit_clf(X, U, o);
  // The spiral turns away from the goal in places: a plain quadratic is violated there, the fitted V less.
  int quad = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i) quad += X.row(i).dot(U.row(i)) > 0;
  EXPECT_GT(quad, 0);
  EXPECT_LE(lb.violated_share, nm.violated_share + 1.0 / 300);
  EXPECT_LT(lb.violated_share, static_cast<double>(quad) / 300);
}

// The restarts run in parallel: the starts are drawn in order first and ties go to the first, so one, two or
// three threads give the same function, bit for bit, with either solver (the sequential loop's choice).
TEST(ClfObjective, TheFitDoesNotDependOnTheThreadCount) {
  std::mt19937 rng(8);
  MatrixXd X, U;
  swing(300, 2, rng, X, U);
  for (const ClfSolver solver : {ClfSolver::NelderMead, ClfSolver::Lbfgs}) {
    ClfFitOptions o;
    o.max_terms = 2;
    o.solver = solver;
    o.threads = 1;
    const ClfFit one = fit_clf(X, U, o);
    ASSERT_GT(one.tried.size(), 1u) << "the data must need terms, so that the random restarts run";
    for (const int threads : {2, 3}) {
      o.threads = threads;
      const ClfFit many = fit_clf(X, U, o);
      EXPECT_EQ(many.tried, one.tried);
      EXPECT_EQ(many.violated_share, one.violated_share);
      ASSERT_EQ(many.clf.terms(), one.clf.terms());
      EXPECT_EQ(many.clf.P0(), one.clf.P0());
      for (size_t l = 0; l < one.clf.P().size(); ++l) {
        EXPECT_EQ(many.clf.P()[l], one.clf.P()[l]);
        EXPECT_EQ(many.clf.mu()[l], one.clf.mu()[l]);
      }
    }
  }
}
