// The training pipeline on recordings as they come: in any length unit (the same recording in millimetres and
// in metres gives the same model up to scale, and every default is relative to the demonstrations), the
// demonstrator's pace recorded in the model, the held-out fidelity reported, and the reproductions within the
// recorded pace.
#include <gtest/gtest.h>

#include <cmath>

#include "lspbd/io/kinesthetic.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/task/training.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

// Five demonstrations of a reach over a via point (up, across, down), 100 Hz, tremor-free but noisy, mm.
Demonstrations via_point_recording() {
  KinestheticGenerator g;
  g.rate = 100;
  g.speed = 150;
  g.ramp = 0.8;
  g.noise = 0.2;
  g.tremble.clear();
  g.hold = 0.3;
  for (int k = 0; k < 5; ++k) {
    const double dy = 25.0 * (k - 2);
    g.paths.push_back({Vector3d(450, -150 + dy, 40), Vector3d(380, -60 + dy, 220), Vector3d(200, 20, 240),
                       Vector3d(60, 10, 90), Vector3d(0, 0, 0)});
  }
  return generate_demonstrations(g, 7, {"x", "y", "z"});
}

Demonstrations scaled(Demonstrations d, double s, const std::string& unit) {
  for (auto& demo : d.demos) demo.x *= s;
  d.unit = unit;
  return d;
}

TrainingOptions quick() {
  TrainingOptions o;
  o.checking.ring_points = 2;
  return o;
}

}  // namespace

TEST(TrainingUnits, MetresAndMillimetresGiveTheSameReproductionUpToScale) {
  const Demonstrations mm = via_point_recording();
  const Demonstrations m = scaled(mm, 1e-3, "m");
  const TrainingResult a = train_from_recording(mm, quick()), b = train_from_recording(m, quick());
  const double reach = a.model->demos().extent;
  EXPECT_NEAR(b.model->demos().extent * 1e3, reach, 1e-9 * reach);
  EXPECT_EQ(b.model->demos().unit, "m");
  for (const auto& demo : mm.demos) {
    ReproductionOptions o;
    o.velocity_field.radius = suggested_field_radius(*a.model);
    const Reproduction ra = reproduce(*a.model, demo.x.row(0).transpose(), o);
    o.velocity_field.radius = suggested_field_radius(*b.model);
    const Reproduction rb = reproduce(*b.model, 1e-3 * demo.x.row(0).transpose(), o);
    ASSERT_EQ(ra.status, Status::Converged);
    ASSERT_EQ(rb.status, Status::Converged);
    // The default tolerance is a share of the reach: within 1 mm (0.001 m) of the goal in both units.
    EXPECT_LT(ra.final_error, 1.0);
    EXPECT_LT(rb.final_error, 1e-3);
    const Eigen::Index n = std::min(ra.trajectory.x.rows(), rb.trajectory.x.rows());
    const double worst = (ra.trajectory.x.topRows(n) - 1e3 * rb.trajectory.x.topRows(n)).rowwise().norm().maxCoeff();
    EXPECT_LT(worst, 1e-3 * reach) << "metre and millimetre reproductions differ by " << worst / reach
                                   << " of the reach";
  }
}

TEST(TrainingUnits, TheDefaultToleranceIsAShareOfTheReachNotOneUnit) {
  const Demonstrations m = scaled(via_point_recording(), 1e-3, "m");
  const TrainingResult r = train_from_recording(m, quick());
  const ResolvedOptions o = resolve(*r.model, ReproductionOptions{});
  EXPECT_DOUBLE_EQ(o.tol, kDefaultTolShare * r.model->demos().extent);
  // From a demo's start the run takes steps before it converges (with tol = 1 m it would converge at once).
  const Reproduction run = reproduce(*r.model, m.demos[0].x.row(0).transpose());
  EXPECT_GT(run.steps, 50);
}

