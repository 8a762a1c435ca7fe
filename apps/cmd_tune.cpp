// `lspbd tune`: search sigma x C for the best success rate, then convergence, then closeness to the
// demonstrations (the closed-form leave-one-demonstration-out error).
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/task/experiment.hpp"
#include "lspbd/io/io.hpp"
#include "progress.hpp"

namespace lspbd::cli {
namespace {
struct Args {
  std::string task, out, sigmas = "100,150,210,300,450,700,1166", Cs = "0.2,1,4,16,50,200";
  int draws = 1, threads = 0;
};

void run(const Args& a) {
  const Task task = load_task(a.task);
  if (model_kind(task.model_kind).learner != "lssvm")
    throw InvalidArgument("tune searches the LS-SVM's sigma x C: the task's model.type must be position, ds1 or ds2, not " +
                          task.model_kind);
  const auto sigmas = parse_numbers(a.sigmas, "--sigmas"), Cs = parse_numbers(a.Cs, "--Cs");
  std::vector<ExperimentConfig> grid;
  for (double s : sigmas)
    for (double C : Cs) {
      ExperimentConfig c;
      std::ostringstream name;
      name << task.model_kind << "-sigma" << s << "-C" << C;
      c.name = name.str();
      c.model = task.model;
      c.model.lssvm = {s, C};
      c.reproduction = task.reproduction;
      if (c.model.type == ModelType::PositionRecursion) c.reproduction.dt.reset();
      grid.push_back(c);
    }
  ExperimentOptions opt;
  opt.draws = a.draws;
  opt.threads = a.threads;
  opt.progress = progress_bar("tune");
  const ExperimentResult r = run_experiment(task, grid, opt);

  nlohmann::json cells = nlohmann::json::array();
  int best = -1;
  std::tuple<double, double, double> best_key{-1, -1, 0};
  for (size_t i = 0; i < r.configs.size(); ++i) {
    std::vector<double> con, suc, lodo;
    for (const auto& d : r.configs[i].draws)
      if (d.trained) {
        con.push_back(d.aggregate.convergence_rate);
        suc.push_back(d.aggregate.success_rate);
        lodo.push_back(d.lodo_rms);
      }
    const bool ok = !con.empty();
    const double mc = ok ? median(con) : 0, ms = ok ? median(suc) : 0, ml = ok ? median(lodo) : INFINITY;
    cells.push_back({{"sigma", r.configs[i].config.model.lssvm.sigma},
                     {"C", r.configs[i].config.model.lssvm.C},
                     {"trained", ok},
                     {"con", mc},
                     {"suc", ms},
                     {"lodo_rms", ok ? ml : -1.0}});
    const std::tuple<double, double, double> key{ms, mc, -ml};  // success, then convergence, then closeness
    if (ok && key > best_key) {
      best_key = key;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) throw NumericalError("tune: no grid point could be trained");
  const auto& b = r.configs[static_cast<size_t>(best)].config.model.lssvm;
  const std::filesystem::path out(a.out);
  std::filesystem::create_directories(out);
  nlohmann::json j{{"format", "lspbd-tune"},
                   {"version", 1},
                   {"task", task.name},
                   {"model_type", to_string(task.model.type)},
                   {"draws", a.draws},
                   {"sigmas", sigmas},
                   {"Cs", Cs},
                   {"cells", cells},
                   {"best", cells[static_cast<size_t>(best)]}};
  write_file_atomic(out / "tune.json", j.dump(1) + "\n");
  std::ostringstream md;
  md << "# Tuning sigma and C on " << task.name << " (" << to_string(task.model.type) << ", " << a.draws
     << " draw(s))\n\nSuccess rate (convergence rate) [leave-one-demonstration-out RMS]:\n\n| sigma \\ C |";
  for (double C : Cs) md << " " << C << " |";
  md << "\n|---|";
  for (size_t k = 0; k < Cs.size(); ++k) md << "---|";
  md << "\n";
  for (size_t i = 0; i < sigmas.size(); ++i) {
    md << "| " << sigmas[i] << " |";
    for (size_t k = 0; k < Cs.size(); ++k) {
      const auto& c = cells[i * Cs.size() + k];
      if (!c["trained"].get<bool>()) {
        md << " failed |";
        continue;
      }
      md.precision(3);
      md << " " << static_cast<int>(std::lround(100 * c["suc"].get<double>())) << "% ("
         << static_cast<int>(std::lround(100 * c["con"].get<double>())) << "%) [" << c["lodo_rms"].get<double>()
         << "] |";
    }
    md << "\n";
  }
  md << "\nBest (success, then convergence, then the smallest leave-one-demonstration-out error): sigma = " << b.sigma
     << ", C = " << b.C << ": success " << std::lround(100 * std::get<0>(best_key)) << "%, convergence "
     << std::lround(100 * std::get<1>(best_key)) << "%.\n";
  write_file_atomic(out / "tune.md", md.str());
  std::cout << md.str();
}
}  // namespace

void add_tune_command(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* cmd =
      app.add_subcommand("tune", "Search sigma x C on a task by simulated success and leave-one-demo-out error");
  cmd->add_option("--task", a->task, "task file (YAML)")->required();
  cmd->add_option("--out", a->out, "output directory: tune.json, tune.md")->required();
  cmd->add_option("--sigmas", a->sigmas, "sigma grid (default 100,150,210,300,450,700,1166)");
  cmd->add_option("--Cs", a->Cs, "C grid (default 0.2,1,4,16,50,200)");
  cmd->add_option("--draws", a->draws, "demonstration draws per grid point (default 1: the task's file)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", a->threads, "worker threads (default: every core)")->check(CLI::Range(0, 256));
  cmd->callback([a] { run(*a); });
}

}  // namespace lspbd::cli
