// Differencing as the paper (backward differences), against closed forms on polynomial trajectories.
#include <gtest/gtest.h>

#include "lspbd/io/demonstrations.hpp"
#include "lspbd/core/error.hpp"
#include "support/matrix_compare.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using lspbd::test::near;

namespace {
// x(t) = (t^2, 3t) at non-uniform times.
Demonstration quadratic_demo() {
  Demonstration d;
  d.id = 4;
  d.t.resize(6);
  d.t << 0.0, 0.1, 0.3, 0.4, 0.7, 1.0;
  d.x.resize(6, 2);
  for (int i = 0; i < 6; ++i) d.x.row(i) << d.t(i) * d.t(i), 3 * d.t(i);
  return d;
}
}  // namespace

TEST(Differentiate, BackwardDifferencesDropTheUndefinedSamples) {
  const Demonstration d = quadratic_demo();
  const Kinematics k = differentiate(d, 2);
  ASSERT_EQ(k.t.size(), 4);  // samples 2..5
  for (int j = 0; j < 4; ++j) {
    const int i = j + 2;
    // (t_i^2 - t_{i-1}^2) / (t_i - t_{i-1}) = t_i + t_{i-1}
    EXPECT_NEAR(k.xdot(j, 0), d.t(i) + d.t(i - 1), 1e-12);
    EXPECT_NEAR(k.xdot(j, 1), 3.0, 1e-12);
    // ((t_i + t_{i-1}) - (t_{i-1} + t_{i-2})) / (t_i - t_{i-1}) = (t_i - t_{i-2}) / (t_i - t_{i-1})
    EXPECT_NEAR(k.xddot(j, 0), (d.t(i) - d.t(i - 2)) / (d.t(i) - d.t(i - 1)), 1e-10);
    EXPECT_NEAR(k.xddot(j, 1), 0.0, 1e-10);
    EXPECT_EQ(k.t(j), d.t(i));
    EXPECT_TRUE(near(k.x.row(j), d.x.row(i), 0));
  }
  EXPECT_EQ(differentiate(d, 1).t.size(), 5);
  EXPECT_EQ(differentiate(d, 0).t.size(), 6);
  EXPECT_EQ(differentiate(d, 0).xdot.size(), 0);
}

TEST(Differentiate, StrideKeepsEveryKthSampleAfterDifferencing) {
  const Demonstration d = quadratic_demo();
  const Kinematics full = differentiate(d, 1);
  const Kinematics k = differentiate(d, 1, 2);
  ASSERT_EQ(k.t.size(), 3);  // rows 0, 2, 4 of the 5 differenced samples
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(k.t(j), full.t(2 * j));
    EXPECT_TRUE(near(k.xdot.row(j), full.xdot.row(2 * j), 0));  // full-rate difference, not over the stride
  }
}

TEST(Differentiate, RecordedDerivativesAreUsedAsTheyAre) {
  Demonstration d = quadratic_demo();
  d.xdot = MatrixXd::Constant(6, 2, 7.0);
  d.xddot = MatrixXd::Constant(6, 2, -1.0);
  const Kinematics k = differentiate(d, 2);
  ASSERT_EQ(k.t.size(), 6);
  EXPECT_TRUE(near(k.xdot, d.xdot, 0));
  EXPECT_TRUE(near(k.xddot, d.xddot, 0));
}

TEST(Demonstrations, SummariesAndValidation) {
  Demonstrations set;
  set.names = {"a", "b"};
  set.demos = {quadratic_demo(), quadratic_demo()};
  set.demos[1].x.array() += 1.0;
  EXPECT_NEAR(set.mean_sampling_period(), 0.2, 1e-15);
  EXPECT_NEAR(set.longest_duration(), 1.0, 1e-15);
  EXPECT_TRUE(near(set.mean_final_position(), Eigen::Vector2d(1.5, 3.5), 1e-15));
  EXPECT_NO_THROW(set.validate());
  set.demos[1].t(3) = set.demos[1].t(2);
  EXPECT_THROW(set.validate(), InvalidArgument);
}

// One downsampling for the task's training rate and LASA's protocol: every factor-th sample, recorded
// derivatives kept for one demonstration and dropped for a training set (differenced again at the new rate).
TEST(Demonstrations, DownsampleKeepsEveryFactorthSample) {
  Demonstration d;
  d.id = 4;
  d.t = Eigen::VectorXd::LinSpaced(7, 0.0, 0.6);
  d.x = Eigen::MatrixXd::Random(7, 2);
  d.xdot = Eigen::MatrixXd::Random(7, 2);
  const Demonstration s = downsample(d, 3);
  ASSERT_EQ(s.samples(), 3);
  EXPECT_EQ(s.id, 4);
  EXPECT_DOUBLE_EQ(s.t(2), d.t(6));
  EXPECT_EQ(s.x.row(1), d.x.row(3));
  EXPECT_EQ(s.xdot.row(2), d.xdot.row(6));
  EXPECT_EQ(s.xddot.size(), 0);
  Demonstrations set;
  set.names = {"x", "y"};
  set.demos = {d, d};
  const Demonstrations ds = downsample(set, 2);
  ASSERT_EQ(ds.demos.size(), 2u);
  EXPECT_EQ(ds.demos[1].samples(), 4);
  EXPECT_EQ(ds.demos[1].xdot.size(), 0);
  EXPECT_EQ(ds.names, set.names);
  // 10 Hz recorded, 5 Hz wanted: every 2nd sample; rate 0: as recorded.
  EXPECT_EQ(at_training_rate(set, 5).demos[0].samples(), 4);
  EXPECT_EQ(at_training_rate(set, 0).demos[0].samples(), 7);
  EXPECT_THROW((void)downsample(d, 0), InvalidArgument);
}