TEST(TrainingPace, ReproductionsStartFromRestAndKeepTheRecordedPace) {
  const Demonstrations mm = via_point_recording();
  const TrainingResult r = train_from_recording(mm, quick());
  const DemoSummary& d = r.model->demos();
  ASSERT_GT(d.peak_speed, 0);
  ASSERT_GT(d.acceleration_p99, 0);
  // The recording's own step, not the training period.
  EXPECT_NEAR(d.recorded_period, 0.01, 1e-9);
  ReproductionOptions o;
  o.velocity_field.radius = suggested_field_radius(*r.model);
  for (const auto& demo : mm.demos) {
    const Reproduction run = reproduce(*r.model, demo.x.row(0).transpose(), o);
    ASSERT_EQ(run.status, Status::Converged);
    const MatrixXd& v = run.trajectory.xdot;
    const double dt = run.trajectory.t(1) - run.trajectory.t(0);
    EXPECT_NEAR(dt, 0.01, 1e-12);
    double peak = 0, accel = 0;
    for (Eigen::Index i = 1; i < v.rows(); ++i) {
      peak = std::max(peak, v.row(i).norm());
      accel = std::max(accel, (v.row(i) - v.row(i - 1)).norm() / dt);
    }
    EXPECT_LE(peak, d.peak_speed * (1 + 1e-9));
    EXPECT_LE(accel, d.acceleration_p99 * (1 + 1e-6)) << "from rest: the first step's change is within the limit too";
    EXPECT_LE(v.row(1).norm(), d.acceleration_p99 * dt * (1 + 1e-9));
  }
}

TEST(TrainingFidelity, TheHeldOutFidelityIsReportedInTheRecordingsUnits) {
  const TrainingResult r = train_from_recording(scaled(via_point_recording(), 1.0, "mm"), quick());
  ASSERT_TRUE(r.fidelity.has_value());
  EXPECT_GT(r.fidelity->distance(), 0);
  bool said = false;
  for (const auto& line : r.lines)
    said = said || (line.find("fidelity") != std::string::npos && line.find(" mm ") != std::string::npos);
  EXPECT_TRUE(said);
}

// A CLF with a minimum of its own: on these 15 demonstrations (6 mm apart, two via points, re-aims; the
// benchmark's recording) the unbounded fit puts a term 1e9 times steeper than P0 60 reaches away, whose crease
// holds one ring start dead 419 mm from the goal (no step goes down V there). The check finds it; the CLF
// refitted with bounded terms converges from every start, that one included, and train says so.
TEST(TrainingCheck, AStartThatTheClfHoldsIsFreedByABoundedRefit) {
  KinestheticGenerator g;
  g.rate = 100;
  g.ramp = 1.0;
  g.hold = 0.4;
  g.noise = 0.2;
  g.tremble = {6.0, 3.0};
  g.tremble_duration = 0.5;
  for (int k = 0; k < 15; ++k) {
    const double d = 6.0 * (k - 7);
    g.paths.push_back({Vector3d(480, -140 + d, 40), Vector3d(400, -60 + d, 250), Vector3d(160, 30, 260),
                       Vector3d(0, 0, 150), Vector3d(0, 0, 0)});
  }
  g.speed = 260;
  const Demonstrations demos = generate_demonstrations(g, 3, {"x", "y", "z"});
  const TrainingResult r = train_from_recording(demos);
  ASSERT_TRUE(r.check.has_value());
  EXPECT_EQ(r.check->failed(), 0);
  bool said = false;
  for (const auto& line : r.lines) said = said || line.find("bounded terms") != std::string::npos;
  EXPECT_TRUE(said) << "the first fit held a start: the refit is reported";
  ReproductionOptions o;
  o.velocity_field.radius = suggested_field_radius(*r.model);
  const Reproduction run = reproduce(*r.model, Vector3d(470.496, -131.582, 74.584), o);
  EXPECT_EQ(run.status, Status::Converged) << run.final_error << " from the goal";
}
