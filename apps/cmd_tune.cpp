// `lspbd tune`: search sigma x C for the best success rate, then convergence, then closeness to the
// demonstrations (the rule lives in lspbd/task/tune.hpp).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "lspbd/task/tune.hpp"
#include "progress.hpp"

namespace lspbd::cli {
namespace {
struct TuneArgs {
  std::string figures = "auto";
  std::string task, out, sigmas = "100,150,210,300,450,700,1166", Cs = "0.2,1,4,16,50,200";
  int draws = 1, threads = 0;
  bool avoid = false;
};

void run_tune_command(const TuneArgs& a) {
  check_figures_mode(a.figures);
  const Task task = load_task(a.task);
  TuneOptions o;
  o.sigmas = parse_numbers(a.sigmas, "--sigmas");
  o.Cs = parse_numbers(a.Cs, "--Cs");
  o.draws = a.draws;
  o.threads = a.threads;
  o.avoid = a.avoid;
  o.progress = progress_bar("tune");
  const TuneResult r = run_tune(task, o);
  write_tune(r, a.out);
  std::cout << tune_markdown(r);
  make_figures(a.figures, "tune", a.out);
}
}  // namespace

void add_tune_command(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  auto* cmd =
      app.add_subcommand("tune", "Search sigma x C on a task by simulated success and leave-one-demo-out error");
  set_example(cmd, "lspbd tune --task examples/paper_task.yaml --sigmas 210,300 --Cs 4,16 --out out/tune");
  cmd->add_option("--task", a->task, "task file (YAML)")->required();
  cmd->add_option("--out", a->out, "output directory: tune.json, tune.md, figures/")->required();
  cmd->add_option("--sigmas", a->sigmas, "sigma grid (default 100,150,210,300,450,700,1166)");
  cmd->add_option("--Cs", a->Cs, "C grid (default 0.2,1,4,16,50,200)");
  cmd->add_option("--draws", a->draws, "demonstration draws per grid point (default 1: the task's file)")
      ->check(whole_range(1, 1000));
  cmd->add_option("--threads", a->threads, "worker threads (default: every core)")->check(whole_range(0, 256));
  cmd->add_flag("--avoid", a->avoid,
                "avoid the task's obstacles by DS modulation (by default tune scores the model's own motion, as the "
                "paper's comparisons)");
  cmd->add_option("--figures", a->figures, "auto (if matplotlib is there), on, off")->capture_default_str();
  cmd->callback([a] { run_tune_command(*a); });
}

}  // namespace lspbd::cli
