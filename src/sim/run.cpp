#include "lspbd/sim/run.hpp"

#include <algorithm>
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
  const bool reacts =
      options.control.contact.observer && options.control.contact.on_contact != robot::OnContact::Ignore;
  if ((options.push || options.intruder) && (options.control.force_loop || reacts)) {
    // The baseline: position control alone (the observer still reports, it does not act).
    SimOptions off = options;
    off.control.force_loop = false;
    off.control.contact.on_contact = robot::OnContact::Ignore;
    run.without_force_loop = simulate(arm, model, task, off);
  }
  return run;
}

nlohmann::json metrics_json(const SimMetrics& m) {
  nlohmann::json contacts = nlohmann::json::array();
  for (const ContactEvent& c : m.contacts)
    contacts.push_back(
        {{"start", c.start},
         {"end", c.end},
         {"duration_s", c.end - c.start},
         {"detected", c.detected >= 0 ? nlohmann::json(c.detected) : nlohmann::json(nullptr)},
         {"detection_delay_s", c.detection_delay >= 0 ? nlohmann::json(c.detection_delay) : nlohmann::json(nullptr)},
         {"link", c.link},
         {"link_alternative", c.link_alternative},
         {"touched", c.touched},
         {"peak_force_n", c.peak_force},
         {"peak_force_estimate_n", c.peak_force_estimate},
         {"reaction", c.reaction}});
  nlohmann::json link_clearance = nlohmann::json::object();
  for (const auto& [link, c] : m.link_clearance)
    link_clearance[link] = std::isfinite(c) ? nlohmann::json(c) : nlohmann::json(nullptr);
  return {{"reached_goal", m.reached_goal},
          {"status", m.status},
          {"final_error_mm", m.final_error},
          {"tolerance_mm", m.tolerance},
          {"goal", {m.goal(0), m.goal(1), m.goal(2)}},
          {"sensor_zeroing", m.sensor_zeroing},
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
          {"on_contact", m.on_contact},
          {"resume", m.resume},
          {"contacts", contacts},
          {"link_clearance_mm", link_clearance},
          {"tool_clearance_mm",
           std::isfinite(m.tool_clearance) ? nlohmann::json(m.tool_clearance) : nlohmann::json(nullptr)},
          {"tool_clearance_obstacle", m.tool_clearance_obstacle},
          {"tool_clearance_time_s", m.tool_clearance_time},
          {"collided", m.tool_clearance < 0 || !m.links_in_contact.empty()},
          {"link_slowed_steps", m.link_slowed_steps},
          {"false_detections", m.false_detections},
          {"observer_residual_max_nm", m.observer_residual_max},
          {"accel_clamp_steps", m.accel_clamps},
          {"camera_frames", m.camera_frames},
          {"most_perceived_obstacles", m.most_perceived},
          {"perception_update_ms_max", m.perception_update_ms_max},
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
  if (o.intruder) {
    const Intruder& in = *o.intruder;
    j["intruder"] = {{"t0", in.t0},
                     {"duration", in.duration},
                     {"hold", in.hold},
                     {"from", {in.from(0), in.from(1), in.from(2)}},
                     {"to", {in.to(0), in.to(1), in.to(2)}},
                     {"radius", in.radius},
                     {"region", in.region},
                     {"clamped", in.clamped}};
  }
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
    os << " (without the force loop and the contact reaction: " << run.without_force_loop->metrics.peak_contact_force
       << " N, " << run.without_force_loop->metrics.status << ")";
  os << ", " << m.duration << " s simulated in " << m.wall_seconds << " s\n"
     << "results: " << (out / "sim.csv").string() << ", " << (out / "metrics.json").string() << "\n";
  if (m.limit_clamps > 0) {
    os << "warning: joint limits held the reference for " << m.limit_clamps << " ms (";
    for (size_t j = 0; j < m.limit_clamps_per_joint.size(); ++j)
      if (m.limit_clamps_per_joint[j] > 0)
        os << arm.limits().names[j] << ": " << m.limit_clamps_per_joint[j] << " ms; ";
    os << "the planned path leaves what the arm reaches with the tool down: check it with lspbd arm ik)\n";
  }
  if (std::isfinite(m.tool_clearance)) {
    os << "smallest tool clearance " << m.tool_clearance << " mm (" << m.tool_clearance_obstacle << ", at "
       << m.tool_clearance_time << " s)\n";
    if (m.tool_clearance < 0)
      os << "warning: the tool entered obstacle '" << m.tool_clearance_obstacle << "' by " << -m.tool_clearance
         << " mm at " << m.tool_clearance_time << " s\n";
  }
  {
    const auto worst = std::min_element(m.link_clearance.begin(), m.link_clearance.end(),
                                        [](const auto& a, const auto& b) { return a.second < b.second; });
    if (worst != m.link_clearance.end() && std::isfinite(worst->second)) {
      os << "smallest link clearance " << worst->second << " mm (" << worst->first << ")";
      if (m.link_slowed_steps > 0) os << "; the motion slowed for it during " << m.link_slowed_steps << " ms";
      os << "\n";
      if (worst->second < 0)
        os << "warning: link " << worst->first << " entered an obstacle by " << -worst->second << " mm\n";
    }
  }
  for (const ContactEvent& c : m.contacts) {
    os << "contact at " << c.start << " s for " << c.end - c.start << " s (" << c.touched << "), peak " << c.peak_force
       << " N: ";
    if (c.detected >= 0)
      os << "detected after " << 1000 * c.detection_delay << " ms at " << c.link << ", reaction " << c.reaction << "\n";
    else
      os << "not detected\n";
  }
  if (m.false_detections > 0) os << "warning: " << m.false_detections << " contact detections without a contact\n";
  if (!m.reached_goal && m.status == "converged")
    os << "warning: the reproduction converged but the tool ended " << m.final_error << " mm from the goal (tolerance "
       << m.tolerance << " mm)\n";
  for (const auto& w : m.mujoco_warnings) os << "warning: MuJoCo: " << w << "\n";
  return os.str();
}

}  // namespace lspbd::sim
