// `lspbd arm ik`: a reproduced Cartesian trajectory to joints, with reachability, limit margins and
// manipulability.
#include <cmath>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/robot/arm.hpp"
#include "lspbd/sim/run.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::cli {
namespace {

constexpr double kDeg = 180.0 / M_PI;

struct IkArgs {
  std::string traj, task, out, urdf;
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
  c->add_option("--task", ik->task, "task file: the task frame's pose and the axes' columns")->required();
  c->add_option("-o,--out", ik->out,
                "joints CSV: [start,t,]q1..qn,reachable,position_error_mm,limit_margin_deg,manipulability")
      ->required();
  c->add_option("--urdf", ik->urdf, "the arm's URDF (default: models/iiwa14.urdf)");
  c->callback([ik] { run_ik(*ik); });
}

}  // namespace lspbd::cli
