// Perception of one 160 x 120 depth frame (issue 30's <= 5 ms): the obstacle map's update (self filter, voxels,
// clearing, clusters, tracks) on frames of a workspace scene, and the simulated camera's ray casting beside it.
#include <benchmark/benchmark.h>

#include <atomic>
#include <random>
#include <thread>

#include "bench_data.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/perception/map_thread.hpp"
#include "lspbd/perception/obstacle_map.hpp"
#include "lspbd/reproduce/generator.hpp"

using namespace lspbd;
using namespace lspbd::perception;
using Eigen::Vector3d;

namespace {
// A table under the workspace (outside the map's region), the paper's two obstacles (a cylinder and a box) and a ball
// crossing at 40 mm/s, in mm, seen from 1.3 m at 30 Hz with 2 mm noise and 2% dropouts; an arm link in view (filtered
// as self).
struct Scene {
  DepthCamera camera;
  std::vector<Obstacle> obstacles;
  std::vector<Capsule> self{{Vector3d(-300, -400, -200), Vector3d(-100, -300, 100), 60}};
  Scene() {
    camera.position = Vector3d(0, -1300, 700);
    camera.look_at = Vector3d(0, 0, -100);
    camera.noise = 2;
    camera.dropout = 0.02;
    camera.max_range = 4000;
    obstacles.push_back({"table", Cuboid{Vector3d(0, 0, -420), Vector3d(1600, 1600, 40), Eigen::Matrix3d::Identity()}});
    obstacles.push_back({"cylinder", Cylinder{Vector3d(-200, 0, -250), Vector3d::UnitZ(), 80, 300}});
    obstacles.push_back(
        {"box", Cuboid{Vector3d(250, 100, -300), Vector3d(150, 150, 200), Eigen::Matrix3d::Identity()}});
    obstacles.push_back({"ball", Sphere{Vector3d(-400, -200, -100), 50}, Vector3d(40, 0, 0)});
  }
};
}  // namespace

static void BM_ObstacleMapUpdate(benchmark::State& state) {
  const Scene s;
  std::mt19937_64 rng(1);
  std::vector<DepthFrame> frames;
  for (int f = 0; f < 60; ++f) frames.push_back(capture(s.camera, s.obstacles, f / s.camera.rate, rng, s.self));
  ObstacleMapParams p;
  p.voxel = 20;
  p.region.min = Vector3d(-800, -800, -390);  // the workspace above the table
  p.region.max = Vector3d(800, 800, 600);
  ObstacleMap map(p);
  map.set_self(s.self);
  size_t k = 0;
  double t0 = 0;
  for (auto _ : state) {
    DepthFrame& f = frames[k % frames.size()];
    f.time = t0 + static_cast<double>(k) / s.camera.rate;  // time runs on when the frames repeat
    benchmark::DoNotOptimize(map.update(f, s.camera));
    ++k;
  }
  state.counters["returns"] = static_cast<double>(frames.front().points.rows());
  state.counters["voxels"] = static_cast<double>(map.occupied());
  state.counters["obstacles"] = static_cast<double>(map.obstacles().size());
}
BENCHMARK(BM_ObstacleMapUpdate)->Unit(benchmark::kMillisecond);

static void BM_DepthCapture(benchmark::State& state) {
  const Scene s;
  std::mt19937_64 rng(1);
  double t = 0;
  for (auto _ : state) benchmark::DoNotOptimize(capture(s.camera, s.obstacles, t += 1 / 30.0, rng, s.self));
}
BENCHMARK(BM_DepthCapture)->Unit(benchmark::kMillisecond);

// The 1 kHz control cycle (take the newest boxes, move them on, a second-order DS step with the modulation
// of them) with the map idle (0) and with another thread handing it frames as fast as they are cast and the
// map updating beside the cycle (1): the update must not slow the cycle (2 cores: the cycle, the map and the
// camera's casting share them).
static void BM_ControlCycleBesideTheMap(benchmark::State& state) {
  const Scene s;
  static const auto model = train(bench::bench_demos(), {ModelType::SecondOrderDs, {300.0, 16.0}, std::nullopt, 4});
  ReproductionOptions o;
  o.dt = 0.001;
  o.velocity_field.radius = 10.0;
  o.modulation.enabled = true;
  o.modulation.margin = 60;
  MotionGenerator gen(*model, o);
  const Eigen::VectorXd start = Vector3d(340, 0, 200);
  gen.reset(start);
  ObstacleMapParams p;
  p.voxel = 20;
  p.region.min = Vector3d(-800, -800, -390);
  p.region.max = Vector3d(800, 800, 600);
  ObstacleMapThread map(p, s.camera);
  std::mt19937_64 rng(1);
  for (int f = 0; f < 10; ++f) map.wait(map.submit(capture(s.camera, s.obstacles, f / 30.0, rng, s.self), s.self));
  std::atomic<bool> running{state.range(0) == 1};
  std::thread camera([&] {
    std::mt19937_64 r(2);
    for (int f = 10; running; ++f) (void)map.submit(capture(s.camera, s.obstacles, f / 30.0, r, s.self), s.self);
  });
  Perceived seen = map.make_target();
  GeneratorInput in;
  in.obstacles.reserve(64);
  GeneratorOutput out = gen.make_output();
  long takes = 0, i = 0;
  for (auto _ : state) {
    takes += map.take(seen);
    in.obstacles.clear();
    extrapolate(seen, seen.time + 0.001 * static_cast<double>(i++ % 33), in.obstacles);
    if (gen.step(in, out) != Status::Running) gen.reset(start);
    benchmark::DoNotOptimize(out.position.data());
  }
  running = false;
  camera.join();
  state.counters["takes"] = static_cast<double>(takes);
  state.counters["map_updates"] = static_cast<double>(map.stats().updated);
  state.counters["obstacles"] = static_cast<double>(seen.obstacles.size());
}
BENCHMARK(BM_ControlCycleBesideTheMap)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
