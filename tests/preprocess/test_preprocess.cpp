// Demonstration preprocessing against closed forms: Savitzky-Golay is exact on polynomials and reduces white
// noise by its central coefficient (the tables of Savitzky & Golay 1964); rest trimming and end alignment on
// demos whose rest and ends are known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/preprocess/preprocess.hpp"

using namespace lspbd;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Minimum-jerk reach from a to b over [t0, t1], at rest outside it.
double min_jerk(double t, double t0, double t1, double a, double b) {
  const double s = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  return a + (b - a) * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5));
}

Demonstration reach(int rest_before, int moving, int rest_after, double rate, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  const int n = rest_before + moving + rest_after;
  Demonstration d;
  d.t = VectorXd::LinSpaced(n, 0, (n - 1) / rate);
  d.x.resize(n, 3);
  const double t0 = rest_before / rate, t1 = (rest_before + moving) / rate;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 3; ++j)
      d.x(i, j) = min_jerk(d.t(i), t0, t1, 100.0 * (j + 1), -20.0 * j) + noise * n01(rng);
  return d;
}

}  // namespace

TEST(SavitzkyGolay, IsExactOnPolynomialsUpToItsOrderWithUnevenSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> gap(0.005, 0.02);
  Demonstration d;
  const int n = 200;
  d.t.resize(n);
  d.t(0) = 0;
  for (int i = 1; i < n; ++i) d.t(i) = d.t(i - 1) + gap(rng);
  d.x.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = d.t(i);
    d.x(i, 0) = 3 - 2 * t + 0.5 * t * t - 0.25 * t * t * t;
    d.x(i, 1) = 7 * t;
  }
  const Demonstration s = smooth_positions(d, {11, 3});
  EXPECT_LT((s.x - d.x).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(SavitzkyGolay, ReducesWhiteNoiseByItsCentralCoefficient) {
  // For window 2m + 1 and degree 2 or 3 the smoothed value's noise variance is sigma^2 times the central
  // coefficient c0 = 3 (3 m^2 + 3 m - 1) / ((2m - 1)(2m + 1)(2m + 3)); m = 7: 501 / 3315.
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0, 1);
  const int n = 40000;
  Demonstration d;
  d.t = VectorXd::LinSpaced(n, 0, (n - 1) * 0.01);
  d.x.resize(n, 1);
  for (int i = 0; i < n; ++i) d.x(i, 0) = n01(rng);
  const Demonstration s = smooth_positions(d, {15, 3});
  const VectorXd interior = s.x.col(0).segment(7, n - 14);
  const double var = (interior.array() - interior.mean()).square().mean();
  const double m = 7, c0 = 3 * (3 * m * m + 3 * m - 1) / ((2 * m - 1) * (2 * m + 1) * (2 * m + 3));
  EXPECT_NEAR(var / c0, 1.0, 0.08) << "variance " << var << ", expected " << c0;
}

TEST(SavitzkyGolay, TheWindowRuleFollowsTheSampleRate) {
  EXPECT_EQ(smoothing_window(reach(0, 400, 0, 100, 0, 1), 3), 15);  // 0.15 s at 100 Hz
  EXPECT_EQ(smoothing_window(reach(0, 1000, 0, 1000, 0, 1), 3), 151);
  EXPECT_EQ(smoothing_window(reach(0, 30, 0, 10, 0, 1), 3), 5);  // at least 5 samples
  EXPECT_EQ(smoothing_window(reach(0, 20, 0, 1000, 0, 1), 3), 3);  // at most a fifth of the samples, odd
  EXPECT_THROW((void)smooth_positions(reach(0, 50, 0, 100, 0, 1), {4, 3}), InvalidArgument);
  EXPECT_THROW((void)smooth_positions(reach(0, 50, 0, 100, 0, 1), {3, 3}), InvalidArgument);
}

TEST(TrimRest, CutsTheRestBeforeAndAfterTheMotionAndKeepsOneSampleOfEach) {
  const Demonstration d = reach(50, 300, 80, 100, 0, 1);
  const Demonstration t = trim_rest(d, {0.005});
  // Minimum jerk covers the share 10 s^3 - 15 s^4 + 6 s^5 of its path: 0.5% at s = 0.083 (and, by symmetry,
  // within 0.5% of the end from s = 0.917): motion samples k = 0..24 of 300 (k = 0 is sample 50) and
  // k = 276..300 stay within it; the rest and those are cut but the one next to the motion on each side.
  const Index cut_start = static_cast<Index>(std::lround(t.t(0) * 100));
  const Index cut_end = d.samples() - cut_start - t.samples();
  EXPECT_EQ(cut_start, 50 + 24);
  EXPECT_EQ(cut_end, 80 + 23);
  EXPECT_EQ(trim_rest(d, {0.0}).samples(), d.samples() - 50 - 79);  // share 0: the exact rest only
  EXPECT_THROW((void)trim_rest(d, {0.5}), InvalidArgument);
}

