// The stabilised DS: the attractor's stability constraint, the CLF's properties (V > 0, gradient against
// finite differences), the correction's guarantee (V decreases at rate rho wherever it acts, zero where
// the demonstrations already descend V), and convergence from seeded random starts far from the data.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/learn/clf.hpp"
#include "lspbd/motion/stable_ds.hpp"
#include "support/alloc_counter.hpp"
#include "support/case_count.hpp"
#include "support/matrix_compare.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using lspbd::test::near;

namespace {

// A 2-D motion that first moves away from the goal (so |x|^2 is not a Lyapunov function of it) while
// turning half a circle: r(s) = 20 (1 - s) (1 + 1.5 sin(pi s)), theta(s) = theta0 + pi s; five demos from
// shifted angles, 200 samples each with central-difference velocities.
Demonstrations s_demos() {
  Demonstrations d;
  d.names = {"x1", "x2"};
  for (int k = 0; k < 5; ++k) {
    Demonstration demo;
    demo.id = k;
    const int n = 200;
    demo.t = VectorXd::LinSpaced(n, 0.0, 4.0);
    demo.x.resize(n, 2);
    demo.xdot.resize(n, 2);
    for (int i = 0; i < n; ++i) {
      const double s = demo.t(i) / 4.0;
      const double r = 20 * (1 - s) * (1 + 1.5 * std::sin(M_PI * s)), th = 0.1 * (k - 2) + M_PI * s;
      demo.x.row(i) << r * std::cos(th), r * std::sin(th);
    }
    for (int i = 0; i < n; ++i) {
      const int j = std::min(i + 1, n - 1), h = std::max(i - 1, 0);
      demo.xdot.row(i) = (demo.x.row(j) - demo.x.row(h)) / (demo.t(j) - demo.t(h));
    }
    demo.xdot.row(n - 1).setZero();
    d.demos.push_back(demo);
  }
  return d;
}

}  // namespace

TEST(LinearAttractor, IsTheLeastSquaresFitWhenStableAndClampedOtherwise) {
  std::mt19937 rng(3);
  std::normal_distribution<double> z(0.0, 1.0);
  MatrixXd X(300, 2);
  for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = z(rng);
  MatrixXd A(2, 2);
  A << -1, -2, 2, -1.5;  // stable: symmetric part diag(-1, -1.5)
  const MatrixXd fitted = fit_linear_attractor(X, X * A.transpose(), 0.1);
  EXPECT_TRUE(near(fitted, A, 1e-9));
  MatrixXd U(2, 2);
  U << 0.5, 1, -1, -2;  // symmetric part has eigenvalues 0.5 and -2: clamped to <= -0.1
  const MatrixXd c = fit_linear_attractor(X, X * U.transpose(), 0.1);
  const VectorXd eig = Eigen::SelfAdjointEigenSolver<MatrixXd>((c + c.transpose()) / 2).eigenvalues();
  EXPECT_LE(eig.maxCoeff(), -0.1 + 1e-12);
  EXPECT_TRUE(near((c - c.transpose()) / 2, (U - U.transpose()) / 2, 1e-9));  // the rotation is kept
}

// Planar demonstrations whose third axis is held within 1% of the spread (a height kept by hand) and drifts
// with the progress along the path: a plain least-squares solve reads that drift as gains of 3-4 on the
// height (noise / spread), which the skew part then spreads into every row. The fit must keep the plane's
// own least-squares dynamics and give the height the bare contraction.
TEST(LinearAttractor, GivesAnAxisTheDemosDoNotSpanThePureContraction) {
  std::mt19937 rng(5);
  std::normal_distribution<double> z(0.0, 1.0);
  const int n = 400;
  MatrixXd X(n, 3), Xdot(n, 3);
  Eigen::Matrix2d A2;
  A2 << -0.5, -0.8, 0.8, -0.3;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d p(200 * z(rng), 150 * z(rng));
    const Eigen::Vector2d bend(0.1 * p(0) * p(0) / 200, -0.1 * p(0) * p(1) / 200);  // not quite linear
    X.row(i) << p.transpose(), 2 * std::tanh(p(0) / 200) + 0.3 * z(rng);
    Xdot.row(i) << (A2 * p + bend).transpose(), 0.5 * z(rng);
  }
  const double margin = 0.1;
  const MatrixXd A = fit_linear_attractor(X, Xdot, margin);
  // The plane's least squares by the normal equations (a second method): the dropped direction tilts from
  // the height axis by about its spread ratio (2e-3), so the plane's block agrees to about 1e-3.
  const MatrixXd P = X.leftCols(2), Yp = Xdot.leftCols(2);
  const MatrixXd plane = (P.transpose() * P).ldlt().solve(P.transpose() * Yp).transpose();
  EXPECT_TRUE(near(A.topLeftCorner(2, 2), plane, 1e-3));
  EXPECT_NEAR(A(2, 2), -margin, 1e-2);
  EXPECT_LT(A.col(2).head(2).cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_LT(A.row(2).head(2).cwiseAbs().maxCoeff(), 1e-2);
  // What the plain solve gives on the same data: gains above 1 on the height.
  const MatrixXd plain = X.colPivHouseholderQr().solve(Xdot).transpose();
  EXPECT_GT(plain.col(2).head(2).cwiseAbs().maxCoeff(), 1.0);
}

