// `lspbd train`: learn a motion model (position recursion, first- or second-order DS) from demonstrations.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::cli {
namespace {

struct TrainArgs {
  std::string demos, columns, model_type, goal, out, approx;
  double sigma = 0, C = 0;
  int stride = 1;
  double training_rate = 0;
  bool cv = false;
};

void run_train(const TrainArgs& a) {
  DemoCsvOptions csv;
  if (!a.columns.empty()) csv.columns = split_names(a.columns);
  // Downsampled before differencing, as the task files' demonstrations.training_rate (0: as recorded).
  const Demonstrations demos = at_training_rate(read_demonstrations(a.demos, csv), a.training_rate);
  TrainOptions opt;
  opt.type = model_type_from_string(a.model_type);
  opt.lssvm = {a.sigma, a.C};
  opt.stride = a.stride;
  opt.approx = parse_approx(a.approx);
  if (!a.goal.empty()) {
    const auto g = parse_numbers(a.goal, "--goal");
    opt.goal = Eigen::Map<const Eigen::VectorXd>(g.data(), static_cast<Eigen::Index>(g.size()));
  }
  const auto model = train(demos, opt);
  std::cerr << "train: " << to_string(opt.type) << " model of " << model->dim() << " dimensions from "
            << demos.demos.size() << " demos, " << model->regressor().size()
            << " training pairs; rcond(K + I/C) = " << model->regressor().fit_info().rcond << "\n";
  if (a.cv) {
    // Leave-one-demonstration-out: the honest error for densely sampled demos (see docs/design.md).
    const TrainingPairs p = training_pairs(demos, opt.type, model->goal(), opt.stride);
    if (demos.demos.size() < 2) throw InvalidArgument("--cv needs at least 2 demonstrations");
    std::cerr << "train: leave-one-demonstration-out RMS error = " << rms(block_residuals(p.X, p.Y, p.block, opt.lssvm))
              << "\n";
  }
  save_motion_model(a.out, *model);
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "Learn a motion model from demonstrations (LS-SVM, eq. 1-7)");
  cmd->add_option("--demos", a->demos, "demonstrations: CSV (demo,t,<positions>) or a LASA .mat file")->required();
  cmd->add_option("--columns", a->columns, "position columns of a CSV, e.g. x,y,z (default: all but demo, t)");
  cmd->add_option("--model-type", a->model_type, "position | ds1 | ds2")
      ->required()
      ->check(CLI::IsMember({"position", "ds1", "ds2"}));
  cmd->add_option("--sigma", a->sigma, "Gaussian kernel width, position units (> 0)")->required();
  cmd->add_option("--C", a->C, "penalty of the training errors (> 0)")->required();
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
