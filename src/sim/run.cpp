#include "lspbd/sim/run.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lspbd/io/io.hpp"

namespace lspbd::sim {
namespace {
constexpr double kDeg = 180.0 / M_PI;
}

robot::Arm load_arm(const std::filesystem::path& urdf) {
  return robot::Arm::from_urdf(urdf.empty() ? default_models_dir() / "iiwa14.urdf" : urdf, "tool_tip");
}

SimRun simulate_run(const robot::Arm& arm, const MotionModel& model, const Task& task, const SimOptions& options) {
  SimRun run{options, simulate(arm, model, task, options), std::nullopt};
  if ((options.push || options.intruder) && options.control.force_loop) {
    SimOptions off = options;
    off.control.force_loop = false;
    run.without_force_loop = simulate(arm, model, task, off);
  }
  return run;
}

nlohmann::json metrics_json(const SimMetrics& m) {
  return {{"reached_goal", m.reached_goal},
          {"status", m.status},
          {"final_error_mm", m.final_error},
          {"tracking_error_max_mm", m.tracking_error_max},
          {"tracking_error_rms_mm", m.tracking_error_rms},
          {"path_deviation_mm", m.path_deviation},
          {"peak_contact_force_n", m.peak_contact_force},
          {"peak_wrist_force_n", m.peak_wrist_force},
          {"links_in_contact", m.links_in_contact},
          {"mujoco_warnings", m.mujoco_warnings},
          {"joint_limit_margin_deg", kDeg * m.joint_limit_margin},
          {"joint_speed_margin", m.joint_speed_margin},
          {"speed_clamp_steps", m.speed_clamps},
          {"limit_clamp_steps", m.limit_clamps},
          {"limit_clamp_steps_per_joint", m.limit_clamps_per_joint},
          {"simulated_seconds", m.duration},
          {"wall_seconds", m.wall_seconds},
          {"realtime_factor", m.wall_seconds > 0 ? m.duration / m.wall_seconds : 0.0}};
}

nlohmann::json run_json(const SimRun& run, const robot::Arm& arm, const Task& task,
                        const std::filesystem::path& task_file) {
  const SimOptions& o = run.options;
  nlohmann::json j = metrics_json(run.result.metrics);
  j["force_loop"] = o.control.force_loop;
  j["goal"] = {run.result.goal(0), run.result.goal(1), run.result.goal(2)};  // task frame: the figures' goal
  if (o.start) j["start"] = {(*o.start)(0), (*o.start)(1), (*o.start)(2)};
  if (run.without_force_loop) j["without_force_loop"] = metrics_json(run.without_force_loop->metrics);
  nlohmann::json limits = nlohmann::json::array();
  for (int i = 0; i < arm.dof(); ++i)
    limits.push_back({{"joint", arm.limits().names[static_cast<size_t>(i)]},
                      {"lower_deg", kDeg * arm.limits().lower(i)},
                      {"upper_deg", kDeg * arm.limits().upper(i)},
                      {"velocity_deg_s", kDeg * arm.limits().velocity(i)}});
  j["joint_limits"] = limits;
  j["task"] = std::filesystem::absolute(task_file).string();
  j["geometry"] = geometry_json(task);
  return j;
}

void write_run(const SimRun& run, const robot::Arm& arm, const Task& task, const std::filesystem::path& task_file,
               const std::filesystem::path& out, const std::vector<std::pair<std::string, std::string>>& extra) {
  OutputStage::check_folder(out);
  OutputStage stage;  // all the run's files, or none (and no folder) on an error
  stage.file(out / "sim.csv", format_matrix_csv(run.result.log, (out / "sim.csv").string()));
  if (run.without_force_loop)
    stage.file(out / "sim_no_force_loop.csv",
               format_matrix_csv(run.without_force_loop->log, (out / "sim_no_force_loop.csv").string()));
  stage.file(out / "metrics.json", run_json(run, arm, task, task_file).dump(1) + "\n");
  for (const auto& [name, contents] : extra) stage.file(out / name, contents);
  stage.commit();
}

std::string run_summary(const SimRun& run, const robot::Arm& arm, const std::filesystem::path& out) {
  const SimMetrics& m = run.result.metrics;
  std::ostringstream os;
  os << "simulate: " << m.status << ", final error " << m.final_error << " mm, path deviation " << m.path_deviation
     << " mm, peak contact force " << m.peak_contact_force << " N";
  if (run.without_force_loop)
    os << " (without the force loop: " << run.without_force_loop->metrics.peak_contact_force << " N, "
       << run.without_force_loop->metrics.status << ")";
  os << ", " << m.duration << " s simulated in " << m.wall_seconds << " s\n"
     << "results: " << (out / "sim.csv").string() << ", " << (out / "metrics.json").string() << "\n";
  if (m.limit_clamps > 0) {
    os << "warning: joint limits held the reference for " << m.limit_clamps << " ms (";
    for (size_t j = 0; j < m.limit_clamps_per_joint.size(); ++j)
      if (m.limit_clamps_per_joint[j] > 0) os << arm.limits().names[j] << ": " << m.limit_clamps_per_joint[j] << " ms; ";
    os << "the planned path leaves what the arm reaches with the tool down: check it with lspbd arm ik)\n";
  }
  for (const auto& w : m.mujoco_warnings) os << "warning: MuJoCo: " << w << "\n";
  return os.str();
}

}  // namespace lspbd::sim
