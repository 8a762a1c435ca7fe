// `lspbd experiment`: the paper's comparisons on a task, over K demonstration draws.
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/task/experiment.hpp"
#include "lspbd/task/view.hpp"
#include "progress.hpp"

namespace lspbd::cli {
namespace {
struct ExperimentArgs {
  std::string task, out, configs;
  std::optional<int> draws;
  int threads = 0;
  std::string trajectories = "draw0", figures = "auto";
  bool view = false;
};

void run_experiment_command(const ExperimentArgs& a) {
  OutputStage::check_folder(a.out);
  check_figures_mode(a.figures);
  if (a.view) (void)viewer_bundle();  // before the work
  const Task task = load_task(a.task);
  std::vector<ExperimentConfig> configs = paper_configs(task);
  if (!a.configs.empty()) {
    std::vector<ExperimentConfig> chosen;
    for (const auto& name : split_names(a.configs)) {
      const auto it = std::find_if(configs.begin(), configs.end(), [&](const auto& c) { return c.name == name; });
      if (it == configs.end())
        throw InvalidArgument("--configs: '" + name + "' is not a configuration of the experiment");
      chosen.push_back(*it);
    }
    configs = chosen;
  }
  ExperimentOptions opt;
  opt.draws = a.draws.value_or(task.draws);
  opt.threads = a.threads;
  opt.progress = progress_bar("experiment");
  opt.keep_every_draw = a.trajectories == "all";
  const ExperimentResult r = run_experiment(task, configs, opt);

  const std::filesystem::path out(a.out);
  OutputStage stage;                              // the folder's files all at once, or none (and no folder) on an error
  std::vector<std::pair<size_t, size_t>> tables;  // (config, draw): draw 0 as <config>.csv; all with --trajectories all
  for (size_t c = 0; c < r.configs.size(); ++c)
    for (size_t k = 0; k < r.configs[c].draws.size(); ++k)
      if (k == 0 || opt.keep_every_draw) tables.emplace_back(c, k);
  std::vector<std::pair<std::string, NamedMatrix>> draw0(a.view ? r.configs.size() : 0);  // the page shows draw 0
  stage.in_parallel(static_cast<int>(tables.size()), a.threads, [&](int j) {  // 10-200 MB of text, in parallel
    const auto [c, k] = tables[static_cast<size_t>(j)];
    const auto& config = r.configs[c];
    const auto path = out / "trajectories" / (config.config.name + (k ? ".draw" + std::to_string(k) : "") + ".csv");
    NamedMatrix table = trajectory_table(config.draws[k].reproductions, r.demos[0].names);
    stage.file(path, format_matrix_csv(table, path.string()));
    if (k == 0 && a.view) draw0[c] = {config.config.name, std::move(table)};
  });
  if (a.view)
    stage.file(out / "view.html",
               view_page(view_document(nlohmann::json::array({experiment_scene(task, &r.demos[0], draw0)})),
                         "lspbd experiment: " + task.name));
  stage.file(out / "training_demos.csv", format_demonstrations_csv(r.demos[0]));
  nlohmann::json j = to_json(r, task);
  j["demonstrations_file"] = std::filesystem::absolute(task.demos.file).string();
  stage.file(out / "results.json", j.dump(1) + "\n");
  const std::string md = summary_markdown(r, task);
  stage.file(out / "summary.md", md);
  stage.commit();
  std::cout << md << "\nresults: " << (out / "results.json").string() << ", " << (out / "summary.md").string()
            << ", trajectories in " << (out / "trajectories").string() << "\n";
  if (a.view) std::cout << "view: " << (out / "view.html").string() << "\n";
  make_figures(a.figures, "experiment", out);
}
}  // namespace

void add_experiment_command(CLI::App& app) {
  auto a = std::make_shared<ExperimentArgs>();
  auto* cmd =
      app.add_subcommand("experiment", "Run the paper's comparisons (formalism, sigma, C, velocity field) on a task");
  set_example(cmd, "lspbd experiment --task examples/paper_task.yaml --draws 1 --out out/experiment");
  cmd->add_option("--task", a->task, "task file (YAML), e.g. examples/paper_task.yaml")->required();
  cmd->add_option("--out", a->out, "output directory: results.json, summary.md, trajectories/, figures/")->required();
  cmd->add_option("--draws", a->draws, "demonstration draws K (default: the task's experiment.draws)")
      ->check(whole_range(1, 1000));
  cmd->add_option("--threads", a->threads, "worker threads (default: every core)")->check(whole_range(0, 256));
  cmd->add_option("--configs", a->configs, "only these configurations, e.g. ds2,position")
      ->check([](const std::string& s) {  // given empty, it would mean every configuration, silently
        return s.find_first_not_of(" \t") == std::string::npos
                   ? std::string("is empty: name configurations (e.g. ds2,position), or leave --configs out for all")
                   : std::string();
      });
  cmd->add_option("--trajectories", a->trajectories,
                  "draw0: trajectories/<config>.csv of draw 0; all: also <config>.draw<k>.csv of every draw k")
      ->check(CLI::IsMember({"draw0", "all"}))
      ->capture_default_str();
  cmd->add_option("--figures", a->figures, "auto (if matplotlib is there), on, off")->capture_default_str();
  cmd->add_flag("--view", a->view, "also write view.html: draw 0's reproductions in 3-D in a browser (lspbd view)");
  cmd->callback([a] { run_experiment_command(*a); });
}

}  // namespace lspbd::cli
