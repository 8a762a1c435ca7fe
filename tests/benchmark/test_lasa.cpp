// LASA protocol pieces against hand-computed cases: DTW of two short sequences, SEA of a unit offset,
// RMSE and e_dot of small matrices, and the rollout stop rule against a plain loop. With a LASA copy
// (LSPBD_LASA_DIR) also the split of a real shape.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "lspbd/core/error.hpp"
#include "lspbd/benchmark/lasa.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST(LasaMetrics, DtwOfTwoShortSequences) {
  MatrixXd a(3, 1), b(2, 1);
  a << 0, 1, 2;
  b << 0, 2;
  // Cost |a_i - b_j|: [[0, 2], [1, 1], [2, 0]]; the best path (0,0) (1,0) (2,1) costs 0 + 1 + 0.
  EXPECT_DOUBLE_EQ(dtw_distance(a, b), 1.0);
  EXPECT_DOUBLE_EQ(dtw_distance(b, a), 1.0);
  EXPECT_DOUBLE_EQ(dtw_distance(a, a), 0.0);
  // A time-shifted copy costs nothing: warping absorbs the repeated sample.
  MatrixXd c(4, 1);
  c << 0, 0, 1, 2;
  EXPECT_DOUBLE_EQ(dtw_distance(c, a), 0.0);
  EXPECT_THROW((void)dtw_distance(MatrixXd(0, 1), a), InvalidArgument);
}

TEST(LasaMetrics, SweptAreaOfAUnitOffsetIsTheLength) {
  const int n = 11;
  MatrixXd a(n, 2), b(n, 2);
  for (int i = 0; i < n; ++i) {
    a.row(i) << 0.7 * i, 0.0;
    b.row(i) << 0.7 * i, 1.0;
  }
  EXPECT_NEAR(swept_error_area(a, b), 7.0, 1e-12);  // a 7 x 1 strip
  // A 3-D copy, tilted out of the plane, has the same area.
  MatrixXd a3(n, 3), b3(n, 3);
  a3 << a, MatrixXd::Zero(n, 1);
  b3 << b.col(0), MatrixXd::Zero(n, 1), b.col(1);
  EXPECT_NEAR(swept_error_area(a3, b3), 7.0, 1e-12);
}

TEST(LasaMetrics, RmseAndDirectionErrorByHand) {
  MatrixXd p(2, 2), r(2, 2);
  p << 1, 1, 0, 0;
  r << 0, 0, 0, 2;
  EXPECT_NEAR(velocity_rmse(p, r), (1.0 + std::sqrt(2.0)) / 2, 1e-15);
  MatrixXd q(3, 2), s(3, 2);
  q << 1, 0, 0, 1, 1, 1;
  s << 1, 0, 1, 0, 0, 0;  // angles 0 and 90 degrees; the last pair has no angle (a zero vector)
  EXPECT_NEAR(velocity_direction_error(q, s), 0.5, 1e-15);
  MatrixXd anti(1, 2), ref(1, 2);
  anti << -1, 0;
  ref << 2, 0;
  EXPECT_NEAR(velocity_direction_error(anti, ref), 2.0, 1e-15);  // opposite: |1 - (-1)|
}

TEST(LasaRollout, FollowsTheStopRuleExactly) {
  // xdot = -x from 10: explicit Euler x_k = 10 * 0.99^k; the speed of step k is |x_{k-1}|.
  MatrixXd A(1, 1);
  A << -1;
  const test::LinearDs m(A, VectorXd::Zero(1));
  LasaProtocol p;
  VectorXd x0(1);
  x0 << 10;
  const Rollout r = lasa_rollout(m, x0, VectorXd::Zero(1), {}, p);
  int slow = 0, steps = 0;
  double x = 10;
  for (int k = 1; k <= p.max_steps; ++k) {
    const double speed = std::abs(x);
    x += p.dt * -x;
    steps = k;
    slow = speed < p.stop_speed ? slow + 1 : 0;
    if (slow >= p.stop_steps) break;
  }
  EXPECT_TRUE(r.stopped_slow);
  ASSERT_EQ(r.x.rows(), steps + 1);
  EXPECT_NEAR(r.x(steps, 0), x, 1e-12);
  // A system that never slows runs to the step limit: 3000 steps, 3001 rows.
  const test::ConstantVelocityDs c(VectorXd::Ones(1), VectorXd::Zero(1));
  const Rollout rc = lasa_rollout(c, x0, VectorXd::Zero(1), {}, p);
  EXPECT_FALSE(rc.stopped_slow);
  EXPECT_EQ(rc.x.rows(), p.max_steps + 1);
  EXPECT_NEAR(rc.x(p.max_steps, 0), 10 + p.max_steps * p.dt, 1e-9);
  // Fixed steps with the demo's dt (for SEA): no stop rule.
  const Rollout rf = lasa_rollout(m, x0, VectorXd::Zero(1), {}, p, 700, 0.02);
  EXPECT_EQ(rf.x.rows(), 701);
  EXPECT_NEAR(rf.x(700, 0), 10 * std::pow(0.98, 700), 1e-12);
}

namespace {
std::filesystem::path lasa_dir() {
  const char* env = std::getenv("LSPBD_LASA_DIR");
  return env && *env ? std::filesystem::path(env) : std::filesystem::path(LSPBD_DEFAULT_LASA_DIR);
}
}  // namespace

TEST(LasaShape, SplitsTheDemosAsTheProtocolSays) {
  if (!std::filesystem::exists(lasa_dir() / "Angle.mat"))
    GTEST_SKIP() << "no LASA copy at " << lasa_dir() << " (set LSPBD_LASA_DIR)";
  const LasaShape s = load_lasa_shape(lasa_dir(), "Angle");
  ASSERT_EQ(s.train.demos.size(), 4u);
  ASSERT_EQ(s.test.demos.size(), 3u);
  for (const auto* set : {&s.train, &s.test})
    for (const auto& d : set->demos) {
      EXPECT_EQ(d.samples(), 500);  // every 2nd of 1000
      EXPECT_EQ(d.xdot.rows(), 500);
    }
  EXPECT_EQ(s.train.demos[0].id + 4, s.test.demos[0].id);
  EXPECT_NEAR(s.goal.norm(), 0.0, 1e-12);  // LASA demos end at the origin
  EXPECT_GT(s.start_distance, 0);
  try {
    (void)load_lasa_shape(lasa_dir(), "NoSuchShape");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Angle"), std::string::npos) << e.what();
  }
}
