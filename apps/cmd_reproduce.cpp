// `lspbd reproduce`: run a motion model from one or more starts; write the trajectories and a summary. With
// --task, among the task's obstacles, moving ones moving: avoided unless the task says avoid_obstacles: false
// or --no-avoid is given; every run that enters one is warned about.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/task/sensors.hpp"
#include "lspbd/task/task.hpp"
#include "lspbd/task/view.hpp"

namespace lspbd::cli {
namespace {

// Unset options keep the base options' value: the defaults, or the task's reproduction section.
struct ReproduceArgs {
  std::string model, task, start, starts, out, summary, field_mode, integrator, ds2_integration, goal;
  std::optional<double> dt, t_max, tol, field_radius, time_scale, max_speed, max_acceleration;
  std::string workspace_min, workspace_max, view;
  bool avoid = false, no_avoid = false, no_pace = false;
};

// The task's starts, one per row (goal frame, as the task's model is learnt).
Eigen::MatrixXd task_starts(const Task& task) {
  if (task.starts.empty())
    throw InvalidArgument(task.path.string() + ": the task has no starts; give --start or --starts");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(task.starts.size()), 3);
  for (size_t i = 0; i < task.starts.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = task.starts[i].transpose();
  return m;
}

ReproductionOptions options_from(const ReproduceArgs& a, ReproductionOptions opt) {
  opt.dt = a.dt ? a.dt : opt.dt, opt.t_max = a.t_max ? a.t_max : opt.t_max;
  if (a.tol) opt.tol = a.tol;
  opt.velocity_field.radius = a.field_radius.value_or(opt.velocity_field.radius);
  if (!a.field_mode.empty()) opt.velocity_field.mode = velocity_field_mode_from_string(a.field_mode.c_str());
  opt.time_scale = a.time_scale.value_or(opt.time_scale);
  if (!a.integrator.empty()) opt.integrator = a.integrator == "rk4" ? Integrator::Rk4 : Integrator::Euler;
  if (!a.ds2_integration.empty())
    opt.ds2_integration = a.ds2_integration[0] == 's' ? Ds2Integration::StateVelocity : Ds2Integration::ModelVelocity;
  if (!a.goal.empty()) opt.goal = parse_vector(a.goal, "--goal");
  opt.max_speed = a.max_speed.value_or(opt.max_speed);
  opt.max_acceleration = a.max_acceleration.value_or(opt.max_acceleration);
  if (a.no_pace) opt.pace.enabled = false;
  if (a.workspace_min.empty() != a.workspace_max.empty())
    throw InvalidArgument("--workspace-min and --workspace-max go together");
  if (!a.workspace_min.empty()) {
    opt.workspace_min = parse_vector(a.workspace_min, "--workspace-min");
    opt.workspace_max = parse_vector(a.workspace_max, "--workspace-max");
  }
  return opt;
}

void run_reproduce(const ReproduceArgs& a) {
  if ((a.avoid || a.no_avoid) && a.task.empty())
    throw InvalidArgument(std::string(a.avoid ? "--avoid" : "--no-avoid") +
                          " needs --task (the obstacles are the task's)");
  OutputStage::check_file(a.out);  // before the work: a bad target costs nothing
  if (!a.summary.empty()) OutputStage::check_file(a.summary, {a.out});
  if (!a.view.empty()) {
    OutputStage::check_file(a.view, {a.out, a.summary});
    (void)viewer_bundle();
  }
  const std::optional<Task> task = a.task.empty() ? std::nullopt : std::optional<Task>(load_task(a.task));
  const auto model =
      !a.model.empty() ? load_motion_model(a.model) : learn_task_model(*task, task_demonstrations(*task));
  const Eigen::MatrixXd starts = !a.start.empty() ? Eigen::MatrixXd(parse_vector(a.start, "--start").transpose())
                                 : !a.starts.empty()
                                     ? select_columns(read_matrix_csv(a.starts), model->names(), a.starts)
                                     : task_starts(*task);
  if (starts.cols() != model->dim())
    throw InvalidArgument("--start has " + std::to_string(starts.cols()) + " entries, the model has " +
                          std::to_string(model->dim()) + " dimensions");
  ReproductionOptions base = !task ? ReproductionOptions{} : a.no_avoid ? task->reproduction : task_reproduction(*task);
  if (!task) base.velocity_field.radius = suggested_field_radius(*model);  // on unless --velocity-field 0
  ReproductionOptions opt = options_from(a, base);
  if (a.avoid && !opt.modulation.enabled) opt = avoiding(*task, opt);
  (void)resolve(*model, opt);  // every option checked before any work (dt longer than t_max too)

  std::vector<Reproduction> runs;
  SensedRun seen;  // what the cameras saw from the first start, for the page
  for (Eigen::Index i = 0; i < starts.rows(); ++i)
    runs.push_back(task ? reproduce_task(*task, *model, starts.row(i).transpose(), opt,
                                         i == 0 && !a.view.empty() ? &seen : nullptr)
                        : reproduce(*model, starts.row(i).transpose(), opt));
  nlohmann::json summary = nlohmann::json::array();
  int converged = 0;
  double clearance = INFINITY;  // the tool's: signed distance minus its radius
  for (size_t i = 0; i < runs.size(); ++i) {
    converged += runs[i].status == Status::Converged;
    const Eigen::RowVectorXd s = starts.row(static_cast<Eigen::Index>(i));
    summary.push_back(summary_json(runs[i], task ? task->tool_diameter / 2 : 0.0));
    summary.back().update({{"start_index", i}, {"start", std::vector<double>(s.data(), s.data() + s.size())}});
    if (task) clearance = std::min(clearance, runs[i].clearance - task->tool_diameter / 2);
  }
  const std::vector<std::string> collisions = task ? collision_warnings(runs, *task) : std::vector<std::string>{};
  OutputStage stage;  // every file or none
  const NamedMatrix table = trajectory_table(runs, model->names());
  stage.file(a.out, format_matrix_csv(table, a.out));
  if (!a.view.empty()) {
    if (model->dim() != 2 && model->dim() != 3)
      throw InvalidArgument("--view: the page draws 2-D or 3-D motions, the model has " + std::to_string(model->dim()) +
                            " dimensions");
    nlohmann::json scene;
    if (task) {
      scene = task_scene(*task);
    } else {  // no task: the motion and the model's goal alone
      const Eigen::VectorXd g = model->goal();
      scene = {{"dim", model->dim()},
               {"axes", model->names()},
               {"unit", "the demonstrations' units"},
               {"goal", std::vector<double>(g.data(), g.data() + g.size())},
               {"reproductions", nlohmann::json::array()}};
    }
    scene["title"] = "reproduce: " + std::filesystem::path(a.out).filename().string();
    add_trajectory_table(scene, table, model->names(), "reproduction");
    if (task) add_perception_log(scene, *task, seen.records);
    stage.file(a.view, view_page(view_document(nlohmann::json::array({scene})), scene["title"].get<std::string>()));
  }
  if (!a.summary.empty()) stage.file(a.summary, summary.dump(1) + "\n");
  stage.commit();
  for (const auto& line : collisions) std::cerr << "reproduce: warning: " << line << "\n";
  std::cerr << "reproduce: " << converged << " of " << runs.size() << " converged";
  if (std::isfinite(clearance))
    std::cerr << ", smallest clearance " << clearance << " " << task->unit << " (the tool's surface to an obstacle's"
              << (opt.modulation.enabled ? "; avoiding" : "; not avoiding") << ")"
              << (collisions.empty() ? "" : ", " + std::to_string(collisions.size()) + " collided");
  std::cerr << " -> " << a.out << "\n";
}

}  // namespace

void add_reproduce_command(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  auto* cmd = app.add_subcommand("reproduce", "Reproduce the learned motion from new starts");
  set_example(cmd, "lspbd reproduce --model model.json --start -120,60 -o runs.csv");
  auto* model = cmd->add_option("--model", a->model, "model file (lspbd train); with --task, default: the task's");
  auto* task = cmd->add_option("--task", a->task, "task file: its reproduction options and obstacles (task frame)");
  auto* avoid = cmd->add_flag("--avoid", a->avoid,
                              "avoid the task's obstacles even when the task says reproduction.avoid_obstacles: false");
  cmd->add_flag("--no-avoid", a->no_avoid,
                "with --task: the model's own motion through the obstacles (the paper's unguarded runs); by default it "
                "avoids them")
      ->excludes(avoid);
  auto* start = cmd->add_option("--start", a->start, "one start a,b,... (absolute coordinates)");
  auto* starts = cmd->add_option(
      "--starts", a->starts, "CSV of starts, header = the model's position names (with --task, default: its starts)");
  start->excludes(starts);
  cmd->add_option("--dt", a->dt, "step, s (default: the demos' mean sampling period)");
  cmd->add_option(
      "--t-max", a->t_max,
      "time limit, s (default: 3 x the longest demo, or for a stable model twice the time its guaranteed rate "
      "takes from twice the demos' reach, if longer)");
  cmd->add_option("--tol", a->tol,
                  "convergence tolerance, position units (default: 0.001 x the demos' reach, their largest "
                  "distance from the goal)");
  cmd->add_option("--velocity-field", a->field_radius,
                  "velocity field radius R at the goal (0 = off; default: the task's, or a tenth of the demos' reach)");
  cmd->add_option("--velocity-field-mode", a->field_mode, "radial | per-axis (default radial)")
      ->check(CLI::IsMember({"radial", "per-axis"}));
  cmd->add_option("--time-scale", a->time_scale, "> 1 faster, < 1 slower (DS models; default 1)");
  cmd->add_option("--integrator", a->integrator, "euler | rk4 (first-order DS; default euler)")
      ->check(CLI::IsMember({"euler", "rk4"}));
  cmd->add_option("--ds2-integration", a->ds2_integration,
                  "model-velocity (eq. 8 with f_xdot, default) | state-velocity")
      ->check(CLI::IsMember({"model-velocity", "state-velocity"}));
  cmd->add_option("--goal", a->goal, "goal g1,g2,... (default: the model's)");
  cmd->add_option("--max-speed", a->max_speed,
                  "speed limit, units/s (default: the demos' peak speed, unless --no-pace; 0 = that default)");
  cmd->add_option("--max-acceleration", a->max_acceleration,
                  "acceleration limit, units/s^2 (default: the demos' 99th-percentile acceleration, from rest at the "
                  "start, unless --no-pace; 0 = that default)");
  cmd->add_flag("--no-pace", a->no_pace,
                "no default speed and acceleration limits from the demos' pace (the model's own speed)");
  cmd->add_option("--workspace-min", a->workspace_min, "workspace box: lower corner a,b,... (with --workspace-max)");
  cmd->add_option("--workspace-max", a->workspace_max, "workspace box: upper corner a,b,...");
  cmd->add_option("-o,--output", a->out, "trajectories CSV: start,t,<names>,d_<names>,dd_<names>")->required();
  cmd->add_option("--view", a->view,
                  "also write this HTML page: the reproductions (with --task, its scene) in a browser");
  cmd->add_option("--summary", a->summary, "summary JSON: one record per start (with --task: min_clearance)");
  cmd->callback([a, start, starts, model, task] {
    if (start->count() == 0 && starts->count() == 0 && task->count() == 0)
      throw CLI::RequiredError("--start or --starts (or --task, whose starts are the default)");
    if (model->count() == 0 && task->count() == 0) throw CLI::RequiredError("--model or --task");
    run_reproduce(*a);
  });
}

}  // namespace lspbd::cli