TEST(Wsaqf, IsPositiveAwayFromTheGoalAndItsGradientMatchesFiniteDifferences) {
  MatrixXd P0(2, 2), P1(2, 2);
  P0 << 0.6, 0.1, 0.1, 0.4;
  P1 << 2.0, 0.5, 0.5, 1.0;
  VectorXd mu1(2);
  mu1 << 0.3, -0.2;
  const Wsaqf V(P0, {P1}, {mu1}, 10.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-40, 40);
  VectorXd g(2), gp(2);
  for (int t = 0; t < 2000; ++t) {
    VectorXd x(2);
    x << u(rng), u(rng);
    const double v = V.value_gradient(x, g);
    EXPECT_GT(v, 0);
    for (int j = 0; j < 2; ++j) {
      const double h = 1e-6 * (1 + std::abs(x(j)));
      VectorXd a = x, b = x;
      a(j) += h;
      b(j) -= h;
      const double fd = (V.value_gradient(a, gp) - V.value_gradient(b, gp)) / (2 * h);
      EXPECT_NEAR(g(j), fd, 1e-5 * (1 + std::abs(fd)));
    }
  }
  EXPECT_EQ(V.value_gradient(VectorXd::Zero(2), g), 0.0);
}

TEST(ClfCorrection, DescendsAtRateRhoWhereItActsAndLeavesDescendingVelocitiesAlone) {
  const Wsaqf V(MatrixXd::Identity(2, 2) * 0.5, {}, {}, 1.0);  // V = |x|^2 / 2, grad = x
  const ClfCorrection c{0.2, 1.0, 2.0};
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-10, 10);
  VectorXd g(2);
  int acted = 0;
  for (int t = 0; t < 10000; ++t) {
    VectorXd x(2), f(2);
    x << u(rng), u(rng);
    f << u(rng), u(rng);
    VectorXd fc = f;
    const double v = V.value_gradient(x, g);
    const double rho = c.gamma * v + c.v0 * g.norm() * (1 - std::exp(-x.squaredNorm() / (c.r * c.r)));
    const bool changed = correct_velocity(V, c, x, fc);
    if (g.dot(f) <= -rho) {
      EXPECT_FALSE(changed);
      EXPECT_EQ(fc, f);
    } else {
      ++acted;
      EXPECT_TRUE(changed);
      EXPECT_NEAR(g.dot(fc), -rho, 1e-9 * (1 + rho));
      // The smallest change: along grad V only.
      const VectorXd delta = fc - f;
      EXPECT_NEAR(std::abs(delta.normalized().dot(g.normalized())), 1.0, 1e-9);
    }
  }
  EXPECT_GT(acted, 1000);
}

