// The stable second-order DS: its velocity error e = xdot - f(x) decays as exp(-K t) (the closed form of
// edot = -K e) on a linear f, where the central difference of J_f xdot is exact; from random starts and
// start velocities a learned one converges; its query allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/motion/stable_ds2.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "support/alloc_counter.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::VectorXd;

namespace {

std::unique_ptr<StableDs2Model> linear_ds2(double K) {
  MatrixXd A(2, 2);
  A << -1.0, 0.5, -0.5, -1.0;  // a stable spiral
  auto f = std::make_unique<test::LinearDs>(A, VectorXd::Zero(2));
  return std::make_unique<StableDs2Model>(test::axis_names(2), VectorXd::Zero(2), test::test_summary(), std::move(f), K,
                                          1e-3);
}

}  // namespace

TEST(StableDs2, TheVelocityErrorDecaysAtTheGain) {
  const double K = 8.0, dt = 1e-4;
  const auto model = linear_ds2(K);
  ReproductionOptions o;
  o.dt = dt;
  o.t_max = 2.0;
  o.tol = 1e-9;
  o.stall_speed = 0.0;
  o.ds2_integration = Ds2Integration::StateVelocity;  // x += v dt + a dt^2 / 2, v += a dt
  MotionGenerator gen(*model, o);
  const Vector2d x0(3, -2), v0(-5, 7);
  gen.reset(x0, v0);
  MatrixXd A(2, 2);
  A << -1.0, 0.5, -0.5, -1.0;
  const double e0 = (v0 - A * x0).norm();
  for (int k = 1; k <= 10000; ++k) {
    gen.step();
    if (k % 2000) continue;
    // The executed velocity is the backward difference over the step: compare the state's own velocity error
    // through f at the midpoint, to first order in dt.
    const VectorXd x = gen.position(), v = gen.velocity();
    const double e = (v - A * (x - 0.5 * dt * v)).norm();
    const double expected = e0 * std::exp(-K * k * dt);
    EXPECT_NEAR(e, expected, 2e-3 * e0 + 1e-3 * expected) << "t = " << k * dt;
  }
}

// The generator's step of a stable-ds2 model is the exact discretisation: the state's velocity error shrinks by
// exp(-K dt) per step (the closed form of edot = -K e), at any dt and however sharply f turns. The executed
// velocity of step k + 1 is the state's velocity of step k (x_{k+1} = x_k + dt v_k), so e_k is read from it.
// (Eq. 8 with the analytic J_f xdot misses this identity by f's linearisation error over each step.)
TEST(StableDs2, EachStepShrinksTheVelocityErrorByExpMinusKdtWhereFTurnsSharply) {
  const double K = 9.0, a = 2.0, w = 1e-4;  // J_f up to a / 2w = 10^4 /s
  const Vector2d goal(0.2, -0.1);
  auto turn = std::make_unique<test::SharpTurnDs>(a, w, goal);
  const test::SharpTurnDs& f = *turn;
  const StableDs2Model model(test::axis_names(2), goal, test::test_summary(), std::move(turn), K, 1e-6);
  for (const double dt : {0.001, 0.01, 0.05}) {
    ReproductionOptions o;
    o.dt = dt;
    o.t_max = 40.0;
    o.tol = 1e-6;
    o.stall_speed = 0.0;
    MotionGenerator gen(model, o);
    const Vector2d x0 = goal + Vector2d(1.0, 0.3), v0(0.4, -2.0);
    gen.reset(x0, v0);
    const double e0 = (v0 - f.f(x0 - goal)).norm();
    bool crossed = false;
    for (int k = 0; gen.status() == Status::Running; ++k) {
      gen.step();
      const Vector2d x = gen.position(), v = gen.velocity(), xk = x - dt * v;
      crossed = crossed || xk(0) - goal(0) < 0.5;
      const double e = (v - f.f(xk - goal)).norm(), expected = e0 * std::exp(-K * dt * k);
      ASSERT_NEAR(e, expected, 1e-10 * (1 + v.norm())) << "dt " << dt << ", step " << k;
    }
    EXPECT_TRUE(crossed);
    EXPECT_EQ(gen.status(), Status::Converged) << "dt " << dt;
  }
}

