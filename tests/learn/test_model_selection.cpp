// Grid search by leave-one-demonstration-out: against an exhaustive loop over the same grid, and the
// edge-extension rule on a problem whose best sigma lies outside the first grid.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/learn/model_selection.hpp"

using namespace lspbd;
using Eigen::MatrixXd;

namespace {
struct Data {
  MatrixXd X, Y;
  std::vector<int> block;
};
// Four noisy "demonstrations" of y = sin(x) on shifted intervals.
Data sine_demos(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);
  Data d;
  d.X.resize(160, 1);
  d.Y.resize(160, 1);
  for (int i = 0; i < 160; ++i) {
    const int demo = i / 40;
    d.X(i, 0) = -3.0 + 6.0 * (i % 40) / 39.0 + 0.1 * demo;
    d.Y(i, 0) = std::sin(d.X(i, 0)) + noise(rng);
    d.block.push_back(demo);
  }
  return d;
}
}  // namespace

TEST(GeometricGrid, EndsAndRatios) {
  const auto g = geometric_grid(0.1, 1000.0, 5);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_DOUBLE_EQ(g.front(), 0.1);
  EXPECT_NEAR(g.back(), 1000.0, 1e-9);
  for (size_t i = 1; i < g.size(); ++i) EXPECT_NEAR(g[i] / g[i - 1], 10.0, 1e-9);
  EXPECT_THROW((void)geometric_grid(0.0, 1.0, 3), InvalidArgument);
}

TEST(GridSearch, PicksTheExhaustiveMinimumWhateverTheThreads) {
  const Data d = sine_demos(3);
  GridSearchOptions o;
  o.sigmas = geometric_grid(0.1, 10.0, 7);
  o.Cs = geometric_grid(0.01, 1e4, 7);
  o.max_extensions = 0;
  double best = INFINITY;
  LssvmParams arg;
  for (double s : o.sigmas)
    for (double c : o.Cs) {
      const double e = rms(block_residuals(d.X, d.Y, d.block, {s, c}));
      if (e < best) best = e, arg = {s, c};
    }
  for (int threads : {1, 2, 3}) {
    o.threads = threads;
    const GridSearchResult r = select_by_block_cv(d.X, d.Y, d.block, o);
    EXPECT_EQ(r.best.sigma, arg.sigma);
    EXPECT_EQ(r.best.C, arg.C);
    EXPECT_DOUBLE_EQ(r.best_score, best);
    EXPECT_EQ(r.points.size(), 49u);
  }
  // The chosen model generalises across demonstrations: near the noise level (0.05).
  EXPECT_LT(best, 0.08);
}

TEST(GridSearch, ExtendsPastAnEdgeUntilTheBestIsInside) {
  const Data d = sine_demos(4);
  GridSearchOptions o;
  o.sigmas = {0.01, 0.02, 0.04};  // far too narrow for a sine over [-3, 3]: the best is the upper edge
  o.Cs = geometric_grid(0.1, 1e3, 5);
  o.max_extensions = 0;
  const GridSearchResult fixed = select_by_block_cv(d.X, d.Y, d.block, o);
  EXPECT_TRUE(fixed.on_edge);
  EXPECT_EQ(fixed.best.sigma, 0.04);
  o.max_extensions = 10;
  const GridSearchResult grown = select_by_block_cv(d.X, d.Y, d.block, o);
  EXPECT_GT(grown.best.sigma, 0.04);
  EXPECT_LT(grown.best_score, fixed.best_score);
  EXPECT_GT(grown.points.size(), fixed.points.size());
}

TEST(GridSearch, RejectsBadGrids) {
  const Data d = sine_demos(5);
  GridSearchOptions o;
  o.sigmas = {1.0, 0.5};
  o.Cs = {1.0};
  EXPECT_THROW((void)select_by_block_cv(d.X, d.Y, d.block, o), InvalidArgument);
  o.sigmas = {};
  EXPECT_THROW((void)select_by_block_cv(d.X, d.Y, d.block, o), InvalidArgument);
}

TEST(GridSearch, OneEigendecompositionPerSigmaGivesThePerPointScores) {
  const Data d = sine_demos(5);
  GridSearchOptions o;
  o.sigmas = geometric_grid(0.1, 10.0, 5);
  o.Cs = geometric_grid(0.01, 1e4, 9);
  o.max_extensions = 0;
  o.method = GridCv::PerPoint;
  const GridSearchResult per_point = select_by_block_cv(d.X, d.Y, d.block, o);
  o.method = GridCv::SharedEigen;
  const GridSearchResult shared = select_by_block_cv(d.X, d.Y, d.block, o);
  ASSERT_EQ(per_point.points.size(), shared.points.size());
  for (size_t i = 0; i < shared.points.size(); ++i) {
    EXPECT_EQ(per_point.points[i].params.sigma, shared.points[i].params.sigma);
    EXPECT_EQ(per_point.points[i].params.C, shared.points[i].params.C);
    EXPECT_NEAR(shared.points[i].score / per_point.points[i].score, 1.0, 1e-8)
        << "sigma=" << shared.points[i].params.sigma << " C=" << shared.points[i].params.C;
  }
  EXPECT_EQ(shared.best.sigma, per_point.best.sigma);
  EXPECT_EQ(shared.best.C, per_point.best.C);
}
