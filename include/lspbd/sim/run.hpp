#pragma once
// A simulation run as `lspbd simulate` makes it: the run, the same run without the force loop when a
// disturbance tests it, the files (sim.csv, metrics.json) and the summary with its warnings.
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "lspbd/sim/simulation.hpp"

namespace lspbd::sim {

//! The arm of a URDF with its tool site "tool_tip" (empty: models/iiwa14.urdf).
[[nodiscard]] robot::Arm load_arm(const std::filesystem::path& urdf = {});

struct SimRun {
  SimOptions options;
  SimResult result;
  //! With a push or an intruder and the force loop on: the same run with it off, the comparison the force
  //! loop is judged by.
  std::optional<SimResult> without_force_loop;
};

//! Runs simulate() and, when a disturbance tests the force loop, the run without it.
[[nodiscard]] SimRun simulate_run(const robot::Arm& arm, const MotionModel& model, const Task& task,
                                  const SimOptions& options);

//! One run's metrics in metrics.json's terms (mm, N, deg).
[[nodiscard]] nlohmann::json metrics_json(const SimMetrics& m);

//! metrics.json: the metrics, the start, the comparison run's, the joint limits, the task file and its geometry.
[[nodiscard]] nlohmann::json run_json(const SimRun& run, const robot::Arm& arm, const Task& task,
                                      const std::filesystem::path& task_file);

//! Writes sim.csv (and sim_no_force_loop.csv) and metrics.json into `out` (created if missing), with the
//! `extra` files (name in `out`, contents; e.g. the viewer's page) in the same all-or-nothing stage.
void write_run(const SimRun& run, const robot::Arm& arm, const Task& task, const std::filesystem::path& task_file,
               const std::filesystem::path& out,
               const std::vector<std::pair<std::string, std::string>>& extra = {});

//! The lines `lspbd simulate` prints: status, errors, forces, where the files are, and a warning when joint
//! limits held the reference.
[[nodiscard]] std::string run_summary(const SimRun& run, const robot::Arm& arm, const std::filesystem::path& out);

}  // namespace lspbd::sim
