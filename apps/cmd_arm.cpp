// `lspbd arm ik` (a reproduced Cartesian trajectory to joints, with reachability, limit margins and
// manipulability) and `lspbd simulate` (the task on the simulated 7-DOF arm, MuJoCo).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/robot/arm.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::cli {
namespace {

constexpr double kDeg = 180.0 / M_PI;

robot::Arm load_arm(const std::string& urdf) {
  const std::filesystem::path p =
      urdf.empty() ? sim::default_models_dir() / "iiwa14.urdf" : std::filesystem::path(urdf);
  return robot::Arm::from_urdf(p, "tool_tip");
}

// ---- arm ik ----

struct IkArgs {
  std::string traj, task, out, urdf;
};

void run_ik(const IkArgs& a) {
  const Task task = load_task(a.task, TaskLoad::AllowMissingDemos);
  const robot::Arm arm = load_arm(a.urdf);
  const NamedMatrix table = read_matrix_csv(a.traj);
  const Eigen::MatrixXd X = select_columns(table, task.demos.columns, a.traj);
  const auto col = [&](const char* name) -> std::optional<Eigen::VectorXd> {
    for (size_t i = 0; i < table.names.size(); ++i)
      if (table.names[i] == name) return table.values.col(static_cast<Eigen::Index>(i));
    return std::nullopt;
  };
  const auto t = col("t"), start = col("start");
  const robot::TaskFrame frame = sim::task_frame(task);
  const int n = arm.dof();
  std::vector<std::string> names;
  if (start) names.push_back("start");
  if (t) names.push_back("t");
  for (int j = 0; j < n; ++j) names.push_back("q" + std::to_string(j + 1));
  for (const char* k : {"reachable", "position_error_mm", "limit_margin_deg", "manipulability"}) names.push_back(k);
  Eigen::MatrixXd out(X.rows(), static_cast<Eigen::Index>(names.size()));
  Eigen::VectorXd q = sim::preferred_posture(arm);
  int reachable = 0;
  double min_margin = INFINITY, min_manip = INFINITY, worst_speed = 0;
  Eigen::VectorXd prev_q;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const bool new_run = i == 0 || (start && (*start)(i) != (*start)(i - 1));
    const Eigen::Vector3d p = frame.to_base(X.row(i).transpose());
    robot::IkOptions continuity;
    continuity.restarts = 5;  // continuity first: from the previous sample's joints
    const robot::IkResult r =
        new_run ? sim::tool_down_ik(arm, p, std::nullopt) : sim::tool_down_ik(arm, p, q, continuity);
    q = r.q;
    Eigen::Index c = 0;
    if (start) out(i, c++) = (*start)(i);
    if (t) out(i, c++) = (*t)(i);
    out.row(i).segment(c, n) = q.transpose();
    c += n;
    const double margin = std::min((q - arm.limits().lower).minCoeff(), (arm.limits().upper - q).minCoeff());
    const double manip = arm.manipulability(q);
    out(i, c++) = r.ok;
    out(i, c++) = 1000 * r.position_error;
    out(i, c++) = kDeg * margin;
    out(i, c++) = manip;
    reachable += r.ok;
    if (r.ok) min_margin = std::min(min_margin, margin), min_manip = std::min(min_manip, manip);
    if (!new_run && t && prev_q.size() && r.ok) {
      const double dt = (*t)(i) - (*t)(i - 1);
      if (dt > 0)
        worst_speed =
            std::max(worst_speed, ((q - prev_q).cwiseAbs().array() / (dt * arm.limits().velocity.array())).maxCoeff());
    }
    prev_q = r.ok ? q : Eigen::VectorXd();
  }
  write_matrix_csv(a.out, {names, out});
  std::cout << "arm ik: " << reachable << " of " << X.rows() << " samples reachable with the tool pointing down";
  if (reachable > 0)
    std::cout << "; smallest joint limit margin " << kDeg * min_margin << " deg, smallest manipulability " << min_manip
              << (t ? ", largest joint speed " + std::to_string(100 * worst_speed) + "% of its limit" : std::string());
  std::cout << "\njoints: " << a.out << "\n";
}

// ---- simulate ----