// The S demonstrations lifted into 3-D with a height held within 0.5% of the spread (drifting along the
// path): the height is a direction they do not span. The fitted V must be the plane's fit there plus a plain
// quadratic of P0's mean eigenvalue in the height (no asymmetric term touches it), and P0 stays conditioned.
TEST(Clf, OnADirectionTheDemosDoNotSpanVIsAPlainQuadratic) {
  const Demonstrations d2 = s_demos();
  const TrainingPairs p2 = training_pairs(d2, ModelType::FirstOrderDs, VectorXd::Zero(2));
  const double spread = p2.X.cwiseAbs().maxCoeff();
  MatrixXd X(p2.X.rows(), 3), Y(p2.Y.rows(), 3);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const double h = 0.005 * spread * std::sin(3.0 * static_cast<double>(i) / static_cast<double>(X.rows()));
    X.row(i) << p2.X.row(i), h;
    Y.row(i) << p2.Y.row(i), 0.01 * p2.Y.row(i).norm();  // the height creeps up as the hand moves
  }
  ClfFitOptions o;
  o.max_evaluations = 3000;
  const ClfFit fit = fit_clf(X, Y, o);
  const Wsaqf& V = fit.clf;
  ASSERT_EQ(V.dim(), 3);
  // The height axis is (to the tilt of the spanned plane, ~0.5%) an eigenvector of P0, with the mean of the
  // other two eigenvalues.
  const Eigen::Vector3d e3(0, 0, 1);
  const Eigen::Vector3d P0e3 = V.P0() * e3;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> plane(V.P0().topLeftCorner(2, 2));
  EXPECT_NEAR(P0e3(2), plane.eigenvalues().mean(), 1e-2 * V.P0().trace());
  EXPECT_LT(P0e3.head(2).norm(), 1e-2 * V.P0().trace());
  for (const MatrixXd& P : V.P()) EXPECT_LT((P * e3).norm(), 1e-2 * (1 + P.norm()));
  // Conditioning: every eigenvalue of P0 at least 0.05 / (1 + 0.05 d) of the fitted block's trace.
  const Eigen::SelfAdjointEigenSolver<MatrixXd> all(V.P0());
  EXPECT_GT(all.eigenvalues().minCoeff(), 0.9 * 0.05 / (1 + 0.05 * 2) * V.P0().topLeftCorner(2, 2).trace());
  // And it still does its job on the demonstrations.
  EXPECT_LT(fit.violated_share, 0.1);
}

namespace {

// A 3-D WSAQF with two asymmetric terms (random factors, seeded), length unit 10.
Wsaqf random_wsaqf(std::mt19937& rng) {
  std::normal_distribution<double> z(0.0, 1.0);
  auto random_psd = [&](double ridge) {
    MatrixXd L(3, 3);
    for (Eigen::Index i = 0; i < L.size(); ++i) L.data()[i] = z(rng);
    MatrixXd P = L * L.transpose();
    P.diagonal().array() += ridge;
    return MatrixXd((P + P.transpose()) / 2);
  };
  std::vector<MatrixXd> P = {random_psd(0.0), random_psd(0.0)};
  auto random_vector = [&] { return VectorXd(VectorXd::NullaryExpr(3, [&] { return z(rng); })); };
  std::vector<VectorXd> mu = {random_vector(), random_vector()};
  return Wsaqf(random_psd(0.5), std::move(P), std::move(mu), 10.0);
}

// True when no term of V switches on or off along x + s w, |s| <= h: q_l(s) = xn(s)^T P_l (xn(s) - mu_l) with
// xn(s) = (x + s w) / scale is the quadratic q0 + q1 s + q2 s^2; its sign is checked at both ends and at the
// vertex (independently of the library's code).
bool no_term_switches(const Wsaqf& V, const VectorXd& x, const VectorXd& w, double h) {
  const VectorXd xn = x / V.scale(), wn = w / V.scale();
  for (int l = 0; l < V.terms(); ++l) {
    const MatrixXd& P = V.P()[static_cast<size_t>(l)];
    const VectorXd& mu = V.mu()[static_cast<size_t>(l)];
    const double q0 = xn.dot(P * (xn - mu)), q1 = wn.dot(P * (xn - mu)) + xn.dot(P * wn), q2 = wn.dot(P * wn);
    auto q = [&](double s) { return q0 + q1 * s + q2 * s * s; };
    const bool positive = q(-h) > 0;
    if ((q(h) > 0) != positive) return false;
    const double vertex = q2 != 0 ? -q1 / (2 * q2) : 0;
    if (std::abs(vertex) < h && (q(vertex) > 0) != positive) return false;
  }
  return true;
}

}  // namespace

