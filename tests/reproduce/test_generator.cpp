// The generator's cycle interface, step(input, output): goal and obstacles changing every cycle, measured
// positions, bad input ignored and named, against closed forms and the plain step(); allocation-free.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include "lspbd/motion/stable_ds2.hpp"
#include "lspbd/reproduce/generator.hpp"
#include "support/alloc_counter.hpp"
#include "support/case_count.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using lspbd::test::case_count;

namespace {

ReproductionOptions options_at(double dt) {
  ReproductionOptions o;
  o.dt = dt;
  o.t_max = 100.0;
  o.tol = 1e-3;
  o.stall_speed = 0.0;
  return o;
}

}  // namespace

TEST(GeneratorStep, EmptyInputIsThePlainStepBitForBit) {
  const test::LinearDs2 model(4.0, 3.0, VectorXd::Zero(3), Vector3d(1, 2, 3));
  ReproductionOptions o = options_at(0.01);
  o.velocity_field.radius = 0.5;
  MotionGenerator a(model, o), b(model, o);
  a.reset(Vector3d(10, -5, 7));
  b.reset(Vector3d(10, -5, 7));
  GeneratorInput in;
  GeneratorOutput out = b.make_output();
  for (int i = 0; i < 3000 && a.status() == Status::Running; ++i) {
    a.step();
    b.step(in, out);
    ASSERT_EQ(out.position, a.position()) << "step " << i;
    ASSERT_EQ(out.velocity, a.velocity());
    ASSERT_EQ(out.acceleration, a.acceleration());
    ASSERT_EQ(out.status, a.status());
    ASSERT_STREQ(out.input_error, "");
  }
  EXPECT_EQ(out.status, Status::Converged);
  EXPECT_EQ(out.time, a.time());
  EXPECT_DOUBLE_EQ(out.error, a.error());
}

TEST(GeneratorStep, AMovedGoalIsFollowedAsTheClosedFormSays) {
  // xdot = -k (x - g): after the goal moves to g2 at t1, x(t) - g2 = (x(t1) - g2) exp(-k (t - t1)) exactly
  // for the exact flow; explicit Euler gives (1 - k dt)^steps, which is what the generator must match.
  const double k = 2.0, dt = 0.001;
  const test::LinearDs model(-k * MatrixXd::Identity(3, 3), Vector3d::Zero());
  MotionGenerator gen(model, options_at(dt));
  gen.reset(Vector3d(5, 0, 0));
  GeneratorInput in;
  GeneratorOutput out = gen.make_output();
  for (int i = 0; i < 500; ++i) gen.step(in, out);
  const Vector3d x1 = out.position, g2(-3, 4, 1);
  in.goal = g2;
  const int steps = 800;
  for (int i = 0; i < steps; ++i) gen.step(in, out);
  const Vector3d expected = g2 + (x1 - g2) * std::pow(1 - k * dt, steps);
  EXPECT_LT((out.position - expected).norm(), 1e-9 * (x1 - g2).norm());
  EXPECT_EQ(gen.goal(), VectorXd(g2));
  EXPECT_NEAR(out.error, (out.position - g2).norm(), 1e-12);
}

TEST(GeneratorStep, AConvergedMotionRestartsTowardAMovedGoal) {
  const test::LinearDs model(-3.0 * MatrixXd::Identity(3, 3), Vector3d::Zero());
  ReproductionOptions o = options_at(0.01);
  o.velocity_field.radius = 0.2;
  MotionGenerator gen(model, o);
  gen.reset(Vector3d(1, 1, 1));
  GeneratorInput in;
  GeneratorOutput out = gen.make_output();
  while (gen.step(in, out) == Status::Running) {
  }
  ASSERT_EQ(out.status, Status::Converged);
  in.goal = Vector3d(2, -1, 0.5);
  EXPECT_EQ(gen.step(in, out), Status::Running);
  while (gen.step(in, out) == Status::Running) {
  }
  EXPECT_EQ(out.status, Status::Converged);
  EXPECT_LT((out.position - in.goal).norm(), *o.tol);
}

