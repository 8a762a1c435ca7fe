// Obstacle avoidance by DS modulation (Khansari-Zadeh & Billard 2012, Huber et al. 2019), against
// independent expectations: the geometry's normals against finite differences of the exact distances, M's
// eigen-structure as the papers state it, impenetrability on the inflated surface, M -> I far away, and
// reproductions of a linear DS past a sphere, a cylinder, a box and two touching spheres (checked with
// signed_distance, not with the modulation's own Gamma), and past a sphere crossing the path.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/reproduce/modulation.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "support/alloc_counter.hpp"
#include "support/case_count.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using lspbd::test::case_count;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Vector3d d(n(rng), n(rng), n(rng));
  return d.normalized();
}

Matrix3d rotation_rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Vector3d::UnitX()))
      .toRotationMatrix();
}

Obstacle sphere(Vector3d c, double r, const char* name = "ball") { return {name, Sphere{c, r}}; }
Obstacle cylinder(Vector3d c, Vector3d axis, double r, double h) {
  return {"post", Cylinder{c, axis.normalized(), r, h}};
}
Obstacle box(Vector3d c, Vector3d size, Matrix3d rot) { return {"box", Cuboid{c, size, rot}}; }

std::vector<Obstacle> shapes() {
  return {sphere(Vector3d(1, 2, 3), 20), cylinder(Vector3d(-5, 0, 4), Vector3d(1, 2, 0.5), 15, 40),
          box(Vector3d(3, -2, 1), Vector3d(30, 20, 50), rotation_rpy(0.3, -0.7, 1.1))};
}

// A point on the obstacle inflated by margin, along direction d from its reference point (bisection on the
// exact distance: the shapes are convex, so the ray leaves once).
Vector3d surface_point(const Obstacle& o, const Vector3d& d, double margin) {
  const Vector3d c = reference_point(o);
  double lo = 0, hi = 10 * (bounding_radius(o) + margin);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (signed_distance(o, Vector3d(c + mid * d)) < margin ? lo : hi) = mid;
  }
  return c + hi * d;
}

ReproductionOptions avoid_options(double margin) {
  ReproductionOptions o;
  o.dt = 0.01;
  o.t_max = 60.0;
  o.tol = 0.5;
  o.stall_speed = 0.0;
  o.divergence_radius = 1e4;
  o.modulation.enabled = true;
  o.modulation.margin = margin;
  return o;
}

}  // namespace

TEST(Geometry, DistanceGradientIsTheFiniteDifferenceOfTheExactDistance) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-80, 80);
  const double h = 1e-6;
  for (const Obstacle& o : shapes()) {
    int checked = 0;
    for (int i = 0; i < case_count(2000); ++i) {
      const Vector3d p(u(rng), u(rng), u(rng));
      Vector3d fd;
      for (int j = 0; j < 3; ++j) {
        const Vector3d e = h * Vector3d::Unit(j);
        fd(j) = (signed_distance(o, Vector3d(p + e)) - signed_distance(o, Vector3d(p - e))) / (2 * h);
      }
      if (std::abs(fd.norm() - 1) > 1e-4) continue;  // a kink of the inside distance (medial axis): skip
      ASSERT_LT((distance_gradient(o, p) - fd).norm(), 1e-5) << o.name << " at " << p.transpose();
      ++checked;
    }
    EXPECT_GT(checked, case_count(2000) * 9 / 10) << o.name;
  }
  // Degenerate points give a unit vector, never NaN.
  EXPECT_NEAR(distance_gradient(sphere(Vector3d::Zero(), 5), Vector3d::Zero()).norm(), 1.0, 1e-15);
  EXPECT_NEAR(distance_gradient(cylinder(Vector3d::Zero(), Vector3d::UnitZ(), 5, 10), Vector3d::Zero()).norm(), 1.0,
              1e-15);
  EXPECT_NEAR(
      distance_gradient(box(Vector3d::Zero(), Vector3d(2, 2, 2), Matrix3d::Identity()), Vector3d::Zero()).norm(), 1.0,
      1e-15);
}

