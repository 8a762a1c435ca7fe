// LS-SVM fit time, single-query latency (p50/p99 from per-call timing) and batch prediction.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "bench_data.hpp"
#include "call_times.hpp"
#include "core/detail/vexp.hpp"
#include "lspbd/learn/lssvm.hpp"
#include "lspbd/learn/model_selection.hpp"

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

// The cost floor of one query (issue 8): N exponentials plus 2d + m multiply-adds per sample (d
// subtractions and d FMAs for the distance, m FMAs for the dot products), at this machine's throughput
// of the vectorised exp and of independent FMAs, measured in the same run (best of 50 repeats).
struct Floor {
  double exp_ns = 0;        // one exp, in a long independent stream
  double eigen_exp_ns = 0;  // the same through Eigen's array exp, for comparison
  double std_exp_ns = 0;    // and std::exp one at a time
  double fma_ns = 0;        // one double FMA lane at full throughput
};

Floor measure_floor() {
  using Clock = std::chrono::steady_clock;
  constexpr int kN = 2048;
  alignas(64) static double in[kN], out[kN];
  for (int i = 0; i < kN; ++i) in[i] = -20.0 * i / kN;
  auto best_ns = [](auto&& fn, int repeats) {
    double best = 1e300;
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = Clock::now();
      fn();
      best = std::min(best, std::chrono::duration<double, std::nano>(Clock::now() - t0).count());
    }
    return best;
  };
  Floor f;
  // ns per value of one exp-of-the-array pass, repeated 16 times per timing.
  auto per_value = [&](auto&& pass) {
    return best_ns(
               [&] {
                 for (int rep = 0; rep < 16; ++rep) {
                   pass();
                   benchmark::DoNotOptimize(out);
                   benchmark::ClobberMemory();
                 }
               },
               50) /
           (16.0 * kN);
  };
  f.exp_ns = per_value([&] {
    for (int i = 0; i < kN; i += 4) _mm256_store_pd(out + i, lspbd::detail::exp4(_mm256_load_pd(in + i)));
  });
  f.eigen_exp_ns = per_value([&] { Eigen::Map<Eigen::ArrayXd>(out, kN) = Eigen::Map<Eigen::ArrayXd>(in, kN).exp(); });
  f.std_exp_ns = per_value([&] {
    for (int i = 0; i < kN; ++i) out[i] = std::exp(in[i]);
  });
  // Ten independent accumulators hide the FMA latency; the loop is long enough for the clock to ramp up.
  constexpr int kIters = 100000, kAcc = 10;
  f.fma_ns = best_ns(
                 [&] {
                   __m256d acc[kAcc];
                   for (int a = 0; a < kAcc; ++a) acc[a] = _mm256_set1_pd(1.0 + a);
                   const __m256d mul = _mm256_set1_pd(0.9999999), add = _mm256_set1_pd(1e-9);
                   for (int it = 0; it < kIters; ++it)
                     for (int a = 0; a < kAcc; ++a) acc[a] = _mm256_fmadd_pd(acc[a], mul, add);
                   for (int a = 0; a < kAcc; ++a) benchmark::DoNotOptimize(acc[a]);
                 },
                 50) /
             (4.0 * kIters * kAcc);
  return f;
}

const Floor& machine_floor() {
  static const Floor f = measure_floor();
  return f;
}

void BM_ExpThroughput(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(machine_floor());
  state.counters["exp_ns"] = machine_floor().exp_ns;
  state.counters["eigen_exp_ns"] = machine_floor().eigen_exp_ns;
  state.counters["std_exp_ns"] = machine_floor().std_exp_ns;
  state.counters["fma_lane_ns"] = machine_floor().fma_ns;
}
BENCHMARK(BM_ExpThroughput)->Iterations(1);

// Per-call wall time of predict(x, out), reported as percentiles (Google Benchmark gives means only),
// and the ratio of the median to the cost floor above.
// Times predict(x, out) call by call over the rows of X (row i * stride), p50/p99 into the state's counters.
void time_queries(benchmark::State& state, const Lssvm& m, const Eigen::MatrixXd& X, Eigen::Index stride) {
  Eigen::VectorXd out(m.output_dim());
  lspbd::bench::CallTimes times;
  Eigen::Index i = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& x = X.row((i * stride) % X.rows()).transpose();
    const auto t0 = std::chrono::steady_clock::now();
    m.predict(x, out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.data());
    times.add(t0, t1);
    ++i;
  }
  times.report(state);
}

void BM_Query(benchmark::State& state) {
  const auto data = lspbd::bench::smooth_curves(state.range(0));
  time_queries(state, Lssvm::fit(data.X, data.Y, kParams), data.X, 1);
  const double n = static_cast<double>(state.range(0)), d = 6, mo = 6;
  const double floor_us = n * (machine_floor().exp_ns + (2 * d + mo) * machine_floor().fma_ns) / 1e3;
  state.counters["floor_us"] = floor_us;
  state.counters["p50/floor"] = state.counters["p50_us"] / floor_us;
  state.counters["N"] = n;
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

// One query of a fixed-size model: m = 500 landmarks (fitted on 100,000 pairs; the query only sees m).
void BM_QueryNystrom(benchmark::State& state) {
  const auto data = lspbd::bench::smooth_curves(100000, 10);
  const Lssvm m = Lssvm::fit_nystrom(data.X, data.Y, kParams, {500, 1});
  time_queries(state, m, data.X, 7919);  // a stride that visits the ten curves in turn
  state.counters["landmarks"] = static_cast<double>(m.size());
}
BENCHMARK(BM_QueryNystrom)->Unit(benchmark::kMicrosecond);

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

// Grid throughput of leave-one-block-out model selection: 5 sigmas x 9 Cs on the first 3 input and output
// columns (a first-order DS on positions), N pairs in four demonstrations (range(1) = 0) or one block per
// sample (leave-one-out, range(1) = 1), per point (range(2) = 0) or one eigendecomposition per sigma (1).
void BM_GridCv(benchmark::State& state) {
  const auto data = lspbd::bench::smooth_curves(state.range(0));
  const Eigen::MatrixXd X = data.X.leftCols(3), Y = data.Y.leftCols(3);
  std::vector<int> block(static_cast<size_t>(X.rows()));
  const Eigen::Index per = (X.rows() + 3) / 4;  // smooth_curves' four curves
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    block[static_cast<size_t>(i)] = state.range(1) ? static_cast<int>(i) : static_cast<int>(i / per);
  lspbd::GridSearchOptions o;
  o.sigmas = lspbd::geometric_grid(100.0, 1000.0, 5);
  o.Cs = lspbd::geometric_grid(1.0, 1e4, 9);
  o.max_extensions = 0;
  o.search = lspbd::GridStrategy::Grid;  // every point: the throughput of scoring them
  o.method = state.range(2) ? lspbd::GridCv::SharedEigen : lspbd::GridCv::PerPoint;
  size_t points = 0;
  for (auto _ : state) {
    const lspbd::GridSearchResult r = lspbd::select_by_block_cv(X, Y, block, o);
    points += r.points.size();
    benchmark::DoNotOptimize(r.best_score);
  }
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
  state.counters["N"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_GridCv)
    ->ArgNames({"N", "loo", "shared_eigen"})
    ->ArgsProduct({{1500}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
