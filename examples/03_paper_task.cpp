// The paper's comparisons on its bundled replica, one demonstration draw (make demo runs ten).
#include <cstdio>
#include <lspbd/task/experiment.hpp>

int main(int argc, char** argv) {
  const auto task = lspbd::load_task(argc > 1 ? argv[1] : "examples/paper_task.yaml");
  std::vector<lspbd::ExperimentConfig> configs;
  for (const auto& c : lspbd::paper_configs(task))
    if (c.name == "position" || c.name == "ds2" || c.name == "ds2-no-vf") configs.push_back(c);
  const auto result = lspbd::run_experiment(task, configs, {1, 0, {}});
  for (const auto& c : result.configs) {
    const auto& a = c.draws[0].aggregate;
    std::printf(
        "%-10s con %3.0f%%  suc %3.0f%%  (paper: con %s, suc %s)\n", c.config.name.c_str(), 100 * a.convergence_rate,
        100 * a.success_rate,
        c.config.paper.con ? std::to_string(static_cast<int>(100 * *c.config.paper.con)).append("%").c_str() : "-",
        c.config.paper.suc ? std::to_string(static_cast<int>(100 * *c.config.paper.suc)).append("%").c_str() : "-");
  }
  return result.configs[1].draws[0].aggregate.convergence_rate > result.configs[2].draws[0].aggregate.convergence_rate
             ? 0
             : 1;
}
