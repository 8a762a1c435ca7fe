// The obstacle barrier behind the modulation (keep_outside): a step never ends inside an obstacle inflated by the
// margin, whatever the model (the paper's kinds cannot avoid by themselves) and however coarse the step. Checked
// against the exact signed distance of each shape.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "lspbd/reproduce/modulation.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "support/case_count.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using lspbd::test::case_count;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

Obstacle sphere(Vector3d c, double r) { return {"ball", Sphere{c, r}}; }

Obstacle random_obstacle(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1), size(10, 60);
  const Vector3d c(100 * u(rng), 100 * u(rng), 100 * u(rng));
  const Eigen::Matrix3d R = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  switch (rng() % 3) {
    case 0: return {"ball", Sphere{c, size(rng)}};
    case 1: return {"post", Cylinder{c, R.col(0), size(rng), 3 * size(rng)}};
    default: return {"box", Cuboid{c, Vector3d(size(rng), size(rng), 2 * size(rng)), R}};
  }
}

double clearance(const std::vector<Obstacle>& obstacles, const Vector3d& p, double dt) {
  double d = INFINITY;
  for (const Obstacle& o : obstacles) d = std::min(d, signed_distance(o, Vector3d(p - o.velocity * dt)));
  return d;
}

}  // namespace

TEST(Barrier, AStepIntoASphereEndsOnItsInflatedSurface) {
  const std::vector<Obstacle> ball = {sphere(Vector3d(0, 0, 0), 50)};
  const double margin = 10;
  Vector3d x(0, 0, 55);  // 5 inside the inflated sphere (radius 60)
  EXPECT_EQ(keep_outside(Vector3d(0, 0, 80), x, ball, margin, 0.01), Barrier::Slid);
  EXPECT_NEAR(x.norm(), 60.0, 1e-6);  // moved radially onto the inflated surface
  EXPECT_NEAR(x(0), 0.0, 1e-12);
  Vector3d clear(0, 0, 70);
  EXPECT_EQ(keep_outside(Vector3d(0, 0, 80), clear, ball, margin, 0.01), Barrier::Clear);
  EXPECT_EQ(clear, Vector3d(0, 0, 70));
}

TEST(Barrier, AMovingObstacleIsJudgedWhereItIsAtTheStepsEnd) {
  // The ball moves +z at 1000 units/s: in 0.01 s by 10. A step that ends 65 from its start centre ends 55 from
  // where it is then: inside its inflated surface (60).
  std::vector<Obstacle> ball = {sphere(Vector3d(0, 0, 0), 50)};
  ball[0].velocity = Vector3d(0, 0, 1000);
  Vector3d x(0, 0, 65);
  EXPECT_EQ(keep_outside(Vector3d(0, 0, 80), x, ball, 10, 0.01), Barrier::Slid);
  EXPECT_NEAR(x(2), 70.0, 1e-6);
  // Already inside it (it came onto the motion): the modulation's escape, within the speed limit, answers.
  Vector3d escaping(0, 0, 58);
  EXPECT_EQ(keep_outside(Vector3d(0, 0, 55), escaping, ball, 10, 0.01), Barrier::Clear);
  EXPECT_EQ(escaping, Vector3d(0, 0, 58));
}

TEST(Barrier, EveryStepEndsOutsideEveryInflatedObstacleOrIsNotTaken) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int slid = 0, held = 0;
  for (int c = 0; c < case_count(2000); ++c) {
    std::vector<Obstacle> obstacles;
    for (int k = 0; k < 1 + c % 4; ++k) obstacles.push_back(random_obstacle(rng));
    const double margin = c % 5 == 0 ? 0.0 : 15 * std::abs(u(rng));
    Vector3d from;
    do from = Vector3d(150 * u(rng), 150 * u(rng), 150 * u(rng));
    while (clearance(obstacles, from, 0) < margin);
    // Half the steps aimed at an obstacle (at 0.5-1.5 times its reference point's distance), half anywhere.
    const Vector3d aim = reference_point(obstacles[static_cast<size_t>(c) % obstacles.size()]);
    const Vector3d asked = c % 2 == 0 ? Vector3d(from + (1 + 0.5 * u(rng)) * (aim - from))
                                      : Vector3d(from + Vector3d(80 * u(rng), 80 * u(rng), 80 * u(rng)));
    Vector3d x = asked;
    const Barrier b = keep_outside(from, x, obstacles, margin, 0.0);
    ASSERT_TRUE(x.allFinite());
    const double d = clearance(obstacles, x, 0);
    if (b == Barrier::Clear) {
      EXPECT_EQ(x, asked);
      EXPECT_GE(d, margin);
    } else if (b == Barrier::Slid) {
      ++slid;
      EXPECT_GE(d, margin - 1e-9 * (1 + margin)) << "case " << c;
      EXPECT_LT(clearance(obstacles, asked, 0), margin);
    } else {
      ++held;
      EXPECT_EQ(x, from);
    }
  }
  EXPECT_GT(slid, case_count(2000) / 4);  // the cases reach the projection, and it nearly always clears
  EXPECT_LT(held, slid / 10);
}

TEST(Barrier, ModelsThatCannotAvoidNeverEnterAtACoarseStep) {
  // A wall-like box and a ball straight across the path to the goal, steps of 0.1 s: the position recursion
  // and ds2 jump tens of units a step, through the modulation's gradual bend. Every recorded position stays
  // outside the inflated obstacles; the motion slides around them (or stops against them), it never crosses.
  const double margin = 20;
  const std::vector<Obstacle> obstacles = {{"wall", Cuboid{Vector3d(150, 0, 0), Vector3d(20, 160, 160),
                                                           Eigen::Matrix3d::Identity()}},
                                           sphere(Vector3d(60, 40, 0), 20)};
  class Recursion final : public MotionModel {  // x_{k+1} = 0.7 x_k: a jump of 30% of the distance a step
   public:
    Recursion()
        : MotionModel(ModelType::PositionRecursion, test::axis_names(3), Vector3d::Zero(), test::test_summary()) {}

   protected:
    void compute(const Eigen::Ref<const VectorXd>& s, Eigen::Ref<VectorXd> out) const noexcept override {
      out = 0.7 * s;
    }
  } recursion;
  const test::LinearDs2 ds2(9.0, 2.0, VectorXd::Zero(3), Vector3d::Zero());  // underdamped: it overshoots
  const test::LinearDs ds1(-3.0 * MatrixXd::Identity(3, 3), Vector3d::Zero());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uyz(-70, 70);
  for (const MotionModel* m : {static_cast<const MotionModel*>(&ds1), static_cast<const MotionModel*>(&ds2),
                               static_cast<const MotionModel*>(&recursion)}) {
    ReproductionOptions o;
    if (m != &recursion) o.dt = 0.1;  // the recursion steps at its own period, 30% of the way each step
    o.t_max = 30;
    o.tol = 0.5;
    o.pace.enabled = false;
    o.modulation.enabled = true;
    o.modulation.margin = margin;
    o.obstacles = obstacles;
    for (int c = 0; c < case_count(30); ++c) {
      const Vector3d start(300, uyz(rng), uyz(rng));
      const Reproduction r = reproduce(*m, start, o);
      for (Eigen::Index k = 0; k < r.trajectory.x.rows(); ++k)
        ASSERT_GE(clearance(obstacles, r.trajectory.x.row(k).transpose(), 0), margin - 1e-6)
            << to_string(m->type()) << " from " << start.transpose() << ", step " << k;
      EXPECT_GE(r.clearance, margin - 1e-6);
    }
  }
}