TEST(Geometry, GammaIsOneOnTheInflatedSurfaceAndTheRadialRatioForASphere) {
  const Obstacle s = sphere(Vector3d(1, 2, 3), 20);
  EXPECT_NEAR(distance_gamma(s, Vector3d(1, 2, 3 + 25), 5.0), 1.0, 1e-15);
  EXPECT_NEAR(distance_gamma(s, Vector3d(1, 2 + 75, 3), 5.0), 75.0 / 25.0, 1e-14);  // |x - c| / (r + margin)
  for (const Obstacle& o : shapes()) {
    std::mt19937 rng(3);
    for (int i = 0; i < 100; ++i) {
      const Vector3d p = surface_point(o, random_unit(rng), 4.0);
      EXPECT_NEAR(distance_gamma(o, p, 4.0), 1.0, 1e-9) << o.name;
    }
  }
}

TEST(Modulation, EigenvaluesAndEigenvectorsAreThePapers) {
  // M = E D E^-1: the reference direction r is an eigenvector with lambda_r = 1 - 1/Gamma^(1/rho), every
  // tangent (orthogonal to the normal n) one with lambda_e = 1 + 1/Gamma^(1/rho).
  std::mt19937 rng(5);
  for (const double rho : {1.0, 2.0, 0.5}) {
    ModulationParams p;
    p.margin = 3.0;
    p.reactivity = rho;
    for (const Obstacle& o : shapes()) {
      for (int i = 0; i < case_count(200); ++i) {
        const Vector3d d = random_unit(rng);
        const Vector3d x = surface_point(o, d, p.margin) + std::uniform_real_distribution<double>(0.01, 100)(rng) * d;
        const double gamma = distance_gamma(o, x, p.margin);
        ASSERT_GT(gamma, 1.0);
        const double lr = 1 - std::pow(gamma, -1 / rho), le = 1 + std::pow(gamma, -1 / rho);
        const Matrix3d M = modulation_matrix(x, o, p, reference_point(o));
        const Vector3d r = (x - reference_point(o)).normalized(), n = distance_gradient(o, x);
        EXPECT_LT((M * r - lr * r).norm(), 1e-9);
        const Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
        EXPECT_LT((M * e1 - le * e1).norm(), 1e-9);
        EXPECT_LT((M * e2 - le * e2).norm(), 1e-9);
        const auto l = modulation_eigenvalues(gamma, rho);
        EXPECT_NEAR(l.reference, lr, 1e-15);
        EXPECT_NEAR(l.tangent, le, 1e-15);
        // modulate() (without forming M) is M v for a velocity toward the obstacle (the tail rule is off then).
        Vector3d v = -random_unit(rng) * 7.0;
        if (n.dot(v) > 0) v = -v;
        const Vector3d expected = M * v;
        modulate(x, v, {o}, p);
        EXPECT_LT((v - expected).norm(), 1e-9 * (1 + expected.norm()));
      }
    }
  }
}

TEST(Modulation, OnTheInflatedSurfaceTheNormalComponentVanishes) {
  std::mt19937 rng(8);
  ModulationParams p;
  p.margin = 5.0;
  for (const Obstacle& o : shapes()) {
    for (int i = 0; i < case_count(500); ++i) {
      // Just outside the surface (Gamma = 1 + 1e-12): the normal component is lambda_r n.v, lambda_r ~ 1e-12.
      const Vector3d d = random_unit(rng);
      Vector3d x = surface_point(o, d, p.margin);
      x += 1e-10 * distance_gradient(o, x);
      const Vector3d n = distance_gradient(o, x);
      Vector3d v = 100.0 * random_unit(rng);
      if (n.dot(v) > 0) v -= 2 * n.dot(v) * n;  // toward the obstacle
      const ModulationResult r = modulate(x, v, {o}, p);
      ASSERT_FALSE(r.inside);
      EXPECT_LT(std::abs(n.dot(v)), 1e-6) << o.name;
    }
  }
}

TEST(Modulation, FarAwayMIsTheIdentityAndMovingAwayIsNotSlowed) {
  ModulationParams p;
  p.margin = 2.0;
  for (const Obstacle& o : shapes()) {
    const Vector3d x = reference_point(o) + Vector3d(3e7, -2e7, 1e7);
    EXPECT_LT((modulation_matrix(x, o, p, reference_point(o)) - Matrix3d::Identity()).norm(), 1e-5);
    Vector3d v(-1, 0.5, 0.2);
    modulate(x, v, {o}, p);
    EXPECT_LT((v - Vector3d(-1, 0.5, 0.2)).norm(), 1e-5);
  }
  // Huber's tail-effect removal: a velocity along the reference direction (moving away) passes unchanged;
  // with the tail effect it is slowed by lambda_r.
  const Obstacle s = sphere(Vector3d::Zero(), 10);
  const Vector3d x(0, 0, 15);
  Vector3d v(0, 0, 4);
  modulate(x, v, {s}, p);
  EXPECT_LT((v - Vector3d(0, 0, 4)).norm(), 1e-12);
  p.tail_effect = true;
  modulate(x, v, {s}, p);
  EXPECT_NEAR(v.z(), 4 * (1 - 12.0 / 15.0), 1e-12);
}

