// LASA handwriting `.mat` reader, through libmatio: the files are read as they are (licence: no
// conversion of them is stored anywhere by lspbd).
#include <matio.h>

#include <cstdint>
#include <memory>
#include <string>

#include "core/detail/files.hpp"
#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"

namespace lspbd {
namespace {
using detail::cat;
using Eigen::Index;

// A MAT v5 file is a 128-byte header and then elements, each an 8-byte tag (type, byte count) and its data.
// libmatio reads an element cut short by the end of the file without a word, leaving the missing values
// uninitialised, so every top-level element's declared size is checked against the file's real size first.
// Returns "" or the problem.
std::string truncation_problem(const std::string& bytes) {
  if (bytes.size() < 128) return {};  // no v5 header: libmatio refuses it as not a .mat file
  const bool little = bytes[126] == 'I' && bytes[127] == 'M';
  const bool big = bytes[126] == 'M' && bytes[127] == 'I';
  if (!little && !big) return {};  // not v5 (v7.3 is HDF5): libmatio judges it
  const auto u32 = [&](size_t at) {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const auto b = static_cast<unsigned char>(bytes[at + static_cast<size_t>(little ? 3 - k : k)]);
      v = (v << 8) | b;
    }
    return v;
  };
  constexpr std::uint32_t kCompressed = 15;
  for (size_t at = 128; at < bytes.size();) {
    if (bytes.size() - at < 8) return cat("it ends inside an element's tag at byte ", at);
    const std::uint32_t type = u32(at);
    if (type >> 16) {  // the small element format: the data sit in the tag
      at += 8;
      continue;
    }
    const std::uint64_t n = u32(at + 4);
    if (n > bytes.size() - at - 8)
      return cat("the element at byte ", at, " declares ", n, " bytes, but the file holds only ", bytes.size() - at - 8,
                 " after its tag (a truncated file?)");
    at += 8 + n;
    if (type != kCompressed) at += (8 - n % 8) % 8;  // uncompressed elements are padded to 8 bytes
  }
  return {};
}

struct MatCloser {
  void operator()(mat_t* m) const noexcept { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const noexcept { Mat_VarFree(v); }
};

// A real double matrix field of a struct, rows x cols as stored (column-major, as MATLAB).
Eigen::MatrixXd double_field(matvar_t* s, const char* field, const std::string& where) {
  matvar_t* f = Mat_VarGetStructFieldByName(s, field, 0);
  if (!f) throw InputError(cat(where, ": field '", field, "' is missing"));
  if (f->class_type != MAT_C_DOUBLE || f->isComplex || f->rank != 2 || !f->data)
    throw InputError(cat(where, ": field '", field, "' is not a real double matrix"));
  const size_t r = f->dims[0], c = f->dims[1];
  // A LASA recording holds about 10^4 values a field: a header declaring more than 10^7 is not one, and is
  // refused before anything is copied (a few bytes of a file could otherwise ask for gigabytes).
  //! Limit: the values one field of a LASA .mat file may declare (rows x columns).
  constexpr size_t kMaxValues = 10'000'000;
  if (c != 0 && r > kMaxValues / c)
    throw InputError(cat(where, ": field '", field, "' declares ", r, " x ", c, " values, more than the ", kMaxValues,
                         " a demonstration file may hold"));
  if (f->nbytes < r * c * sizeof(double))
    throw InputError(cat(where, ": field '", field, "' holds fewer values than it declares (a truncated file?)"));
  const auto rows = static_cast<Index>(r), cols = static_cast<Index>(c);
  return Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(f->data), rows, cols);
}

}  // namespace

Demonstrations read_lasa_mat(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (detail::check_input_file(path) == 0) throw InputError(cat(file, ": the file is empty (not a .mat file)"));
  if (const std::string problem = truncation_problem(read_file(path)); !problem.empty())
    throw InputError(cat(file, ": not a complete .mat file: ", problem));
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw InputError(cat(file, ": not a MATLAB .mat file that libmatio can read"));
  std::unique_ptr<matvar_t, VarFreer> demos(Mat_VarRead(mat.get(), "demos"));
  if (!demos) throw InputError(cat(file, ": no variable 'demos' (a LASA file has a 'demos' cell array)"));
  if (demos->class_type != MAT_C_CELL) throw InputError(cat(file, ": 'demos' is not a cell array"));
  size_t count = 1;
  for (int k = 0; k < demos->rank; ++k) count *= demos->dims[k];
  if (count == 0) throw InputError(cat(file, ": 'demos' is empty"));

  Demonstrations out;
  for (size_t i = 0; i < count; ++i) {
    const std::string where = cat(file, ": demos{", i + 1, "}");
    matvar_t* s = Mat_VarGetCell(demos.get(), static_cast<int>(i));
    if (!s || s->class_type != MAT_C_STRUCT) throw InputError(cat(where, " is not a struct"));
    // libmatio trusts the file: check the struct has its fields before asking for one (a fuzzer found a
    // crafted file whose struct had none).
    size_t members = 1;
    for (int k = 0; k < s->rank; ++k) members *= s->dims[k];
    const unsigned nfields = Mat_VarGetNumberOfFields(s);
    char* const* names = Mat_VarGetStructFieldnames(s);
    bool named = names != nullptr;
    for (unsigned f = 0; named && f < nfields; ++f) named = names[f] != nullptr;
    if (!s->data || members < 1 || nfields < 1 || !named) throw InputError(cat(where, " is a struct without fields"));
    const Eigen::MatrixXd pos = double_field(s, "pos", where);  // d x N
    const Eigen::MatrixXd t = double_field(s, "t", where);      // 1 x N
    const Eigen::MatrixXd vel = double_field(s, "vel", where);
    const Eigen::MatrixXd acc = double_field(s, "acc", where);
    const Index d = pos.rows(), n = pos.cols();
    if (t.size() != n || t.rows() != 1)
      throw InputError(cat(where, ": 't' is ", t.rows(), " x ", t.cols(), ", expected 1 x ", n, " like 'pos'"));
    if (vel.rows() != d || vel.cols() != n || acc.rows() != d || acc.cols() != n)
      throw InputError(cat(where, ": 'vel' and 'acc' must be ", d, " x ", n, " like 'pos'"));
    if (i == 0) {
      for (Index k = 0; k < d; ++k) out.names.push_back(cat("x", k + 1));
    } else if (d != out.dim()) {
      throw InputError(cat(where, ": 'pos' has ", d, " rows, demos{1} has ", out.dim()));
    }
    Demonstration demo;
    demo.id = static_cast<int>(i + 1);
    demo.t = t.transpose();
    demo.x = pos.transpose();
    demo.xdot = vel.transpose();
    demo.xddot = acc.transpose();
    out.demos.push_back(std::move(demo));
  }
  try {
    out.validate();
  } catch (const InvalidArgument& e) {
    throw InputError(cat(file, ": ", e.what()));
  }
  return out;
}

}  // namespace lspbd
