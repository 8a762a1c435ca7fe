// The obstacle map on its own thread: the same obstacles as the map updated in line (a second method), a
// newer frame replacing one the map has not reached, and a 1 kHz generator cycle that takes the newest
// obstacles and allocates nothing while the map's thread updates beside it.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>

#include "lspbd/perception/map_thread.hpp"
#include "lspbd/reproduce/generator.hpp"
#include "support/alloc_counter.hpp"
#include "support/perception_scene.hpp"
#include "support/test_models.hpp"

using namespace lspbd;
using namespace lspbd::perception;
using Eigen::Vector3d;

namespace {
DepthCamera camera() { return test::workspace_camera(); }
ObstacleMapParams params() { return test::workspace_map(); }

// A ball crossing the view at 40 mm/s.
Obstacle ball() {
  Obstacle b{"ball", Sphere{Vector3d(-100, 0, 50), 60}};
  b.velocity = Vector3d(40, 0, 0);
  return b;
}

bool same(const Obstacle& a, const Obstacle& b) {
  const auto& x = std::get<Cuboid>(a.shape);
  const auto& y = std::get<Cuboid>(b.shape);
  return a.name == b.name && x.center == y.center && x.size == y.size && a.velocity == b.velocity;
}
}  // namespace

TEST(ObstacleMapThread, GivesTheObstaclesOfTheMapUpdatedInLine) {
  const DepthCamera cam = camera();
  ObstacleMap inline_map(params());
  ObstacleMapThread threaded(params(), cam);
  std::mt19937_64 rng(5);
  Perceived got;
  for (int k = 0; k < 30; ++k) {
    const DepthFrame f = capture(cam, {ball()}, k / cam.rate, rng);
    (void)inline_map.update(f, cam);
    threaded.wait(threaded.submit(f, {}));
    ASSERT_TRUE(threaded.take(got));
    EXPECT_EQ(got.frame, k);
    EXPECT_DOUBLE_EQ(got.time, f.time);
    ASSERT_EQ(got.obstacles.size(), inline_map.obstacles().size()) << "frame " << k;
    for (size_t i = 0; i < got.obstacles.size(); ++i) EXPECT_TRUE(same(got.obstacles[i], inline_map.obstacles()[i]));
    EXPECT_FALSE(threaded.take(got)) << "nothing newer until the next frame";
  }
  EXPECT_EQ(threaded.voxel_centres().rows(), inline_map.voxel_centres().rows());
  const MapThreadStats s = threaded.stats();
  EXPECT_EQ(s.submitted, 30);
  EXPECT_EQ(s.updated, 30);
  EXPECT_EQ(s.dropped, 0);
  EXPECT_GT(s.update_seconds_max, 0.0);
}

TEST(ObstacleMapThread, ANewerFrameReplacesOneTheMapHasNotReached) {
  const DepthCamera cam = camera();
  ObstacleMapThread threaded(params(), cam);
  std::mt19937_64 rng(6);
  std::vector<DepthFrame> frames;
  for (int k = 0; k < 40; ++k) frames.push_back(capture(cam, {ball()}, k / cam.rate, rng));
  long last = -1;
  for (const DepthFrame& f : frames) last = threaded.submit(f, {});  // faster than the map takes them in
  threaded.wait(last);
  const MapThreadStats s = threaded.stats();
  EXPECT_EQ(s.submitted, 40);
  EXPECT_EQ(s.updated + s.dropped, 40);
  Perceived got;
  ASSERT_TRUE(threaded.take(got));
  EXPECT_EQ(got.frame, last) << "the newest frame is never the one dropped";
}

TEST(ObstacleMapThread, TheControlCycleAllocatesNothingWhileTheMapUpdatesBesideIt) {
  if (!lspbd::test::alloc_counting_available()) GTEST_SKIP() << "malloc interposer off under sanitizers";
  const DepthCamera cam = camera();
  ObstacleMapThread threaded(params(), cam);
  // The camera's side: frames of the moving ball handed in as fast as they are cast.
  std::atomic<bool> running{true};
  std::atomic<long> frames{0};
  std::thread producer([&] {
    std::mt19937_64 rng(7);
    for (long k = 0; running; ++k) {
      (void)threaded.submit(capture(cam, {ball()}, k / cam.rate, rng), {});
      frames = k + 1;
    }
  });
  while (frames < 3) std::this_thread::yield();  // the thread has started (and allocated its own buffers)

  const test::LinearDs eq_model(-Eigen::Matrix3d::Identity(), Vector3d::Zero());
  ReproductionOptions o;
  o.dt = 0.001;
  o.t_max = 100;
  o.max_speed = 100;
  o.velocity_field.radius = 1.0;
  o.modulation.enabled = true;
  o.modulation.margin = 1.0;
  MotionGenerator gen(eq_model, o);
  gen.reset(Vector3d(300, 100, 200));
  GeneratorInput in;
  in.obstacles.reserve(64);
  GeneratorOutput out = gen.make_output();
  Perceived seen = threaded.make_target();  // reserved once, as make_output()
  long takes = 0;
  std::size_t count = 0;
  {
    lspbd::test::AllocCounter counter;
    for (int i = 0; i < 20000 || takes < 5; ++i) {
      takes += threaded.take(seen);
      in.obstacles.clear();
      extrapolate(seen, seen.time + 0.001 * (i % 33), in.obstacles);
      gen.step(in, out);
      if (i > 2000000) break;
    }
    count = counter.count();
  }
  running = false;
  producer.join();
  EXPECT_EQ(count, 0u);
  EXPECT_GE(takes, 5) << "the cycle took new obstacles while the map updated";
  EXPECT_GE(threaded.stats().updated, 5);
  ASSERT_FALSE(seen.obstacles.empty()) << "the ball is seen";
}
