// Motion models: training pairs, learning a linear DS from its own samples, goal frame, model files.
#include <gtest/gtest.h>

#include <cmath>

#include "lspbd/core/error.hpp"
#include "lspbd/io/model_file.hpp"
#include "lspbd/learn/lssvm_file.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "support/matrix_compare.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::VectorXd;
using lspbd::test::near;

namespace {

// xdot = A x with A = [[-1, -2], [2, -1]]: x(t) = e^-t R(2t) x0, a stable spiral into the origin.
Vector2d spiral(const Vector2d& x0, double t) {
  const double c = std::cos(2 * t), s = std::sin(2 * t);
  return std::exp(-t) * Vector2d(c * x0(0) - s * x0(1), s * x0(0) + c * x0(1));
}

// Demos from 8 starts on a circle of radius 10, 100 Hz for 4 s, with exact recorded velocities.
Demonstrations spiral_demos(double offset_angle = 0.0) {
  Demonstrations d;
  d.names = {"x", "y"};
  for (int k = 0; k < 8; ++k) {
    const double a = offset_angle + k * M_PI / 4;
    const Vector2d x0(10 * std::cos(a), 10 * std::sin(a));
    Demonstration demo;
    demo.id = k;
    demo.t = VectorXd::LinSpaced(401, 0.0, 4.0);
    demo.x.resize(401, 2);
    demo.xdot.resize(401, 2);
    for (int i = 0; i < 401; ++i) {
      const Vector2d x = spiral(x0, demo.t(i));
      demo.x.row(i) = x.transpose();
      demo.xdot.row(i) << -x(0) - 2 * x(1), 2 * x(0) - x(1);
    }
    d.demos.push_back(demo);
  }
  return d;
}

Demonstrations small_demos() {
  Demonstrations d;
  d.names = {"a", "b"};
  for (int k = 0; k < 2; ++k) {
    Demonstration demo;
    demo.id = k;
    demo.t = VectorXd::LinSpaced(6, 0.0, 0.5);
    demo.x.resize(6, 2);
    for (int i = 0; i < 6; ++i) demo.x.row(i) << (5 - i) * (1.0 + k), (5 - i) * (i + 1.0);
    d.demos.push_back(demo);
  }
  return d;
}

}  // namespace

TEST(TrainingPairs, IndexRangesAndGoalFrame) {
  const Demonstrations d = small_demos();
  const Vector2d goal(1.0, -2.0);
  const TrainingPairs p0 = training_pairs(d, ModelType::PositionRecursion, goal);
  const TrainingPairs p1 = training_pairs(d, ModelType::FirstOrderDs, goal);
  const TrainingPairs p2 = training_pairs(d, ModelType::SecondOrderDs, goal);
  EXPECT_EQ(p0.X.rows(), 10);  // i = 0..n-2 per demo
  EXPECT_EQ(p1.X.rows(), 10);  // i = 1..n-1
  EXPECT_EQ(p2.X.rows(), 8);   // i = 2..n-1
  EXPECT_EQ(p2.X.cols(), 4);
  const Demonstration& d0 = d.demos[0];
  // position: x_0 -> x_1, relative to the goal
  EXPECT_TRUE(near(p0.X.row(0), d0.x.row(0) - goal.transpose(), 0));
  EXPECT_TRUE(near(p0.Y.row(0), d0.x.row(1) - goal.transpose(), 0));
  // ds1 first pair is sample 1 with xdot_1 = (x_1 - x_0) / 0.1
  EXPECT_TRUE(near(p1.X.row(0), d0.x.row(1) - goal.transpose(), 0));
  EXPECT_TRUE(near(p1.Y.row(0), (d0.x.row(1) - d0.x.row(0)) / 0.1, 1e-12));
  // ds2 first pair is sample 2: [x_2 - g, xdot_2] -> [xdot_2, xddot_2]
  const Eigen::RowVector2d v1 = (d0.x.row(1) - d0.x.row(0)) / 0.1, v2 = (d0.x.row(2) - d0.x.row(1)) / 0.1;
  EXPECT_TRUE(near(p2.X.row(0).head(2), d0.x.row(2) - goal.transpose(), 0));
  EXPECT_TRUE(near(p2.X.row(0).tail(2), v2, 1e-12));
  EXPECT_TRUE(near(p2.Y.row(0).tail(2), (v2 - v1) / 0.1, 1e-9));
  EXPECT_EQ(p2.block, (std::vector<int>{0, 0, 0, 0, 1, 1, 1, 1}));
}

