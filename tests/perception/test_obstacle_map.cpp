// The obstacle map against the true geometry it was shown: a ball seen by a 160 x 120 depth camera with the
// noise and dropouts of a real one becomes one obstacle holding the ball and not much more; a ball moving at
// 40 mm/s is tracked at its speed and leaves no ghost; stray returns and the robot's own links are not
// obstacles.
#include <gtest/gtest.h>

#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/perception/obstacle_map.hpp"
#include "support/perception_scene.hpp"

using namespace lspbd;
using namespace lspbd::perception;
using Eigen::Vector3d;

namespace {
DepthCamera camera() { return test::workspace_camera(); }
ObstacleMapParams params() { return test::workspace_map(); }

// Whether the box holds p (within tol).
bool holds(const Obstacle& o, const Vector3d& p, double tol = 0) {
  const auto& b = std::get<Cuboid>(o.shape);
  return ((b.rotation.transpose() * (p - b.center)).cwiseAbs().array() <= 0.5 * b.size.array() + tol).all();
}

// Feeds frames of `scene` from t0 to t1 at the camera's rate; returns the time of the last frame.
double run(ObstacleMap& map, const DepthCamera& cam, const std::vector<Obstacle>& scene, double t0, double t1,
           std::mt19937_64& rng, const std::vector<Capsule>& occluders = {}) {
  double t = t0;
  for (; t <= t1 + 1e-9; t += 1 / cam.rate) (void)map.update(capture(cam, scene, t, rng, occluders), cam);
  return t - 1 / cam.rate;
}
}  // namespace

TEST(ObstacleMap, ABallBecomesOneBoxThatHoldsIt) {
  const DepthCamera cam = camera();
  const Obstacle ball{"ball", Sphere{Vector3d(100, 0, 50), 60}};
  ObstacleMap map(params());
  std::mt19937_64 rng(3);
  (void)run(map, cam, {ball}, 0, 0.5, rng);
  ASSERT_EQ(map.obstacles().size(), 1u);
  const Obstacle& o = map.obstacles().front();
  const auto& b = std::get<Cuboid>(o.shape);
  std::cout << "box centre " << b.center.transpose() << ", size " << b.size.transpose() << " mm\n";
  // Every point of the ball's surface the camera can see is inside, and its centre too.
  EXPECT_TRUE(holds(o, Vector3d(100, 0, 50)));
  for (int k = 0; k < 200; ++k) {
    Vector3d d = Vector3d::Random().normalized();
    const Vector3d p = Vector3d(100, 0, 50) + 60 * d;
    if ((cam.position - p).dot(d) > 0) EXPECT_TRUE(holds(o, p, 1e-9)) << p.transpose();
  }
  // Not much more: within two voxels of the ball's own bounding box on every side.
  EXPECT_LE(b.size.maxCoeff(), 120 + 4 * 20);
  EXPECT_LT(o.velocity.norm(), 30.0) << "a ball at rest";
}

TEST(ObstacleMap, AMovingBallIsTrackedAndLeavesNoGhost) {
  const DepthCamera cam = camera();
  Obstacle ball{"ball", Sphere{Vector3d(-200, 0, 50), 50}, Vector3d(40, 0, 0)};  // mm/s
  ObstacleMap map(params());
  std::mt19937_64 rng(5);
  (void)run(map, cam, {ball}, 0, 1.0, rng);
  ASSERT_EQ(map.obstacles().size(), 1u);
  const std::string track = map.obstacles().front().name;
  const double t = run(map, cam, {ball}, 1.0 + 1 / cam.rate, 6.0, rng);
  ASSERT_EQ(map.obstacles().size(), 1u) << "one ball, one obstacle";
  const Obstacle& o = map.obstacles().front();
  const Vector3d now = Vector3d(-200, 0, 50) + t * ball.velocity;
  std::cout << "at " << t << " s: box centre " << std::get<Cuboid>(o.shape).center.transpose() << " (ball at "
            << now.transpose() << "), velocity " << o.velocity.transpose() << " mm/s\n";
  EXPECT_TRUE(holds(o, now));
  EXPECT_NEAR(o.velocity.x(), 40.0, 8.0);
  EXPECT_LT(std::abs(o.velocity.y()) + std::abs(o.velocity.z()), 15.0);
  // Where the ball was 5 s ago (200 mm back, four radii): nothing.
  EXPECT_FALSE(holds(o, Vector3d(-200, 0, 50)));
  EXPECT_EQ(o.name, track) << "one track from 1 s on";
}

