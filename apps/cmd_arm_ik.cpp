// `lspbd arm ik`: a reproduced Cartesian trajectory to joints, with reachability, limit margins,
// manipulability and, with the task's obstacles, every link kept clear of them.
#include <cmath>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/robot/arm.hpp"
#include "lspbd/sim/run.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/sim/tool_path_ik.hpp"
#include "lspbd/task/sensors.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::cli {
namespace {

constexpr double kDeg = 180.0 / M_PI;

struct IkArgs {
  std::string traj, task, out, urdf;
  bool no_avoid = false;
};

void run_ik(const IkArgs& a) {
  const Task task = load_task(a.task, TaskLoad::AllowMissingDemos);
  const robot::Arm arm = sim::load_arm(a.urdf);
  const NamedMatrix table = read_matrix_csv(a.traj);
  const Eigen::MatrixXd X = select_columns(table, task.demos.columns, a.traj);
  const auto col = [&](const char* name) -> std::optional<Eigen::VectorXd> {
    for (size_t i = 0; i < table.names.size(); ++i)
      if (table.names[i] == name) return table.values.col(static_cast<Eigen::Index>(i));
    return std::nullopt;
  };
  const auto t = col("t"), start = col("start");
  const robot::TaskFrame frame = sim::task_frame(task);
  sim::ToolPathIkOptions o;
  o.avoid_links = !a.no_avoid;
  const std::vector<Obstacle> known = known_obstacles(task);  // the controller's: not the unknown ones
  const sim::ToolPathIk r = sim::tool_path_ik(arm, X, frame, known, t, start, o);
  const bool clearance = o.avoid_links && !known.empty();
  const int n = arm.dof();
  std::vector<std::string> names;
  if (start) names.push_back("start");
  if (t) names.push_back("t");
  for (int j = 0; j < n; ++j) names.push_back("q" + std::to_string(j + 1));
  for (const char* k : {"reachable", "position_error_mm", "limit_margin_deg", "manipulability"}) names.push_back(k);
  if (clearance) names.push_back("link_clearance_mm");
  Eigen::MatrixXd out(X.rows(), static_cast<Eigen::Index>(names.size()));
  int reachable = 0;
  double min_margin = INFINITY, min_manip = INFINITY, worst_speed = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const bool ok = r.reachable[static_cast<size_t>(i)];
    Eigen::Index c = 0;
    if (start) out(i, c++) = (*start)(i);
    if (t) out(i, c++) = (*t)(i);
    out.row(i).segment(c, n) = r.q.row(i);
    c += n;
    out(i, c++) = ok;
    out(i, c++) = 1000 * r.position_error(i);
    out(i, c++) = kDeg * r.limit_margin(i);
    out(i, c++) = r.manipulability(i);
    if (clearance) out(i, c++) = 1000 * frame.unit * r.link_clearance(i);
    reachable += ok;
    if (ok) min_margin = std::min(min_margin, r.limit_margin(i)), min_manip = std::min(min_manip, r.manipulability(i));
    const bool same_run = i > 0 && (!start || (*start)(i) == (*start)(i - 1));
    if (same_run && t && ok && r.reachable[static_cast<size_t>(i - 1)]) {
      if (const double dt = (*t)(i) - (*t)(i - 1); dt > 0)
        worst_speed = std::max(worst_speed, ((r.q.row(i) - r.q.row(i - 1)).transpose().cwiseAbs().array() /
                                             (dt * arm.limits().velocity.array()))
                                                .maxCoeff());
    }
  }
  write_matrix_csv(a.out, {names, out});
  std::cout << "arm ik: " << reachable << " of " << X.rows() << " samples reachable with the tool pointing down";
  if (reachable > 0)
    std::cout << "; smallest joint limit margin " << kDeg * min_margin << " deg, smallest manipulability " << min_manip
              << (t ? ", largest joint speed " + std::to_string(100 * worst_speed) + "% of its limit" : std::string());
  std::cout << "\n";
  if (clearance) {
    const std::string unit = task.unit;
    std::cout << "links kept clear of the task's obstacles; smallest clearance per link (" << unit << "):";
    for (const auto& [link, c] : r.link_clearance_min) std::cout << " " << link << " " << c;
    std::cout << "\n";
    for (const auto& [link, c] : r.link_clearance_min)
      if (c < 0)
        std::cerr << "lspbd: warning: " << link << " enters an obstacle by " << -c << " " << unit << " (its capsule of "
                  << 1000 * o.links.radius << " mm); the path needs the arm there\n";
    if (r.slowed_steps > 0)
      std::cout << "the tool was held back " << r.slowed_steps << " control steps to keep a link clear\n";
  }
  std::cout << "joints: " << a.out << "\n";
}

}  // namespace

void add_arm_commands(CLI::App& app) {
  auto* arm = app.add_subcommand("arm", "The 7-DOF arm's kinematics (URDF, KDL)");
  set_example(arm, "lspbd arm ik --traj runs3.csv --task examples/paper_task.yaml -o joints.csv");
  arm->require_subcommand(1);
  auto ik = std::make_shared<IkArgs>();
  auto* c = arm->add_subcommand("ik", "Convert a reproduced Cartesian trajectory (task frame) into joints");
  set_example(c,
              "lspbd arm ik --traj runs3.csv --task examples/paper_task.yaml -o joints.csv   (runs3.csv: lspbd "
              "reproduce --task examples/paper_task.yaml --model model3.json --start 0,-600,-520 -o runs3.csv)");
  c->add_option("--traj", ik->traj, "trajectory CSV (lspbd reproduce's: start,t,<axes>,...)")->required();
  c->add_option("--task", ik->task, "task file: the task frame's pose, the axes' columns and the obstacles")
      ->required();
  c->add_option("-o,--out", ik->out,
                "joints CSV: [start,t,]q1..qn,reachable,position_error_mm,limit_margin_deg,manipulability"
                "[,link_clearance_mm with obstacles]")
      ->required();
  c->add_option("--urdf", ik->urdf, "the arm's URDF (default: models/iiwa14.urdf)");
  c->add_flag("--no-avoid", ik->no_avoid, "the links are not kept clear of the task's obstacles");
  c->callback([ik] { run_ik(*ik); });
}

}  // namespace lspbd::cli
