#include "lspbd/io/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "core/detail/csv.hpp"
#include "core/detail/files.hpp"
#include "core/detail/format.hpp"
#include "io/detail/cleanup.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/core/parse.hpp"

namespace lspbd {
namespace fs = std::filesystem;
using detail::cat;
using Eigen::Index;

namespace {

//! Limit: the largest file any reader reads, in bytes (1 GiB), so that a huge file is an error, not an OOM.
constexpr std::uintmax_t kMaxFileBytes = 1ull << 30;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

// A column name is written as it is, so it must read back the same: no quotes, commas or control characters.
bool is_plain_name(std::string_view name) {
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f || c == '"' || c == ',') return false;
  }
  // A byte order mark (U+FEFF) in a name: the reader skips one at the start of a file, so a written header
  // that begins with it would be read back as another name.
  if (name.find("\xEF\xBB\xBF") != std::string_view::npos) return false;
  return !name.empty() && name.front() != ' ' && name.back() != ' ' && name.front() != '#';
}

bool is_skipped(std::string_view line) {
  line = trim(line);
  return line.empty() || line.front() == '#';
}

// "# units: mm" (or "# unit: m"): the length unit of the file's positions, a short plain word.
void read_unit_comment(std::string_view line, std::string& unit) {
  line = trim(line);
  if (line.empty() || line.front() != '#') return;
  line = trim(line.substr(1));
  for (std::string_view key : {"units:", "unit:"}) {
    if (line.substr(0, key.size()) != key) continue;
    const std::string_view value = trim(line.substr(key.size()));
    if (is_unit_name(value)) unit = std::string(value);
  }
}

}  // namespace

