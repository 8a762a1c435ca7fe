// Grid search by leave-one-demonstration-out: against an exhaustive loop over the same grid, and the
// edge-extension rule on a problem whose best sigma lies outside the first grid. The refined search
// (a screen on a subsample, then exact descents) against the full grid on random demonstrations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/learn/model_selection.hpp"
#include "support/case_count.hpp"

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

// `demos` noisy demonstrations of a first-order DS in `dim` dimensions, `per` samples each: random smooth
// paths (a shared shape plus each demo's own offsets) ending at the origin; inputs x, outputs xdot with
// noise. The noise level and the shape vary with the seed.
Data random_reaches(unsigned seed, int demos, int per, int dim) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> gauss(0, 1);
  const double noise = 0.02 * (1 + 4 * (seed % 3));
  Data d;
  d.X.resize(demos * per, dim);
  d.Y.resize(demos * per, dim);
  std::vector<double> base(dim), wiggle(3 * dim);
  for (auto& b : base) b = u(rng);
  for (auto& w : wiggle) w = 0.5 * u(rng);
  for (int k = 0; k < demos; ++k) {
    std::vector<double> a(dim), w(3 * dim);
    for (int j = 0; j < dim; ++j) a[j] = base[j] + 0.15 * u(rng);
    for (int j = 0; j < 3 * dim; ++j) w[j] = wiggle[j] + 0.1 * u(rng);
    for (int i = 0; i < per; ++i) {
      const double t = static_cast<double>(i) / per, dt = 1.0 / per;
      for (int j = 0; j < dim; ++j) {
        auto x = [&](double s) {
          double v = a[j];
          for (int q = 0; q < 3; ++q) v += w[3 * j + q] * std::sin((q + 1) * M_PI * s);
          return (1 - s) * (1 - s) * v;
        };
        d.X(k * per + i, j) = x(t) + 0.2 * noise * gauss(rng);
        d.Y(k * per + i, j) = (x(t + dt) - x(t)) / dt + noise * gauss(rng);
      }
      d.block.push_back(k);
    }
  }
  return d;
}

GridSearchOptions default_grid(const Data& d) {
  GridSearchOptions o;
  const double extent = d.X.rowwise().norm().maxCoeff();
  for (double f : default_sigma_factors()) o.sigmas.push_back(f * extent);
  o.Cs = default_Cs();
  return o;
}

void expect_same_result(const GridSearchResult& a, const GridSearchResult& b) {
  EXPECT_EQ(a.best.sigma, b.best.sigma);
  EXPECT_EQ(a.best.C, b.best.C);
  EXPECT_EQ(a.best_score, b.best_score);
  EXPECT_EQ(a.on_edge, b.on_edge);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].params.sigma, b.points[i].params.sigma);
    EXPECT_EQ(a.points[i].params.C, b.points[i].params.C);
    EXPECT_EQ(a.points[i].score, b.points[i].score);
  }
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
  o.search = GridStrategy::Grid;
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
  o.search = GridStrategy::Grid;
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
  o.search = GridStrategy::Grid;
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

// The refined search finds the full grid's choice, or one whose exact score is within 3% of it, from far
// fewer exact points. Measured with LSPBD_TEST_CASES=100 (screens of 20-25 samples a demo, coarser than
// the default's): the same point in 96, 0.01-1.8% above the grid's best in 4; 11.8 exact points a search
// against the grid's 51.3. (With 150-sample demos and 150-sample screens: the same in 59 of 60.)
TEST(GridSearch, RefinedSearchScoresWithinThreePercentOfTheFullGrid) {
  const int cases = test::case_count(6);
  size_t grid_points = 0, refined_points = 0;
  double ratio_sum = 0;
  for (int c = 0; c < cases; ++c) {
    const Data d = random_reaches(100 + static_cast<unsigned>(c), 4 + c % 2, 100, 2 + c % 2);
    GridSearchOptions o = default_grid(d);
    o.bias = c % 2 == 1;
    o.screen_samples = 100;
    o.search = GridStrategy::Grid;
    const GridSearchResult grid = select_by_block_cv(d.X, d.Y, d.block, o);
    o.search = GridStrategy::Refine;
    const GridSearchResult refined = select_by_block_cv(d.X, d.Y, d.block, o);
    EXPECT_EQ(refined.screen_stride, 4 + c % 2) << "case " << c;  // 400 or 500 samples down to 100
    EXPECT_EQ(refined.descent_stride, 1);  // at most descent_samples = 600: the descents are exact
    EXPECT_FALSE(refined.screen.empty());
    // Its score is the exact leave-one-demonstration-out error of the point it names.
    EXPECT_NEAR(refined.best_score / rms(block_residuals(d.X, d.Y, d.block, refined.best)), 1.0, 1e-9);
    const double ratio = refined.best_score / grid.best_score;
    EXPECT_LE(ratio, 1.03) << "case " << c << ": grid sigma=" << grid.best.sigma << " C=" << grid.best.C
                           << ", refined sigma=" << refined.best.sigma << " C=" << refined.best.C;
    ratio_sum += ratio;
    grid_points += grid.points.size();
    refined_points += refined.points.size();
  }
  EXPECT_LE(ratio_sum / cases, 1.005);
  EXPECT_LT(refined_points * 2, grid_points);  // the exact points: 9-25 a search against 42-64
}