TEST(FirstOrderDs, LinearDsFromItsOwnSamplesReproducesTheAnalyticSolution) {
  const Demonstrations demos = spiral_demos();
  TrainOptions opt;
  opt.type = ModelType::FirstOrderDs;
  opt.lssvm = {4.0, 1e6};
  opt.goal = Vector2d::Zero();
  opt.stride = 4;
  const auto model = train(demos, opt);
  // From a start between two demos (not a training start), by RK4.
  const Vector2d x0(10 * std::cos(M_PI / 8), 10 * std::sin(M_PI / 8));
  ReproductionOptions ro;
  ro.dt = 0.01;
  ro.integrator = Integrator::Rk4;
  ro.tol = 0.05;
  ro.t_max = 8.0;
  ro.pace.enabled = false;  // the ODE's own solution, which starts at full speed
  const Reproduction r = reproduce(*model, x0, ro);
  EXPECT_EQ(r.status, Status::Converged);
  double worst = 0;
  for (Eigen::Index k = 0; k < r.trajectory.t.size(); ++k)
    worst = std::max(worst, (r.trajectory.x.row(k).transpose() - spiral(x0, r.trajectory.t(k))).norm());
  EXPECT_LT(worst, 0.05) << "largest deviation from e^(At) x0 over the run, |x0| = 10";
}

TEST(MotionModel, GoalFrameTranslatesTheWholeReproduction) {
  const auto model = train(spiral_demos(), {ModelType::FirstOrderDs, {4.0, 1e4}, Vector2d::Zero(), 4});
  const Vector2d start(8.0, 3.0), shift(250.0, -40.0);
  ReproductionOptions a;
  a.dt = 0.01;
  a.tol = 0.05;
  ReproductionOptions b = a;
  b.goal = shift;
  const Reproduction ra = reproduce(*model, start, a);
  const Reproduction rb = reproduce(*model, start + shift, b);
  ASSERT_EQ(ra.trajectory.t.size(), rb.trajectory.t.size());
  EXPECT_EQ(ra.status, Status::Converged);
  EXPECT_TRUE(near(rb.trajectory.x.rowwise() - shift.transpose(), ra.trajectory.x, 1e-9));
  EXPECT_TRUE(near(rb.trajectory.xdot, ra.trajectory.xdot, 1e-6));
}

TEST(MotionModel, FileRoundTripEvaluatesBitForBit) {
  lspbd::test::TempDir dir;
  for (ModelType type : {ModelType::PositionRecursion, ModelType::FirstOrderDs, ModelType::SecondOrderDs}) {
    const auto model = train(small_demos(), {type, {3.0, 10.0}, std::nullopt, 1});
    save_motion_model(dir.path() / "m.json", *model);
    const auto back = load_motion_model(dir.path() / "m.json");
    EXPECT_EQ(back->type(), type);
    EXPECT_EQ(back->names(), model->names());
    EXPECT_TRUE(near(back->goal(), model->goal(), 0));
    const MatrixXd X = MatrixXd::Random(7, model->state_dim()) * 5;
    EXPECT_TRUE(near(back->evaluate_rows(X), model->evaluate_rows(X), 0));
    EXPECT_EQ(back->input_names(), model->input_names());
    EXPECT_EQ(back->demos().sample_period, model->demos().sample_period);
  }
}

TEST(MotionModel, LoadingAnotherFileTypeIsAClearError) {
  lspbd::test::TempDir dir;
  const auto p = dir.path() / "lssvm.json";
  save_lssvm(p, {Lssvm::fit(MatrixXd::Random(4, 1), MatrixXd::Random(4, 1), {1, 1}), {"x"}, {"y"}});
  try {
    (void)load_motion_model(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), p.string() + ": is a 'lspbd-lssvm' file, expected 'lspbd-motion-model'");
  }
}

TEST(MotionModel, RejectsBadOptions) {
  const Demonstrations d = small_demos();
  EXPECT_THROW((void)train(d, {ModelType::FirstOrderDs, {0.0, 1.0}, std::nullopt, 1}), InvalidArgument);
  try {
    (void)train(d, {ModelType::FirstOrderDs, {1.0, 1.0}, VectorXd::Zero(3), 1});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()), "goal has 3 entries, the demonstrations have 2 dimensions (2 columns)");
  }
  EXPECT_THROW((void)model_type_from_string("ds3"), InvalidArgument);
}
