// Reproduction: integrators against closed forms, time scaling, statuses, and the real-time contract.
#include <gtest/gtest.h>

#include <cmath>

#include "lspbd/core/error.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "support/alloc_counter.hpp"
#include "support/matrix_compare.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::VectorXd;
using lspbd::test::near;

TEST(SecondOrderDs, Eq8IsExactOnConstantAcceleration) {
  const Vector3d a(0.3, -1.2, 2.0), v0(4.0, 1.0, -3.0), x0(10.0, -5.0, 7.0), goal(1e6, 0, 0);
  const lspbd::test::LinearDs2 model(0.0, 0.0, a, goal);
  ReproductionOptions o;
  o.dt = 0.01;
  o.t_max = 2.0;
  o.divergence_radius = 1e9;
  o.stall_speed = 0.0;
  for (auto mode : {Ds2Integration::ModelVelocity, Ds2Integration::StateVelocity}) {
    o.ds2_integration = mode;
    MotionGenerator gen(model, o);
    gen.reset(x0, v0);
    while (gen.step() == Status::Running) {
      const double t = gen.time();
      ASSERT_TRUE(near(gen.position(), x0 + v0 * t + 0.5 * a * t * t, 1e-10, 1e-13)) << "t = " << t;
    }
    EXPECT_EQ(gen.status(), Status::Timeout);
    EXPECT_NEAR(gen.time(), 2.0, 1e-9);
  }
}

TEST(FirstOrderDs, EulerAndRk4AgainstTheExponential) {
  // xdot = -2 (x - g): x(t) = g + e^-2t (x0 - g). Euler is first order, RK4 fourth order in dt.
  MatrixXd A = -2.0 * MatrixXd::Identity(2, 2);
  const Vector2d goal(1, 1), x0(11, -9);
  const lspbd::test::LinearDs model(A, goal);
  auto max_error = [&](Integrator integ, double dt) {
    ReproductionOptions o;
    o.dt = dt;
    o.t_max = 1.0;
    o.tol = 1e-9;
    o.stall_speed = 0.0;
    o.integrator = integ;
    MotionGenerator gen(model, o);
    gen.reset(x0);
    double worst = 0;
    while (gen.step() == Status::Running)
      worst = std::max(worst, (gen.position() - (goal + std::exp(-2 * gen.time()) * (x0 - goal))).norm());
    return worst;
  };
  const double e1 = max_error(Integrator::Euler, 0.01), e2 = max_error(Integrator::Euler, 0.005);
  EXPECT_NEAR(e1 / e2, 2.0, 0.1);  // first order
  const double r1 = max_error(Integrator::Rk4, 0.02), r2 = max_error(Integrator::Rk4, 0.01);
  EXPECT_NEAR(r1 / r2, 16.0, 1.5);  // fourth order
  EXPECT_LT(r2, 1e-7);
}

TEST(Reproduction, TimeScaleTwoHalvesTheDuration) {
  MatrixXd A(2, 2);
  A << -1, -2, 2, -1;
  const Vector2d goal(0, 0), x0(10, 0);
  const lspbd::test::LinearDs ds1(A, goal);
  const lspbd::test::LinearDs2 ds2(4.0, 3.0, Vector2d::Zero(), goal);  // critically damped-ish oscillator
  for (const MotionModel* m : {static_cast<const MotionModel*>(&ds1), static_cast<const MotionModel*>(&ds2)}) {
    ReproductionOptions o;
    o.dt = 0.0005;
    o.tol = 0.01;
    o.t_max = 30;
    o.stall_speed = 0.0;
    // RK4 for ds1, so that Euler's own O(dt) error (dt is effectively doubled by the scale) stays out of it.
    o.integrator = m->type() == ModelType::FirstOrderDs ? Integrator::Rk4 : Integrator::Euler;
    const Reproduction slow = reproduce(*m, x0, o);
    o.time_scale = 2.0;
    const Reproduction fast = reproduce(*m, x0, o);
    ASSERT_EQ(slow.status, Status::Converged);
    ASSERT_EQ(fast.status, Status::Converged);
    const double t1 = slow.trajectory.t(slow.trajectory.t.size() - 1),
                 t2 = fast.trajectory.t(fast.trajectory.t.size() - 1);
    EXPECT_NEAR(t2, t1 / 2, 2 * 0.0005) << to_string(m->type());
    // The same path: the fast run at t is the slow run at 2t.
    const Eigen::Index k = fast.trajectory.t.size() / 2;
    EXPECT_TRUE(near(fast.trajectory.x.row(k), slow.trajectory.x.row(2 * k), 0.02));
  }
}

