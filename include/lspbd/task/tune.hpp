#pragma once
// `lspbd tune`'s rule: search sigma x C on a task for the best success rate, then convergence, then
// closeness to the demonstrations (the closed-form leave-one-demonstration-out error), over seeded draws.
#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "lspbd/task/task.hpp"

namespace lspbd {

struct TuneOptions {
  std::vector<double> sigmas{100, 150, 210, 300, 450, 700, 1166};
  std::vector<double> Cs{0.2, 1, 4, 16, 50, 200};
  int draws = 1;    //!< demonstration draws per grid point (1: the task's file)
  int threads = 0;  //!< 0 = every core
  //! Avoid the task's obstacles (DS modulation, the boundary). Off by default: tune scores sigma and C as the
  //! paper's comparisons run, on the model's own motion, whatever reproduction.avoid_obstacles says.
  bool avoid = false;
  std::function<void(int done, int total)> progress;  //!< called from worker threads, serialised
};

//! One grid point: medians over the draws that trained.
struct TuneCell {
  double sigma = 0, C = 0;
  bool trained = false;      //!< at least one draw trained
  double convergence = 0;    //!< median convergence rate (0 when none trained)
  double success = 0;        //!< median success rate
  double lodo_rms = -1;      //!< median leave-one-demonstration-out RMS; -1 when none trained
};

struct TuneResult {
  std::string task;        //!< the task's name
  ModelType model_type{};  //!< the task's model type, whose sigma and C were searched
  int draws = 1;
  bool avoid = false;  //!< the reproductions avoided the obstacles (DS modulation)
  std::vector<double> sigmas, Cs;
  std::vector<TuneCell> cells;  //!< sigma-major: cells[i * Cs.size() + k] is (sigmas[i], Cs[k])
  size_t best = 0;              //!< the cell with the best success, then convergence, then smallest lodo_rms
};

//! Runs the task's reproductions for every sigma x C (the task's model otherwise). Throws NumericalError
//! when no grid point could be trained; deterministic whatever the thread count.
[[nodiscard]] TuneResult run_tune(const Task& task, const TuneOptions& options);

//! tune.json (format lspbd-tune, version 1).
[[nodiscard]] nlohmann::json tune_json(const TuneResult& r);
//! tune.md: the success (convergence) [lodo RMS] table and the best point.
[[nodiscard]] std::string tune_markdown(const TuneResult& r);
//! Writes tune.json and tune.md into `out` (created if missing).
void write_tune(const TuneResult& r, const std::filesystem::path& out);

}  // namespace lspbd
