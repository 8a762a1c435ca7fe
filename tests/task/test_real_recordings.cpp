// The user's path (train_from_recording, every default) on recordings as a human guiding the arm makes them:
// several 3-D demonstrations over via points, 100 Hz with timestamp jitter, hand tremor, sensor noise and one
// 3-15 sample dropout each (mixed kinds), in millimetres and the same recordings in metres. What the issue asks,
// judged from the reproductions' own trajectories against expectations computed here independently:
//   - fidelity: the reproduction from each demonstration's start stays as close to it as the demonstration is to
//     its nearest sibling (mean ratio <= 1), distances by brute force over the polyline's segments;
//   - every demonstration's start and starts moved 3-10% of the reach away converge within 1 mm (0.001 m);
//   - speed <= 1.2 x and acceleration <= 1.5 x the demonstrator's, measured on the same draw without the
//     recording's artefacts (no dropout, jitter or tremor: the motion the hand made);
//   - metres and millimetres give the same reproductions within 0.1% of the reach, with no unit given.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "lspbd/io/kinesthetic.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/task/training.hpp"

using namespace lspbd;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

struct RecordedTask {
  const char* name;
  KinestheticGenerator g;
};

// Via points of each demonstration, `L` of them, the start and the via points spread per demonstration.
KinestheticGenerator task_generator(const std::vector<Vector3d>& via, int L, double spread, unsigned seed) {
  KinestheticGenerator g;
  g.rate = 100;
  g.speed = 220;
  g.speed_variation = 0.3;
  g.ramp = 0.8;
  g.hold = 0.4;
  g.noise = 0.15;
  g.tremble = {5.0, 2.5};
  g.tremble_duration = 0.4;
  g.via_jitter = Vector3d(3, 6, 6);
  g.tremor = 0.4;
  g.timestamp_jitter = 0.0015;
  g.dropouts = 1;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < L; ++k) {
    std::vector<Vector3d> path = via;
    path.front() += spread * Vector3d(n(rng), n(rng), 0.3 * n(rng));
    g.paths.push_back(path);
  }
  return g;
}

std::vector<RecordedTask> tasks() {
  return {
      {"pick-over", task_generator({Vector3d(450, -150, 40), Vector3d(420, -80, 240), Vector3d(150, 30, 250),
                                    Vector3d(0, 0, 140), Vector3d(0, 0, 0)},
                                   9, 30, 11)},
      {"L-corner",
       task_generator({Vector3d(-350, 300, 120), Vector3d(-320, -20, 110), Vector3d(-40, -10, 60), Vector3d(0, 0, 0)},
                      12, 25, 12)},
  };
}

// Mean over the rows of P of the distance to the polyline R (every segment tried).
double closest(const MatrixXd& P, const MatrixXd& R) {
  double sum = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    double best = INFINITY;
    for (Eigen::Index j = 0; j + 1 < R.rows(); ++j) {
      const Eigen::RowVectorXd a = R.row(j), s = R.row(j + 1) - R.row(j);
      const double u = s.squaredNorm() > 0 ? std::clamp((P.row(i) - a).dot(s) / s.squaredNorm(), 0.0, 1.0) : 0.0;
      best = std::min(best, (P.row(i) - a - u * s).norm());
    }
    sum += best;
  }
  return sum / static_cast<double>(P.rows());
}

// The hand's own pace: peak speed and 99th-percentile acceleration of the clean draw, 5-sample moving average.
std::pair<double, double> demonstrator_pace(const Demonstrations& clean) {
  double peak = 0;
  std::vector<double> acc;
  for (const auto& d : clean.demos) {
    const Eigen::Index n = d.samples() - 4;
    MatrixXd x(n, 3);
    VectorXd t(n);
    for (Eigen::Index i = 0; i < n; ++i)
      x.row(i) = d.x.middleRows(i, 5).colwise().mean(), t(i) = d.t.segment(i, 5).mean();
    Eigen::RowVector3d prev = Eigen::RowVector3d::Zero();
    for (Eigen::Index i = 1; i < n; ++i) {
      const Eigen::RowVector3d v = (x.row(i) - x.row(i - 1)) / (t(i) - t(i - 1));
      peak = std::max(peak, v.norm());
      if (i > 1) acc.push_back((v - prev).norm() / (t(i) - t(i - 1)));
      prev = v;
    }
  }
  std::sort(acc.begin(), acc.end());
  return {peak, acc[static_cast<size_t>(0.99 * static_cast<double>(acc.size() - 1))]};
}

