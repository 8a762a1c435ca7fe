// `lspbd reproduce`: run a motion model from one or more starts; write the trajectories and a summary.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/reproduce/reproduction.hpp"

namespace lspbd::cli {
namespace {

struct ReproduceArgs {
  std::string model, start, starts, out, summary, field_mode = "radial", integrator = "euler",
                                                  ds2_integration = "model-velocity", goal;
  std::optional<double> dt, t_max;
  double tol = 1.0, field_radius = 0.0, time_scale = 1.0, max_speed = 0.0, max_acceleration = 0.0;
  std::string workspace_min, workspace_max;
};

void run_reproduce(const ReproduceArgs& a) {
  const auto model = load_motion_model(a.model);
  Eigen::MatrixXd starts;
  if (!a.start.empty()) {
    const auto s = parse_numbers(a.start, "--start");
    starts = Eigen::Map<const Eigen::RowVectorXd>(s.data(), static_cast<Eigen::Index>(s.size()));
  } else {
    starts = select_columns(read_matrix_csv(a.starts), model->names(), a.starts);
  }
  if (starts.cols() != model->dim())
    throw InvalidArgument("--start has " + std::to_string(starts.cols()) + " entries, the model has " +
                          std::to_string(model->dim()) + " dimensions");
  ReproductionOptions opt;
  opt.dt = a.dt;
  opt.t_max = a.t_max;
  opt.tol = a.tol;
  opt.velocity_field.radius = a.field_radius;
  opt.velocity_field.mode = velocity_field_mode_from_string(a.field_mode.c_str());
  opt.time_scale = a.time_scale;
  opt.integrator = a.integrator == "rk4" ? Integrator::Rk4 : Integrator::Euler;
  opt.ds2_integration =
      a.ds2_integration == "state-velocity" ? Ds2Integration::StateVelocity : Ds2Integration::ModelVelocity;
  if (!a.goal.empty()) opt.goal = parse_vector(a.goal, "--goal");
  opt.max_speed = a.max_speed;
  opt.max_acceleration = a.max_acceleration;
  if (!a.workspace_min.empty() || !a.workspace_max.empty()) {
    if (a.workspace_min.empty() || a.workspace_max.empty())
      throw InvalidArgument("--workspace-min and --workspace-max go together");
    opt.workspace_min = parse_vector(a.workspace_min, "--workspace-min");
    opt.workspace_max = parse_vector(a.workspace_max, "--workspace-max");
  }
  (void)resolve(*model, opt);  // every option checked before any work

  std::vector<Reproduction> runs;
  for (Eigen::Index i = 0; i < starts.rows(); ++i) runs.push_back(reproduce(*model, starts.row(i).transpose(), opt));
  const Eigen::Index n = model->dim();
  nlohmann::json summary = nlohmann::json::array();
  int converged = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Trajectory& tr = runs[i].trajectory;
    const Eigen::Index m = tr.t.size();
    const Reproduction& rep = runs[i];
    converged += rep.status == Status::Converged;
    std::vector<double> start(static_cast<size_t>(n));
    for (Eigen::Index k = 0; k < n; ++k) start[static_cast<size_t>(k)] = starts(static_cast<Eigen::Index>(i), k);
    summary.push_back({{"start_index", i},
                       {"start", start},
                       {"status", to_string(rep.status)},
                       {"final_error", rep.final_error},
                       {"steps", rep.steps},
                       {"duration", tr.t(m - 1)},
                       {"max_speed", rep.max_speed},
                       {"max_acceleration", rep.max_acceleration},
                       {"entered_velocity_field", rep.entered_velocity_field},
                       {"fault_reason", rep.fault_reason}});
  }
  write_matrix_csv(a.out, trajectory_table(runs, model->names()));
  if (!a.summary.empty()) write_file_atomic(a.summary, summary.dump(1) + "\n");
  std::cerr << "reproduce: " << converged << " of " << runs.size() << " converged -> " << a.out << "\n";
}

}  // namespace

void add_reproduce_command(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  auto* cmd = app.add_subcommand("reproduce", "Reproduce the learned motion from new starts");
  cmd->add_option("--model", a->model, "model file written by `lspbd train`")->required();
  auto* start = cmd->add_option("--start", a->start, "one start a,b,... (absolute coordinates)");
  auto* starts = cmd->add_option("--starts", a->starts, "CSV of starts, header = the model's position names");
  start->excludes(starts);
  cmd->add_option("--dt", a->dt, "step, s (default: the demos' mean sampling period)");
  cmd->add_option("--t-max", a->t_max, "time limit, s (default: 3 x the longest demo)");
  cmd->add_option("--tol", a->tol, "convergence tolerance, position units (default 1)");
  cmd->add_option("--velocity-field", a->field_radius, "velocity field radius R around the goal (0 = off)");
  cmd->add_option("--velocity-field-mode", a->field_mode, "radial | per-axis (default radial)")
      ->check(CLI::IsMember({"radial", "per-axis"}));
  cmd->add_option("--time-scale", a->time_scale, "> 1 faster, < 1 slower (DS models; default 1)");
  cmd->add_option("--integrator", a->integrator, "euler | rk4 (first-order DS; default euler)")
      ->check(CLI::IsMember({"euler", "rk4"}));
  cmd->add_option("--ds2-integration", a->ds2_integration,
                  "model-velocity (eq. 8 with f_xdot, default) | state-velocity")
      ->check(CLI::IsMember({"model-velocity", "state-velocity"}));
  cmd->add_option("--goal", a->goal, "goal g1,g2,... (default: the model's)");
  cmd->add_option("--max-speed", a->max_speed, "speed limit, units/s (0 = off)");
  cmd->add_option("--max-acceleration", a->max_acceleration, "acceleration limit, units/s^2 (0 = off)");
  cmd->add_option("--workspace-min", a->workspace_min, "workspace box: lower corner a,b,... (with --workspace-max)");
  cmd->add_option("--workspace-max", a->workspace_max, "workspace box: upper corner a,b,...");
  cmd->add_option("-o,--output", a->out, "trajectories CSV: start,t,<names>,d_<names>,dd_<names>")->required();
  cmd->add_option("--summary", a->summary, "summary JSON: one record per start");
  cmd->callback([a, start, starts] {
    if (start->count() == 0 && starts->count() == 0) throw CLI::RequiredError("--start or --starts");
    run_reproduce(*a);
  });
}

}  // namespace lspbd::cli
