// The guarantee at every executed step: for stable kinds trained with any sigma and C a user gives, the
// generator's executed steps (Euler or RK4 at the cycle's dt, with or without the pace limits) never raise the
// model's Lyapunov function outside the velocity field, and every start converges at the default step.
// Seeded random property tests: models, starts and dt drawn; LSPBD_TEST_CASES raises the count.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lspbd/motion/registry.hpp"
#include "lspbd/motion/stable_ds.hpp"
#include "lspbd/reproduce/generator.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "support/alloc_counter.hpp"
#include "support/case_count.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

// Three to five 3-D reaches through a jittered via point to the origin, min-jerk in time, in `scale` units
// (a reach of about 500 scale units).
Demonstrations via_point_demos(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_int_distribution<int> count(3, 5);
  const Vector3d via(250 + 30 * n(rng), 150 + 30 * n(rng), 80 + 20 * n(rng));
  Demonstrations demos;
  demos.names = {"x", "y", "z"};
  const int L = count(rng);
  for (int l = 0; l < L; ++l) {
    const Vector3d start(450 + 20 * n(rng), -100 + 30 * n(rng), 200 + 20 * n(rng));
    const Vector3d mid = via + Vector3d(10 * n(rng), 10 * n(rng), 5 * n(rng));
    Demonstration d;
    d.id = l + 1;
    const int N = 120;
    const double T = 3.0;
    d.t = VectorXd::LinSpaced(N, 0.0, T);
    d.x.resize(N, 3);
    for (int i = 0; i < N; ++i) {
      const double u = i / double(N - 1), s = u * u * u * (10 - 15 * u + 6 * u * u);
      // A quadratic Bezier through the via point's control: start -> mid -> origin.
      const Vector3d p = (1 - s) * (1 - s) * start + 2 * (1 - s) * s * mid;
      d.x.row(i) = scale * p.transpose();
    }
    demos.demos.push_back(d);
  }
  return demos;
}

struct Case {
  std::unique_ptr<MotionModel> model;
  double sigma = 0, C = 0;
};

Case random_case(std::mt19937_64& rng, const std::string& kind) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double scale = u(rng) < 0.5 ? 1.0 : 0.001;  // millimetres or metres
  const Demonstrations demos = via_point_demos(rng, scale);
  LearnSettings s;
  // sigma from 2% to 50% of the reach, C from 1 to 1e5: steep fields among them (the sigma 40, C 1000).
  s.sigma = 500 * scale * std::exp(std::log(0.02) + u(rng) * std::log(0.5 / 0.02));
  s.C = std::exp(u(rng) * std::log(1e5));
  s.convergence_rate_factor = 1.0;
  s.threads = 1;
  Case c;
  c.sigma = *s.sigma;
  c.C = *s.C;
  c.model = learn_model(kind, demos, s);
  return c;
}

}  // namespace

TEST(StepGuarantee, EveryExecutedStepOfStableDs1GoesDownItsLyapunovFunction) {
  std::mt19937_64 rng(2812);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int cases = test::case_count(8);
  for (int k = 0; k < cases; ++k) {
    const Case c = random_case(rng, "stable-ds1");
    const MotionModel& m = *c.model;
    ASSERT_TRUE(m.has_lyapunov());
    const double extent = m.demos().extent;
    for (int trial = 0; trial < 4; ++trial) {
      ReproductionOptions o;
      // The default step (the training period) or a coarser or finer one, Euler or RK4, paced or not.
      if (trial > 0) o.dt = m.demos().sample_period * std::exp(std::log(0.2) + u(rng) * std::log(4.0 / 0.2));
      o.integrator = trial % 2 ? Integrator::Rk4 : Integrator::Euler;
      o.pace.enabled = trial != 3;
      o.velocity_field.radius = suggested_field_radius(m);
      MotionGenerator gen(m, o);
      VectorXd start = VectorXd::Random(3) * 0.6 * extent;
      start(0) += 0.6 * extent;
      gen.reset(start);
      VectorXd grad(3);
      double V = m.lyapunov(gen.position(), gen.goal(), grad);
      long steps = 0;
      while (gen.status() == Status::Running) {
        gen.step();
        ++steps;
        const double V1 = m.lyapunov(gen.position(), gen.goal(), grad);
        if (!gen.velocity_field().active())
          ASSERT_LE(V1, V) << "case " << k << " (sigma " << c.sigma << ", C " << c.C << ") trial " << trial
                           << ": V rose at step " << steps << " (dt " << gen.options().dt << ")";
        V = V1;
      }
      EXPECT_EQ(gen.status(), Status::Converged)
          << "case " << k << " (sigma " << c.sigma << ", C " << c.C << ") trial " << trial << ": "
          << to_string(gen.status()) << " " << gen.error() / extent << " reaches from the goal at dt "
          << gen.options().dt;
    }
  }
}

TEST(StepGuarantee, StableDs2ConvergesFromEveryStartAtTheDefaultStep) {
  std::mt19937_64 rng(2813);
  const int cases = test::case_count(4);
  for (int k = 0; k < cases; ++k) {
    const Case c = random_case(rng, "stable-ds2");
    const MotionModel& m = *c.model;
    ASSERT_TRUE(m.has_lyapunov());
    ReproductionOptions o;
    o.velocity_field.radius = suggested_field_radius(m);
    for (int trial = 0; trial < 3; ++trial) {
      VectorXd start = VectorXd::Random(3) * 0.6 * m.demos().extent;
      start(0) += 0.6 * m.demos().extent;
      const Reproduction r = reproduce(m, start, o);
      EXPECT_EQ(r.status, Status::Converged)
          << "case " << k << " (sigma " << c.sigma << ", C " << c.C << "): " << to_string(r.status) << " "
          << r.final_error / m.demos().extent << " reaches from the goal";
    }
  }
}

TEST(StepGuarantee, TheGuardedAndPacedStepAllocatesNothing) {
  if (!test::alloc_counting_available()) GTEST_SKIP() << "allocation counting is off in this build";
  std::mt19937_64 rng(2814);
  for (const char* kind : {"stable-ds1", "stable-ds2"}) {
    const Case c = random_case(rng, kind);
    ReproductionOptions o;
    o.velocity_field.radius = suggested_field_radius(*c.model);
    MotionGenerator gen(*c.model, o);
    VectorXd start = VectorXd::Constant(3, 0.5 * c.model->demos().extent);
    gen.reset(start);
    GeneratorInput in;
    GeneratorOutput out = gen.make_output();
    std::size_t allocations = 0;
    {
      const test::AllocCounter counter;
      for (int i = 0; i < 200 && gen.status() == Status::Running; ++i) gen.step(in, out);
      allocations = counter.count();
    }
    EXPECT_EQ(allocations, 0u) << kind;
  }
}