TEST(Wsaqf, HessianTimesADirectionIsTheGradientsDirectionalDerivative) {
  // Where no term switches, V is a quartic polynomial and its gradient a cubic along any line, so the
  // Richardson combination (4 D(h) - D(2h)) / 3 of central differences D is exact for it: the comparison
  // is to round-off only, about eps |grad V| / h (the tolerance: 100 times that).
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-40, 40);
  const double eps = std::numeric_limits<double>::epsilon();
  int compared = 0;
  const int cases = test::case_count(2000);
  for (int t = 0; t < cases; ++t) {
    const Wsaqf V = random_wsaqf(rng);
    VectorXd x(3), w(3), g(3), Hw(3), g0(3), gp(3), gm(3);
    x << u(rng), u(rng), u(rng);
    w << u(rng), u(rng), u(rng);
    const double h = 1e-3 * V.scale() / w.norm();
    const double v = V.value_gradient_hessian(x, w, g, Hw);
    EXPECT_EQ(v, V.value_gradient(x, g0));
    EXPECT_TRUE(near(g, g0, 0, 1e-15));
    if (!no_term_switches(V, x, w, 2 * h)) continue;
    ++compared;
    auto D = [&](double s) {
      (void)V.value_gradient(x + s * w, gp);
      (void)V.value_gradient(x - s * w, gm);
      return VectorXd((gp - gm) / (2 * s));
    };
    const VectorXd richardson = (4 * D(h) - D(2 * h)) / 3;
    double scale = g.cwiseAbs().maxCoeff();
    for (double s : {-2 * h, -h, h, 2 * h})
      scale = std::max(scale, ((void)V.value_gradient(x + s * w, gp), gp.cwiseAbs().maxCoeff()));
    EXPECT_TRUE(near(Hw, richardson, 100 * eps * scale / h)) << "case " << t;
  }
  EXPECT_GT(compared, cases * 99 / 100);  // a switch within 2 h of a random point is rare
}

TEST(ClfCorrection, ItsDirectionalDerivativeMatchesACentralDifferenceOfTheCorrection) {
  // u(x) = B x + b (du = B w along w); g(x) = the corrected u(x). Compared where neither the correction nor a
  // term of V switches within the differences' reach: against the Richardson value R = (4 D(h) - D(2h)) / 3,
  // with the tolerance |D(h) - D(2h)| (three times the estimated O(h^2) error of D(h); R's is O(h^4)) plus
  // round-off eps |g| / h, times ten. The median tolerance is checked to be small, so the test has teeth.
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> u(-40, 40);
  std::normal_distribution<double> z(0.0, 1.0);
  const double eps = std::numeric_limits<double>::epsilon();
  const int cases = test::case_count(2000);
  int compared = 0, acted = 0;
  std::vector<double> relative_tolerances;
  for (int t = 0; t < cases; ++t) {
    const Wsaqf V = random_wsaqf(rng);
    const ClfCorrection c{0.3, 2.0, 5.0};
    MatrixXd B(3, 3);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = z(rng);
    const VectorXd b = 5 * VectorXd::NullaryExpr(3, [&] { return z(rng); });
    VectorXd x(3), w(3);
    x << u(rng), u(rng), u(rng);
    w << u(rng), u(rng), u(rng);
    auto corrected = [&](const VectorXd& p, bool* changed = nullptr) {
      VectorXd up = B * p + b;
      const bool ch = correct_velocity(V, c, p, up);
      if (changed) *changed = ch;
      return up;
    };
    VectorXd gu = B * x + b, dgu = B * w;
    const bool changed = correct_velocity_with_derivative(V, c, x, w, gu, dgu);
    bool ref_changed = false;
    const VectorXd ref = corrected(x, &ref_changed);
    EXPECT_EQ(changed, ref_changed);
    EXPECT_TRUE(near(gu, ref, 1e-12 * (1 + ref.norm()))) << "case " << t;
    if (!changed) EXPECT_TRUE(near(dgu, B * w, 0));  // u untouched: its derivative too
    const double h = 1e-5 * V.scale() / w.norm();
    bool same_branch = no_term_switches(V, x, w, 2 * h);
    for (double s : {-2 * h, -h, h, 2 * h}) {
      bool ch = false;
      (void)corrected(x + s * w, &ch);
      same_branch = same_branch && ch == changed;
    }
    if (!same_branch) continue;
    ++compared;
    acted += changed;
    auto D = [&](double s) { return VectorXd((corrected(x + s * w) - corrected(x - s * w)) / (2 * s)); };
    const VectorXd Dh = D(h), D2h = D(2 * h), richardson = (4 * Dh - D2h) / 3;
    const double tol = 10 * ((Dh - D2h).cwiseAbs().maxCoeff() + eps * (1 + ref.cwiseAbs().maxCoeff()) / h);
    EXPECT_TRUE(near(dgu, richardson, tol)) << "case " << t << (changed ? " (corrected)" : "");
    relative_tolerances.push_back(tol / (1e-300 + richardson.cwiseAbs().maxCoeff()));
  }
  EXPECT_GT(compared, cases * 99 / 100);
  EXPECT_GT(acted, compared / 5);  // the correction's own derivative is exercised, not only B w
  std::nth_element(relative_tolerances.begin(), relative_tolerances.begin() + relative_tolerances.size() / 2,
                   relative_tolerances.end());
  EXPECT_LT(relative_tolerances[relative_tolerances.size() / 2], 1e-6);
}

