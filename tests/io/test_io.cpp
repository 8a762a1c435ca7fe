// Readers and writers: good files, every bad-input case by its message, LASA files as they are.
#include <gtest/gtest.h>
#include <matio.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/io/cleanup.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/io/model_file.hpp"
#include "support/lasa_like.hpp"
#include "support/matrix_compare.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;
using lspbd::test::near;
using lspbd::test::TempDir;

namespace {

std::string demo_error(const TempDir& dir, const std::string& text, const DemoCsvOptions& opt = {}) {
  const auto p = dir.write_text("demos.csv", text);
  try {
    (void)read_demonstrations_csv(p, opt);
  } catch (const InputError& e) {
    std::string m = e.what();
    const std::string prefix = p.string();
    if (m.rfind(prefix, 0) == 0) m = "demos.csv" + m.substr(prefix.size());  // path-independent
    return m;
  }
  return "no error";
}

}  // namespace

TEST(DemoCsv, ReadsDemosInOrderWithSelectedColumns) {
  TempDir dir;
  const auto p = dir.write_text("demos.csv",
                                "# two demos\n"
                                "demo,t,x,y,z\n"
                                "3,0.0,1,2,3\n3,0.5,1.5,2,3\n3,1.0,2,2,3\n"
                                "1,0.0,-1,0,0\n1,0.2,-0.5,0,0\n1,0.4,0,0,0\n1,0.6,0.5,0,0\n");
  const Demonstrations all = read_demonstrations_csv(p);
  ASSERT_EQ(all.demos.size(), 2u);
  EXPECT_EQ(all.names, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(all.demos[0].id, 3);
  EXPECT_EQ(all.demos[1].samples(), 4);
  EXPECT_EQ(all.demos[1].x(3, 0), 0.5);
  EXPECT_EQ(all.demos[0].xdot.size(), 0);
  const Demonstrations zy = read_demonstrations_csv(p, {{"z", "y"}});
  EXPECT_EQ(zy.names, (std::vector<std::string>{"z", "y"}));
  EXPECT_EQ(zy.demos[0].x(0, 0), 3.0);
  EXPECT_EQ(zy.demos[0].x(0, 1), 2.0);
}

TEST(DemoCsv, TheUnitCommentBeforeTheHeaderIsRead) {
  TempDir dir;
  const std::string body = "demo,t,x\n1,0,0\n1,1,1\n1,2,2\n";
  // Blank and whitespace-only lines around the comment are skipped, not read as a comment.
  EXPECT_EQ(read_demonstrations_csv(dir.write_text("a.csv", "\n  \n# units: m\n\n" + body)).unit, "m");
  EXPECT_EQ(read_demonstrations_csv(dir.write_text("b.csv", "#unit:mm\n" + body)).unit, "mm");
  EXPECT_EQ(read_demonstrations_csv(dir.write_text("c.csv", "\n#\n# two demos\n" + body)).unit, "");
  // After the header a comment is data's annotation, not the file's unit.
  EXPECT_EQ(read_demonstrations_csv(dir.write_text("d.csv", body + "# units: m\n")).unit, "");
  // A value that is not a unit name is not taken.
  EXPECT_EQ(read_demonstrations_csv(dir.write_text("e.csv", "# units: metres per 2\n" + body)).unit, "");
}

TEST(DemoCsv, ReadsRecordedVelocities) {
  TempDir dir;
  const auto p = dir.write_text("demos.csv", "demo,t,x,d_x\n0,0,0,1\n0,1,1,1\n0,2,2,0\n");
  const Demonstrations d = read_demonstrations_csv(p);
  EXPECT_EQ(d.names, std::vector<std::string>{"x"});
  ASSERT_EQ(d.demos[0].xdot.rows(), 3);
  EXPECT_EQ(d.demos[0].xdot(2, 0), 0.0);
  EXPECT_EQ(d.demos[0].xddot.size(), 0);
}

TEST(DemoCsv, WriteThenReadIsExact) {
  TempDir dir;
  Demonstrations d;
  d.names = {"p", "q"};
  std::mt19937 rng(1);
  std::normal_distribution<double> n;
  for (int k = 0; k < 2; ++k) {
    Demonstration demo;
    demo.id = k + 1;
    demo.t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.4 + k);
    demo.x.resize(5, 2);
    for (int i = 0; i < 10; ++i) demo.x.data()[i] = n(rng) * 1e3;
    d.demos.push_back(demo);
  }
  write_demonstrations_csv(dir.path() / "d.csv", d);
  const Demonstrations r = read_demonstrations_csv(dir.path() / "d.csv");
  ASSERT_EQ(r.demos.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(near(r.demos[k].x, d.demos[k].x, 0));
    EXPECT_TRUE(near(r.demos[k].t, d.demos[k].t, 0));
  }
}