struct SimArgs {
  std::string task, model, start, push, intruder, out, urdf, mjcf, figures = "auto";
  bool no_force_loop = false;
  double t_max = 0;
};

nlohmann::json metrics_json(const sim::SimMetrics& m) {
  return {{"reached_goal", m.reached_goal},
          {"status", m.status},
          {"final_error_mm", m.final_error},
          {"tracking_error_max_mm", m.tracking_error_max},
          {"tracking_error_rms_mm", m.tracking_error_rms},
          {"path_deviation_mm", m.path_deviation},
          {"peak_contact_force_n", m.peak_contact_force},
          {"peak_wrist_force_n", m.peak_wrist_force},
          {"links_in_contact", m.links_in_contact},
          {"joint_limit_margin_deg", kDeg * m.joint_limit_margin},
          {"joint_speed_margin", m.joint_speed_margin},
          {"speed_clamp_steps", m.speed_clamps},
          {"limit_clamp_steps", m.limit_clamps},
          {"limit_clamp_steps_per_joint", m.limit_clamps_per_joint},
          {"simulated_seconds", m.duration},
          {"wall_seconds", m.wall_seconds},
          {"realtime_factor", m.wall_seconds > 0 ? m.duration / m.wall_seconds : 0.0}};
}

void run_sim(const SimArgs& a) {
  check_figures_mode(a.figures);
  const Task task = load_task(a.task);
  const auto model = load_motion_model(a.model);
  const robot::Arm arm = load_arm(a.urdf);
  sim::SimOptions o;
  if (!a.mjcf.empty()) o.mjcf = a.mjcf;
  o.t_max = a.t_max;
  o.control.force_loop = !a.no_force_loop;
  if (!a.start.empty()) {
    const auto s = parse_numbers(a.start, "--start");
    if (s.size() != 3) throw InvalidArgument("--start needs 3 numbers (x', y', z' of the task frame)");
    o.start = Eigen::Vector3d(s[0], s[1], s[2]);
  }
  if (!a.push.empty() && !a.intruder.empty()) throw InvalidArgument("--push and --intruder: give one of them");
  if (!a.push.empty()) {
    const auto p = parse_numbers(a.push, "--push");
    if (p.size() != 5 || !(p[1] > 0))
      throw InvalidArgument("--push needs t0,duration,fx,fy,fz (s, s > 0, N in the base frame)");
    o.push = sim::Push{p[0], p[1], Eigen::Vector3d(p[2], p[3], p[4])};
  }
  if (!a.intruder.empty()) {
    const auto p = parse_numbers(a.intruder, "--intruder");
    if ((p.size() != 8 && p.size() != 9) || !(p[1] > 0))
      throw InvalidArgument(
          "--intruder needs t0,duration,from_x,from_y,from_z,to_x,to_y,to_z[,radius] (s, s > 0, task frame)");
    sim::Intruder in;
    in.t0 = p[0];
    in.duration = p[1];
    in.from = Eigen::Vector3d(p[2], p[3], p[4]);
    in.to = Eigen::Vector3d(p[5], p[6], p[7]);
    if (p.size() == 9) in.radius = p[8];
    if (!(in.radius > 0)) throw InvalidArgument("--intruder: the radius must be > 0");
    o.intruder = in;
  }
  const sim::SimResult r = sim::simulate(arm, *model, task, o);
  std::optional<sim::SimResult> without;
  if ((o.push || o.intruder) && o.control.force_loop) {  // the comparison the force loop is judged by
    sim::SimOptions off = o;
    off.control.force_loop = false;
    without = sim::simulate(arm, *model, task, off);
  }
  const std::filesystem::path out(a.out);
  std::filesystem::create_directories(out);
  write_matrix_csv(out / "sim.csv", r.log);
  nlohmann::json j = metrics_json(r.metrics);
  j["force_loop"] = o.control.force_loop;
  j["start"] = {o.start ? (*o.start)(0) : NAN, o.start ? (*o.start)(1) : NAN, o.start ? (*o.start)(2) : NAN};
  if (!o.start) j.erase("start");
  if (without) {
    write_matrix_csv(out / "sim_no_force_loop.csv", without->log);
    j["without_force_loop"] = metrics_json(without->metrics);
  }
  nlohmann::json limits = nlohmann::json::array();
  for (int i = 0; i < arm.dof(); ++i)
    limits.push_back({{"joint", arm.limits().names[static_cast<size_t>(i)]},
                      {"lower_deg", kDeg * arm.limits().lower(i)},
                      {"upper_deg", kDeg * arm.limits().upper(i)},
                      {"velocity_deg_s", kDeg * arm.limits().velocity(i)}});
  j["joint_limits"] = limits;
  j["task"] = std::filesystem::absolute(a.task).string();
  j["geometry"] = geometry_json(task);
  write_file_atomic(out / "metrics.json", j.dump(1) + "\n");
  std::cout << "simulate: " << r.metrics.status << ", final error " << r.metrics.final_error << " mm, path deviation "
            << r.metrics.path_deviation << " mm, peak contact force " << r.metrics.peak_contact_force << " N";
  if (without)
    std::cout << " (without the force loop: " << without->metrics.peak_contact_force << " N, "
              << without->metrics.status << ")";
  std::cout << ", " << r.metrics.duration << " s simulated in " << r.metrics.wall_seconds << " s\n"
            << "results: " << (out / "sim.csv").string() << ", " << (out / "metrics.json").string() << "\n";
  if (r.metrics.limit_clamps > 0) {
    std::cout << "warning: joint limits held the reference for " << r.metrics.limit_clamps << " ms (";
    for (size_t j = 0; j < r.metrics.limit_clamps_per_joint.size(); ++j)
      if (r.metrics.limit_clamps_per_joint[j] > 0)
        std::cout << arm.limits().names[j] << ": " << r.metrics.limit_clamps_per_joint[j] << " ms; ";
    std::cout << "the planned path leaves what the arm reaches with the tool down: check it with lspbd arm ik)\n";
  }
  make_figures(a.figures, "simulate", out);
}

}  // namespace