TEST(Reproduction, StatusesAreClassified) {
  const Vector2d goal(0, 0);
  ReproductionOptions o;
  o.dt = 0.01;
  o.t_max = 5;
  const lspbd::test::ConstantVelocityDs away(Vector2d(100, 0), goal);
  ReproductionOptions od = o;
  od.divergence_radius = 200;
  EXPECT_EQ(reproduce(away, Vector2d(5, 0), od).status, Status::Diverged);
  EXPECT_EQ(reproduce(away, Vector2d(5, 0), o).status, Status::Timeout);  // 505 from the goal, within 10 x extent
  const lspbd::test::ConstantVelocityDs slowly(Vector2d(0, 0.5), goal);
  ReproductionOptions ot = o;
  ot.stall_speed = 1.0;  // 0.5 units/s is slower than that
  EXPECT_EQ(reproduce(slowly, Vector2d(5, 0), ot).status, Status::Stalled);
  ot.stall_speed = 0.0;
  const Reproduction r = reproduce(slowly, Vector2d(5, 0), ot);
  EXPECT_EQ(r.status, Status::Timeout);
  EXPECT_NEAR(r.trajectory.t(r.trajectory.t.size() - 1), 5.0, 1e-9);
  ot.tol = 1.0;
  EXPECT_EQ(reproduce(slowly, Vector2d(0.5, 0), ot).status, Status::Converged);  // starts within tol
}

TEST(Reproduction, StallIsLocalConvergenceAwayFromTheGoal) {
  // xdot = -(x - p) with p = (10, 0) converges to p, not to the goal (0, 0): the paper's local convergence.
  class ToPoint final : public MotionModel {
   public:
    ToPoint() : MotionModel(ModelType::FirstOrderDs, {"x", "y"}, Vector2d::Zero(), lspbd::test::test_summary()) {}

   protected:
    void compute(const Eigen::Ref<const VectorXd>& s, Eigen::Ref<VectorXd> out) const noexcept override {
      out = -(s - Vector2d(10, 0));
    }
  } model;
  ReproductionOptions o;
  o.dt = 0.01;
  o.t_max = 100;
  o.stall_speed = 0.01;
  o.stall_time = 0.5;
  const Reproduction r = reproduce(model, Vector2d(30, 5), o);
  EXPECT_EQ(r.status, Status::Stalled);
  EXPECT_NEAR(r.final_error, 10.0, 0.05);
}

TEST(Reproduction, OptionErrorsNameTheOption) {
  const lspbd::test::LinearDs model(-MatrixXd::Identity(2, 2), Vector2d::Zero());
  auto error = [&](ReproductionOptions o) -> std::string {
    try {
      (void)resolve(model, o);
    } catch (const InvalidArgument& e) {
      return e.what();
    }
    return "no error";
  };
  ReproductionOptions o;
  o.dt = 0.0;
  EXPECT_EQ(error(o), "dt must be a finite number > 0, got 0");
  o = {};
  o.tol = -1;
  EXPECT_EQ(error(o), "tol must be a finite number > 0, got -1");
  o = {};
  o.goal = VectorXd::Zero(3);
  EXPECT_EQ(error(o), "goal has 3 entries, the model has 2 dimensions");
  o = {};
  o.time_scale = 0;
  EXPECT_EQ(error(o), "time scale must be a finite number > 0, got 0");
  o = {};
  o.dt = 1e-9;
  EXPECT_NE(error(o).find("steps, more than the limit"), std::string::npos);
  o = {};
  o.dt = 2.0;
  o.t_max = 1.0;
  EXPECT_EQ(error(o), "dt (2 s) is longer than t_max (1 s): the reproduction would take no step; lower dt or raise t_max");
  MotionGenerator gen(model, {});
  EXPECT_THROW(gen.reset(VectorXd::Zero(3)), InvalidArgument);
}