// Many samples: the descents too on a subsample (every k-th of each demo, C scaled by N / N_sub as the
// screen's), and only the point they choose is fitted on all samples. Its exact leave-one-demonstration-out
// error is within 5% of the full grid's best. Measured with LSPBD_TEST_CASES=24 (subsamples of 38-50
// samples a demo): at most 2.05% above it.
TEST(GridSearch, SubsampledDescentsScoreWithinFivePercentOfTheFullGrid) {
  const int cases = test::case_count(4);
  double worst = 0;
  int same = 0;
  for (int c = 0; c < cases; ++c) {
    const Data d = random_reaches(300 + static_cast<unsigned>(c), 4 + c % 2, 150, 2 + c % 2);  // 600 or 750
    GridSearchOptions o = default_grid(d);
    o.bias = c % 2 == 1;
    o.search = GridStrategy::Grid;
    const GridSearchResult grid = select_by_block_cv(d.X, d.Y, d.block, o);
    o.search = GridStrategy::Refine;
    o.screen_samples = 60;
    o.descent_samples = 200;
    const GridSearchResult sub = select_by_block_cv(d.X, d.Y, d.block, o);
    EXPECT_EQ(sub.descent_stride, 3 + c % 2) << "case " << c;  // 600 / 3 = 200, 750 / 4 <= 200
    EXPECT_EQ(sub.screen_stride, sub.descent_stride * 4) << "case " << c;  // 200 (or 190) down to 60
    // The choice is a point of the full data's grid (decades of C, with its extensions), not the
    // subsample's C N / N_sub.
    EXPECT_NEAR(std::log10(sub.best.C), std::round(std::log10(sub.best.C)), 1e-12) << "C=" << sub.best.C;
    const double exact = rms(block_residuals(d.X, d.Y, d.block, sub.best));
    const double ratio = exact / grid.best_score;
    EXPECT_LE(ratio, 1.05) << "case " << c << ": grid sigma=" << grid.best.sigma << " C=" << grid.best.C
                           << ", subsampled sigma=" << sub.best.sigma << " C=" << sub.best.C;
    worst = std::max(worst, ratio);
    same += sub.best.sigma == grid.best.sigma && sub.best.C == grid.best.C;
    // With descent_samples 0 the descents are exact: the full data's score of the point named.
    o.descent_samples = 0;
    const GridSearchResult full = select_by_block_cv(d.X, d.Y, d.block, o);
    EXPECT_EQ(full.descent_stride, 1);
    EXPECT_NEAR(full.best_score / rms(block_residuals(d.X, d.Y, d.block, full.best)), 1.0, 1e-9);
  }
  std::cout << "subsampled descents: the grid's point in " << same << " of " << cases
            << " cases; worst exact score / grid's best = " << worst << "\n";
}

TEST(GridSearch, SubsampledDescentsAreTheSameWhateverTheThreads) {
  const Data d = random_reaches(9, 4, 150, 3);
  GridSearchOptions o = default_grid(d);
  o.screen_samples = 60;
  o.descent_samples = 200;
  o.threads = 1;
  const GridSearchResult one = select_by_block_cv(d.X, d.Y, d.block, o);
  EXPECT_EQ(one.descent_stride, 3);
  for (int threads : {2, 3}) {
    o.threads = threads;
    expect_same_result(select_by_block_cv(d.X, d.Y, d.block, o), one);
  }
}

