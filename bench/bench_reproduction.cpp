// One reproduction step (model query + integration + velocity field check) at N = 2000 training pairs,
// per formalism and for the stable registry kinds, and their bare queries, with p50/p99 from per-call timing.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_data.hpp"
#include "call_times.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/evaluate/metrics.hpp"
#include "lspbd/motion/gmr.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/motion/stable_ds.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/task/experiment.hpp"

namespace {
using namespace lspbd;

void BM_Step(benchmark::State& state) {
  const auto type = static_cast<ModelType>(state.range(0));
  const Demonstrations demos = lspbd::bench::bench_demos();
  const auto model = train(demos, {type, {300.0, 16.0}, std::nullopt, 1});
  ReproductionOptions o;
  if (type != ModelType::PositionRecursion) o.dt = 0.001;  // a 1 kHz loop; the recursion steps at its own period
  o.velocity_field.radius = 10.0;
  MotionGenerator gen(*model, o);
  const Eigen::VectorXd start = demos.demos[0].x.row(0).transpose();
  gen.reset(start);
  lspbd::bench::CallTimes times;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = gen.step();
    const auto t1 = std::chrono::steady_clock::now();
    if (s != Status::Running) gen.reset(start);
    times.add(t0, t1);
  }
  times.report(state);
  state.counters["N"] = static_cast<double>(model->regressor().size());
  state.SetLabel(to_string(type));
}
BENCHMARK(BM_Step)
    ->Arg(static_cast<int>(ModelType::PositionRecursion))
    ->Arg(static_cast<int>(ModelType::FirstOrderDs))
    ->Arg(static_cast<int>(ModelType::SecondOrderDs))
    ->Unit(benchmark::kMicrosecond);

// One first-order DS step (N = 2000, 1 kHz) avoiding range(0) obstacles by modulation (0: modulation off,
// the plain ds1 step; 1: a sphere on the path; 3: two overlapping spheres and a box), with p50/p99.
void BM_StepAvoiding(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  const Demonstrations demos = lspbd::bench::bench_demos();
  const auto model = train(demos, {ModelType::FirstOrderDs, {300.0, 16.0}, std::nullopt, 1});
  ReproductionOptions o;
  o.dt = 0.001;
  o.velocity_field.radius = 10.0;
  o.modulation.enabled = count > 0;
  o.modulation.margin = 10.0;
  const Eigen::Vector3d mid = demos.demos[0].x.row(250).transpose();
  if (count >= 1) o.obstacles.push_back({"ball", Sphere{mid, 20.0}});
  if (count >= 3) {
    o.obstacles.push_back({"touching", Sphere{mid + Eigen::Vector3d(0, 0, 40), 20.0}});
    o.obstacles.push_back({"box", Cuboid{mid + Eigen::Vector3d(-100, 50, 0), Eigen::Vector3d(30, 30, 30)}});
  }
  MotionGenerator gen(*model, o);
  const Eigen::VectorXd start = demos.demos[0].x.row(0).transpose();
  gen.reset(start);
  lspbd::bench::CallTimes times;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = gen.step();
    const auto t1 = std::chrono::steady_clock::now();
    if (s != Status::Running) gen.reset(start);
    times.add(t0, t1);
  }
  times.report(state);
  state.counters["obstacles"] = count;
}
BENCHMARK(BM_StepAvoiding)->Arg(0)->Arg(1)->Arg(3)->Unit(benchmark::kMicrosecond);

// One query of the benchmark's other learners at about 2000 training pairs: the stabilised DS (attractor
// + residual LS-SVM, and + the CLF correction) and GMR, with p50/p99.
void BM_QueryLearner(benchmark::State& state) {
  const Demonstrations demos = lspbd::bench::bench_demos();
  std::unique_ptr<MotionModel> model;
  const char* label = "";
  if (state.range(0) < 2) {
    StableDsOptions o;
    o.lssvm = LssvmParams{300.0, 16.0, false};
    o.clf = state.range(0) == 1;
    model = train_stable_ds(demos, o);
    label = o.clf ? "lssvm-clf" : "lssvm-prior";
  } else {
    GmrTrainOptions o;
    o.min_components = o.max_components = 8;
    model = train_gmr(demos, o);
    label = "gmr K=8";
  }
  Eigen::VectorXd x = demos.demos[1].x.row(100).transpose(), out(3);
  lspbd::bench::CallTimes times;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    model->evaluate(x, out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.data());
    x(0) += 1e-9;  // a new query each time
    times.add(t0, t1);
  }
  times.report(state);
  state.SetLabel(label);
}
BENCHMARK(BM_QueryLearner)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// The registry kinds of issue 16's speed goal (the stable models within 2x of today's ds1 step), learnt once
// per process through learn_model with sigma = 300, C = 16 fixed (no selection) on the ~2000-pair data.
const char* const kKinds[] = {"ds1", "stable-ds1", "stable-ds2"};

