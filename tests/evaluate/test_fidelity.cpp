// How closely a path follows a demonstration: the closest-point distance against closed forms and a brute-force
// second method, the sibling distances of parallel demonstrations, and the held-out score's given siblings.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/evaluate/fidelity.hpp"
#include "lspbd/evaluate/similarity.hpp"
#include "lspbd/motion/registry.hpp"

using namespace lspbd;
using Eigen::MatrixXd;

namespace {

// The definition, point by point and segment by segment, with nothing skipped.
double brute_force(const MatrixXd& path, const MatrixXd& reference) {
  double sum = 0;
  for (Eigen::Index i = 0; i < path.rows(); ++i) {
    double best = (path.row(i) - reference.row(0)).norm();
    for (Eigen::Index j = 0; j + 1 < reference.rows(); ++j) {
      const Eigen::RowVectorXd a = reference.row(j), seg = reference.row(j + 1) - a;
      const double l2 = seg.squaredNorm();
      const double u = l2 > 0 ? std::clamp((path.row(i) - a).dot(seg) / l2, 0.0, 1.0) : 0.0;
      best = std::min(best, (path.row(i) - a - u * seg).norm());
    }
    sum += best;
  }
  return sum / static_cast<double>(path.rows());
}

// A straight demonstration from (0, offset, 0) to the origin's line end (10, offset, 0), 11 samples, 1 s apart.
Demonstration line(int id, double offset) {
  Demonstration d;
  d.id = id;
  d.t = Eigen::VectorXd::LinSpaced(11, 0, 10);
  d.x = MatrixXd::Zero(11, 3);
  d.x.col(0) = Eigen::VectorXd::LinSpaced(11, 0, 10);
  d.x.col(1).setConstant(offset);
  return d;
}

Demonstrations parallel_lines(const std::vector<double>& offsets) {
  Demonstrations demos;
  demos.names = {"x", "y", "z"};
  for (size_t k = 0; k < offsets.size(); ++k) demos.demos.push_back(line(static_cast<int>(k + 1), offsets[k]));
  return demos;
}

}  // namespace

TEST(ClosestPointDistance, ClosedForms) {
  MatrixXd reference(3, 2);
  reference << 0, 0, 1, 0, 1, 1;  // along x, then up
  MatrixXd above(1, 2), beyond(1, 2), corner(1, 2), inside(1, 2);
  above << 0.5, -2;   // below the first segment's middle: 2
  beyond << -3, -4;   // before its start: to the start point, 5
  corner << 2, 0.5;   // beside the second segment: 1
  inside << 0.5, 0.5; // 0.5 from both segments
  EXPECT_DOUBLE_EQ(mean_closest_point_distance(above, reference), 2.0);
  EXPECT_DOUBLE_EQ(mean_closest_point_distance(beyond, reference), 5.0);
  EXPECT_DOUBLE_EQ(mean_closest_point_distance(corner, reference), 1.0);
  EXPECT_DOUBLE_EQ(mean_closest_point_distance(inside, reference), 0.5);
  MatrixXd all(4, 2);
  all << above, beyond, corner, inside;
  EXPECT_DOUBLE_EQ(mean_closest_point_distance(all, reference), (2.0 + 5.0 + 1.0 + 0.5) / 4);
  // A reference of one point, and one with a repeated point (a zero-length segment).
  EXPECT_DOUBLE_EQ(mean_closest_point_distance(beyond, reference.topRows(1)), 5.0);
  MatrixXd repeated(3, 2);
  repeated << 0, 0, 0, 0, 1, 0;
  EXPECT_DOUBLE_EQ(mean_closest_point_distance(above, repeated), 2.0);
}

TEST(ClosestPointDistance, EqualsTheBruteForceOnRandomPaths) {
  std::mt19937 rng(5);
  std::normal_distribution<double> step(0.0, 1.0);
  for (int c = 0; c < 20; ++c) {
    const int d = 2 + c % 3, n = 5 + 37 * c % 300, m = 2 + 53 * c % 200;
    // Random walks: coherent like trajectories, with sharp turns and crossings.
    MatrixXd path(n, d), reference(m, d);
    path.row(0).setZero();
    reference.row(0).setConstant(3.0);
    for (int i = 1; i < n; ++i)
      for (int k = 0; k < d; ++k) path(i, k) = path(i - 1, k) + step(rng);
    for (int i = 1; i < m; ++i)
      for (int k = 0; k < d; ++k) reference(i, k) = reference(i - 1, k) + (c % 4 == 0 ? 0.0 : step(rng));
    const double expected = brute_force(path, reference);
    EXPECT_NEAR(mean_closest_point_distance(path, reference), expected, 1e-12 * (1 + expected)) << "case " << c;
  }
}

TEST(ClosestPointDistance, RefusesEmptyOrMismatchedPaths) {
  EXPECT_THROW((void)mean_closest_point_distance(MatrixXd(0, 2), MatrixXd::Zero(2, 2)), InvalidArgument);
  EXPECT_THROW((void)mean_closest_point_distance(MatrixXd::Zero(2, 3), MatrixXd::Zero(2, 2)), InvalidArgument);
}

TEST(Fidelity, SiblingDistancesOfParallelLines) {
  // Lines 1 and 3 apart: each is its nearest sibling's offset away, whatever the order.
  const std::vector<double> s = sibling_distances(parallel_lines({0, 1, 4, -3}));
  ASSERT_EQ(s.size(), 4u);
  EXPECT_DOUBLE_EQ(s[0], 1.0);
  EXPECT_DOUBLE_EQ(s[1], 1.0);
  EXPECT_DOUBLE_EQ(s[2], 3.0);
  EXPECT_DOUBLE_EQ(s[3], 3.0);
}

TEST(Fidelity, GivenSiblingDistancesAreUsedAndCheckedForCount) {
  const Demonstrations demos = parallel_lines({0, 1, 4});
  LearnSettings s;
  s.sigma = 5;
  s.C = 100;
  const DemoLearner learn = [&](const Demonstrations& rest) { return model_kind("stable-ds1").learn(rest, s, nullptr); };
  FidelityOptions o;
  o.threads = 1;
  const FidelityScore computed = lodo_fidelity(learn, demos, o);
  o.siblings = sibling_distances(demos);
  const FidelityScore given = lodo_fidelity(learn, demos, o);
  ASSERT_EQ(given.demos.size(), computed.demos.size());
  for (size_t k = 0; k < given.demos.size(); ++k) {
    EXPECT_EQ(given.demos[k].sibling, computed.demos[k].sibling);
    EXPECT_EQ(given.demos[k].distance, computed.demos[k].distance);
  }
  o.siblings = {1.0, 2.0};
  EXPECT_THROW((void)lodo_fidelity(learn, demos, o), InvalidArgument);
}
