// Convergence and success rates (eq. 11-12) and the velocity characteristic on hand-built trajectories.
#include <gtest/gtest.h>

#include "lspbd/evaluate/metrics.hpp"

using namespace lspbd;
using Eigen::Vector3d;

namespace {
// A straight run from a to b in `steps` steps of dt, then its status.
Reproduction line(const Vector3d& a, const Vector3d& b, int steps, double dt, Status status) {
  Reproduction r;
  r.status = status;
  r.final_error = b.norm();
  Trajectory& t = r.trajectory;
  t.t.resize(steps + 1);
  t.x.resize(steps + 1, 3);
  t.xdot.setZero(steps + 1, 3);
  t.xddot.setZero(steps + 1, 3);
  for (int k = 0; k <= steps; ++k) {
    t.t(k) = k * dt;
    t.x.row(k) = (a + (b - a) * (static_cast<double>(k) / steps)).transpose();
    if (k > 0) t.xdot.row(k) = (t.x.row(k) - t.x.row(k - 1)) / dt;
    if (k > 0) t.xddot.row(k) = (t.xdot.row(k) - t.xdot.row(k - 1)) / dt;
  }
  return r;
}

TaskSpace space() {
  TaskSpace s;
  s.obstacles = {{"cyl", Cylinder{Vector3d(0, -300, 0), Vector3d::UnitX(), 20.0, 200.0}}};
  s.boundary = {Vector3d(-100, -700, -700), Vector3d(100, 100, 100)};
  s.tool_radius = 60;
  s.start_window = 1.0;
  return s;
}
}  // namespace

TEST(Metrics, SuccessNeedsConvergenceClearanceAndTheBoundary) {
  const TaskSpace s = space();
  // Passes 100 mm from the cylinder's axis: clearance 100 - 20 - 60 = 20.
  const TrajectoryMetrics ok =
      evaluate(line(Vector3d(0, -600, 100), Vector3d(0, 0, 100), 600, 0.05, Status::Converged), s);
  EXPECT_TRUE(ok.success);
  EXPECT_NEAR(ok.clearance[0], 20.0, 1e-9);
  EXPECT_NEAR(ok.path_length, 600.0, 1e-9);
  EXPECT_NEAR(ok.duration, 30.0, 1e-12);
  // Straight through the inflated cylinder: converged, not successful; clearance negative.
  const TrajectoryMetrics hit =
      evaluate(line(Vector3d(0, -600, 0), Vector3d(0, 0, 0.5), 600, 0.05, Status::Converged), s);
  EXPECT_TRUE(hit.converged);
  EXPECT_TRUE(hit.collided);
  EXPECT_FALSE(hit.success);
  EXPECT_NEAR(hit.clearance[0], -80.0, 1.0);
  // One jump across the obstacle is caught between the samples.
  const TrajectoryMetrics jump =
      evaluate(line(Vector3d(0, -600, 0), Vector3d(0, 0, 0.5), 1, 0.5, Status::Converged), s);
  EXPECT_TRUE(jump.collided);
  // Leaving the boundary.
  const TrajectoryMetrics out =
      evaluate(line(Vector3d(0, -600, -650), Vector3d(0, -600, -750), 10, 0.1, Status::Converged), s);
  EXPECT_TRUE(out.left_boundary);
  EXPECT_FALSE(out.success);
  const TrajectoryMetrics stalled =
      evaluate(line(Vector3d(0, -600, 100), Vector3d(0, -500, 100), 10, 0.1, Status::Stalled), s);
  EXPECT_FALSE(stalled.converged);
  EXPECT_FALSE(stalled.success);

  const AggregateMetrics a = aggregate({ok, hit, jump, out, stalled});
  EXPECT_DOUBLE_EQ(a.convergence_rate, 4.0 / 5.0);  // eq. 11
  EXPECT_DOUBLE_EQ(a.success_rate, 1.0 / 5.0);      // eq. 12
}

TEST(Metrics, VelocityCharacteristicWholeRunAndAfterTheStart) {
  const TaskSpace s = space();
  // 600 mm in 30 s: 20 mm/s, but from rest in one 0.05 s step: 400 mm/s^2 at the start only.
  const TrajectoryMetrics m =
      evaluate(line(Vector3d(0, -600, 100), Vector3d(0, 0, 100), 600, 0.05, Status::Converged), s);
  EXPECT_NEAR(m.max_speed, 20.0, 1e-9);
  EXPECT_NEAR(m.max_acceleration, 400.0, 1e-6);
  EXPECT_NEAR(m.max_acceleration_after_start, 0.0, 1e-6);
  EXPECT_FALSE(m.within_limits);
  EXPECT_TRUE(m.within_limits_after_start);
}

TEST(Metrics, Median) {
  EXPECT_EQ(median({3, 1, 2}), 2.0);
  EXPECT_EQ(median({4, 1, 2, 3}), 2.5);
  EXPECT_EQ(median({}), 0.0);
}