// A ball that an arm's link hides from the camera for 3 s (longer than `hold`) stays an obstacle: a voxel
// behind a nearer return is kept, and one on the ball's rim, whose centre's pixel sees past the ball's
// outline, is not taken as seen through.
TEST(ObstacleMap, ABallHiddenBehindALinkIsKept) {
  const DepthCamera cam = camera();
  const Vector3d c(100, 0, 50);
  const Obstacle ball{"ball", Sphere{c, 60}};
  ObstacleMap map(params());
  std::mt19937_64 rng(4);
  double t = run(map, cam, {ball}, 0, 0.5, rng);
  // A link 30% of the way from the ball to the camera, wide enough to hide it whole.
  const Vector3d at = c + 0.3 * (cam.position - c);
  const Capsule link{at - Vector3d(300, 0, 0), at + Vector3d(300, 0, 0), 80};
  const DepthFrame seen = capture(cam, {ball}, t, rng, {link});
  for (Eigen::Index i = 0; i < seen.points.rows(); ++i)
    ASSERT_GT((seen.points.row(i).transpose() - c).norm(), 70.0) << "the link must hide the ball whole";
  map.set_self({link});  // the link's own returns are not obstacles
  const size_t before = map.occupied();
  t = run(map, cam, {ball}, t + 1 / cam.rate, t + 3.5, rng, {link});
  bool held = false;
  for (const Obstacle& o : map.obstacles()) held = held || holds(o, c);
  EXPECT_TRUE(held) << "the ball, hidden since 0.5 s, at " << t << " s";
  EXPECT_EQ(map.occupied(), before) << "every voxel of the ball kept while hidden";
}

TEST(ObstacleMap, StrayReturnsAndTheRobotsOwnLinksAreNotObstacles) {
  const DepthCamera cam = camera();
  std::mt19937_64 rng(9);
  // Stray returns: a few hundred single points scattered over the workspace, new ones each frame.
  ObstacleMap strays(params());
  for (int f = 0; f < 15; ++f) {
    DepthFrame frame;
    frame.time = f / cam.rate;
    frame.depth = Eigen::MatrixXd::Constant(cam.height, cam.width, NAN);
    frame.points.resize(300, 3);
    for (int i = 0; i < 300; ++i) frame.points.row(i) = 400 * Vector3d::Random().transpose();
    (void)strays.update(frame, cam);
  }
  EXPECT_TRUE(strays.obstacles().empty()) << strays.obstacles().size() << " obstacles from stray returns";
  // A link in view (a capsule): an obstacle unless the map knows it as the robot's own.
  const Capsule link{Vector3d(-150, 0, 100), Vector3d(150, 0, 250), 60};
  ObstacleMap blind(params()), self(params());
  self.set_self({link});
  (void)run(blind, cam, {}, 0, 0.3, rng, {link});
  (void)run(self, cam, {}, 0, 0.3, rng, {link});
  EXPECT_EQ(blind.obstacles().size(), 1u);
  EXPECT_TRUE(self.obstacles().empty());
}

TEST(ObstacleMap, BadParametersAreRefused) {
  ObstacleMapParams p;
  EXPECT_THROW(ObstacleMap{p}, InvalidArgument);  // no voxel edge
  p.voxel = 10;
  p.velocity_window = 0;
  try {
    ObstacleMap m(p);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_window"), std::string::npos) << e.what();
  }
}