TEST(Reproduction, PositionRecursionStepsAtItsTrainingPeriod) {
  Demonstrations d;
  d.names = {"x"};
  Demonstration demo;
  demo.t = VectorXd::LinSpaced(21, 0, 2.0);  // 10 Hz
  demo.x = VectorXd::LinSpaced(21, 10, 0);
  d.demos = {demo};
  const auto model = train(d, {ModelType::PositionRecursion, {3.0, 1e4}, std::nullopt, 2});
  EXPECT_NEAR(model->recursion_step(), 0.2, 1e-12);
  ReproductionOptions o;
  o.tol = 0.3;
  const Reproduction r = reproduce(*model, VectorXd::Constant(1, 10.0), o);
  EXPECT_NEAR(r.trajectory.t(1), 0.2, 1e-12);
  EXPECT_EQ(r.status, Status::Converged);
  o.dt = 0.1;
  EXPECT_THROW((void)resolve(*model, o), InvalidArgument);
  o.dt.reset();
  o.time_scale = 2;
  EXPECT_THROW((void)resolve(*model, o), InvalidArgument);
}

TEST(MotionGenerator, StepAllocatesNothing) {
  if (!lspbd::test::alloc_counting_available()) GTEST_SKIP() << "malloc interposer off under sanitizers";
  Demonstrations d;
  d.names = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    Demonstration demo;
    demo.t = VectorXd::LinSpaced(300, 0, 3.0);
    demo.x.resize(300, 3);
    for (int i = 0; i < 300; ++i)
      demo.x.row(i) << (299 - i) * 0.3, std::sin(i * 0.02 + k) * 10, k * 2.0 * (299 - i) / 299.0;
    d.demos.push_back(demo);
  }
  for (ModelType type : {ModelType::PositionRecursion, ModelType::FirstOrderDs, ModelType::SecondOrderDs}) {
    const auto model = train(d, {type, {30.0, 100.0}, std::nullopt, 1});
    for (Integrator integ : {Integrator::Euler, Integrator::Rk4}) {
      if (integ == Integrator::Rk4 && type != ModelType::FirstOrderDs) continue;
      ReproductionOptions o;
      o.integrator = integ;
      o.velocity_field = {20.0, VelocityFieldMode::PerAxis, 0.5};
      MotionGenerator gen(*model, o);
      gen.reset(d.demos[0].x.row(0).transpose());
      const VectorXd measured = d.demos[1].x.row(5).transpose();
      std::size_t count = 0;
      {
        lspbd::test::AllocCounter counter;
        for (int i = 0; i < 2000; ++i) gen.step();
        gen.step(measured);
        count = counter.count();
      }
      EXPECT_EQ(count, 0u) << to_string(type);
    }
  }
  static_assert(noexcept(std::declval<MotionGenerator&>().step()), "step() is the real-time path");
}

TEST(Status, EveryStatusHasAName) {
  EXPECT_STREQ(lspbd::to_string(lspbd::Status::Running), "running");
  EXPECT_STREQ(lspbd::to_string(lspbd::Status::Converged), "converged");
  EXPECT_STREQ(lspbd::to_string(lspbd::Status::Stalled), "stalled");
  EXPECT_STREQ(lspbd::to_string(lspbd::Status::Diverged), "diverged");
  EXPECT_STREQ(lspbd::to_string(lspbd::Status::Timeout), "timeout");
  EXPECT_STREQ(lspbd::to_string(lspbd::Status::Fault), "fault");
}
