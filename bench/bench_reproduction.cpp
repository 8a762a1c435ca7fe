// One reproduction step (model query + integration + velocity field check) at N = 2000 training pairs,
// per formalism, with p50/p99 from per-call timing.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "bench_data.hpp"
#include "call_times.hpp"
#include "lspbd/gmr.hpp"
#include "lspbd/reproduction.hpp"
#include "lspbd/stable_ds.hpp"

namespace {
using namespace lspbd;

// 4 demos of 500 samples at 100 Hz along smooth 3-D curves ending at rest near the origin: ds1 and ds2
// then have about 2000 training pairs.
Demonstrations bench_demos() {
  Demonstrations d;
  d.names = {"x", "y", "z"};
  for (int c = 0; c < 4; ++c) {
    Demonstration demo;
    demo.id = c;
    demo.t = Eigen::VectorXd::LinSpaced(502, 0.0, 5.01);
    demo.x.resize(502, 3);
    for (int i = 0; i < 502; ++i) {
      const double s = 1.0 - demo.t(i) / 5.01, a = 300.0 + 40.0 * c;
      demo.x.row(i) << a * s * std::cos(2.0 * s + 0.7 * c), a * s * std::sin(2.0 * s + 0.7 * c), 200.0 * s * s;
    }
    d.demos.push_back(demo);
  }
  return d;
}

void BM_Step(benchmark::State& state) {
  const auto type = static_cast<ModelType>(state.range(0));
  const Demonstrations demos = bench_demos();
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

// One query of the benchmark's other learners at about 2000 training pairs: the stabilised DS (attractor
// + residual LS-SVM, and + the CLF correction) and GMR, with p50/p99.
void BM_QueryLearner(benchmark::State& state) {
  const Demonstrations demos = bench_demos();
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

}  // namespace

BENCHMARK_MAIN();
