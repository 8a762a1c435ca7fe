// The check after training names exactly the starts that do not converge, on a model whose basin is known.
#include <gtest/gtest.h>

#include <cmath>

#include "lspbd/core/error.hpp"
#include "lspbd/evaluate/convergence_check.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

// ds1 attracted to the goal inside a ball of radius R around it and repelled outside: its basin is the ball.
class BallBasin final : public MotionModel {
 public:
  BallBasin(double R, Eigen::Index n)
      : MotionModel(ModelType::FirstOrderDs, test::axis_names(n), VectorXd::Zero(n), test::test_summary()), R_(R) {}

 protected:
  void compute(const Eigen::Ref<const VectorXd>& s_G, Eigen::Ref<VectorXd> out) const noexcept override {
    out = (s_G.norm() < R_ ? -1.0 : 1.0) * s_G;
  }

 private:
  double R_;
};

Demonstrations demos_from(const std::vector<VectorXd>& starts) {
  Demonstrations d;
  d.names = test::axis_names(starts[0].size());
  int id = 1;
  for (const auto& s : starts) {
    Demonstration demo;
    demo.id = id++;
    demo.t = VectorXd::LinSpaced(3, 0, 0.02);
    demo.x = MatrixXd(3, s.size());
    for (int i = 0; i < 3; ++i) demo.x.row(i) = (s * (1.0 - 0.5 * i)).transpose();
    d.demos.push_back(demo);
  }
  return d;
}

}  // namespace

TEST(ConvergenceCheck, NamesExactlyTheStartsOutsideTheBasin) {
  const BallBasin model(10.0, 3);
  // Demo 1 well inside (its ring too); demo 2's start at 9.5: in 3-D every ring start is farther (its radius
  // 0.1 x 9.5 on the normal plane: sqrt(9.5^2 + 0.95^2) = 9.547 < 10, all inside); demo 3 at 10.5: outside,
  // ring and all.
  const Demonstrations demos = demos_from({Vector3d(3, 0, 0), Vector3d(0, 9.5, 0), Vector3d(0, 0, 10.5)});
  ConvergenceCheckOptions o;
  o.reproduction.tol = 0.01;
  o.reproduction.t_max = 30;
  const ConvergenceCheck c = check_convergence(model, demos, o);
  ASSERT_EQ(c.starts.size(), 27u);
  EXPECT_EQ(c.failed(), 9);
  for (const auto& s : c.starts) {
    const bool inside = s.start.norm() < 10.0;
    EXPECT_EQ(s.status == Status::Converged, inside) << s.label;
    EXPECT_EQ(s.label.rfind("demo 3", 0) == 0, !inside) << s.label;
    if (s.label.find("ring") != std::string::npos) {
      const VectorXd demo_start = demos.demos[static_cast<size_t>(s.label[5] - '1')].x.row(0).transpose();
      EXPECT_NEAR((s.start - demo_start).norm(), 0.1 * demo_start.norm(), 1e-12);  // on the ring
      EXPECT_NEAR((s.start - demo_start).dot(demo_start), 0.0, 1e-9);          // normal to the goal direction
    }
  }
  const auto w = c.warnings();
  ASSERT_EQ(w.size(), 9u);
  EXPECT_NE(w[0].find("demo 3 start at (0, 0, 10.5): diverged"), std::string::npos) << w[0];
}

TEST(ConvergenceCheck, InTwoDimensionsTheRingCirclesTheStart) {
  const BallBasin model(10.0, 2);
  const Demonstrations demos = demos_from({VectorXd(Eigen::Vector2d(9.5, 0))});
  ConvergenceCheckOptions o;
  o.ring_points = 4;
  o.reproduction.tol = 0.01;
  const ConvergenceCheck c = check_convergence(model, demos, o);
  ASSERT_EQ(c.starts.size(), 5u);
  // The ring point at phi = pi/2 lies on the far side of the start: 9.5 + 0.95 = 10.45, outside the basin.
  EXPECT_EQ(c.failed(), 1);
  for (const auto& s : c.starts) EXPECT_EQ(s.status == Status::Converged, s.start.norm() < 10.0) << s.label;
  EXPECT_THROW((void)check_convergence(BallBasin(10.0, 3), demos, o), InvalidArgument);
}
