// `lspbd train`: learn a motion model of any registry kind (`lspbd models`) from demonstrations.
#include <iostream>
#include <memory>
#include <utility>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::cli {
namespace {

struct TrainArgs {
  std::string demos, columns, model_type, goal, out, approx;
  std::optional<double> sigma, C;
  int stride = 1;
  double training_rate = 0;
  bool cv = false;
};

void run_train(const TrainArgs& a) {
  DemoCsvOptions csv;
  if (!a.columns.empty()) csv.columns = split_names(a.columns);
  // Downsampled before differencing, as the task files' demonstrations.training_rate (0: as recorded).
  const Demonstrations demos = at_training_rate(read_demonstrations(a.demos, csv), a.training_rate);
  const ModelKind& kind = model_kind(a.model_type);
  LearnSettings opt;
  opt.sigma = a.sigma;
  opt.C = a.C;
  opt.stride = a.stride;
  opt.approx = parse_approx(a.approx);
  if (!a.goal.empty()) {
    const auto g = parse_numbers(a.goal, "--goal");
    opt.goal = Eigen::Map<const Eigen::VectorXd>(g.data(), static_cast<Eigen::Index>(g.size()));
  }
  // --cv's closed form is the exact LS-SVM's: refuse before training rather than after.
  if (a.cv && kind.learner != "lssvm")
    throw InvalidArgument("--cv is for the LS-SVM formalisms (position, ds1, ds2), not " + kind.name);
  LearnReport report;
  const auto model = kind.learn(demos, opt, &report);
  std::cerr << "train: " << kind.name << " model of " << model->dim() << " dimensions from " << demos.demos.size()
            << " demos";
  for (const auto& [key, value] : report.fit) {
    if (key == "training_pairs") std::cerr << ", " << static_cast<long>(value) << " training pairs";
    if (key == "rcond") std::cerr << "; rcond(K + I/C) = " << value;
  }
  std::cerr << "\n";
  if (!report.chosen.empty()) {  // what the kind's own rule chose
    std::cerr << "train: chose";
    const char* sep = " ";
    for (const auto& [key, value] : report.chosen) std::cerr << std::exchange(sep, ", ") << key << " = " << value;
    std::cerr << "\n";
  }
  if (a.cv) {
    // Leave-one-demonstration-out: the honest error for densely sampled demos (see docs/design.md).
    const TrainingPairs p = training_pairs(demos, kind.type, model->goal(), opt.stride);
    if (demos.demos.size() < 2) throw InvalidArgument("--cv needs at least 2 demonstrations");
    std::cerr << "train: leave-one-demonstration-out RMS error = "
              << rms(block_residuals(p.X, p.Y, p.block, LssvmParams{*opt.sigma, *opt.C})) << "\n";
  }
  save_motion_model(a.out, *model);
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "Learn a motion model from demonstrations (LS-SVM, eq. 1-7)");
  cmd->add_option("--demos", a->demos, "demonstrations: CSV (demo,t,<positions>) or a LASA .mat file")->required();
  cmd->add_option("--columns", a->columns, "position columns of a CSV, e.g. x,y,z (default: all but demo, t)");
  std::vector<std::string> kinds;
  for (const auto& k : model_kinds()) kinds.push_back(k.name);
  cmd->add_option("--model-type", a->model_type, "model kind: " + model_kind_names() + " (lspbd models)")
      ->required()
      ->check(CLI::IsMember(kinds));
  cmd->add_option("--sigma", a->sigma,
                  "Gaussian kernel width, position units (> 0); position, ds1, ds2 need it, the others choose it");
  cmd->add_option("--C", a->C, "penalty of the training errors (> 0); needed with --sigma");
  cmd->add_option("--goal", a->goal, "goal g1,g2,... (default: mean of the demos' last positions)");
  cmd->add_option("--stride", a->stride, "keep every k-th sample after differencing (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option(
         "--training-rate", a->training_rate,
         "Hz: downsample the recording to it before differencing (as a task's training_rate; default: as recorded)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--cv", a->cv, "also report the leave-one-demonstration-out error (of the exact LS-SVM)");
  cmd->add_option("--approx", a->approx, "exact (default) or nystrom:M, a fixed-size LS-SVM with M landmarks");
  cmd->add_option("-o,--output", a->out, "model file to write (JSON)")->required();
  cmd->callback([a] { run_train(*a); });
}

}  // namespace lspbd::cli