std::pair<double, double> run_pace(const Trajectory& tr) {
  double peak = 0, acc = 0;
  Eigen::RowVector3d prev = Eigen::RowVector3d::Zero();
  for (Eigen::Index i = 1; i < tr.x.rows(); ++i) {
    const Eigen::RowVector3d v = (tr.x.row(i) - tr.x.row(i - 1)) / (tr.t(i) - tr.t(i - 1));
    peak = std::max(peak, v.norm());
    acc = std::max(acc, (v - prev).norm() / (tr.t(i) - tr.t(i - 1)));
    prev = v;
  }
  return {peak, acc};
}

}  // namespace

TEST(RealRecordings, TrainFollowsTheDemonstratorInAnyUnit) {
  for (const RecordedTask& task : tasks()) {
    SCOPED_TRACE(task.name);
    const Demonstrations mm = generate_demonstrations(task.g, 5, {"x", "y", "z"});
    KinestheticGenerator in_m = task.g;
    in_m.length_scale = 1e-3;
    const Demonstrations m = generate_demonstrations(in_m, 5, {"x", "y", "z"});
    KinestheticGenerator hand = task.g;
    hand.dropouts = 0;
    hand.timestamp_jitter = 0;
    hand.tremor = 0;
    const auto [hand_peak, hand_acc] = demonstrator_pace(generate_demonstrations(hand, 5, {"x", "y", "z"}));

    const TrainingResult a = train_from_recording(mm), b = train_from_recording(m);
    const MotionModel& model = *a.model;
    const Vector3d goal = model.goal();
    double reach = 0;
    for (const auto& d : mm.demos)
      for (Eigen::Index i = 0; i < d.samples(); ++i) reach = std::max(reach, (d.x.row(i).transpose() - goal).norm());

    ReproductionOptions oa, ob;
    oa.velocity_field.radius = suggested_field_radius(*a.model);
    ob.velocity_field.radius = suggested_field_radius(*b.model);
    double ratio = 0, peak = 0, acc = 0, unit_gap = 0;
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> share(0.03, 0.10);
    const int L = static_cast<int>(mm.demos.size());
    for (int k = 0; k < L; ++k) {
      const MatrixXd& demo = mm.demos[static_cast<size_t>(k)].x;
      double sibling = INFINITY;
      for (int j = 0; j < L; ++j)
        if (j != k) sibling = std::min(sibling, closest(demo, mm.demos[static_cast<size_t>(j)].x));
      std::vector<VectorXd> starts{demo.row(0).transpose()};
      for (int s = 0; s < 2; ++s) {
        Vector3d dir(n(rng), n(rng), n(rng));
        starts.push_back(demo.row(0).transpose() + share(rng) * reach * dir.normalized());
      }
      for (size_t s = 0; s < starts.size(); ++s) {
        const Reproduction ra = reproduce(*a.model, starts[s], oa);
        const Reproduction rb = reproduce(*b.model, 1e-3 * starts[s], ob);
        const Eigen::Index last = ra.trajectory.x.rows() - 1;
        EXPECT_LT((ra.trajectory.x.row(last).transpose() - goal).norm(), 1.0) << "demo " << k << " start " << s;
        EXPECT_LT((rb.trajectory.x.row(rb.trajectory.x.rows() - 1).transpose() - 1e-3 * goal).norm(), 1e-3)
            << "metres: demo " << k << " start " << s;
        const auto [p, q] = run_pace(ra.trajectory);
        peak = std::max(peak, p), acc = std::max(acc, q);
        const Eigen::Index rows = std::min(ra.trajectory.x.rows(), rb.trajectory.x.rows());
        unit_gap =
            std::max(unit_gap,
                     (ra.trajectory.x.topRows(rows) - 1e3 * rb.trajectory.x.topRows(rows)).rowwise().norm().maxCoeff());
        if (s == 0) ratio += closest(ra.trajectory.x, demo) / sibling;
      }
    }
    ratio /= L;
    EXPECT_LE(ratio, 1.0) << "reproductions farther from their demonstrations than the demonstrations from each other";
    EXPECT_LE(peak, 1.2 * hand_peak) << "peak speed " << peak << " against the hand's " << hand_peak;
    EXPECT_LE(acc, 1.5 * hand_acc) << "peak acceleration " << acc << " against the hand's 99th percentile " << hand_acc;
    EXPECT_LE(unit_gap, 1e-3 * reach) << "metres and millimetres differ by " << unit_gap / reach << " of the reach";
  }
}