const MotionModel& kind_model(int index) {
  static std::map<int, std::unique_ptr<MotionModel>> models;  // Google Benchmark reruns the body; train once
  auto& m = models[index];
  if (!m) {
    LearnSettings s;
    s.sigma = 300.0;
    s.C = 16.0;
    m = learn_model(kKinds[index], lspbd::bench::bench_demos(), s);
  }
  return *m;
}

// One MotionGenerator step of a registry kind at 1 kHz with a velocity field of radius 10, as BM_Step.
void BM_KindStep(benchmark::State& state) {
  const int index = static_cast<int>(state.range(0));
  const MotionModel& model = kind_model(index);
  const Demonstrations demos = lspbd::bench::bench_demos();
  ReproductionOptions o;
  o.dt = 0.001;
  o.velocity_field.radius = 10.0;
  MotionGenerator gen(model, o);
  const Eigen::VectorXd start = demos.demos[0].x.row(0).transpose();
  gen.reset(start);
  lspbd::bench::CallTimes times;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = gen.step();
    const auto t1 = std::chrono::steady_clock::now();
    if (s != Status::Running) gen.reset(start);
    times.add(t0, t1);
  }
  times.report(state);
  state.SetLabel(kKinds[index]);
}
BENCHMARK(BM_KindStep)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// The bare query of the same kinds (evaluate towards the trained goal) at a demonstration sample; the
// second-order kind's state is [x, xdot] with the demonstration's velocity there.
void BM_KindQuery(benchmark::State& state) {
  const int index = static_cast<int>(state.range(0));
  const MotionModel& model = kind_model(index);
  const Demonstrations demos = lspbd::bench::bench_demos();
  const Demonstration& d = demos.demos[1];
  const Eigen::Index n = model.dim();
  Eigen::VectorXd s(model.state_dim()), out(model.output_dim());
  s.head(n) = d.x.row(100).transpose();
  if (model.state_dim() > n) s.tail(n) = (d.x.row(101) - d.x.row(99)).transpose() / (d.t(101) - d.t(99));
  lspbd::bench::CallTimes times;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    model.evaluate(s, out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.data());
    s(0) += 1e-9;  // a new query each time
    times.add(t0, t1);
  }
  times.report(state);
  state.SetLabel(kKinds[index]);
}
BENCHMARK(BM_KindQuery)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// The paper's sweep: one of its configurations (range(1): 0 = the position recursion, 1 = the second-order
// DS; sigma = 300, C = 16, the task's training rate) reproduced and evaluated from the task's 50 starts, on
// range(0) threads; reproductions per second.
void BM_Sweep(benchmark::State& state) {
  const Task task = load_task(LSPBD_EXAMPLES_DIR "/paper_task.yaml");
  const std::vector<ExperimentConfig> configs = paper_configs(task);
  const ExperimentConfig& c = configs.at(static_cast<size_t>(state.range(1)));
  ExperimentOptions eo;
  eo.draws = 1;
  eo.threads = 1;
  const ExperimentResult demos = run_experiment(task, {c}, eo);  // the draw-0 demonstrations as the sweep sees them
  const auto model = train(demos.demos.front(), c.model);
  const TaskSpace space = task_space(task);
  const int threads = static_cast<int>(state.range(0));
  std::vector<TrajectoryMetrics> metrics(task.starts.size());
  size_t runs = 0, steps = 0;
  for (auto _ : state) {
    std::vector<size_t> n(task.starts.size());
    parallel_for(static_cast<int>(task.starts.size()), threads, [&](int i) {
      const Reproduction rep = reproduce(*model, task.starts[static_cast<size_t>(i)], c.reproduction);
      metrics[static_cast<size_t>(i)] = evaluate(rep, space);
      n[static_cast<size_t>(i)] = static_cast<size_t>(rep.steps);
    });
    runs += task.starts.size();
    for (size_t k : n) steps += k;
  }
  state.counters["reproductions_per_s"] = benchmark::Counter(static_cast<double>(runs), benchmark::Counter::kIsRate);
  state.counters["steps_per_run"] = static_cast<double>(steps) / static_cast<double>(std::max<size_t>(runs, 1));
  state.counters["N"] = static_cast<double>(model->regressor().size());
  state.SetLabel(c.name);
}
BENCHMARK(BM_Sweep)
    ->ArgNames({"threads", "config"})
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