namespace {
// The reproduction of xdot = -(x - g) from random starts past these obstacles: never inside an inflated
// obstacle (exact distances), converged. Starts within `skip_deg` of the saddle ray (from the obstacles'
// centre away from the goal) are skipped and counted.
void expect_avoids(const std::vector<Obstacle>& obstacles, double margin, int cases, unsigned seed) {
  const Vector3d goal(0, 0, 0);
  const test::LinearDs model(-MatrixXd::Identity(3, 3), goal);
  ReproductionOptions o = avoid_options(margin);
  o.obstacles = obstacles;
  Vector3d centre = Vector3d::Zero();
  for (const Obstacle& ob : obstacles) centre += reference_point(ob) / static_cast<double>(obstacles.size());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(180, 400), uyz(-150, 150);
  int skipped = 0, run = 0;
  double worst = 1e300;
  while (run < cases) {
    const Vector3d start(ux(rng), uyz(rng), uyz(rng));
    bool inside = false;
    for (const Obstacle& ob : obstacles) inside = inside || signed_distance(ob, start) < margin + 1.0;
    if (inside) continue;
    const Vector3d away = (centre - goal).normalized(), s = start - centre;
    if (s.dot(away) > 0 && std::acos(std::min(1.0, s.normalized().dot(away))) < 0.5 * std::numbers::pi / 180) {
      ++skipped;
      continue;
    }
    ++run;
    const Reproduction r = reproduce(model, start, o);
    for (Eigen::Index k = 0; k < r.trajectory.x.rows(); ++k) {
      const Vector3d p = r.trajectory.x.row(k).transpose();
      for (const Obstacle& ob : obstacles) {
        const double d = signed_distance(ob, p);
        worst = std::min(worst, d - margin);
        ASSERT_GE(d, margin - 1e-6) << ob.name << ": start " << start.transpose() << ", step " << k;
      }
    }
    ASSERT_EQ(r.status, Status::Converged)
        << "start " << start.transpose() << ", ended at " << r.trajectory.x.bottomRows(1);
  }
  ::testing::Test::RecordProperty("skipped_near_saddle", skipped);
  ::testing::Test::RecordProperty("closest_approach_beyond_margin", std::to_string(worst));
}
}  // namespace

TEST(ModulatedReproduction, ALinearDsPassesASphere) {
  expect_avoids({sphere(Vector3d(120, 10, -5), 40)}, 10.0, case_count(200), 21);
}

TEST(ModulatedReproduction, ALinearDsPassesACylinder) {
  expect_avoids({cylinder(Vector3d(120, 0, 0), Vector3d(0.2, 0.3, 1), 30, 120)}, 10.0, case_count(200), 22);
}

TEST(ModulatedReproduction, ALinearDsPassesAnOrientedBox) {
  expect_avoids({box(Vector3d(130, 0, 0), Vector3d(40, 120, 80), rotation_rpy(0.4, 0.2, -0.3))}, 10.0, case_count(200),
                23);
}

TEST(ModulatedReproduction, ALinearDsPassesTwoTouchingSpheres) {
  // The inflated spheres overlap: they share a reference point in the lens, so the flow leaves the crevice.
  expect_avoids({sphere(Vector3d(130, -30, 0), 30, "left"), sphere(Vector3d(130, 30, 0), 30, "right")}, 10.0,
                case_count(200), 24);
}

