// The sigma x C tune rule on the bundled replica task: the best cell by success, convergence, closeness;
// the same result on one or two threads; the reports name every cell.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lspbd/core/error.hpp"
#include "lspbd/task/tune.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;

namespace {
const std::filesystem::path kTask = std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml";

TuneOptions small_grid(int threads) {
  TuneOptions o;
  o.sigmas = {210, 300};
  o.Cs = {16, 50};
  o.threads = threads;
  return o;
}
}  // namespace

TEST(Tune, PicksTheBestCellByItsRuleWhateverTheThreadCount) {
  const Task t = load_task(kTask);
  const TuneResult one = run_tune(t, small_grid(1));
  const TuneResult two = run_tune(t, small_grid(2));
  EXPECT_EQ(tune_json(one).dump(), tune_json(two).dump());
  ASSERT_EQ(one.cells.size(), 4u);
  EXPECT_EQ(one.cells[1].sigma, 210);  // sigma-major
  EXPECT_EQ(one.cells[1].C, 50);
  const TuneCell& b = one.cells.at(one.best);
  ASSERT_TRUE(b.trained);
  for (const TuneCell& c : one.cells) {
    if (!c.trained) continue;
    const bool better = c.success > b.success || (c.success == b.success && c.convergence > b.convergence) ||
                        (c.success == b.success && c.convergence == b.convergence && c.lodo_rms < b.lodo_rms);
    EXPECT_FALSE(better) << "sigma " << c.sigma << ", C " << c.C << " beats the chosen cell";
  }
  const nlohmann::json j = tune_json(one);
  EXPECT_EQ(j["format"], "lspbd-tune");
  EXPECT_EQ(j["cells"].size(), 4u);
  EXPECT_EQ(j["best"]["sigma"].get<double>(), b.sigma);
  const std::string md = tune_markdown(one);
  EXPECT_NE(md.find("| sigma \\ C | 16 | 50 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Best (success, then convergence"), std::string::npos) << md;
}

TEST(Tune, WritesBothReports) {
  const Task t = load_task(kTask);
  TuneOptions o = small_grid(0);
  o.sigmas = {300};
  o.Cs = {16};
  const TuneResult r = run_tune(t, o);
  lspbd::test::TempDir dir;
  write_tune(r, dir.path() / "out");
  std::ifstream md(dir.path() / "out" / "tune.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_EQ(text.str(), tune_markdown(r));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "tune.json"));
}

TEST(Tune, AnEmptyGridIsRejected) {
  const Task t = load_task(kTask);
  TuneOptions o = small_grid(1);
  o.Cs.clear();
  EXPECT_THROW((void)run_tune(t, o), InvalidArgument);
}

// With --avoid every reproduction is guarded against the obstacles and the workspace boundary, so a run that
// converges also succeeds: success equals convergence in every cell; the unguarded paper DS does not have
// that (its collisions and exits are what the paper's success rate counts).
TEST(Tune, AvoidingTheObstaclesEveryConvergedRunSucceeds) {
  const Task t = load_task(kTask);
  TuneOptions o = small_grid(0);
  o.avoid = true;
  const TuneResult r = run_tune(t, o);
  EXPECT_TRUE(r.avoid);
  EXPECT_TRUE(tune_json(r).at("avoid_obstacles").get<bool>());
  for (const TuneCell& c : r.cells) {
    ASSERT_TRUE(c.trained);
    EXPECT_DOUBLE_EQ(c.success, c.convergence) << "sigma " << c.sigma << ", C " << c.C;
  }
  const TuneResult plain = run_tune(t, small_grid(0));
  bool some_unguarded_failure = false;
  for (const TuneCell& c : plain.cells) some_unguarded_failure |= c.success < c.convergence;
  EXPECT_TRUE(some_unguarded_failure);
}
