#pragma once
// Each subcommand file registers itself on the root app. A subcommand's callback does the work; it throws
// lspbd::Error for bad input (exit 3) and writes its outputs only once everything has succeeded.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace lspbd::cli {

void add_lssvm_commands(CLI::App& app);

//! Parses "a,b,c" into doubles; throws InvalidArgument naming the option.
std::vector<double> parse_numbers(const std::string& text, const std::string& option);
//! Splits "x,y,z" into names.
std::vector<std::string> split_names(const std::string& text);

}  // namespace lspbd::cli
