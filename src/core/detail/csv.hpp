#pragma once
// A strict numeric CSV reader shared by the demonstration and matrix loaders.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace lspbd::detail {

struct NumericCsv {
  std::vector<std::string> header;
  Eigen::MatrixXd values;   // rows x header.size()
  std::vector<long> lines;  // 1-based line number of each row, for messages
  std::string unit;         // from a comment line "# units: mm" before the header ("" when none)
};

// Header row of names, then rows of numbers. Blank lines and lines starting with '#' are skipped; a comment
// "# units: <unit>" (or "# unit: <unit>") before the header states the length unit.
// Throws InputError "<file> line L: column 'c' ..." on anything else.
NumericCsv parse_numeric_csv(std::string_view text, const std::string& file);

// Appends the shortest text that reads back as exactly v (no temporary string: the CSV writers call it once
// per number of files of 10-200 MB).
void append_double(std::string& out, double v);

}  // namespace lspbd::detail
