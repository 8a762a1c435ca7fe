// Velocity field (eq. 9-10): continuity at entry, monotone convergence, the per-axis fallback.
#include <gtest/gtest.h>

#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/motion/velocity_field.hpp"
#include "support/matrix_compare.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using Eigen::VectorXd;
using lspbd::test::near;

namespace {
VectorXd random_vector(std::mt19937& rng, Eigen::Index n, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = g(rng);
  return v;
}
}  // namespace

TEST(VelocityField, RadialKeepsTheSpeedAtEntry) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Index n = 2 + trial % 2;
    const VectorXd goal = random_vector(rng, n, 100);
    const VectorXd x = goal + random_vector(rng, n, 10);
    const VectorXd v_in = random_vector(rng, n, 50);
    VelocityField f({1e9, VelocityFieldMode::Radial, 0.0}, n);
    ASSERT_TRUE(f.update(x, v_in, goal));
    VectorXd v(n);
    f.velocity(x, goal, v);
    EXPECT_NEAR(v.norm(), v_in.norm(), 1e-9 * v_in.norm());
    EXPECT_LT(v.dot(x - goal), 0.0);  // radial, toward the goal
  }
}

TEST(VelocityField, PerAxisKeepsTheVelocityVectorWhenGainsAreUsable) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Index n = 2 + trial % 2;
    const VectorXd goal = random_vector(rng, n, 100);
    const VectorXd e = random_vector(rng, n, 10);
    // Each axis moves toward the goal: v_in,j = -r_j e_j with r_j > 0.
    VectorXd v_in = -(VectorXd::Random(n).array().abs() + 0.1).matrix().cwiseProduct(e);
    VelocityField f({1e9, VelocityFieldMode::PerAxis, 0.0}, n);
    f.update(goal + e, v_in, goal);
    EXPECT_FALSE(f.fell_back());
    VectorXd v(n);
    f.velocity(goal + e, goal, v);
    EXPECT_TRUE(near(v, v_in, 1e-9 * v_in.norm()));
  }
}

TEST(VelocityField, PerAxisFallsBackToRadialOnUnusableGains) {
  const VectorXd goal = VectorXd::Zero(2);
  VectorXd x(2), v(2);
  x << 5.0, 5.0;
  v << -3.0, 2.0;  // the y axis moves away from the goal: k_y > 0 would diverge
  VelocityField f({10.0, VelocityFieldMode::PerAxis, 0.0}, 2);
  ASSERT_TRUE(f.update(x, v, goal));
  EXPECT_TRUE(f.fell_back());
  EXPECT_NEAR(f.gains()(0), -3.0 / 5.0, 1e-15);
  EXPECT_NEAR(f.gains()(1), -v.norm() / x.norm(), 1e-15);
  // Every gain negative: the field converges.
  EXPECT_LT(f.gains().maxCoeff(), 0.0);
}

TEST(VelocityField, ReproductionsConvergeMonotonicallyInsideTheField) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Index n = 2 + trial % 2;
    const VelocityFieldMode mode = trial % 4 < 2 ? VelocityFieldMode::Radial : VelocityFieldMode::PerAxis;
    const VectorXd goal = random_vector(rng, n, 100);
    // A constant-velocity DS that passes near the goal: the field must catch it and bring it in.
    const VectorXd dir = random_vector(rng, n, 1).normalized();
    const double speed = std::uniform_real_distribution<double>(5, 100)(rng);
    const VectorXd start = goal - 60.0 * dir + random_vector(rng, n, 3);
    const lspbd::test::ConstantVelocityDs model(speed * dir, goal);
    ReproductionOptions o;
    o.dt = 0.005;
    o.t_max = 60.0;
    o.tol = 0.1;
    o.stall_speed = 0.0;
    o.velocity_field = {20.0, mode, 0.5};
    MotionGenerator gen(model, o);
    gen.reset(start);
    double prev = gen.error();
    bool inside = false;
    while (gen.step() == Status::Running) {
      if (gen.velocity_field().active()) {
        if (inside) EXPECT_LT(gen.error(), prev) << "trial " << trial;
        inside = true;
      }
      prev = gen.error();
    }
    EXPECT_EQ(gen.status(), Status::Converged) << "trial " << trial;
    EXPECT_TRUE(inside);
    // Bounded time: the straight run to the sphere, then at most ln(R / tol) / min_rate inside.
    EXPECT_LE(gen.time(), 70.0 / speed + std::log(20.0 / 0.1) / 0.5 + 2 * 0.005);
  }
}

TEST(VelocityField, ZeroRadiusIsOff) {
  const VectorXd goal = VectorXd::Zero(2);
  VelocityField f({0.0, VelocityFieldMode::Radial, 0.5}, 2);
  EXPECT_FALSE(f.enabled());
  EXPECT_FALSE(f.update(VectorXd::Constant(2, 1e-6), VectorXd::Ones(2), goal));
  EXPECT_THROW(VelocityField({-1.0, VelocityFieldMode::Radial, 0.5}, 2), InvalidArgument);
}
