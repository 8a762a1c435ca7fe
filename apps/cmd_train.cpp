// `lspbd train`: learn a motion model of any registry kind (`lspbd models`) from demonstrations.
#include <chrono>
#include <iostream>
#include <limits>
#include <memory>
#include <utility>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/task/task.hpp"
#include "lspbd/task/training.hpp"

namespace lspbd::cli {
namespace {

struct TrainArgs {
  std::string demos, columns, model_type = kDefaultModelKind, goal, out, approx, units;
  std::optional<double> sigma, C, training_rate, convergence_rate;
  int stride = 1;
  bool cv = false, no_preprocess = false, no_repair = false, no_smooth = false, no_trim = false, no_align = false,
       no_check = false, timings = false;
};

void run_train(const TrainArgs& a) {
  DemoCsvOptions csv;
  if (!a.columns.empty()) csv.columns = split_names(a.columns);
  Demonstrations recorded = read_demonstrations(a.demos, csv);
  if (!a.units.empty()) {
    if (!is_unit_name(a.units))
      throw InvalidArgument("--units: a length unit is 1-16 letters, digits or '_' (mm, m, in), got '" +
                            a.units.substr(0, 32) + "'");
    recorded.unit = a.units;
  }
  TrainingOptions o;
  o.kind = a.model_type;
  const ModelKind& kind = model_kind(o.kind);
  o.learn.sigma = a.sigma;
  o.learn.C = a.C;
  o.learn.stride = a.stride;
  o.learn.convergence_rate_factor = a.convergence_rate;
  o.learn.approx = parse_approx(a.approx);
  if (!a.goal.empty()) o.learn.goal = parse_vector(a.goal, "--goal");
  o.preprocess = !a.no_preprocess;
  o.preprocessing.repair = !a.no_repair;
  o.preprocessing.smooth = !a.no_smooth;
  o.preprocessing.trim = !a.no_trim;
  o.preprocessing.align_goal = !a.no_align;
  o.training_rate = a.training_rate;
  o.check = !a.no_check;
  // --cv's closed form is the exact LS-SVM's: refuse before training rather than after.
  if (a.cv && kind.learner != "lssvm")
    throw InvalidArgument("--cv is for the LS-SVM formalisms (position, ds1, ds2), not " + kind.name);
  if (a.cv && !(a.sigma && a.C)) throw InvalidArgument("--cv reports the error at the given --sigma and --C");
  const TrainingResult r = train_from_recording(recorded, o);
  for (const auto& line : r.lines) std::cerr << "train: " << line << "\n";
  for (const auto& [key, value] : r.learning.fit) {
    if (key == "training_pairs") std::cerr << "train: " << static_cast<long>(value) << " training pairs\n";
    if (key == "rcond") std::cerr << "train: rcond(K + I/C) = " << value << "\n";
  }
  // The first few failed starts by name, then a count: the model file's "training" key keeps them all.
  constexpr size_t kNamed = 6;
  for (size_t i = 0; i < r.warnings.size() && i < kNamed; ++i)
    std::cerr << "train: warning: does not converge from " << r.warnings[i] << "\n";
  if (r.warnings.size() > kNamed)
    std::cerr << "train: warning: and from " << r.warnings.size() - kNamed
              << " more starts (all named in the model file's \"training\" key)\n";
  if (a.cv) {
    // Leave-one-demonstration-out: the honest error for densely sampled demos (see docs/design.md).
    const TrainingPairs p = training_pairs(r.demos, kind.type, r.model->goal(), a.stride);
    if (r.demos.demos.size() < 2) throw InvalidArgument("--cv needs at least 2 demonstrations");
    std::cerr << "train: leave-one-demonstration-out RMS error = "
              << rms(block_residuals(p.X, p.Y, p.block, LssvmParams{*a.sigma, *a.C})) << "\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  const nlohmann::json training = training_json(r);
  save_motion_model(a.out, *r.model, &training);
  if (a.timings) {
    std::cerr << "train: seconds:";
    for (const auto& [step, s] : r.seconds) std::cerr << " " << step << " " << s << ",";
    std::cerr << " write " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << "\n";
  }
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "Learn a motion model from demonstrations (LS-SVM, eq. 1-7)");
  set_example(cmd, "lspbd train --demos examples/demos_2d.csv -o model.json");
  cmd->add_option("--demos", a->demos, "demonstrations: CSV (demo,t,<positions>) or a LASA .mat file")->required();
  cmd->add_option("--units", a->units,
                  "the positions' length unit, stored in the model (default: the CSV's '# units: <u>' line, else "
                  "none); no default depends on it: tolerances, radii, speeds are relative to the demos");
  cmd->add_option("--columns", a->columns, "position columns of a CSV, e.g. x,y,z (default: all but demo, t)");
  std::vector<std::string> kinds;
  for (const auto& k : model_kinds()) kinds.push_back(k.name);
  cmd->add_option("--model-type", a->model_type,
                  "model kind (default " + std::string(kDefaultModelKind) + "): " + model_kind_names())
      ->check(CLI::IsMember(kinds));
  cmd->add_option("--sigma", a->sigma, "Gaussian kernel width, position units (> 0); default: chosen");
  cmd->add_option("--C", a->C, "penalty of the training errors (> 0); with --sigma (default: chosen)");
  cmd->add_option("--convergence-rate", a->convergence_rate,
                  "stable kinds: the CLF's decay rate as this factor x the demos' median |xdot| / |x - goal| (> 0; "
                  "default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--goal", a->goal, "goal g1,g2,... (default: mean of the demos' last positions)");
  cmd->add_option("--stride", a->stride, "keep every k-th sample after differencing (default 1)")
      ->check(whole_range(1, std::numeric_limits<int>::max()));
  cmd->add_option("--training-rate", a->training_rate,
                  "Hz: downsample to it before differencing (0: as recorded; default: about 100 samples per demo)")
      ->check(at_least(0, "Hz"));
  cmd->add_flag("--no-preprocess", a->no_preprocess,
                "learn from the recording as it is (no repair, smoothing, trimming, alignment)");
  cmd->add_flag("--no-repair", a->no_repair,
                "keep the recording's dropouts and uneven stamps as they are (no repair, no resampling)");
  cmd->add_flag("--no-smooth", a->no_smooth, "no Savitzky-Golay smoothing of the positions");
  cmd->add_flag("--no-trim", a->no_trim, "keep the rest at the start and end of each demo");
  cmd->add_flag("--no-align-goal", a->no_align, "leave each demo's end where it is");
  cmd->add_flag("--no-check", a->no_check, "skip the reproductions from the demos' starts after training");
  cmd->add_flag("--timings", a->timings, "print the wall time of each step (preprocess, selection, fit, ..., write)");
  cmd->add_flag("--cv", a->cv, "also report the leave-one-demonstration-out error (of the exact LS-SVM)");
  cmd->add_option("--approx", a->approx, "exact (default) or nystrom:M, a fixed-size LS-SVM with M landmarks");
  cmd->add_option("-o,--output", a->out, "model file to write (JSON)")->required();
  cmd->callback([a] { run_train(*a); });
}

}  // namespace lspbd::cli
