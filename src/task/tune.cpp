#include "lspbd/task/tune.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "lspbd/core/error.hpp"
#include "lspbd/core/statistics.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/task/experiment.hpp"

namespace lspbd {

TuneResult run_tune(const Task& task, const TuneOptions& options) {
  if (options.sigmas.empty() || options.Cs.empty())
    throw InvalidArgument("tune: the sigma and C grids need at least one value each");
  if (model_kind(task.model_kind).learner != "lssvm")
    throw InvalidArgument(
        "tune searches the LS-SVM's sigma x C: the task's model.type must be position, ds1 or ds2, not " +
        task.model_kind);
  std::vector<ExperimentConfig> grid;
  for (double s : options.sigmas)
    for (double C : options.Cs) {
      ExperimentConfig c;
      std::ostringstream name;
      name << task.model_kind << "-sigma" << s << "-C" << C;
      c.name = name.str();
      c.model = task.model;
      c.model.lssvm = {s, C};
      c.reproduction = options.avoid ? avoiding(task, task.reproduction) : task.reproduction;
      if (c.model.type == ModelType::PositionRecursion) c.reproduction.dt.reset();  // steps at its training period
      grid.push_back(c);
    }
  ExperimentOptions opt;
  opt.draws = options.draws;
  opt.threads = options.threads;
  opt.progress = options.progress;
  opt.keep_draw0 = false;  // the grid's scores need the metrics only
  const ExperimentResult r = run_experiment(task, grid, opt);

  TuneResult out{
      task.name, task.model.type, options.draws, options.avoid, options.sigmas, options.Cs, {},
      0};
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
    const double mc = ok ? median(con) : 0, ms = ok ? median(suc) : 0;
    const double ml = ok ? median(lodo) : std::numeric_limits<double>::infinity();
    const auto& p = r.configs[i].config.model.lssvm;
    out.cells.push_back({p.sigma, p.C, ok, mc, ms, ok ? ml : -1.0});
    const std::tuple<double, double, double> key{ms, mc, -ml};  // success, then convergence, then closeness
    if (ok && key > best_key) {
      best_key = key;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) throw NumericalError("tune: no grid point could be trained");
  out.best = static_cast<size_t>(best);
  return out;
}

namespace {
nlohmann::json cell_json(const TuneCell& c) {
  return {{"sigma", c.sigma},     {"C", c.C},         {"trained", c.trained},
          {"con", c.convergence}, {"suc", c.success}, {"lodo_rms", c.lodo_rms}};
}
}  // namespace

nlohmann::json tune_json(const TuneResult& r) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : r.cells) cells.push_back(cell_json(c));
  return {{"format", "lspbd-tune"}, {"version", 1},
          {"task", r.task},         {"model_type", to_string(r.model_type)},
          {"draws", r.draws},       {"avoid_obstacles", r.avoid},
          {"sigmas", r.sigmas},     {"Cs", r.Cs},
          {"cells", cells},         {"best", cell_json(r.cells.at(r.best))}};
}

std::string tune_markdown(const TuneResult& r) {
  const auto& Cs = r.Cs;
  std::ostringstream md;
  md << "# Tuning sigma and C on " << r.task << " (" << to_string(r.model_type) << ", " << r.draws << " draw(s)"
     << (r.avoid ? ", avoiding the obstacles" : "")
     << ")\n\nSuccess rate (convergence rate) [leave-one-demonstration-out RMS]:\n\n| sigma \\ C |";
  for (double C : Cs) md << " " << C << " |";
  md << "\n|---|";
  for (size_t k = 0; k < Cs.size(); ++k) md << "---|";
  md << "\n";
  for (size_t i = 0; i < r.sigmas.size(); ++i) {
    md << "| " << r.sigmas[i] << " |";
    for (size_t k = 0; k < Cs.size(); ++k) {
      const TuneCell& c = r.cells[i * Cs.size() + k];
      if (!c.trained) {
        md << " failed |";
        continue;
      }
      md.precision(3);  // from the first trained cell on, as the report always has (its numbers stay put)
      md << " " << static_cast<int>(std::lround(100 * c.success)) << "% ("
         << static_cast<int>(std::lround(100 * c.convergence)) << "%) [" << c.lodo_rms << "] |";
    }
    md << "\n";
  }
  const TuneCell& b = r.cells.at(r.best);
  md << "\nBest (success, then convergence, then the smallest leave-one-demonstration-out error): sigma = " << b.sigma
     << ", C = " << b.C << ": success " << std::lround(100 * b.success) << "%, convergence "
     << std::lround(100 * b.convergence) << "%.\n";
  return md.str();
}

void write_tune(const TuneResult& r, const std::filesystem::path& out) {
  OutputStage::check_folder(out);
  OutputStage stage;  // both files, or none (and no folder) on an error
  stage.file(out / "tune.json", tune_json(r).dump(1) + "\n");
  stage.file(out / "tune.md", tune_markdown(r));
  stage.commit();
}

}  // namespace lspbd