TEST(StableDs2, ALearnedOneConvergesFromRandomStartsAndVelocities) {
  Demonstrations d;
  d.names = {"x", "y"};
  for (int k = 0; k < 4; ++k) {
    const double a = 0.3 + k * 1.3;
    Demonstration demo;
    demo.id = k;
    demo.t = VectorXd::LinSpaced(151, 0.0, 3.0);
    demo.x.resize(151, 2);
    for (int i = 0; i < 151; ++i) {
      const double t = demo.t(i), r = 100 * std::exp(-1.5 * t), phi = a + 0.8 * t;
      demo.x.row(i) << r * std::cos(phi), r * std::sin(phi);
    }
    d.demos.push_back(demo);
  }
  LearnReport report;
  const auto model = learn_model("stable-ds2", d, {}, &report);
  ASSERT_EQ(model->type(), ModelType::SecondOrderDs);
  // Built around a stable-ds1 learnt separately with the same settings (as the LASA benchmark reuses it):
  // the same model file and the same report.
  LearnReport around_report;
  const auto around = stable_ds2_around(d, learn_model("stable-ds1", d, {}, &around_report), &around_report);
  EXPECT_EQ(around->to_json(), model->to_json());
  EXPECT_EQ(around_report.chosen, report.chosen);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-200, 200), w(-100, 100);
  ReproductionOptions o;
  o.t_max = 60;
  o.tol = 1.0;
  int converged = 0;
  const int starts = 30;
  for (int i = 0; i < starts; ++i) {
    MotionGenerator gen(*model, o);
    gen.reset(Vector2d(u(rng), u(rng)), Vector2d(w(rng), w(rng)));
    while (gen.step() == Status::Running) {
    }
    converged += gen.status() == Status::Converged;
    EXPECT_EQ(gen.status(), Status::Converged)
        << "start " << i << ": " << to_string(gen.status()) << " at " << gen.error();
  }
  EXPECT_EQ(converged, starts);
}

TEST(StableDs2, QueryAllocatesNothingAndRefusesAMismatchedVelocityModel) {
  const auto model = linear_ds2(5.0);
  VectorXd s(4), out(4);
  s << 1, 2, 3, 4;
  if (test::alloc_counting_available()) {
    test::AllocCounter counter;
    for (int i = 0; i < 1000; ++i) model->evaluate(s, out);
    EXPECT_EQ(counter.count(), 0u);
  }
  auto f3 = std::make_unique<test::LinearDs>(-MatrixXd::Identity(3, 3), VectorXd::Zero(3));
  EXPECT_THROW(StableDs2Model(test::axis_names(2), VectorXd::Zero(2), test::test_summary(), std::move(f3), 1.0, 1e-3),
               InvalidArgument);
  auto f2 = std::make_unique<test::LinearDs>(-MatrixXd::Identity(2, 2), VectorXd::Zero(2));
  EXPECT_THROW(StableDs2Model(test::axis_names(2), VectorXd::Zero(2), test::test_summary(), std::move(f2), 0.0, 1e-3),
               InvalidArgument);
}

TEST(StableDs2, AModelFileCannotNestSecondOrderModels) {
  const auto model = linear_ds2(5.0);
  // Not a registry model inside: build the file's JSON by hand from a stable-ds2 whose velocity model claims
  // to be second order (a hand-edited or hostile file).
  nlohmann::json j = model->to_json();
  j["velocity_model"] = j;  // a stable-ds2 inside a stable-ds2
  try {
    (void)motion_model_from_json(j, "m.json: key 'model'");
    FAIL() << "a nested second-order velocity model was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the velocity model must be a first-order DS"), std::string::npos) << e.what();
  }
}