namespace detail {

void append_double(std::string& out, double v) {
  char buf[64];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

NumericCsv parse_numeric_csv(std::string_view text, const std::string& file) {
  NumericCsv csv;
  std::vector<double> data;
  long line_no = 0;
  size_t pos = 0;
  bool have_header = false;
  // A UTF-8 byte order mark (spreadsheets write one) is not part of the first column's name.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;
  while (pos <= text.size()) {
    const size_t nl = text.find('\n', pos);
    const std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    if (is_skipped(line)) {
      if (!have_header) read_unit_comment(line, csv.unit);
      continue;
    }
    const auto fields = split(line);
    if (!have_header) {
      std::set<std::string> seen;
      for (size_t c = 0; c < fields.size(); ++c) {
        std::string_view name = fields[c];
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
        if (name.empty()) throw InputError(cat(file, " line ", line_no, ": header column ", c + 1, " has no name"));
        if (name.size() > kMaxNameBytes)
          throw InputError(cat(file, " line ", line_no, ": header column ", c + 1, " has a name of ", name.size(),
                               " bytes, more than the limit of ", kMaxNameBytes, " (", lspbd::quoted(name), ")"));
        if (!is_utf8(name))
          throw InputError(cat(file, " line ", line_no, ": header column ", c + 1, " is not valid UTF-8 text (",
                               lspbd::quoted(name), "); save the file as UTF-8"));
        if (!is_plain_name(name))
          throw InputError(cat(file, " line ", line_no, ": header column ", c + 1,
                               " has a quote, a control character or a byte order mark in its name"));
        if (!seen.insert(std::string(name)).second)
          throw InputError(cat(file, " line ", line_no, ": column '", name, "' appears twice in the header"));
        csv.header.emplace_back(name);
      }
      have_header = true;
      continue;
    }
    if (fields.size() != csv.header.size())
      throw InputError(cat(file, " line ", line_no, ": ", fields.size(), " fields, but the header has ",
                           csv.header.size(), " columns"));
    for (size_t c = 0; c < fields.size(); ++c) {
      std::string_view f = fields[c];
      const std::string& name = csv.header[c];
      if (f.empty()) throw InputError(cat(file, " line ", line_no, ": column '", name, "' is empty"));
      const auto v = to_real(f);
      if (!v)
        throw InputError(
            cat(file, " line ", line_no, ": column '", name, "' ", number_problem(f), " (", lspbd::quoted(f), ")"));
      data.push_back(*v);
    }
    csv.lines.push_back(line_no);
  }
  if (!have_header) throw InputError(cat(file, ": the file is empty (expected a header row and data rows)"));
  if (csv.lines.empty()) throw InputError(cat(file, ": there is a header but no data rows"));
  const auto rows = static_cast<Index>(csv.lines.size());
  const auto cols = static_cast<Index>(csv.header.size());
  csv.values =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(data.data(), rows, cols);
  return csv;
}

}  // namespace detail

std::uintmax_t detail::check_input_file(const fs::path& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(cat(path.string(), ": no such file"));
  if (fs::is_directory(status)) throw InputError(cat(path.string(), ": is a directory, not a file"));
  const auto size = fs::file_size(path, ec);
  return ec ? 0 : size;
}

std::string read_file(const fs::path& path) {
  const auto size = detail::check_input_file(path);
  if (size > kMaxFileBytes)
    throw InputError(cat(path.string(), ": the file has ", size, " bytes, more than the limit of ", kMaxFileBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(cat(path.string(), ": cannot be opened for reading (", std::strerror(errno), ")"));
  // Read in blocks up to the limit: a device or pipe has no size to check first (/dev/zero never ends).
  std::string text;
  text.reserve(static_cast<size_t>(size));
  std::vector<char> block(1 << 16);
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    text.append(block.data(), static_cast<size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes)
      throw InputError(cat(path.string(), ": more than ", kMaxFileBytes,
                           " bytes read, the limit of a file (is it a device or an endless stream?)"));
  }
  if (in.bad()) throw InputError(cat(path.string(), ": read error"));
  return text;
}

namespace {

// One name for one file however it is written (t.csv, ./t.csv, a/../t.csv): weakly_canonical alone leaves a
// relative path whose first part does not exist as it is.
fs::path same_file_key(const fs::path& p) {
  std::error_code ec;
  const fs::path a = fs::absolute(p, ec);
  return fs::weakly_canonical(ec ? p : a, ec);
}

// `path` may be replaced by a new regular file: absent, or a regular file (a symlink to one is followed).
void check_replaceable(const fs::path& path) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return;
  if (fs::is_directory(st)) throw InputError(cat(path.string(), ": is a folder; name a file to write"));
  if (!fs::is_regular_file(st))
    throw InputError(cat(path.string(),
                         ": is not a regular file (a device, a pipe or a socket); lspbd writes an output by renaming "
                         "a finished file into place, which would replace it: name a regular file"));
}

// Removes a staged temporary file and its registration.
void remove_staged(const std::string& tmp) {
  const detail::StagingSignalsBlocked blocked;
  ::unlink(tmp.c_str());
  detail::unregister_staged_file(tmp);
}

// Writes `contents` to a new temporary file beside `path`, flushed to disk; returns its absolute name,
// registered for removal on a signal (lspbd/io/cleanup.hpp) until it is renamed or removed.
std::string stage_file(const fs::path& path, std::string_view contents) {
  check_replaceable(path);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  const fs::path abs_dir = fs::absolute(dir, ec);
  std::string tmpl = ((ec ? dir : abs_dir) / ("." + path.filename().string() + ".tmp-XXXXXX")).string();
  int fd = -1;
  {
    const detail::StagingSignalsBlocked blocked;  // made and registered as one step
    fd = ::mkstemp(tmpl.data());
    if (fd >= 0) detail::register_staged_file(tmpl);
  }
  if (fd < 0)
    throw InputError(cat(path.string(), ": cannot write in '", dir.string(), "' (", std::strerror(errno), ")"));
  const char* p = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      remove_staged(tmpl);
      throw InputError(cat(path.string(), ": write failed (", std::strerror(err), ")"));
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  // Permissions as an ordinary new file would get (mkstemp makes 0600).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    remove_staged(tmpl);
    throw InputError(cat(path.string(), ": write failed (", std::strerror(err), ")"));
  }
  return tmpl;
}

// Renames a staged temporary into place and drops its registration, as one step for a signal handler.
int rename_staged(const std::string& tmp, const fs::path& target) {
  const detail::StagingSignalsBlocked blocked;
  if (::rename(tmp.c_str(), target.c_str()) != 0) return errno;
  detail::unregister_staged_file(tmp);
  return 0;
}

}  // namespace

void write_file_atomic(const fs::path& path, std::string_view contents) {
  const std::string tmpl = stage_file(path, contents);
  if (const int err = rename_staged(tmpl, path); err != 0) {
    remove_staged(tmpl);
    throw InputError(cat(path.string(), ": cannot replace the file (", std::strerror(err), ")"));
  }
}

OutputStage::~OutputStage() {
  std::error_code ec;
  const detail::StagingSignalsBlocked blocked;
  if (!committed_) {
    for (const auto& [tmp, target] : staged_)
      if (!tmp.empty()) remove_staged(tmp);  // empty: its writing failed, and removed what it had made
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) fs::remove(*it, ec);  // only when empty
  }
  for (const auto& dir : made_) detail::unregister_made_folder(fs::absolute(dir, ec).string());
}