TEST(DemoCsv, BadInputMessagesNameFileLineAndColumn) {
  TempDir dir;
  EXPECT_EQ(demo_error(dir, ""), "demos.csv: the file is empty (expected a header row and data rows)");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n"), "demos.csv: there is a header but no data rows");
  EXPECT_EQ(demo_error(dir, "demo,t,x,y\n0,0,1,2\n0,1,2,abc\n"),
            "demos.csv line 3: column 'y' is not a number ('abc')");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1\n0,1,nan\n"), "demos.csv line 3: column 'x' is not finite ('nan')");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1\n0,1,-inf\n"), "demos.csv line 3: column 'x' is not finite ('-inf')");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1\n0,1\n"), "demos.csv line 3: 2 fields, but the header has 3 columns");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1\n0,1,2,3\n"), "demos.csv line 3: 4 fields, but the header has 3 columns");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1\n0,0.5,2\n0,0.5,3\n"),
            "demos.csv line 4: column 't' is not increasing in demo 0 (0.5 after 0.5)");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1\n0,1,2\n"),
            "demos.csv line 2: demo 0 has 2 samples; at least 3 are needed (two differences)");
  EXPECT_EQ(demo_error(dir, "demo,x\n0,1\n"),
            "demos.csv: column 't' is missing (a demonstration CSV needs 'demo' and 't')");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1\n0,1,1\n0,2,1\n", {{"x", "y"}}), "demos.csv: column 'y' is missing");
  EXPECT_EQ(demo_error(dir, "demo,t\n0,0\n"), "demos.csv: no position columns (only 'demo' and 't')");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0.5,0,1\n"), "demos.csv line 2: column 'demo' is not an integer (0.5)");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1\n0,1,1\n0,2,1\n1,0,1\n1,1,1\n1,2,1\n0,3,1\n"),
            "demos.csv line 8: the rows of demo 0 resume after rows of demo 1: the demonstrations' rows are "
            "interleaved or out of order; put each demo's rows together, in time order (sort by demo, then t)");
  // Two demos' rows alternating: said as such, not as a demo of 1 sample.
  EXPECT_EQ(demo_error(dir, "demo,t,x\n1,0,1\n2,0,5\n1,1,2\n2,1,6\n1,2,3\n2,2,7\n"),
            "demos.csv line 4: the rows of demo 1 resume after rows of demo 2: the demonstrations' rows are "
            "interleaved or out of order; put each demo's rows together, in time order (sort by demo, then t)");
  EXPECT_EQ(demo_error(dir, "demo,t,x,x\n0,0,1,1\n"), "demos.csv line 1: column 'x' appears twice in the header");
  EXPECT_EQ(demo_error(dir, "demo,t,x,y,d_x\n0,0,1,1,1\n"),
            "demos.csv: recorded velocities 'd_<name>' exist for some position columns but not all");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,\n"), "demos.csv line 2: column 'x' is empty");
  EXPECT_EQ(demo_error(dir, "demo,t,x\n0,0,1e999\n"), "demos.csv line 2: column 'x' is out of range ('1e999')");
}

TEST(Files, MissingAndDirectoryAreNamed) {
  TempDir dir;
  try {
    (void)read_matrix_csv(dir.path() / "nope.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir.path() / "nope.csv").string() + ": no such file");
  }
  try {
    (void)read_demonstrations(dir.path());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.path().string() + ": is a directory, not a file");
  }
}

TEST(MatrixCsv, RoundTripIsBitExact) {
  TempDir dir;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  NamedMatrix m{{"a", "b", "c"}, Eigen::MatrixXd(50, 3)};
  for (int i = 0; i < m.values.size(); ++i) m.values.data()[i] = u(rng) * std::pow(10.0, 40 * u(rng));
  write_matrix_csv(dir.path() / "m.csv", m);
  const NamedMatrix r = read_matrix_csv(dir.path() / "m.csv");
  EXPECT_EQ(r.names, m.names);
  EXPECT_TRUE(near(r.values, m.values, 0));
}

