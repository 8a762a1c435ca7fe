// lspbd command-line tool. Exit codes: 0 ok, 2 usage, 3 bad input, 1 internal error.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "lspbd/core/error.hpp"

extern char** environ;

namespace lspbd::cli {

std::string run_plot(const std::string& kind, const std::filesystem::path& out) {
  std::string path = LSPBD_BUILD_PYTHON_PATH;
  if (const char* p = std::getenv("PYTHONPATH"); p && *p) path += std::string(":") + p;
  ::setenv("PYTHONPATH", path.c_str(), 1);
  const std::string python = LSPBD_PYTHON, dir = out.string();
  const char* argv[] = {python.c_str(), "-m", "lspbd.plot", kind.c_str(), dir.c_str(), nullptr};
  std::cout.flush();
  // The module lists the files it wrote on stdout; the command says where they are instead.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, python.c_str(), &actions, nullptr, const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return "cannot run " + python;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return python + " -m lspbd.plot " + kind + " failed (is matplotlib installed? scripts/install-deps installs it)";
  return {};
}

void check_figures_mode(const std::string& mode) {
  if (mode != "auto" && mode != "on" && mode != "off")
    throw InvalidArgument("--figures: expected auto, on or off, got '" + mode + "'");
}

void make_figures(const std::string& mode, const std::string& kind, const std::filesystem::path& out) {
  if (mode == "off") return;
  const std::string why = run_plot(kind, out);
  if (why.empty())
    std::cout << "figures: " << (out / "figures").string() << "\n";
  else if (mode == "on")
    throw InvalidArgument("--figures on: " + why);
  else
    std::cout << "figures skipped: " << why << "\n";
}

std::vector<double> parse_numbers(const std::string& text, const std::string& option) {
  std::vector<double> out;
  for (const auto& field : split_names(text)) {
    double v = 0;
    const char* b = field.data();
    const char* e = b + field.size();
    if (b != e && *b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    if (field.empty() || r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
      throw InvalidArgument(option + ": '" + field + "' is not a finite number (expected a,b,c...)");
    out.push_back(v);
  }
  return out;
}

Eigen::MatrixXd select_columns(const NamedMatrix& table, const std::vector<std::string>& names,
                               const std::string& file) {
  Eigen::MatrixXd out(table.values.rows(), static_cast<Eigen::Index>(names.size()));
  for (size_t k = 0; k < names.size(); ++k) {
    const auto it = std::find(table.names.begin(), table.names.end(), names[k]);
    if (it == table.names.end())
      throw InputError(file + ": column '" + names[k] + "' (an input of the model) is missing");
    out.col(static_cast<Eigen::Index>(k)) = table.values.col(it - table.names.begin());
  }
  return out;
}

NamedMatrix trajectory_table(const std::vector<Reproduction>& runs, const std::vector<std::string>& names) {
  NamedMatrix table;
  table.names = {"start", "t"};
  for (const char* prefix : {"", "d_", "dd_"})
    for (const auto& n : names) table.names.push_back(prefix + n);
  Eigen::Index rows = 0;
  for (const auto& r : runs) rows += r.trajectory.t.size();
  const auto n = static_cast<Eigen::Index>(names.size());
  table.values.resize(rows, 2 + 3 * n);
  Eigen::Index row = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Trajectory& tr = runs[i].trajectory;
    const Eigen::Index m = tr.t.size();
    table.values.block(row, 0, m, 1).setConstant(static_cast<double>(i));
    table.values.block(row, 1, m, 1) = tr.t;
    table.values.block(row, 2, m, n) = tr.x;
    table.values.block(row, 2 + n, m, n) = tr.xdot;
    table.values.block(row, 2 + 2 * n, m, n) = tr.xddot;
    row += m;
  }
  return table;
}

std::optional<NystromOptions> parse_approx(const std::string& text) {
  if (text.empty() || text == "exact") return std::nullopt;
  const std::string prefix = "nystrom:";
  if (text.rfind(prefix, 0) == 0) {
    const std::string count = text.substr(prefix.size());
    double m = 0;
    const auto r = std::from_chars(count.data(), count.data() + count.size(), m);
    if (r.ec == std::errc() && r.ptr == count.data() + count.size() && m >= 1 && m <= 1e7 &&
        m == static_cast<double>(static_cast<long>(m)))
      return NystromOptions{static_cast<Eigen::Index>(m), 1};
  }
  throw InvalidArgument("--approx: '" + text + "' is not 'exact' or 'nystrom:M' with M a whole number >= 1");
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    std::string f = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto b = f.find_first_not_of(" \t"), e = f.find_last_not_of(" \t");
    out.push_back(b == std::string::npos ? std::string() : f.substr(b, e - b + 1));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace lspbd::cli

int main(int argc, char** argv) {
  CLI::App app{"lspbd: teach a robot arm a task from a few demonstrations (LS-SVM programming by demonstration)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lspbd 0.1.0");
  lspbd::cli::add_lssvm_commands(app);
  lspbd::cli::add_train_command(app);
  lspbd::cli::add_models_command(app);
  lspbd::cli::add_predict_command(app);
  lspbd::cli::add_reproduce_command(app);
  lspbd::cli::add_generate_demos_command(app);
  lspbd::cli::add_experiment_command(app);
  lspbd::cli::add_tune_command(app);
  lspbd::cli::add_lasa_command(app);
#ifdef LSPBD_WITH_ROBOT
  lspbd::cli::add_arm_commands(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const lspbd::Error& e) {
    std::cerr << "lspbd: error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "lspbd: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