TEST(AlignEnd, EndsExactlyAtTheGoalAndLeavesTheStart) {
  const Demonstration d = reach(0, 200, 0, 100, 0.5, 4);
  const VectorXd goal = Eigen::Vector3d(1, 2, 3);
  const Demonstration a = align_end(d, goal);
  EXPECT_EQ(a.x.row(a.samples() - 1), goal.transpose());
  EXPECT_EQ(a.x.row(0), d.x.row(0));
  // The shift only grows along the path, by at most the end's offset.
  const double offset = (goal.transpose() - d.x.row(d.samples() - 1)).norm();
  double previous = 0;
  for (Index i = 0; i < d.samples(); ++i) {
    const double shift = (a.x.row(i) - d.x.row(i)).norm();
    EXPECT_GE(shift, previous - 1e-9);
    EXPECT_LE(shift, offset + 1e-9);
    previous = shift;
  }
}

TEST(Preprocess, NoisyRestingDemosBecomeSmoothAndEndAtOneGoal) {
  Demonstrations demos;
  demos.names = {"x", "y", "z"};
  for (unsigned k = 0; k < 5; ++k) demos.demos.push_back(reach(40, 300, 60, 100, 0.1, 10 + k));
  PreprocessReport report;
  const Demonstrations p = preprocess(demos, {}, &report);
  ASSERT_EQ(p.demos.size(), 5u);
  const VectorXd goal = p.demos[0].x.row(p.demos[0].samples() - 1).transpose();
  for (const auto& d : p.demos) {
    EXPECT_EQ(d.x.row(d.samples() - 1).transpose(), goal);
    EXPECT_LT(d.samples(), 400);
  }
  // Axis j ends at -20 j. The goal is the mean of 5 smoothed last positions: per axis the noise (0.1) times
  // the root of the cubic SG-15 end coefficient's square sum (0.6729) over root 5, 0.0367; the norm over 3
  // axes stays below 4.03 of that (the chi distribution's 99.9% point) but once in a thousand seeds.
  EXPECT_LT((goal - Eigen::Vector3d(0, -20, -40)).norm(), 4.03 * 0.0367);
  EXPECT_EQ(report.window, 15);
  EXPECT_EQ(report.lines(demos.names).size(), 3u);
  // Smoothing takes the noise out of the differenced velocities: at rest, by the ratio of the noise gains
  // of a backward difference (sqrt 2) and of the difference of two consecutive cubic SG-15 values (0.1691,
  // from the same tables): 8.36.
  Demonstrations resting;
  resting.names = demos.names;
  resting.demos = {reach(800, 300, 10, 100, 0.1, 99)};
  PreprocessOptions smooth_only;
  smooth_only.trim = smooth_only.align_goal = false;
  const Kinematics raw = differentiate(resting.demos[0], 1);
  const Kinematics smooth = differentiate(preprocess(resting, smooth_only).demos[0], 1);
  const double raw_rms = raw.xdot.middleRows(20, 700).rowwise().norm().array().square().mean();
  const double smooth_rms = smooth.xdot.middleRows(20, 700).rowwise().norm().array().square().mean();
  EXPECT_NEAR(std::sqrt(raw_rms / smooth_rms), 1.41421356 / 0.16910732, 0.1 * 8.36);
  PreprocessOptions off;
  off.smooth = off.trim = off.align_goal = false;
  const Demonstrations same = preprocess(demos, off);
  for (size_t k = 0; k < demos.demos.size(); ++k) EXPECT_EQ(same.demos[k].x, demos.demos[k].x);
}

TEST(TrainingRate, AboutAHundredSamplesOverTheMedianDemoNeverAboveTheRecordedRate) {
  Demonstrations demos;
  demos.names = {"x", "y", "z"};
  demos.demos = {reach(0, 400, 0, 100, 0, 1), reach(0, 500, 0, 100, 0, 2), reach(0, 900, 0, 100, 0, 3)};
  EXPECT_EQ(suggest_training_rate(demos), 20.0);  // median duration 4.99 s: 100 / 4.99 -> 20 Hz
  Demonstrations slow = demos;
  slow.demos = {reach(0, 50, 0, 25, 0, 1), reach(0, 60, 0, 25, 0, 2), reach(0, 70, 0, 25, 0, 3)};
  EXPECT_NEAR(suggest_training_rate(slow), 25.0, 1e-9);  // 100 / 2.36 s = 42 Hz, above the 25 Hz recorded
}
