// The safe motion generator: seeded property tests over random models and random starts across and beyond
// the workspace, faults on non-finite model output, and numerical edge cases of the fit.
// LSPBD_PROPERTY_SCALE multiplies the case counts (default 1: 1,000 models x 100 starts = 100,000 runs).
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

int scale() {
  const char* s = std::getenv("LSPBD_PROPERTY_SCALE");
  return s ? std::max(1, std::atoi(s)) : 1;
}

// A few random smooth demonstrations toward a random goal, n-D.
Demonstrations random_demos(std::mt19937& rng, Eigen::Index n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> count(2, 3), samples(8, 30);
  const double size = std::pow(10.0, 2.0 * u(rng));  // 0.01 .. 100 units
  Demonstrations d;
  for (Eigen::Index j = 0; j < n; ++j) d.names.push_back("q" + std::to_string(j));
  VectorXd goal(n);
  for (Eigen::Index j = 0; j < n; ++j) goal(j) = size * u(rng);
  const int L = count(rng);
  for (int k = 0; k < L; ++k) {
    const int N = samples(rng);
    Demonstration demo;
    demo.id = k;
    demo.t = VectorXd::LinSpaced(N, 0.0, 0.1 * (N - 1));
    demo.x.resize(N, n);
    VectorXd start(n), bend(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      start(j) = goal(j) + size * u(rng);
      bend(j) = size * 0.3 * u(rng);
    }
    for (int i = 0; i < N; ++i) {
      const double s = static_cast<double>(i) / (N - 1);
      demo.x.row(i) = (goal + (1 - s) * (start - goal) + std::sin(M_PI * s) * bend).transpose();
    }
    d.demos.push_back(demo);
  }
  return d;
}

}  // namespace

TEST(SafeGenerator, RandomModelsAndStartsNeverEmitNonFiniteOrBreakLimits) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int models = 1000 * scale(), starts = 100;
  int trained = 0, runs = 0, clamped_starts = 0;
  for (int m = 0; m < models; ++m) {
    const Eigen::Index n = 2 + m % 2;
    const Demonstrations demos = random_demos(rng, n);
    TrainOptions opt;
    opt.type = static_cast<ModelType>(m % 3);
    const double extent = (demos.demos[0].x.row(0) - demos.mean_final_position().transpose()).norm() + 1e-3;
    opt.lssvm = {extent * std::pow(10.0, 2.0 * u(rng)), std::pow(10.0, 3.0 * u(rng))};
    std::unique_ptr<LssvmMotionModel> model;
    try {
      model = train(demos, opt);
    } catch (const NumericalError&) {
      continue;  // a clear error is an acceptable outcome; garbage is not
    }
    ++trained;
    ReproductionOptions ro;
    const double speed = std::max(model->demos().mean_speed, 1e-6);
    ro.max_speed = 2.0 * speed;
    ro.max_acceleration = 5.0 * speed;
    ro.t_max = 100 * model->recursion_step();  // about 100 steps
    if (opt.type != ModelType::PositionRecursion) ro.dt = model->recursion_step();
    ro.tol = 1e-3 * extent;
    const VectorXd centre = model->goal();
    ro.workspace_min = centre.array() - 2.0 * extent;
    ro.workspace_max = centre.array() + 2.0 * extent;
    ro.velocity_field.radius = (m % 4 == 0) ? 0.0 : 0.2 * extent;
    const ResolvedOptions r = resolve(*model, ro);
    for (int s = 0; s < starts; ++s) {
      VectorXd start(n);
      for (Eigen::Index j = 0; j < n; ++j) start(j) = centre(j) + 3.0 * extent * u(rng);  // across and beyond
      MotionGenerator gen(*model, ro);
      gen.reset(start);
      clamped_starts += gen.start_clamped();
      ++runs;
      double vmax = 0, amax = 0;
      bool finite = true, inside = true;
      while (gen.step() == Status::Running) {
        finite = finite && gen.position().allFinite() && gen.velocity().allFinite() && gen.acceleration().allFinite();
        inside = inside && (gen.position().array() >= r.workspace_min.array()).all() &&
                 (gen.position().array() <= r.workspace_max.array()).all();
        vmax = std::max(vmax, gen.velocity().norm());
        amax = std::max(amax, gen.acceleration().norm());
      }
      ASSERT_TRUE(finite) << "model " << m << " start " << s;
      ASSERT_TRUE(inside) << "model " << m << " start " << s;
      ASSERT_NE(gen.status(), Status::Running);
      ASSERT_NE(gen.status(), Status::Fault) << gen.fault_reason();
      ASSERT_LE(gen.time(), r.t_max + r.dt * (1 + 1e-9));
      ASSERT_LE(vmax, r.max_speed * (1 + 1e-9)) << "model " << m << " start " << s;
      ASSERT_LE(amax, r.max_acceleration * (1 + 1e-6)) << "model " << m << " start " << s;
    }
  }
  EXPECT_GT(trained, models * 9 / 10);  // almost every random model trains
  EXPECT_GT(clamped_starts, 0);         // starts beyond the workspace were exercised
  RecordProperty("runs", runs);
}