TEST(GeneratorStep, BadInputIsIgnoredAndNamed) {
  const test::LinearDs model(-1.0 * MatrixXd::Identity(3, 3), Vector3d::Zero());
  ReproductionOptions o = options_at(0.01);
  o.workspace_min = Vector3d::Constant(-10);
  o.workspace_max = Vector3d::Constant(10);
  MotionGenerator gen(model, o);
  gen.reset(Vector3d(3, 0, 0));
  GeneratorOutput out = gen.make_output();
  MotionGenerator twin(model, o);  // the same motion with no input at all
  twin.reset(Vector3d(3, 0, 0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    VectorXd goal, measured;
    const char* says;
  };
  const Case cases[] = {
      {Vector3d(nan, 0, 0), {}, "goal: a NaN"},
      {VectorXd::Zero(2), {}, "goal: not one entry per dimension"},
      {Vector3d(0, 0, 11), {}, "goal: outside the workspace"},
      {{}, Vector3d(0, nan, 0), "measured position: wrong size or not finite"},
      {{}, VectorXd::Zero(4), "measured position: wrong size or not finite"},
  };
  for (const Case& c : cases) {
    GeneratorInput in;
    in.goal = c.goal;
    in.measured_position = c.measured;
    gen.step(in, out);
    twin.step();
    EXPECT_NE(std::string(out.input_error).find(c.says), std::string::npos) << out.input_error;
    EXPECT_EQ(out.position, twin.position());
    EXPECT_EQ(gen.goal(), VectorXd(Vector3d::Zero()));
  }
  GeneratorOutput unsized;
  EXPECT_EQ(gen.step(GeneratorInput{}, unsized), Status::Running);
  EXPECT_NE(std::string(unsized.input_error).find("make_output"), std::string::npos);
}

TEST(GeneratorStep, ClearanceIsTheSignedDistanceToTheNearestObstacleOfThisCycle) {
  const test::ConstantVelocityDs model(Vector3d(10, 0, 0), Vector3d(500, 0, 0));
  MotionGenerator gen(model, options_at(0.01));
  gen.reset(Vector3d::Zero());
  GeneratorInput in;
  GeneratorOutput out = gen.make_output();
  gen.step(in, out);
  EXPECT_EQ(out.clearance, std::numeric_limits<double>::infinity());
  EXPECT_EQ(out.nearest_obstacle, -1);
  Cuboid box;
  box.center = Vector3d(0, 50, 0);
  box.size = Vector3d(10, 10, 10);
  in.obstacles = {{"box", box}, {"ball", Sphere{Vector3d(20, 0, 0), 5.0}}};
  for (int i = 0; i < 100; ++i) {
    // The ball moves toward the reference at 3 units per cycle: the clearance follows it cycle by cycle.
    std::get<Sphere>(in.obstacles[1].shape).center.y() = 30.0 - 3.0 * i;
    gen.step(in, out);
    const Vector3d p = out.position;
    const double ball = (p - std::get<Sphere>(in.obstacles[1].shape).center).norm() - 5.0;
    const double boxd = (p - box.center).cwiseAbs().maxCoeff() <= 5
                            ? -1.0  // inside the box: never here
                            : ((p - box.center).cwiseAbs() - Vector3d::Constant(5)).cwiseMax(0.0).norm();
    ASSERT_NEAR(out.clearance, std::min(ball, boxd), 1e-12) << "cycle " << i;
    ASSERT_EQ(out.nearest_obstacle, ball < boxd ? 1 : 0);
  }
}

TEST(GeneratorStep, RandomCyclesNeverBreakTheContract) {
  // Goals, measurements and obstacles drawn at random every cycle (some invalid): no NaN is ever emitted,
  // the output always equals the generator's state, and a valid goal is always adopted.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-50, 50), coin(0, 1);
  const test::LinearDs2 model(2.0, 2.5, VectorXd::Zero(3), Vector3d::Zero());
  ReproductionOptions o = options_at(0.005);
  o.max_speed = 100;
  o.max_acceleration = 500;
  o.velocity_field.radius = 1.0;
  const int cases = case_count(200);
  for (int c = 0; c < cases; ++c) {
    MotionGenerator gen(model, o);
    gen.reset(Vector3d(u(rng), u(rng), u(rng)));
    GeneratorInput in;
    in.obstacles = {{"s", Sphere{Vector3d(u(rng), u(rng), u(rng)), 5.0}}};
    GeneratorOutput out = gen.make_output();
    for (int i = 0; i < 200; ++i) {
      in.goal.resize(0);
      in.measured_position.resize(0);
      const double r = coin(rng);
      if (r < 0.1) in.goal = Vector3d(u(rng), u(rng), u(rng));
      if (r > 0.95) in.goal = Vector3d(std::numeric_limits<double>::infinity(), 0, 0);
      if (coin(rng) < 0.05) in.measured_position = Vector3d(u(rng), u(rng), u(rng));
      std::get<Sphere>(in.obstacles[0].shape).center += Vector3d(u(rng), u(rng), u(rng)) * 0.01;
      gen.step(in, out);
      ASSERT_TRUE(out.position.allFinite() && out.velocity.allFinite() && out.acceleration.allFinite());
      ASSERT_EQ(out.position, gen.position());
      ASSERT_TRUE(std::isfinite(out.clearance));
      if (r < 0.1) ASSERT_EQ(gen.goal(), in.goal);
    }
  }
}

TEST(GeneratorStep, AllocatesNothingWithGoalAndObstaclesChangingEveryCycle) {
  if (!lspbd::test::alloc_counting_available()) GTEST_SKIP() << "malloc interposer off under sanitizers";
  const test::LinearDs2 eq8_model(2.0, 2.5, VectorXd::Zero(3), Vector3d::Zero());
  // stable-ds2 takes its own step (MotionModel::step) with the generator's memo, not eq. 8: both paths.
  const StableDs2Model step_model(test::axis_names(3), Vector3d::Zero(), test::test_summary(),
                                  std::make_unique<test::LinearDs>(-Eigen::Matrix3d::Identity(), Vector3d::Zero()), 8.0,
                                  1e-6);
  for (const auto& [model, modulation] : {std::pair<const MotionModel&, bool>{eq8_model, false},
                                          {eq8_model, true},
                                          {step_model, false},
                                          {step_model, true}}) {
    ReproductionOptions o = options_at(0.001);
    o.velocity_field.radius = 1.0;
    o.max_speed = 100;
    o.modulation.enabled = modulation;  // obstacle avoidance on: moving obstacles modulated every cycle
    o.modulation.margin = 1.0;
    MotionGenerator gen(model, o);
    gen.reset(Vector3d(30, 20, 10));
    GeneratorInput in;
    in.goal = Vector3d::Zero();
    in.measured_position = Vector3d::Zero();
    Cylinder cyl;
    cyl.radius = 3;
    cyl.height = 10;
    in.obstacles = {{"ball", Sphere{Vector3d(10, 10, 5), 4.0}}, {"post", cyl}};
    in.obstacles[0].velocity = Vector3d(10, 0, 0);  // moving at 0.01 per cycle of 1 ms
    GeneratorOutput out = gen.make_output();
    std::size_t count = 0;
    {
      lspbd::test::AllocCounter counter;
      for (int i = 0; i < 5000; ++i) {
        in.goal(0) = 0.001 * i;  // a goal that moves every cycle
        std::get<Sphere>(in.obstacles[0].shape).center(0) += 0.01;
        in.measured_position = out.position;
        gen.step(in, out);
      }
      count = counter.count();
    }
    EXPECT_EQ(count, 0u) << "modulation " << modulation << ", own step " << model.has_step();
  }
  static_assert(noexcept(std::declval<MotionGenerator&>().step(std::declval<const GeneratorInput&>(),
                                                               std::declval<GeneratorOutput&>())),
                "step(input, output) is the real-time path");
}
