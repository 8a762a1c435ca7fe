#pragma once
// The paper's comparisons (section 3.2) on a task: formalism, sigma, C and the velocity field, each
// repeated over K seeded demonstration draws, run on all cores with results independent of the thread count.
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/evaluate/metrics.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd {

//! A figure the paper reports for a configuration (fractions; unset = not reported).
struct PaperFigure {
  std::optional<double> con, suc;
};

//! One configuration of a comparison.
struct ExperimentConfig {
  std::string name;    //!< e.g. "ds2-sigma210"
  std::string about;   //!< what it varies, for the report
  TrainOptions model;  //!< the LS-SVM formalism and its sigma, C (when model_kind is empty)
  //! A registry kind (`lspbd models`) learned with `learn` instead of `model`'s LS-SVM; empty: `model`.
  std::string model_kind;
  LearnSettings learn;
  ReproductionOptions reproduction;
  PaperFigure paper;
  std::optional<double> training_rate;  //!< Hz; default the task's (demonstrations.training_rate)
  //! The name of an earlier configuration of the same model kind, learn settings and training rate whose
  //! model on each draw this one reuses (it differs in its reproduction only), or, for stable-ds2, a
  //! stable-ds1 one it builds around (stable_ds2_around): each is trained once per draw. Empty, or that
  //! configuration not in the run: its own training.
  std::string model_of;
};

//! The paper's configurations on `task`: formalisms, sigma in {210, 300, 1166} at C = 16, C in {0.2, 16, 50}
//! at sigma = 300, the velocity field off, a soft start, the per-axis field, and other training rates; all
//! unguarded (no obstacle avoidance, as the paper measures). Beside them the stable kinds (stable-ds1,
//! stable-ds2, their own sigma and C rules) avoiding the task's obstacles by modulation at the task's margin.
[[nodiscard]] std::vector<ExperimentConfig> paper_configs(const Task& task);

//! One configuration on one demonstration draw.
struct DrawResult {
  int draw = 0;  //!< 0 = the task's demonstration file, k > 0 = generated with seed base + k
  bool trained = false;
  std::string error;    //!< why training failed, if it did
  double lodo_rms = 0;  //!< leave-one-demonstration-out RMS error of the LS-SVM fit (0 for a model_kind config)
  AggregateMetrics aggregate;
  std::vector<TrajectoryMetrics> starts;
  std::vector<Reproduction> reproductions;  //!< kept for draw 0 (trajectory files, figures), every draw or none
  Eigen::VectorXd goal;                     //!< the model's goal: where the reproductions converge
};

struct ConfigResult {
  ExperimentConfig config;
  std::vector<DrawResult> draws;
};

//! How a paper trend fared over the draws.
struct TrendResult {
  std::string claim;
  int holds = 0, draws = 0;
};

struct ExperimentResult {
  std::vector<ConfigResult> configs;
  std::vector<TrendResult> trends;
  std::vector<Demonstrations> demos;     //!< each draw's demonstrations at the task's training rate
  std::vector<Demonstrations> recorded;  //!< each draw's demonstrations as recorded
};

struct ExperimentOptions {
  int draws = 10;                                     //!< K
  int threads = 0;                                    //!< 0 = every core
  std::function<void(int done, int total)> progress;  //!< called from worker threads, serialised
  bool keep_every_draw = false;                       //!< keep the reproductions of every draw, not only draw 0's
  bool keep_draw0 = true;  //!< keep draw 0's reproductions (false: the metrics alone, as tune needs)
};

//! Runs every configuration on every draw. Deterministic whatever the thread count.
[[nodiscard]] ExperimentResult run_experiment(const Task& task, const std::vector<ExperimentConfig>& configs,
                                              const ExperimentOptions& options);

//! The paper's trends, evaluated per draw on a result of paper_configs().
[[nodiscard]] std::vector<TrendResult> paper_trends(const std::vector<ConfigResult>& configs);

//! The judging space of a task (obstacles, boundary, tool radius, limits).
[[nodiscard]] TaskSpace task_space(const Task& task);

//! Results as JSON (every config, per draw, per start).
[[nodiscard]] nlohmann::json to_json(const ExperimentResult& r, const Task& task);
//! The summary table beside the paper's figures, and the trends, as Markdown.
[[nodiscard]] std::string summary_markdown(const ExperimentResult& r, const Task& task);

}  // namespace lspbd