void OutputStage::check_folder(const fs::path& out) {
  if (out.empty()) throw InputError("an output folder named by an empty path: name a folder (new or existing)");
  std::error_code ec;
  const auto st = fs::status(out, ec);
  if (!ec && fs::exists(st) && !fs::is_directory(st))
    throw InputError(
        cat(out.string(), ": exists and is not a folder; name a folder (new or existing) for the outputs"));
  for (fs::path p = out.parent_path(); !p.empty(); p = p.parent_path()) {
    const auto s = fs::status(p, ec);
    if (!ec && fs::exists(s)) {
      if (!fs::is_directory(s)) throw InputError(cat(out.string(), ": '", p.string(), "' is not a folder"));
      break;
    }
    if (p == p.parent_path()) break;
  }
}

void OutputStage::check_file(const fs::path& path, const std::vector<fs::path>& others) {
  if (path.empty()) throw InputError("an output file named by an empty path: name a file to write");
  check_replaceable(path);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(cat(path.string(), ": the folder '", dir.string(), "' does not exist"));
  const fs::path me = same_file_key(path);
  for (const auto& o : others)
    if (!o.empty() && same_file_key(o) == me)
      throw InvalidArgument(cat(path.string(), ": named for two outputs of this command (each needs its own file)"));
}

void OutputStage::file(const fs::path& path, std::string_view contents) {
  const fs::path me = same_file_key(path);
  size_t slot = 0;
  {  // the target claimed and its folders made under the lock; the writing, the long part, outside it
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [tmp, target] : staged_)
      if (!target.empty() && same_file_key(target) == me)
        throw InvalidArgument(cat(path.string(), ": named for two outputs of this command (each needs its own file)"));
    make_folders_for(path);
    slot = staged_.size();
    staged_.emplace_back(std::string(), path);
  }
  std::string tmp;
  try {
    tmp = stage_file(path, contents);
  } catch (...) {  // nothing staged (stage_file removed its temporary): the target is free again
    const std::lock_guard<std::mutex> lock(mutex_);
    staged_[slot].second.clear();
    throw;
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  staged_[slot].first = std::move(tmp);
}

void OutputStage::in_parallel(int count, int threads, const std::function<void(int)>& job) {
  // Blocked here, the signals are blocked in the workers too (they inherit this thread's mask), so no thread
  // takes one between a file's creation and its registration; it is delivered when this scope ends.
  const detail::StagingSignalsBlocked blocked;
  parallel_for(count, threads, job);
}