TEST(Clf, LearnedFunctionIsDescendedByMostDemonstrationSamples) {
  const Demonstrations d = s_demos();
  const TrainingPairs p = training_pairs(d, ModelType::FirstOrderDs, VectorXd::Zero(2));
  // A plain quadratic |x|^2 is violated where the S first moves away from the goal.
  int quad = 0, n = 0;
  for (Eigen::Index i = 0; i < p.X.rows(); ++i)
    if (p.Y.row(i).norm() > 0 && p.X.row(i).norm() > 1e-6) ++n, quad += p.X.row(i).dot(p.Y.row(i)) > 0;
  ClfFitOptions o;
  o.max_evaluations = 3000;
  const ClfFit fit = fit_clf(p.X, p.Y, o);
  EXPECT_GT(static_cast<double>(quad) / n, 0.05);
  EXPECT_LT(fit.violated_share, static_cast<double>(quad) / n);
  EXPECT_LT(fit.violated_share, 0.05);
}

TEST(StableDs, EveryRolloutFromFarOutsideTheDataReachesTheGoal) {
  const Demonstrations d = s_demos();
  StableDsOptions o;
  o.clf = true;
  o.clf_fit.max_evaluations = 3000;
  o.sigma_factors = {0.05, 0.1, 0.2, 0.4};
  o.Cs = {10, 100, 1000};
  StableDsReport rep;
  const auto m = train_stable_ds(d, o, &rep);
  ASSERT_TRUE(m->clf().has_value());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-300, 300);  // 10x the demos' extent
  VectorXd x(2), v(2);
  for (int t = 0; t < 100; ++t) {
    x << u(rng), u(rng);
    bool reached = false;
    for (int k = 0; k < 100000 && !reached; ++k) {  // explicit Euler, dt = 0.01 s
      m->evaluate(x, v);
      ASSERT_TRUE(v.allFinite());
      x += 0.01 * v;
      reached = x.norm() < 0.5;
    }
    EXPECT_TRUE(reached) << "start " << t << " ended at " << x.transpose();
  }
  // The correction is zero at training samples that already descend V at rate rho.
  const TrainingPairs p = training_pairs(d, ModelType::FirstOrderDs, m->goal());
  int untouched = 0, checked = 0;
  VectorXd g(2), f(2), fc(2);
  for (Eigen::Index i = 0; i < p.X.rows(); ++i) {
    const VectorXd xi = p.X.row(i).transpose();
    m->uncorrected(xi, f);
    const double V = m->clf()->value_gradient(xi, g);
    const ClfCorrection& c = m->correction();
    const double rho = c.gamma * V + c.v0 * g.norm() * (1 - std::exp(-xi.squaredNorm() / (c.r * c.r)));
    if (g.dot(f) > -rho) continue;
    ++checked;
    m->evaluate(xi, fc);
    untouched += fc == f;
  }
  EXPECT_GT(checked, p.X.rows() / 2);
  EXPECT_EQ(untouched, checked);
  // Real-time path and file round trip.
  x << 5, 5;
  if (test::alloc_counting_available()) {
    test::AllocCounter c;
    for (int i = 0; i < 100; ++i) m->evaluate(x, v);
    EXPECT_EQ(c.count(), 0u);
  }
  m->evaluate(x, v);
  const auto back = motion_model_from_json(m->to_json(), "test");
  VectorXd v2(2);
  back->evaluate(x, v2);
  EXPECT_TRUE(near(v2, v, 1e-12, 1e-12));
}

TEST(StableDs, WithoutBiasTheResidualVanishesFarAway) {
  const Demonstrations d = s_demos();
  StableDsOptions o;
  o.sigma_factors = {0.1, 0.2};
  o.Cs = {100};
  const auto m = train_stable_ds(d, o);
  EXPECT_FALSE(m->residual().params().bias);
  VectorXd x(2), v(2);
  x << 1000, -800;
  m->evaluate(x, v);
  EXPECT_TRUE(near(v, m->attractor() * x, 1e-9, 1e-9));  // f -> A x: the attractor alone
  EXPECT_LT(x.dot(v), 0);
}
