// `lspbd predict`: evaluate a motion model's learned f at the rows of a CSV.
#include <memory>

#include "commands.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/motion/motion_model.hpp"

namespace lspbd::cli {
namespace {

struct PredictArgs {
  std::string model, x, out;
};

void run_predict(const PredictArgs& a) {
  const auto model = load_motion_model(a.model);
  const NamedMatrix X = read_matrix_csv(a.x);
  const Eigen::MatrixXd Q = select_columns(X, model->input_names(), a.x);
  write_matrix_csv(a.out, NamedMatrix{model->output_names(), model->evaluate_rows(Q)});
}

}  // namespace

void add_predict_command(CLI::App& app) {
  auto a = std::make_shared<PredictArgs>();
  auto* cmd = app.add_subcommand("predict", "Evaluate a motion model's f at the rows of a CSV");
  set_example(cmd, "lspbd predict --model model.json --x states.csv -o f.csv   (states.csv: x,y,d_x,d_y for a ds2)");
  cmd->add_option("--model", a->model, "model file written by `lspbd train`")->required();
  cmd->add_option("--x", a->x,
                  "CSV whose header names the model's inputs in absolute coordinates "
                  "(ds2: the positions, then d_<name> velocities)")
      ->required();
  cmd->add_option("-o,--output", a->out, "CSV to write; header = the model's outputs")->required();
  cmd->callback([a] { run_predict(*a); });
}

}  // namespace lspbd::cli