void OutputStage::make_folders_for(const fs::path& path) {
  std::error_code ec;
  if (path.has_parent_path()) {
    std::vector<fs::path> missing;  // innermost first
    for (fs::path p = path.parent_path(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
      missing.push_back(p);
      if (p == p.parent_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
      const detail::StagingSignalsBlocked blocked;  // made and registered as one step
      if (!fs::create_directory(*it, ec) && ec)
        throw InputError(cat(path.string(), ": cannot make the folder '", it->string(), "' (", ec.message(), ")"));
      made_.push_back(*it);
      detail::register_made_folder(fs::absolute(*it, ec).string());
    }
  }
}

void OutputStage::commit() {
  // Every file into place before a signal is taken: an interrupted command leaves all its outputs or none.
  const detail::StagingSignalsBlocked blocked;
  for (const auto& [tmp, target] : staged_) {
    if (tmp.empty()) continue;  // a file() that failed
    if (const int err = rename_staged(tmp, target); err != 0)
      throw InputError(cat(target.string(), ": cannot replace the file (", std::strerror(err), ")"));
  }
  committed_ = true;
}

NamedMatrix read_matrix_csv(const fs::path& path) {
  auto csv = detail::parse_numeric_csv(read_file(path), path.string());
  return NamedMatrix{std::move(csv.header), std::move(csv.values)};
}

namespace {

// What the CSV reader refuses is refused before it is written: a name it would not read back the same, a
// name twice, a value that is not finite.
void check_writable(const std::vector<std::string>& names, const Eigen::Ref<const Eigen::MatrixXd>& values,
                    const std::string& where) {
  const std::string at = where.empty() ? "" : where + ": ";
  std::set<std::string> seen;
  for (const auto& n : names) {
    if (!is_plain_name(n) || n.size() > kMaxNameBytes || !is_utf8(n))
      throw InvalidArgument(cat(at, "column name ", lspbd::quoted(n), " cannot be written to CSV (empty, longer than ",
                                kMaxNameBytes,
                                " bytes, not UTF-8, or a quote, comma, control character or edge space in it)"));
    if (!seen.insert(n).second)
      throw InvalidArgument(
          cat(at, "column name ", lspbd::quoted(n), " appears twice: the CSV could not be read back"));
  }
  for (Index c = 0; c < values.cols(); ++c)
    for (Index r = 0; r < values.rows(); ++r)
      if (!std::isfinite(values(r, c)))
        throw InvalidArgument(cat(at, "column ", lspbd::quoted(c < static_cast<Index>(names.size()) ? names[c] : "?"),
                                  ", row ", r + 1, " is ", values(r, c),
                                  ": a CSV holds finite numbers only (the readers refuse the rest)"));
}

}  // namespace

std::string format_matrix_csv(const NamedMatrix& table, const std::string& where) {
  check_writable(table.names, table.values, where);
  std::string out;
  for (size_t c = 0; c < table.names.size(); ++c) out += (c ? "," : "") + table.names[c];
  out += '\n';
  out.reserve(out.size() + static_cast<size_t>(table.values.size()) * 20);  // ~18 characters a number, and a comma
  for (Index r = 0; r < table.values.rows(); ++r) {
    for (Index c = 0; c < table.values.cols(); ++c) {
      if (c) out += ',';
      detail::append_double(out, table.values(r, c));
    }
    out += '\n';
  }
  return out;
}

void write_matrix_csv(const fs::path& path, const NamedMatrix& table) {
  if (static_cast<Index>(table.names.size()) != table.values.cols())
    throw InvalidArgument(cat(path.string(), ": ", table.names.size(), " names for ", table.values.cols(), " columns"));
  write_file_atomic(path, format_matrix_csv(table, path.string()));
}

Demonstrations read_demonstrations_csv(const fs::path& path, const DemoCsvOptions& options) {
  const std::string file = path.string();
  const auto csv = detail::parse_numeric_csv(read_file(path), file);
  std::map<std::string, Index> col;
  for (size_t c = 0; c < csv.header.size(); ++c) col[csv.header[c]] = static_cast<Index>(c);
  for (const char* required : {"demo", "t"})
    if (!col.count(required))
      throw InputError(cat(file, ": column '", required, "' is missing (a demonstration CSV needs 'demo' and 't')"));

  std::vector<std::string> names = options.columns;
  if (names.empty()) {
    for (const auto& h : csv.header)
      if (h != "demo" && h != "t" && h.rfind("d_", 0) != 0 && h.rfind("dd_", 0) != 0) names.push_back(h);
  }
  if (names.empty()) throw InputError(cat(file, ": no position columns (only 'demo' and 't')"));
  std::vector<Index> pcol, vcol, acol;
  for (const auto& n : names) {
    if (!col.count(n)) throw InputError(cat(file, ": column '", n, "' is missing"));
    if (n == "demo" || n == "t") throw InputError(cat(file, ": '", n, "' cannot be a position column"));
    pcol.push_back(col[n]);
    if (col.count("d_" + n)) vcol.push_back(col["d_" + n]);
    if (col.count("dd_" + n)) acol.push_back(col["dd_" + n]);
  }
  // Recorded derivatives are all or nothing, so every sample has the same kind.
  if (!vcol.empty() && vcol.size() != pcol.size())
    throw InputError(cat(file, ": recorded velocities 'd_<name>' exist for some position columns but not all"));
  if (!acol.empty() && acol.size() != pcol.size())
    throw InputError(cat(file, ": recorded accelerations 'dd_<name>' exist for some position columns but not all"));

  const Index did = col["demo"], tid = col["t"];
  // A demo's rows resuming after another's: the rows are interleaved (sample 1 of each, then sample 2 of
  // each...). Said first, before a demo looks one sample long.
  std::set<double> ended;
  for (Index r = 1; r < csv.values.rows(); ++r) {
    const double previous = csv.values(r - 1, did), id = csv.values(r, did);
    if (id == previous) continue;
    ended.insert(previous);
    if (ended.count(id))
      throw InputError(cat(file, " line ", csv.lines[r], ": the rows of demo ", id, " resume after rows of demo ",
                           previous,
                           ": the demonstrations' rows are interleaved or out of order; put each demo's "
                           "rows together, in time order (sort by demo, then t)"));
  }
  Demonstrations out;
  out.names = names;
  out.unit = csv.unit;
  Index r = 0;
  const Index rows = csv.values.rows();
  while (r < rows) {
    const double idv = csv.values(r, did);
    if (idv != std::floor(idv) || std::abs(idv) > 1e9)
      throw InputError(cat(file, " line ", csv.lines[r], ": column 'demo' is not an integer (", idv, ")"));
    const int id = static_cast<int>(idv);
    Index e = r;
    while (e < rows && csv.values(e, did) == idv) ++e;
    const Index n = e - r;
    Demonstration d;
    d.id = id;
    d.t = csv.values.block(r, tid, n, 1);
    d.x.resize(n, static_cast<Index>(pcol.size()));
    for (size_t k = 0; k < pcol.size(); ++k) d.x.col(static_cast<Index>(k)) = csv.values.block(r, pcol[k], n, 1);
    if (!vcol.empty()) {
      d.xdot.resize(n, d.x.cols());
      for (size_t k = 0; k < vcol.size(); ++k) d.xdot.col(static_cast<Index>(k)) = csv.values.block(r, vcol[k], n, 1);
    }
    if (!acol.empty()) {
      d.xddot.resize(n, d.x.cols());
      for (size_t k = 0; k < acol.size(); ++k) d.xddot.col(static_cast<Index>(k)) = csv.values.block(r, acol[k], n, 1);
    }
    for (Index i = 1; i < n; ++i)
      if (!(d.t(i) > d.t(i - 1)))
        throw InputError(cat(file, " line ", csv.lines[r + i], ": column 't' is not increasing in demo ", id, " (",
                             d.t(i), " after ", d.t(i - 1), ")"));
    if (n < 3)
      throw InputError(cat(file, " line ", csv.lines[r], ": demo ", id, " has ", n,
                           " samples; at least 3 are needed (two differences)"));
    out.demos.push_back(std::move(d));
    r = e;
  }
  return out;
}

void write_demonstrations_csv(const fs::path& path, const Demonstrations& demos) {
  write_file_atomic(path, format_demonstrations_csv(demos));
}

std::string format_demonstrations_csv(const Demonstrations& demos) {
  demos.validate();
  std::string out = demos.unit.empty() ? "" : "# units: " + demos.unit + "\n";
  out += "demo,t";
  const bool vel = demos.demos.front().xdot.size() != 0;
  const bool acc = demos.demos.front().xddot.size() != 0;
  std::vector<std::string> header{"demo", "t"};
  for (const char* prefix : {"", "d_", "dd_"})
    if (prefix[0] == 0 || (prefix[1] == '_' ? vel : acc))
      for (const auto& n : demos.names) header.push_back(prefix + n);
  check_writable(header, Eigen::MatrixXd(0, static_cast<Index>(header.size())), "");
  for (const auto& n : demos.names)
    if (n == "demo" || n == "t" || n.rfind("d_", 0) == 0 || n.rfind("dd_", 0) == 0)
      throw InvalidArgument(
          cat("position name ", lspbd::quoted(n),
              " cannot be written: the reader takes 'demo', 't', 'd_*' and 'dd_*' for other columns"));
  for (const auto& n : demos.names) out += "," + n;
  if (vel)
    for (const auto& n : demos.names) out += ",d_" + n;
  if (acc)
    for (const auto& n : demos.names) out += ",dd_" + n;
  out += '\n';
  for (const auto& d : demos.demos) {
    for (Index i = 0; i < d.samples(); ++i) {
      auto put = [&](const Eigen::MatrixXd& m) {
        for (Index c = 0; c < m.cols(); ++c) {
          out += ',';
          detail::append_double(out, m(i, c));
        }
      };
      out += std::to_string(d.id);
      out += ',';
      detail::append_double(out, d.t(i));
      put(d.x);
      if (vel) put(d.xdot);
      if (acc) put(d.xddot);
      out += '\n';
    }
  }
  return out;
}

Demonstrations read_demonstrations(const fs::path& path, const DemoCsvOptions& options) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".yaml" || ext == ".yml")
    throw InputError(cat(path.string(),
                         ": a YAML file (a task?) where demonstrations are expected: give a CSV "
                         "(demo,t,<positions>) or a LASA .mat file; a task goes to --task, and "
                         "`lspbd generate-demos --task FILE -o demos.csv` draws its demonstrations"));
  if (ext == ".mat") {
    if (!options.columns.empty())
      throw InvalidArgument(cat(path.string(), ": column selection applies to CSV files, not .mat"));
    return read_lasa_mat(path);
  }
  return read_demonstrations_csv(path, options);
}

}  // namespace lspbd