void add_arm_commands(CLI::App& app) {
  auto* arm = app.add_subcommand("arm", "The 7-DOF arm's kinematics (URDF, KDL)");
  arm->require_subcommand(1);
  auto ik = std::make_shared<IkArgs>();
  auto* c = arm->add_subcommand("ik", "Convert a reproduced Cartesian trajectory (task frame) into joints");
  c->add_option("--traj", ik->traj, "trajectory CSV (lspbd reproduce's: start,t,<axes>,...)")->required();
  c->add_option("--task", ik->task, "task file: the task frame's pose and the axes' columns")->required();
  c->add_option("-o,--out", ik->out,
                "joints CSV: [start,t,]q1..qn,reachable,position_error_mm,limit_margin_deg,manipulability")
      ->required();
  c->add_option("--urdf", ik->urdf, "the arm's URDF (default: models/iiwa14.urdf)");
  c->callback([ik] { run_ik(*ik); });

  auto s = std::make_shared<SimArgs>();
  auto* sc = app.add_subcommand("simulate", "Run the task on the simulated 7-DOF arm (MuJoCo, 1 kHz loops)");
  sc->add_option("--task", s->task, "task file (YAML)")->required();
  sc->add_option("--model", s->model, "motion model file (lspbd train; a 3-D ds1 or ds2)")->required();
  sc->add_option("--start", s->start, "x',y',z' in the task frame (default: the first demonstration's start)");
  sc->add_option("--push", s->push, "t0,duration,fx,fy,fz: an external force on the tool (s, N, base frame)");
  sc->add_option(
      "--intruder", s->intruder,
      "t0,duration,from_x,from_y,from_z,to_x,to_y,to_z[,radius]: a sphere moving into the path (task frame)");
  sc->add_flag("--no-force-loop", s->no_force_loop, "position control only");
  sc->add_option("--t-max", s->t_max, "simulated seconds at most (default: the task's reproduction t_max)");
  sc->add_option("--urdf", s->urdf, "the arm's URDF (default: models/iiwa14.urdf)");
  sc->add_option("--mjcf", s->mjcf, "the arm's MuJoCo model (default: models/iiwa14.xml)");
  sc->add_option("--out", s->out, "output directory: sim.csv, metrics.json, figures/")->required();
  sc->add_option("--figures", s->figures, "auto (if matplotlib is there), on, off")->capture_default_str();
  sc->callback([s] { run_sim(*s); });
}

}  // namespace lspbd::cli
