#pragma once
// Each subcommand file registers itself on the root app. A subcommand's callback does the work; it throws
// lspbd::Error for bad input (exit 3) and writes its outputs only once everything has succeeded.
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/io/io.hpp"
#include "lspbd/learn/lssvm.hpp"
#include "lspbd/reproduce/reproduction.hpp"

namespace lspbd::cli {

void add_lssvm_commands(CLI::App& app);
void add_train_command(CLI::App& app);
void add_models_command(CLI::App& app);
void add_predict_command(CLI::App& app);
void add_reproduce_command(CLI::App& app);
void add_generate_demos_command(CLI::App& app);
void add_experiment_command(CLI::App& app);
void add_tune_command(CLI::App& app);
void add_lasa_command(CLI::App& app);
void add_arm_commands(CLI::App& app);  // arm ik
void add_simulate_command(CLI::App& app);
void add_view_command(CLI::App& app);
void add_completion_command(CLI::App& app);  // lspbd completion bash

//! Before CLI11 parses argv: "" or the message for a command or long option that `app` does not know, with
//! the nearest known names by edit distance ("trian" -> "train", "--demo" -> "--demos").
std::string check_names(const CLI::App& app, int argc, const char* const* argv);
//! The example that `lspbd COMMAND --help` ends with.
void set_example(CLI::App* cmd, const std::string& example);
//! The bash completion script of `app`'s commands and options.
std::string bash_completion(const CLI::App& app);

//! Parses "a,b,c" into doubles; throws InvalidArgument naming the option.
std::vector<double> parse_numbers(const std::string& text, const std::string& option);
//! parse_numbers as a vector.
Eigen::VectorXd parse_vector(const std::string& text, const std::string& option);
//! The columns `names` of `table`, in that order, matched by name; throws InputError naming the missing one.
Eigen::MatrixXd select_columns(const NamedMatrix& table, const std::vector<std::string>& names,
                               const std::string& file);
//! Reproductions as one table: start,t,<names>,d_<names>,dd_<names> (the trajectory CSV format).
NamedMatrix trajectory_table(const std::vector<Reproduction>& runs, const std::vector<std::string>& names);
//! Parses --approx: "" or "exact" (the exact LS-SVM) or "nystrom:M"; throws InvalidArgument otherwise.
std::optional<NystromOptions> parse_approx(const std::string& text);
//! Runs `python3 -m lspbd.plot KIND OUT` (figures into OUT/figures/) with the build tree's package on the
//! path; returns "" on success, else why it could not (no matplotlib, ...).
std::string run_plot(const std::string& kind, const std::filesystem::path& out);
//! --figures: "auto" (when matplotlib is there), "on" (required: InvalidArgument otherwise) or "off".
void check_figures_mode(const std::string& mode);
//! Draws the figures of OUT as --figures says, and tells where they are (or why not) on stdout.
void make_figures(const std::string& mode, const std::string& kind, const std::filesystem::path& out);
//! Puts the strict number parser (lspbd/core/parse.hpp) in front of every FLOAT, INT and UINT option of
//! `app` and its subcommands: finite decimal numbers only, integers within their type (never wrapped).
void strict_numbers(CLI::App& app);
//! A check of a whole-number option whose message states its range: "'0' is not a whole number from 1 to 1000".
CLI::Validator whole_range(long long lo, long long hi);
//! A check of a number option whose message states its bound: "'-1' is not a number >= 0 Hz".
CLI::Validator at_least(double lo, const std::string& unit = "");
//! Limit: the landmarks a Nystrom fit may ask for (--approx nystrom:M).
inline constexpr long long kMaxLandmarks = 10'000'000;
//! The viewer's page of `document` (lspbd/task/view.hpp) with the built viewer script; throws InputError
//! saying how to build it when it is missing.
std::string view_page(const nlohmann::json& document, const std::string& title);
//! The viewer's script (lspbd-viewer.js): $LSPBD_VIEWER_BUNDLE, this build's, or the installed one; throws
//! InputError saying how to build it when none is there.
std::filesystem::path viewer_bundle();
//! The bundled arm: $LSPBD_MODELS_DIR/iiwa14.urdf, else models/iiwa14.urdf of the source tree.
std::filesystem::path default_urdf();
//! Splits "x,y,z" into names.
std::vector<std::string> split_names(const std::string& text);

}  // namespace lspbd::cli