TEST(SafeGenerator, NonFiniteModelOutputIsAFaultThatHoldsPosition) {
  class Broken final : public MotionModel {
   public:
    Broken() : MotionModel(ModelType::FirstOrderDs, {"x", "y"}, VectorXd::Zero(2), lspbd::test::test_summary()) {}

   protected:
    void compute(const Eigen::Ref<const VectorXd>& s, Eigen::Ref<VectorXd> out) const noexcept override {
      out = s(0) < 5.0 ? VectorXd::Constant(2, NAN) : VectorXd(-s);  // fine far out, NaN near the goal
    }
  } model;
  ReproductionOptions o;
  o.dt = 0.01;
  MotionGenerator gen(model, o);
  gen.reset(Eigen::Vector2d(10, 10));
  Eigen::VectorXd last = gen.position();
  while (gen.step() == Status::Running) {
    ASSERT_TRUE(gen.position().allFinite());
    last = gen.position();
  }
  EXPECT_EQ(gen.status(), Status::Fault);
  EXPECT_STREQ(gen.fault_reason(), "the model returned a non-finite value; holding position");
  EXPECT_EQ(gen.position(), last);  // held where it was
  EXPECT_TRUE(gen.velocity().isZero());
  gen.step();
  EXPECT_EQ(gen.position(), last);
  const Reproduction r = reproduce(model, Eigen::Vector2d(10, 10), o);
  EXPECT_EQ(r.status, Status::Fault);
  EXPECT_TRUE(r.trajectory.x.allFinite());
}

TEST(SafeGenerator, WorkspaceWallIsApproachedWithinTheAccelerationLimit) {
  // A constant velocity straight into a wall: the generator brakes and stops at it, never through it.
  const lspbd::test::ConstantVelocityDs model(Eigen::Vector2d(50, 0), Eigen::Vector2d(0, 0));
  ReproductionOptions o;
  o.dt = 0.01;
  o.t_max = 10;
  o.max_acceleration = 100;
  o.workspace_min = Eigen::Vector2d(-100, -100);
  o.workspace_max = Eigen::Vector2d(40, 100);
  o.stall_time = 0.5;
  MotionGenerator gen(model, o);
  gen.reset(Eigen::Vector2d(-60, 5));
  double amax = 0;
  while (gen.step() == Status::Running) {
    ASSERT_LE(gen.position()(0), 40.0);
    amax = std::max(amax, gen.acceleration().norm());
  }
  EXPECT_LE(amax, 100 * (1 + 1e-9));
  EXPECT_NEAR(gen.position()(0), 40.0, 0.5);  // came to rest at the wall
  EXPECT_EQ(gen.status(), Status::Stalled);   // pushed against it: a definite end, away from the goal
}

TEST(SafeGenerator, OptionErrors) {
  const lspbd::test::LinearDs model(-MatrixXd::Identity(2, 2), Eigen::Vector2d::Zero());
  ReproductionOptions o;
  o.workspace_min = Eigen::Vector2d(-1, -1);
  EXPECT_THROW((void)resolve(model, o), InvalidArgument);
  o.workspace_max = Eigen::Vector2d(1, -2);
  EXPECT_THROW((void)resolve(model, o), InvalidArgument);
  o.workspace_max = Eigen::Vector2d(1, 1);
  o.goal = Eigen::Vector2d(5, 5);
  try {
    (void)resolve(model, o);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "workspace: the goal is outside it");
  }
  ReproductionOptions s;
  s.max_speed = -1;
  EXPECT_THROW((void)resolve(model, s), InvalidArgument);
}

TEST(NumericalEdgeCases, EveryFitIsUsableOrAClearError) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  MatrixXd X(40, 2), Y(40, 1);
  for (int i = 0; i < 40; ++i) {
    X.row(i) << g(rng), g(rng);
    Y(i) = g(rng);
  }
  MatrixXd dup = X;
  dup.bottomRows(20) = dup.topRows(20).array() + 1e-12;  // near-duplicate samples
  int usable = 0, errors = 0;
  for (const MatrixXd* x : {&X, &dup})
    for (double sigma : {1e-6, 1e-3, 1.0, 1e3, 1e6})
      for (double C : {1e-6, 1.0, 1e4, 1e9, 1e15}) {
        SCOPED_TRACE(testing::Message() << "sigma=" << sigma << " C=" << C);
        try {
          const Lssvm m = Lssvm::fit(*x, Y, {sigma, C});
          // Usable: finite, and it satisfies its own equations: (K + I/C) alpha + b = Y to round-off.
          ASSERT_TRUE(m.alpha().allFinite() && m.bias().allFinite());
          ASSERT_GT(m.fit_info().rcond, 0.0);
          MatrixXd H(40, 40);
          for (int i = 0; i < 40; ++i)
            for (int j = 0; j < 40; ++j) H(i, j) = std::exp(-(x->row(i) - x->row(j)).squaredNorm() / (sigma * sigma));
          H.diagonal().array() += 1.0 / C;
          const double residual = ((H * m.alpha()).array() + m.bias()(0) - Y.array()).abs().maxCoeff();
          EXPECT_LT(residual, 1e-14 / m.fit_info().rcond * (1 + Y.cwiseAbs().maxCoeff()) * 40);
          ++usable;
        } catch (const NumericalError& e) {
          EXPECT_NE(std::string(e.what()).find("sigma="), std::string::npos);
          ++errors;
        }
      }
  EXPECT_GT(usable, 30);
  EXPECT_GT(errors, 0);  // an extreme C is refused, not solved into noise
}
