// LS-SVM fit time, single-query latency (p50/p99 from per-call timing) and batch prediction.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "bench_data.hpp"
#include "call_times.hpp"
#include "lspbd/lssvm.hpp"

namespace {
using lspbd::Lssvm;
using lspbd::LssvmParams;

constexpr LssvmParams kParams{300.0, 16.0};  // the paper's DS setting (sigma = 300 mm, C = 16)

void BM_Fit(benchmark::State& state) {
  const auto data = lspbd::bench::smooth_curves(state.range(0));
  for (auto _ : state) {
    Lssvm m = Lssvm::fit(data.X, data.Y, kParams);
    benchmark::DoNotOptimize(m);
  }
  state.counters["N"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_Fit)->Arg(500)->Arg(1000)->Arg(2000)->Arg(4000)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Per-call wall time of predict(x, out), reported as percentiles (Google Benchmark gives means only).
void BM_Query(benchmark::State& state) {
  const auto data = lspbd::bench::smooth_curves(state.range(0));
  const Lssvm m = Lssvm::fit(data.X, data.Y, kParams);
  Eigen::VectorXd out(6);
  lspbd::bench::CallTimes times;
  Eigen::Index i = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& x = data.X.row(i % data.X.rows()).transpose();
    const auto t0 = std::chrono::steady_clock::now();
    m.predict(x, out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.data());
    times.add(t0, t1);
    ++i;
  }
  times.report(state);
  state.counters["N"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_Query)->Arg(500)->Arg(2000)->Arg(8000)->Unit(benchmark::kMicrosecond);

// Fixed-size LS-SVM past the O(N^3) wall: N pairs, m = 500 landmarks (issue target: 100,000 pairs <= 5 s).
void BM_FitNystrom(benchmark::State& state) {
  const auto data = lspbd::bench::smooth_curves(state.range(0), 10);
  for (auto _ : state) {
    Lssvm m = Lssvm::fit_nystrom(data.X, data.Y, kParams, {500, 1});
    benchmark::DoNotOptimize(m);
  }
  state.counters["N"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_FitNystrom)->Arg(4000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_BatchPredict(benchmark::State& state) {
  const auto data = lspbd::bench::smooth_curves(state.range(0));
  const Lssvm m = Lssvm::fit(data.X, data.Y, kParams);
  const auto queries = lspbd::bench::smooth_curves(1000, 3);
  for (auto _ : state) {
    Eigen::MatrixXd P = m.predict(queries.X);
    benchmark::DoNotOptimize(P.data());
  }
  state.SetItemsProcessed(state.iterations() * queries.X.rows());
  state.counters["N"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_BatchPredict)->Arg(2000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
