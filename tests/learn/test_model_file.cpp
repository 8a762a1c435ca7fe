// Model files: exact round trip, and clear errors for another format, an unknown version, a truncated file.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/io/model_file.hpp"
#include "lspbd/learn/lssvm_file.hpp"
#include "support/matrix_compare.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;
using lspbd::test::near;
using lspbd::test::TempDir;

namespace {
LssvmFile sample_model() {
  std::mt19937 rng(8);
  std::normal_distribution<double> n;
  Eigen::MatrixXd X(30, 3), Y(30, 2);
  for (int i = 0; i < X.size(); ++i) X.data()[i] = n(rng);
  for (int i = 0; i < Y.size(); ++i) Y.data()[i] = n(rng);
  return {Lssvm::fit(X, Y, {1.3, 7.0}), {"a", "b", "c"}, {"u", "v"}};
}

std::string load_error(const std::filesystem::path& p) {
  try {
    (void)load_lssvm(p);
  } catch (const InputError& e) {
    return std::string(e.what()).substr(p.string().size());
  }
  return "no error";
}
}  // namespace

TEST(ModelFile, RoundTripPredictsBitForBit) {
  TempDir dir;
  const LssvmFile f = sample_model();
  save_lssvm(dir.path() / "m.json", f);
  const LssvmFile g = load_lssvm(dir.path() / "m.json");
  EXPECT_EQ(g.input_names, f.input_names);
  EXPECT_EQ(g.output_names, f.output_names);
  EXPECT_EQ(g.model.params().sigma, 1.3);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Random(10, 3);
  EXPECT_TRUE(near(g.model.predict(Q), f.model.predict(Q), 0));
}

TEST(ModelFile, RejectsOtherFormatsVersionsAndTruncation) {
  TempDir dir;
  save_lssvm(dir.path() / "m.json", sample_model());
  const std::string good = read_file(dir.path() / "m.json");
  EXPECT_EQ(load_error(dir.write_text("t.json", good.substr(0, good.size() / 2))).substr(0, 42),
            ": not valid JSON (truncated or edited?): [");
  std::string v9 = good;
  v9.replace(v9.find("\"version\":1"), 11, "\"version\":9");
  EXPECT_EQ(load_error(dir.write_text("v.json", v9)),
            ": version 9 of 'lspbd-lssvm' is not supported (this lspbd reads 1 to 1)");
  std::string other = good;
  other.replace(other.find("lspbd-lssvm"), 11, "lspbd-other");
  EXPECT_EQ(load_error(dir.write_text("o.json", other)), ": is a 'lspbd-other' file, expected 'lspbd-lssvm'");
  EXPECT_EQ(load_error(dir.write_text("n.json", "{\"a\": 1}")), ": not an lspbd model file (no \"format\" key)");
  std::string nosigma = good;
  nosigma.replace(nosigma.find("\"sigma\""), 7, "\"sigmx\"");
  EXPECT_EQ(load_error(dir.write_text("s.json", nosigma)), ": key 'lssvm': key 'sigma' is missing");
}
