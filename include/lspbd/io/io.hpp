#pragma once
// Reading and writing the project's files: demonstration CSV, LASA .mat, matrix CSV, atomic writes.
// Every reader throws InputError with the file, line, column and reason.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <mutex>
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

//! Demonstrations as CSV text, in the format read_demonstrations_csv reads.
[[nodiscard]] std::string format_demonstrations_csv(const Demonstrations& demos);
//! Writes demonstrations as CSV in the format read_demonstrations_csv reads.
void write_demonstrations_csv(const std::filesystem::path& path, const Demonstrations& demos);

//! Reads a CSV of a header row of names and rows of numbers.
[[nodiscard]] NamedMatrix read_matrix_csv(const std::filesystem::path& path);

//! Writes a header and rows of numbers (shortest round-trip form of each double), atomically.
void write_matrix_csv(const std::filesystem::path& path, const NamedMatrix& table);

//! Formats a matrix as CSV text (header + rows), numbers in their shortest round-trip form.
//! Throws InvalidArgument, prefixed with `where` (the file it is for), for what the reader would refuse.
[[nodiscard]] std::string format_matrix_csv(const NamedMatrix& table, const std::string& where = "");

//! Writes `contents` to a temporary file beside `path`, flushes it to disk, then renames it over `path`:
//! an existing file is never left half-written. Throws InputError when the directory is not writable.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

//! The outputs of one command, put in place together only when the command has succeeded: each file is
//! written in full to a temporary beside its target (folders it needs are made), and commit() renames them
//! all into place. Destroyed without commit() (an error on the way), it removes its temporaries and the
//! folders it made, so a failed command leaves nothing behind. A target that exists and is not a regular
//! file (a folder, a device such as /dev/null, a pipe) is refused, as is one target named twice.
class OutputStage {
 public:
  OutputStage() = default;
  OutputStage(const OutputStage&) = delete;
  OutputStage& operator=(const OutputStage&) = delete;
  ~OutputStage();
  //! Checks that `out` is a folder or does not exist yet (InputError otherwise); call it before the work.
  static void check_folder(const std::filesystem::path& out);
  //! Checks that `path` can be a file output (absent or a regular file) and is not already named by
  //! `others`; call it before the work, so that a bad target costs nothing.
  static void check_file(const std::filesystem::path& path, const std::vector<std::filesystem::path>& others = {});
  //! Stages `contents` for `path` (InputError when the folder cannot be written). Safe to call from several
  //! threads at once, from the jobs of in_parallel().
  void file(const std::filesystem::path& path, std::string_view contents);
  //! Runs job(i) for i in [0, count) on up to `threads` threads (parallel_for), for jobs that stage files:
  //! they are then written in parallel. SIGINT, SIGTERM and SIGHUP wait until every job has ended, so that
  //! a signal finds each file either not made yet or registered for removal (lspbd/io/cleanup.hpp).
  void in_parallel(int count, int threads, const std::function<void(int)>& job);
  //! Renames every staged file into place.
  void commit();

 private:
  void make_folders_for(const std::filesystem::path& path);            // with mutex_ held
  std::vector<std::pair<std::string, std::filesystem::path>> staged_;  // temporary, target
  std::vector<std::filesystem::path> made_;                            // folders made, outermost first
  bool committed_ = false;
  std::mutex mutex_;  // guards staged_ and made_ while file() runs on several threads
};

//! Whole contents of a file. Throws InputError when it is missing, a directory or unreadable.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

}  // namespace lspbd