TEST(GridSearch, RefinedSearchIsTheSameWhateverTheThreads) {
  const Data d = random_reaches(7, 4, 100, 3);
  GridSearchOptions o = default_grid(d);
  o.screen_samples = 100;
  o.threads = 1;
  const GridSearchResult one = select_by_block_cv(d.X, d.Y, d.block, o);
  EXPECT_EQ(one.screen_stride, 4);
  for (int threads : {2, 3}) {
    o.threads = threads;
    const GridSearchResult r = select_by_block_cv(d.X, d.Y, d.block, o);
    expect_same_result(r, one);
    ASSERT_EQ(r.screen.size(), one.screen.size());
    for (size_t i = 0; i < r.screen.size(); ++i) EXPECT_EQ(r.screen[i].score, one.screen[i].score);
  }
}

// With too few samples to halve, or blocks of one sample (leave-one-out), there is no screen: Refine
// scores the whole grid exactly, as Grid does.
TEST(GridSearch, RefinedSearchIsTheFullGridWithoutAScreen) {
  const Data d = sine_demos(6);  // 160 samples
  GridSearchOptions o;
  o.sigmas = geometric_grid(0.1, 10.0, 5);
  o.Cs = geometric_grid(0.01, 1e4, 5);
  o.search = GridStrategy::Grid;
  const GridSearchResult grid = select_by_block_cv(d.X, d.Y, d.block, o);
  o.search = GridStrategy::Refine;  // screen_samples 400 > 160
  const GridSearchResult refined = select_by_block_cv(d.X, d.Y, d.block, o);
  EXPECT_EQ(refined.screen_stride, 1);
  EXPECT_TRUE(refined.screen.empty());
  expect_same_result(refined, grid);

  std::vector<int> each(d.block.size());
  for (size_t i = 0; i < each.size(); ++i) each[i] = static_cast<int>(i);
  o.screen_samples = 40;  // every 4th sample of each block would keep all of them
  const GridSearchResult loo = select_by_block_cv(d.X, d.Y, each, o);
  o.search = GridStrategy::Grid;
  expect_same_result(loo, select_by_block_cv(d.X, d.Y, each, o));
  EXPECT_TRUE(loo.screen.empty());
}

// The descents may go past the given grid's edge as far as Grid's extensions, and report the edge the same.
TEST(GridSearch, RefinedSearchExtendsPastAnEdgeLikeTheGrid) {
  const Data d = sine_demos(4);
  GridSearchOptions o;
  o.sigmas = {0.01, 0.02, 0.04};  // far too narrow: the best sigma is above 0.04 * 2^3
  o.Cs = geometric_grid(0.1, 1e3, 5);
  o.max_extensions = 3;
  o.screen_samples = 40;
  o.search = GridStrategy::Grid;
  const GridSearchResult grid = select_by_block_cv(d.X, d.Y, d.block, o);
  o.search = GridStrategy::Refine;
  const GridSearchResult refined = select_by_block_cv(d.X, d.Y, d.block, o);
  EXPECT_EQ(refined.screen_stride, 4);
  EXPECT_TRUE(grid.on_edge);
  EXPECT_TRUE(refined.on_edge);
  EXPECT_DOUBLE_EQ(refined.best.sigma, 0.32);  // 0.04 * 2^3, the last extension
  EXPECT_EQ(refined.best.sigma, grid.best.sigma);
  EXPECT_LE(refined.best_score, grid.best_score);
}

TEST(GridSearch, RejectsABadScreen) {
  const Data d = sine_demos(5);
  GridSearchOptions o;
  o.sigmas = {1.0};
  o.Cs = {1.0};
  o.screen_samples = 0;
  try {
    (void)select_by_block_cv(d.X, d.Y, d.block, o);
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("screen_samples must be >= 1"), std::string::npos) << e.what();
  }
  o.screen_samples = 400;
  o.screen_margin = -0.1;
  EXPECT_THROW((void)select_by_block_cv(d.X, d.Y, d.block, o), InvalidArgument);
}