TEST(ModulatedReproduction, EveryFormalismAvoids) {
  // ds2 (eq. 8's step velocity, the state velocity following the executed one) and the position recursion
  // (its jump / dt) go through the same modulation.
  const Vector3d goal = Vector3d::Zero();
  const Obstacle ball = sphere(Vector3d(120, 5, 0), 40);
  class Recursion final : public MotionModel {  // x_{k+1} = g + 0.99 (x_k - g): xdot ~ -(x - g) at dt 0.01
   public:
    Recursion()
        : MotionModel(ModelType::PositionRecursion, test::axis_names(3), Vector3d::Zero(), test::test_summary()) {}

   protected:
    void compute(const Eigen::Ref<const VectorXd>& s, Eigen::Ref<VectorXd> out) const noexcept override {
      out = 0.99 * s;
    }
  } recursion;
  const test::LinearDs2 ds2(4.0, 4.0, VectorXd::Zero(3), goal);
  const test::LinearDs ds1(-MatrixXd::Identity(3, 3), goal);
  for (const MotionModel* m : {static_cast<const MotionModel*>(&ds1), static_cast<const MotionModel*>(&ds2),
                               static_cast<const MotionModel*>(&recursion)}) {
    ReproductionOptions o = avoid_options(10.0);
    o.obstacles = {ball};
    if (m == &recursion) o.dt.reset();
    std::mt19937 rng(31);
    std::uniform_real_distribution<double> uyz(-60, 60);
    for (int c = 0; c < case_count(50); ++c) {
      const Vector3d start(300, uyz(rng), uyz(rng));
      const Reproduction r = reproduce(*m, start, o);
      for (Eigen::Index k = 0; k < r.trajectory.x.rows(); ++k)
        ASSERT_GE(signed_distance(ball, Vector3d(r.trajectory.x.row(k).transpose())), 10.0 - 1e-6)
            << to_string(m->type()) << " step " << k;
      EXPECT_EQ(r.status, Status::Converged) << to_string(m->type()) << " from " << start.transpose() << " ended at "
                                             << r.trajectory.x.bottomRows(1) << " t " << r.trajectory.t.tail(1);
    }
  }
}

TEST(ModulatedReproduction, ASphereCrossingThePathIsAvoidedUnderTheSpeedLimit) {
  // A sphere (r 30) crosses the straight path at 40 mm/s; the motion may move at 50 mm/s. Checked at every
  // cycle against the sphere's pose at the end of the step. Random crossing directions and phases.
  const Vector3d goal = Vector3d::Zero();
  const test::LinearDs model(-MatrixXd::Identity(3, 3), goal);
  const double margin = 10.0, dt = 0.01;
  ReproductionOptions o = avoid_options(margin);
  o.max_speed = 50.0;
  o.dt = dt;
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> phase(-1.5, 1.5), angle(0, 2 * std::numbers::pi);
  int would_collide = 0;  // cases where the same motion without modulation enters the inflated sphere
  const int cases = case_count(50);
  for (int c = 0; c < cases; ++c) {
    ReproductionOptions plain = o;
    plain.modulation.enabled = false;
    MotionGenerator gen(model, o), unguarded(model, plain);
    unguarded.reset(Vector3d(300, 0, 0));
    gen.reset(Vector3d(300, 0, 0));
    const double a = angle(rng);
    const Vector3d dir(0, std::cos(a), std::sin(a));  // across the path (the x axis)
    // It reaches the path at about the time the motion does (3 s to x = 150), give or take `phase` s.
    const double t_cross = 3.0 + phase(rng);
    GeneratorInput in;
    in.obstacles = {sphere(Vector3d(150, 0, 0) - 40.0 * t_cross * dir, 30)};
    in.obstacles[0].velocity = 40.0 * dir;
    GeneratorOutput out = gen.make_output();
    GeneratorOutput plain_out = unguarded.make_output();
    bool collides = false;
    for (int k = 0; k < 6000 && gen.status() == Status::Running; ++k) {
      gen.step(in, out);
      unguarded.step(in, plain_out);
      std::get<Sphere>(in.obstacles[0].shape).center += dt * in.obstacles[0].velocity;  // the pose at the next cycle
      const double d = signed_distance(in.obstacles[0], Vector3d(out.position));
      ASSERT_GE(d, margin - 1e-3) << "case " << c << " cycle " << k;
      ASSERT_FALSE(out.inside_obstacle);
      ASSERT_LE(out.velocity.norm(), 50.0 + 1e-9);
      collides = collides || signed_distance(in.obstacles[0], Vector3d(plain_out.position)) < margin;
    }
    EXPECT_EQ(gen.status(), Status::Converged) << "case " << c;
    would_collide += collides;
  }
  EXPECT_GT(would_collide, cases / 3) << "the crossing must be a real threat";
}