// A byte order mark is skipped at the start of a file only; one inside a name (found by fuzz_matrix_csv: a
// blank line, then a header of two marks) is refused, by the reader and by the writer, since a written header
// that began with it would be read back as another name.
TEST(MatrixCsv, AByteOrderMarkInANameIsRefused) {
  TempDir dir;
  const std::string bom = "\xEF\xBB\xBF";
  const NamedMatrix m = read_matrix_csv(dir.write_text("ok.csv", bom + "a,b\n1,2\n"));
  EXPECT_EQ(m.names, (std::vector<std::string>{"a", "b"}));
  for (const std::string text : {"\n" + bom + bom + "\n.6\n.6\n", bom + bom + "a\n1\n", "a," + bom + "b\n1,2\n"}) {
    try {
      (void)read_matrix_csv(dir.write_text("m.csv", text));
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("byte order mark in its name"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(write_matrix_csv(dir.path() / "w.csv", {{bom + "a"}, Eigen::MatrixXd::Zero(1, 1)}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "w.csv"));
}

// Writers vs readers (issue 18, class 11): whatever a writer emits, its reader takes back exactly; what the
// reader would refuse, the writer refuses first.
TEST(MatrixCsv, ExtremeFiniteValuesRoundTripExactly) {
  TempDir dir;
  const double sub = std::numeric_limits<double>::denorm_min();
  NamedMatrix m{{"a"}, Eigen::MatrixXd(7, 1)};
  m.values << 1e308, -1.7976931348623157e308, sub, -sub, 2.2250738585072014e-308, -0.0, 0.1;
  write_matrix_csv(dir.path() / "m.csv", m);
  const NamedMatrix r = read_matrix_csv(dir.path() / "m.csv");
  ASSERT_EQ(r.values.rows(), 7);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(r.values(i, 0), m.values(i, 0)) << "row " << i;
    EXPECT_EQ(std::signbit(r.values(i, 0)), std::signbit(m.values(i, 0))) << "row " << i;
  }
}

TEST(MatrixCsv, WriterRefusesWhatTheReaderRefuses) {
  TempDir dir;
  const auto fails = [&](const NamedMatrix& m) {
    try {
      write_matrix_csv(dir.path() / "w.csv", m);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(fails({{"a", "a"}, Eigen::MatrixXd::Zero(2, 2)}).find("'a' appears twice"), std::string::npos);
  Eigen::MatrixXd inf = Eigen::MatrixXd::Zero(2, 1);
  inf(1, 0) = INFINITY;
  EXPECT_NE(fails({{"a"}, inf}).find("column 'a', row 2 is inf"), std::string::npos);
  inf(1, 0) = NAN;
  EXPECT_NE(fails({{"a"}, inf}).find("row 2 is nan"), std::string::npos);
  EXPECT_NE(fails({{"x\xe9"}, Eigen::MatrixXd::Zero(1, 1)}).find("cannot be written"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "w.csv"));
}

TEST(DemoCsv, WriterRefusesNamesTheReaderTakesForOtherColumns) {
  TempDir dir;
  Demonstrations d;
  d.names = {"x", "d_x"};
  Demonstration one;
  one.t = Eigen::VectorXd::LinSpaced(4, 0, 0.3);
  one.x = Eigen::MatrixXd::Zero(4, 2);
  d.demos.push_back(one);
  EXPECT_THROW(write_demonstrations_csv(dir.path() / "d.csv", d), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "d.csv"));
  d.names = {"x", "y"};
  write_demonstrations_csv(dir.path() / "d.csv", d);
  const Demonstrations r = read_demonstrations_csv(dir.path() / "d.csv");
  EXPECT_EQ(r.names, d.names);
  EXPECT_TRUE(near(r.demos.at(0).x, one.x, 0));
}

TEST(ModelFile, WriterRefusesNonFiniteValues) {
  TempDir dir;
  nlohmann::json j{{"format", "f"}, {"version", 1}, {"model", {{"w", {1.0, INFINITY}}}}};
  try {
    write_versioned_json(dir.path() / "m.json", j);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("key 'model.w[1]'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "m.json"));
  j["model"]["w"][1] = 2.0;
  write_versioned_json(dir.path() / "m.json", j);
  EXPECT_EQ(read_versioned_json(dir.path() / "m.json", "f", 1), j);
}

TEST(AtomicWrite, ReplacesWholeFileAndLeavesNoTemporary) {
  TempDir dir;
  const auto p = dir.write_text("out.csv", "old contents\n");
  write_file_atomic(p, "new\n");
  EXPECT_EQ(read_file(p), "new\n");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
  EXPECT_THROW(write_file_atomic(dir.path() / "no-such-dir" / "x.csv", "x"), InputError);
}

namespace {
std::filesystem::path lasa_dir() {
  const char* env = std::getenv("LSPBD_LASA_DIR");
  return env ? std::filesystem::path(env) : std::filesystem::path(LSPBD_DEFAULT_LASA_DIR);
}
}  // namespace

TEST(LasaMat, ReadsAngleAsItIs) {
  const auto file = lasa_dir() / "Angle.mat";
  if (!std::filesystem::exists(file))
    GTEST_SKIP() << "LASA data not found at " << file << " (set LSPBD_LASA_DIR to a copy of the dataset)";
  const Demonstrations d = read_demonstrations(file);
  ASSERT_EQ(d.demos.size(), 7u);
  EXPECT_EQ(d.dim(), 2);
  for (const auto& demo : d.demos) {
    ASSERT_EQ(demo.samples(), 1000);
    // Properties of the dataset documented in shared/data/lasa/README.md, checked independently here:
    EXPECT_EQ(demo.x.row(999).norm(), 0.0);     // every demo ends at the target
    EXPECT_EQ(demo.xdot.row(999).norm(), 0.0);  // recorded vel is 0 at the last sample
    const double dt = demo.t(1) - demo.t(0);
    const Eigen::RowVectorXd fwd = (demo.x.row(11) - demo.x.row(10)) / dt;  // vel is a forward difference
    EXPECT_TRUE(near(demo.xdot.row(10), fwd, 1e-6, 1e-6));
  }
}

TEST(LasaMat, ReadsAFileOfTheDatasetsStructure) {
  // Runs without the dataset: a file of its structure with our own data.
  TempDir dir;
  const auto file = (dir.path() / "like.mat").string();
  ASSERT_TRUE(lspbd::test::write_lasa_like(file, 3, 40));
  const Demonstrations d = read_lasa_mat(file);
  ASSERT_EQ(d.demos.size(), 3u);
  EXPECT_EQ(d.names, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(d.demos[1].samples(), 40);
  EXPECT_NEAR(d.demos[1].x(0, 0), -110.0, 1e-12);
  EXPECT_EQ(d.demos[1].x.row(39).norm(), 0.0);
  EXPECT_NEAR(d.demos[0].xdot(5, 0), (d.demos[0].x(6, 0) - d.demos[0].x(5, 0)) / 0.01, 1e-9);  // recorded, as is
  EXPECT_EQ(d.demos[0].t(39), 0.39);
}

TEST(LasaMat, OtherStructuresAreRejected) {
  TempDir dir;
  const auto file = (dir.path() / "other.mat").string();
  {
    mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    double data[4] = {1, 2, 3, 4};
    size_t dims[2] = {2, 2};
    matvar_t* v = Mat_VarCreate("demos", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data, 0);
    Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE);
    Mat_VarFree(v);
    matvar_t* w = Mat_VarCreate("other", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data, 0);
    Mat_VarWrite(mat, w, MAT_COMPRESSION_NONE);
    Mat_VarFree(w);
    Mat_Close(mat);
  }
  try {
    (void)read_lasa_mat(file);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), file + ": 'demos' is not a cell array");
  }
  const auto text = dir.write_text("text.mat", "this is not a mat file at all, just some text");
  EXPECT_THROW((void)read_lasa_mat(text), InputError);
}

namespace {
std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void put_u32(std::string& b, size_t at, std::uint32_t v) { std::memcpy(&b[at], &v, 4); }  // little-endian host
std::uint32_t get_u32(const std::string& b, size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, &b[at], 4);
  return v;
}
// The offset of the first 8-byte-aligned tag (type, bytes) in b after byte 128.
size_t find_tag(const std::string& b, std::uint32_t type, std::uint32_t bytes) {
  for (size_t at = 128; at + 8 <= b.size(); at += 8)
    if (get_u32(b, at) == type && get_u32(b, at + 4) == bytes) return at;
  return std::string::npos;
}
std::string read_error(const std::string& file) {
  try {
    (void)read_lasa_mat(file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

// libmatio trusts a nested element's declared size and a matrix's dimensions: a 3 KB file declaring a
// huge field made it allocate and fill gigabytes. The reader checks the whole tree against the bytes first.
TEST(LasaMat, ANestedElementLargerThanItsParentIsRefused) {
  TempDir dir;
  const auto file = (dir.path() / "like.mat").string();
  ASSERT_TRUE(lspbd::test::write_lasa_like(file, 2, 20));
  std::string b = file_bytes(file);
  const size_t pos_data = find_tag(b, 9, 2 * 20 * 8);  // miDOUBLE, the first 2 x 20 'pos'
  ASSERT_NE(pos_data, std::string::npos);
  put_u32(b, pos_data + 4, 0x10000000);  // 256 MiB in a file of about 3 KB; the top-level size unchanged
  const std::string bad = dir.write_text("bad.mat", b).string();
  const std::string msg = read_error(bad);
  EXPECT_NE(msg.find("the element at byte " + std::to_string(pos_data) +
                     " declares 268435456 bytes, but its parent holds only"),
            std::string::npos)
      << msg;
}

TEST(LasaMat, DimensionsBeyondTheDataAreRefusedBeforeLibmatioAllocates) {
  TempDir dir;
  const auto file = (dir.path() / "like.mat").string();
  ASSERT_TRUE(lspbd::test::write_lasa_like(file, 2, 20));
  std::string b = file_bytes(file);
  // The dimensions element (miINT32, 8 bytes: 2 and 20) of the first 'pos': the next tag after its flags.
  size_t dims = std::string::npos;
  for (size_t at = 128; at + 16 <= b.size(); at += 8)
    if (get_u32(b, at) == 5 && get_u32(b, at + 4) == 8 && get_u32(b, at + 8) == 2 && get_u32(b, at + 12) == 20) {
      dims = at;
      break;
    }
  ASSERT_NE(dims, std::string::npos);
  put_u32(b, dims + 12, 0x7FFFFFF0);  // 2 x 2147483632 doubles: 32 GiB declared, 40 values held
  const std::string bad = dir.write_text("bad.mat", b).string();
  EXPECT_NE(read_error(bad).find("a matrix declaring 4294967264 values holds 40"), std::string::npos)
      << read_error(bad);
  // The fuzzer's 3 KB file that made libmatio allocate and fill 0.3-2 GB: refused, in a child whose peak
  // memory above its parent's is measured.
  const std::string oom = std::string(LSPBD_EXAMPLES_DIR) + "/../fuzz/seeds/fuzz_lasa_mat/regress-oom-3730e5b62d53";
  struct rusage before {};
  getrusage(RUSAGE_SELF, &before);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) _exit(read_error(oom).find(": not a complete .mat file: ") != std::string::npos ? 0 : 1);
  int status = 0;
  struct rusage child {};
  ASSERT_EQ(wait4(pid, &status, 0, &child), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_error(oom);
  EXPECT_LT(child.ru_maxrss - before.ru_maxrss, 64 * 1024) << "KB above the parent's peak";
}

TEST(LasaMat, ACompressedFileIsCheckedInsideToo) {
  TempDir dir;
  const auto file = (dir.path() / "z.mat").string();
  {  // the LASA structure, compressed (as MATLAB saves by default)
    mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    const char* fields[] = {"pos", "t", "vel", "acc", nullptr};
    size_t one[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct2(nullptr, 2, one, fields);
    double pos[6] = {-2, 1, -1, 0.5, 0, 0}, t[3] = {0, 0.1, 0.2}, vel[6] = {10, -5, 10, -5, 0, 0}, acc[6] = {};
    const double* parts[] = {pos, t, vel, acc};
    for (int f = 0; f < 4; ++f) {
      size_t dims[2] = {f == 1 ? 1u : 2u, 3};
      Mat_VarSetStructFieldByName(
          s, fields[f], 0,
          Mat_VarCreate(fields[f], MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(parts[f]), 0));
    }
    size_t dims[2] = {1, 1};
    matvar_t* cells[] = {s};
    matvar_t* cell = Mat_VarCreate("demos", MAT_C_CELL, MAT_T_CELL, 2, dims, cells, 0);
    ASSERT_EQ(Mat_VarWrite(mat, cell, MAT_COMPRESSION_ZLIB), 0);
    Mat_VarFree(cell);
    Mat_Close(mat);
  }
  const Demonstrations d = read_lasa_mat(file);
  ASSERT_EQ(d.demos.size(), 1u);
  EXPECT_EQ(d.demos[0].x(2, 0), 0.0);
  std::string b = file_bytes(file);
  ASSERT_EQ(get_u32(b, 128), 15u);  // miCOMPRESSED
  b.resize(b.size() - 6);           // the compressed stream cut short (the top-level size fixed to match)
  put_u32(b, 132, static_cast<std::uint32_t>(b.size() - 136));
  const std::string bad = dir.write_text("cut.mat", b).string();
  EXPECT_NE(read_error(bad).find("its compressed data are damaged or cut short"), std::string::npos) << read_error(bad);
}

namespace {
// Runs `body` in a child process that removes its staged outputs on a signal; its wait status (-1: no child).
int status_of_child(const std::function<void()>& body) {
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    remove_staged_outputs_on_signals();
    body();
    _exit(7);  // reached only when no signal ended the child
  }
  int status = 0;
  return waitpid(pid, &status, 0) == pid ? status : -1;
}
}  // namespace

// SIGTERM while outputs are staged: the handler removes the temporaries and the folders made for them,
// then the process ends by the signal. After commit() the outputs are all in place, none half.
TEST(OutputStage, ASignalRemovesTheStagedFilesAndFolders) {
  for (const bool commit : {false, true}) {
    TempDir dir;
    const int status = status_of_child([&] {
      OutputStage stage;
      stage.file(dir.path() / "new" / "deeper" / "a.csv", "a\n1\n");
      stage.file(dir.path() / "b.csv", "b\n2\n");
      if (commit) stage.commit();
      raise(SIGTERM);  // the handler re-raises with the default action: the child ends here
    });
    ASSERT_NE(status, -1);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
    std::vector<std::string> left;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path()))
      left.push_back(std::filesystem::relative(e.path(), dir.path()).string());
    std::sort(left.begin(), left.end());
    if (commit)
      EXPECT_EQ(left, (std::vector<std::string>{"b.csv", "new", "new/deeper", "new/deeper/a.csv"}));
    else
      EXPECT_TRUE(left.empty()) << left.front();
  }
}

// Files staged from parallel jobs (the experiment's trajectories): after commit() each holds what its job
// wrote, in the folders the jobs named; when one job fails, the stage left uncommitted removes every file
// and folder the others staged; one target named by two jobs is refused.
TEST(OutputStage, FilesStagedFromParallelJobsAreAllInPlaceOrNone) {
  constexpr int kFiles = 64;
  auto contents = [](int i) {
    return std::string(static_cast<size_t>(1000 + 37 * i), static_cast<char>('a' + i % 26));
  };
  auto name = [](int i) { return std::filesystem::path("sub" + std::to_string(i % 3)) / (std::to_string(i) + ".txt"); };
  {
    TempDir dir;
    OutputStage stage;
    stage.in_parallel(kFiles, 4, [&](int i) { stage.file(dir.path() / "out" / name(i), contents(i)); });
    stage.commit();
    for (int i = 0; i < kFiles; ++i) EXPECT_EQ(file_bytes((dir.path() / "out" / name(i)).string()), contents(i)) << i;
    int entries = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path())) entries += e.is_regular_file();
    EXPECT_EQ(entries, kFiles);  // no temporary left beside them
  }
  {
    TempDir dir;
    {
      OutputStage stage;
      EXPECT_THROW(stage.in_parallel(kFiles, 4,
                                     [&](int i) {
                                       if (i == 40) throw InputError("job 40 failed");
                                       stage.file(dir.path() / "out" / name(i), contents(i));
                                     }),
                   InputError);
    }
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
  }
  {
    TempDir dir;
    OutputStage stage;
    std::atomic<int> refused{0};
    stage.in_parallel(8, 4, [&](int) {
      try {
        stage.file(dir.path() / "same.txt", "x");
      } catch (const InvalidArgument&) {
        ++refused;
      }
    });
    EXPECT_EQ(refused.load(), 7);
    stage.commit();
    EXPECT_EQ(file_bytes((dir.path() / "same.txt").string()), "x");
  }
}

// SIGTERM sent while jobs stage files in parallel waits until they have all ended (each file registered),
// then removes every temporary and folder, and the process ends by the signal.
TEST(OutputStage, ASignalDuringParallelStagingLeavesNothing) {
  TempDir dir;
  const int status = status_of_child([&] {
    OutputStage stage;
    stage.in_parallel(200, 4, [&](int i) {
      if (i == 100) ::kill(::getpid(), SIGTERM);  // to the process: held back in every worker
      stage.file(dir.path() / "out" / (std::to_string(i) + ".csv"), std::string(5000, 'x'));
    });  // the signal is delivered as in_parallel returns: the child ends here
  });
  ASSERT_NE(status, -1);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}
