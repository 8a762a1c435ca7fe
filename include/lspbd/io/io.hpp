#pragma once
// Reading and writing the project's files: demonstration CSV, LASA .mat, matrix CSV, atomic writes.
// Every reader throws InputError with the file, line, column and reason.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "lspbd/io/demonstrations.hpp"

namespace lspbd {

//! A numeric table with named columns.
struct NamedMatrix {
  std::vector<std::string> names;  //!< column names
  Eigen::MatrixXd values;          //!< rows x names.size()
};

//! Options of the demonstration CSV reader.
struct DemoCsvOptions {
  //! Position columns; empty = every column except `demo`, `t` and recorded derivatives.
  std::vector<std::string> columns;
};

//! Reads a CSV with a header: `demo` (integer id; a demo's rows contiguous), `t` (s, strictly increasing
//! within a demo), position columns, and optionally recorded velocities `d_<name>` and accelerations
//! `dd_<name>` for every position column.
[[nodiscard]] Demonstrations read_demonstrations_csv(const std::filesystem::path& path,
                                                     const DemoCsvOptions& options = {});

//! Reads a LASA handwriting `.mat` file (a `demos` cell of structs with `pos`, `t`, `vel`, `acc`);
//! recorded `vel` and `acc` are kept as they are. Position names are x1, x2, ...
[[nodiscard]] Demonstrations read_lasa_mat(const std::filesystem::path& path);

//! Reads demonstrations by file extension: `.mat` (LASA) or anything else as CSV.
[[nodiscard]] Demonstrations read_demonstrations(const std::filesystem::path& path, const DemoCsvOptions& options = {});

//! Writes demonstrations as CSV in the format read_demonstrations_csv reads.
void write_demonstrations_csv(const std::filesystem::path& path, const Demonstrations& demos);

//! Reads a CSV of a header row of names and rows of numbers.
[[nodiscard]] NamedMatrix read_matrix_csv(const std::filesystem::path& path);

//! Writes a header and rows of numbers (shortest round-trip form of each double), atomically.
void write_matrix_csv(const std::filesystem::path& path, const NamedMatrix& table);

//! Formats a matrix as CSV text (header + rows), numbers in their shortest round-trip form.
[[nodiscard]] std::string format_matrix_csv(const NamedMatrix& table);

//! Writes `contents` to a temporary file beside `path`, flushes it to disk, then renames it over `path`:
//! an existing file is never left half-written. Throws InputError when the directory is not writable.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

//! Whole contents of a file. Throws InputError when it is missing, a directory or unreadable.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

}  // namespace lspbd
