// The commands' shared helpers (commands.hpp): number and name lists, column selection, the trajectory
// table and --approx.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parse.hpp"

namespace lspbd::cli {

std::vector<double> parse_numbers(const std::string& text, const std::string& option) {
  std::vector<double> out;
  for (const auto& field : split_names(text)) {
    const auto v = to_real(field);
    if (!v) throw InvalidArgument(option + ": " + lspbd::quoted(field) + " is not a finite number (expected a,b,c...)");
    out.push_back(*v);
  }
  return out;
}

Eigen::VectorXd parse_vector(const std::string& text, const std::string& option) {
  const std::vector<double> v = parse_numbers(text, option);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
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
    const auto m = to_integer(std::string_view(text).substr(prefix.size()));
    if (m && *m >= 1 && *m <= kMaxLandmarks) return NystromOptions{static_cast<Eigen::Index>(*m), 1};
  }
  throw InvalidArgument("--approx: " + lspbd::quoted(text) +
                        " is not 'exact' or 'nystrom:M' with M a whole number from 1 to " +
                        std::to_string(kMaxLandmarks));
}

namespace {

// The strict parser in front of CLI11's conversion of one typed option: CLI11 alone reads 0x10, wraps
// nothing but accepts nan and inf, and reports +-1 against a range of 1.8e308.
CLI::Validator strict(const std::string& type) {
  return CLI::Validator(
      [type](std::string& text) -> std::string {
        if (type == "FLOAT") return to_real(text) ? "" : lspbd::quoted(text) + " " + number_problem(text);
        const long long lo = type == "UINT" ? 0 : std::numeric_limits<int>::min();
        const long long hi = type == "UINT" ? std::numeric_limits<unsigned>::max() : std::numeric_limits<int>::max();
        const auto v = to_integer(text);
        if (v && *v >= lo && *v <= hi) return "";
        return lspbd::quoted(text) + " is not a whole number from " + std::to_string(lo) + " to " + std::to_string(hi);
      },
      "");
}

}  // namespace

CLI::Validator whole_range(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const auto v = to_integer(text);
        if (v && *v >= lo && *v <= hi) return "";
        return lspbd::quoted(text) + " is not a whole number from " + std::to_string(lo) + " to " + std::to_string(hi);
      },
      "INT in [" + std::to_string(lo) + " - " + std::to_string(hi) + "]");
}

CLI::Validator at_least(double lo, const std::string& unit) {
  std::ostringstream bound;
  bound << lo;
  return CLI::Validator(
      [lo, unit, b = bound.str()](std::string& text) -> std::string {
        const auto v = to_real(text);
        if (v && *v >= lo) return "";
        return lspbd::quoted(text) + " is not a number >= " + b + (unit.empty() ? "" : " " + unit);
      },
      ">= " + bound.str());
}

void strict_numbers(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    const std::string full = o->get_type_name();
    const std::string type = full.substr(0, full.find(':'));
    if (type == "FLOAT" || type == "INT" || type == "UINT") o->transform(strict(type));
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) strict_numbers(*sub);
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
