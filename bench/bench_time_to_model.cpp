// Time to a model (issue 19): sigma and C by leave-one-demonstration-out over the default grid plus the
// fit, as `lspbd train` runs a kind with automatic settings, for ds1, stable-ds1 and stable-ds2 at 1,000,
// 2,000 and 7,000 training pairs of noisy 3-D reaches (bench_data.hpp). Then the selection alone on the
// ds1 pairs: the full grid (GridStrategy::Grid) against the refined search (Refine, the default) with its
// descents exact or on a subsample (descent_samples).
#include <benchmark/benchmark.h>

#include <string>

#include "bench_data.hpp"
#include "lspbd/io/kinesthetic.hpp"
#include "lspbd/learn/model_selection.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/preprocess/repair.hpp"
#include "lspbd/task/training.hpp"

namespace {

const char* const kKinds[] = {"ds1", "stable-ds1", "stable-ds2"};

// 5 demos of pairs / 5 + 1 samples: `pairs` first-order training pairs.
lspbd::Demonstrations reaches(benchmark::State& state) {
  return lspbd::bench::noisy_reaches(static_cast<int>(state.range(1)) / 5 + 1);
}

double chosen(const lspbd::LearnReport& r, const std::string& key) {
  for (const auto& [k, v] : r.chosen)
    if (k == key) return v;
  return 0;
}

void BM_TimeToModel(benchmark::State& state) {
  const lspbd::Demonstrations demos = reaches(state);
  lspbd::LearnSettings s;  // as lspbd train sets them without --sigma/--C (src/task/training.cpp)
  s.sigma_factors = lspbd::default_sigma_factors();
  s.Cs = lspbd::default_Cs();
  s.convergence_rate_factor = 1.0;
  lspbd::LearnReport report;
  for (auto _ : state) {
    auto model = lspbd::learn_model(kKinds[state.range(0)], demos, s, &report);
    benchmark::DoNotOptimize(model.get());
  }
  state.SetLabel(kKinds[state.range(0)]);
  state.counters["sigma"] = chosen(report, "sigma");
  state.counters["C"] = chosen(report, "C");
  state.counters["lodo_rms"] = chosen(report, "lodo_rms");
}
BENCHMARK(BM_TimeToModel)
    ->ArgNames({"kind", "pairs"})
    ->ArgsProduct({{0, 1, 2}, {1000, 2000}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();
BENCHMARK(BM_TimeToModel)
    ->ArgNames({"kind", "pairs"})
    ->ArgsProduct({{0, 1, 2}, {7000}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// `lspbd train` as a user runs it (train_from_recording, every default: preprocessing, the training-rate rule,
// stable-ds1, sigma and C by leave-one-demonstration-out then by held-out fidelity, the check) on 15 recorded
// demonstrations of 600 samples each (100 Hz, a reach over two via points in mm, noise, re-aims at the target).
void BM_TrainFromRecording(benchmark::State& state) {
  lspbd::KinestheticGenerator g;
  g.rate = 100;
  g.ramp = 1.0;
  g.hold = 0.4;
  g.noise = 0.2;
  g.tremble = {6.0, 3.0};
  g.tremble_duration = 0.5;
  for (int k = 0; k < 15; ++k) {
    const double d = 6.0 * (k - 7);
    g.paths.push_back({Eigen::Vector3d(480, -140 + d, 40), Eigen::Vector3d(400, -60 + d, 250),
                       Eigen::Vector3d(160, 30, 260), Eigen::Vector3d(0, 0, 150), Eigen::Vector3d(0, 0, 0)});
  }
  g.speed = 260;  // 600 samples a demonstration: about 1.2 m of path in 4.2 s of motion, ramps and re-aims
  const lspbd::Demonstrations demos = lspbd::generate_demonstrations(g, 3, {"x", "y", "z"});
  double samples = 0;
  for (const auto& d : demos.demos) samples += static_cast<double>(d.samples());
  lspbd::TrainingResult r;
  for (auto _ : state) {
    r = lspbd::train_from_recording(demos);
    benchmark::DoNotOptimize(r.model.get());
  }
  state.counters["samples_per_demo"] = samples / static_cast<double>(demos.demos.size());
  state.counters["fidelity_ratio"] = r.fidelity ? r.fidelity->ratio() : 0.0;
  state.counters["check_failed"] = r.check ? r.check->failed() : 0;
  for (const auto& [step, seconds] : r.seconds) state.counters["s_" + step] = seconds;
}
BENCHMARK(BM_TrainFromRecording)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->UseRealTime();

// The recording repair alone (repair_recording, defaults) on 15 demonstrations of about 600 samples, each with
// timestamp jitter, tremor and one 3-15 sample dropout of a drawn kind: what preprocessing adds to `train`.
void BM_RepairRecording(benchmark::State& state) {
  lspbd::KinestheticGenerator g;
  g.rate = 100;
  g.speed = 260;
  g.ramp = 1.0;
  g.tremor = 0.3;
  g.timestamp_jitter = 0.0015;
  g.dropouts = 1;
  for (int k = 0; k < 15; ++k)
    g.paths.push_back({Eigen::Vector3d(480, -140 + 6.0 * k, 40), Eigen::Vector3d(400, -60, 250),
                       Eigen::Vector3d(160, 30, 260), Eigen::Vector3d(0, 0, 0)});
  const lspbd::Demonstrations demos = lspbd::generate_demonstrations(g, 3, {"x", "y", "z"});
  for (auto _ : state)
    for (const auto& d : demos.demos) benchmark::DoNotOptimize(lspbd::repair_recording(d));
}
BENCHMARK(BM_RepairRecording)->Unit(benchmark::kMillisecond);

// The search alone on the ds1 pairs (with bias), range(0): 0 = Grid, 1 = Refine with exact descents
// (descent_samples 0), 2 = Refine as by default (descents on at most 1,000 samples), 3 = Refine with
// descents on at most 500. exact_lodo_rms: the chosen point's error on all samples (not timed).
void BM_Selection(benchmark::State& state) {
  const lspbd::Demonstrations demos = reaches(state);
  const Eigen::VectorXd goal = demos.mean_final_position();
  const lspbd::TrainingPairs p = lspbd::training_pairs(demos, lspbd::ModelType::FirstOrderDs, goal, 1);
  lspbd::GridSearchOptions o;
  const double extent = lspbd::summarise_demos(demos, goal, 1).extent;
  for (double f : lspbd::default_sigma_factors()) o.sigmas.push_back(f * extent);
  o.Cs = lspbd::default_Cs();
  const auto mode = state.range(0);
  o.search = mode ? lspbd::GridStrategy::Refine : lspbd::GridStrategy::Grid;
  if (mode == 1) o.descent_samples = 0;
  if (mode == 3) o.descent_samples = 500;
  lspbd::GridSearchResult r;
  for (auto _ : state) {
    r = lspbd::select_by_block_cv(p.X, p.Y, p.block, o);
    benchmark::DoNotOptimize(r.best_score);
  }
  const char* const labels[] = {"grid", "refine exact", "refine", "refine 500"};
  state.SetLabel(labels[mode]);
  state.counters["scored_points"] = static_cast<double>(r.points.size());
  state.counters["descent_stride"] = r.descent_stride;
  state.counters["sigma"] = r.best.sigma;
  state.counters["C"] = r.best.C;
  state.counters["lodo_rms"] = r.best_score;
  state.counters["exact_lodo_rms"] =
      r.descent_stride == 1 ? r.best_score : lspbd::rms(lspbd::block_residuals(p.X, p.Y, p.block, r.best));
}
BENCHMARK(BM_Selection)
    ->ArgNames({"mode", "pairs"})
    ->ArgsProduct({{0, 1, 2, 3}, {1000, 2000}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