TEST(ModulatedReproduction, AnObstacleFasterThanTheSpeedLimitIsReportedAndLeftAlongItsNormal) {
  // The sphere jumps onto the reference: no NaN, inside_obstacle set, the step goes out along the normal at
  // the speed limit.
  const test::LinearDs model(-MatrixXd::Identity(3, 3), Vector3d::Zero());
  ReproductionOptions o = avoid_options(5.0);
  o.max_speed = 50.0;
  MotionGenerator gen(model, o);
  gen.reset(Vector3d(200, 0, 0));
  GeneratorInput in;
  in.obstacles = {sphere(Vector3d(200, -10, 0), 30)};
  in.obstacles[0].velocity = Vector3d(0, 120, 0);
  GeneratorOutput out = gen.make_output();
  const Vector3d before = gen.position();
  gen.step(in, out);
  EXPECT_TRUE(out.inside_obstacle);
  EXPECT_TRUE(gen.modulation().inside);
  EXPECT_TRUE(out.position.allFinite() && out.velocity.allFinite());
  const Vector3d n = distance_gradient(in.obstacles[0], before);
  EXPECT_LT((out.velocity - 50.0 * n).norm(), 1e-9);
  EXPECT_LT(out.clearance, 5.0);
  // On the obstacle's centre itself: still finite.
  in.obstacles[0] = sphere(out.position, 30);
  gen.step(in, out);
  EXPECT_TRUE(out.inside_obstacle);
  EXPECT_TRUE(out.position.allFinite() && out.velocity.allFinite());
  EXPECT_LT(out.clearance, 0.0);
}

TEST(ModulatedReproduction, AGoalOrStartInsideAnInflatedObstacleIsRefusedByName) {
  const test::LinearDs model(-MatrixXd::Identity(3, 3), Vector3d::Zero());
  ReproductionOptions o = avoid_options(5.0);
  o.obstacles = {sphere(Vector3d(3, 0, 0), 1, "vase")};  // the goal is 2 from its surface: inside the margin
  try {
    MotionGenerator gen(model, o);
    FAIL() << "goal inside accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("goal is inside obstacle 'vase'"), std::string::npos) << e.what();
  }
  o.obstacles = {sphere(Vector3d(100, 0, 0), 10, "vase")};
  MotionGenerator gen(model, o);
  try {
    gen.reset(Vector3d(100, 12, 0));
    FAIL() << "start inside accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("start is inside obstacle 'vase'"), std::string::npos) << e.what();
  }
  const test::LinearDs flat(-MatrixXd::Identity(2, 2), VectorXd::Zero(2));
  EXPECT_THROW(MotionGenerator(flat, o), InvalidArgument);
  o.modulation.reactivity = 0;
  EXPECT_THROW(MotionGenerator(model, o), InvalidArgument);
}

TEST(ModulatedReproduction, StepAllocatesNothingWithMovingObstacles) {
  if (!lspbd::test::alloc_counting_available()) GTEST_SKIP() << "malloc interposer off under sanitizers";
  const test::LinearDs model(-MatrixXd::Identity(3, 3), Vector3d::Zero());
  ReproductionOptions o = avoid_options(5.0);
  o.max_speed = 50;
  o.max_acceleration = 500;
  MotionGenerator gen(model, o);
  gen.reset(Vector3d(300, 20, 10));
  GeneratorInput in;
  in.obstacles = {sphere(Vector3d(150, 0, 0), 30, "ball"), sphere(Vector3d(150, 55, 0), 30, "touching"),
                  box(Vector3d(60, -40, 0), Vector3d(20, 20, 20), Matrix3d::Identity())};
  in.obstacles[0].velocity = Vector3d(0, 5, 0);
  GeneratorOutput out = gen.make_output();
  std::size_t count = 0;
  bool modulated = false;
  {
    lspbd::test::AllocCounter counter;
    for (int i = 0; i < 5000; ++i) {
      std::get<Sphere>(in.obstacles[0].shape).center.y() += 0.05;
      gen.step(in, out);
      modulated = modulated || gen.modulation().gamma < 1e300;
    }
    count = counter.count();
  }
  EXPECT_EQ(count, 0u);
  EXPECT_TRUE(modulated);
}
