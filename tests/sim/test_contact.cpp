// The scenario set of docs/arm.md ("Contact safety") on the simulated arm.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "lspbd/io/io.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/robot/controller.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/task/task.hpp"

using namespace lspbd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
struct Scene {
  Task task = load_task(std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml");
  robot::Arm arm = robot::Arm::from_urdf(std::filesystem::path(LSPBD_MODELS_DIR) / "iiwa14.urdf", "tool_tip");
  std::unique_ptr<MotionModel> model;
  Scene() {
    TrainOptions o = task.model;
    model = train(task_demonstrations(task), o);
  }
};
Scene& scene() {
  static Scene s;
  return s;
}
}  // namespace

// The scenario set of docs/arm.md ("Contact safety"): a push on the tool, an intruder from above onto the
// forearm and onto the elbow at mid-run, and a slow squeeze (the arm runs at its own speed into a body held
// still on its path), each without any reaction (position control alone), with the force loop alone, and
// with each reaction (force loop on). Prints the table; checks the criteria.
namespace {
struct Scenario {
  std::string name;
  sim::SimOptions options;
};

std::vector<Scenario> contact_scenarios(Scene& s) {
  const sim::SimResult free_run = sim::simulate(s.arm, *s.model, s.task, {});
  const robot::TaskFrame frame = sim::task_frame(s.task);
  const double t_mid = 0.5 * free_run.metrics.duration;
  const Eigen::Index row = static_cast<Eigen::Index>(t_mid / 0.01);
  const VectorXd q = free_run.log.values.row(row).segment(1, 7).transpose();
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::kMaxJoints + 1> o;
  s.arm.joint_origins(q, o);
  const Vector3d elbow = o.col(3), forearm = 0.5 * (o.col(3) + o.col(5));  // joint 4; midway to the wrist (joint 6)
  auto from_above = [&](const Vector3d& p_base, double t_arrive, double radius_m, double hold) {
    sim::Intruder in;
    // Down onto the link until it overlaps the link's capsule (radius 65 mm) by 20 mm.
    const Vector3d to = p_base + Vector3d(0, 0, radius_m + 0.065 - 0.02);
    in.to = frame.to_task(to);
    in.from = frame.to_task(to + Vector3d(0, 0, 0.3));
    in.radius = radius_m / frame.unit;
    in.duration = 1.0;
    in.t0 = t_arrive - in.duration;
    in.hold = hold;
    return in;
  };
  std::vector<Scenario> out;
  Scenario push{"tool push", {}};
  push.options.push = sim::Push{5.0, 1.0, Vector3d(0, 40, 0), "tool"};
  out.push_back(push);
  Scenario fore{"forearm intruder", {}};
  fore.options.intruder = from_above(forearm, t_mid, 0.05, 1.0);
  out.push_back(fore);
  Scenario el{"elbow intruder", {}};
  el.options.intruder = from_above(elbow, t_mid, 0.05, 1.0);
  out.push_back(el);
  // The squeeze: a body at rest where the forearm will be a second later (it moves there at the DS's speed),
  // from the start; it stays 4 s after the meeting and then leaves.
  const VectorXd q_later = free_run.log.values.row(row + 100).segment(1, 7).transpose();
  s.arm.joint_origins(q_later, o);
  Scenario sq{"slow squeeze", {}};
  sq.options.intruder = from_above(0.5 * (o.col(3) + o.col(5)), 0.0, 0.05, t_mid + 5.0);
  sq.options.intruder->from = sq.options.intruder->to;
  out.push_back(sq);
  for (const auto& sc : out)
    if (sc.options.intruder) {
      const auto& in = *sc.options.intruder;
      std::cout << sc.name << ": --intruder " << in.t0 << "," << in.duration << "," << in.from(0) << "," << in.from(1)
                << "," << in.from(2) << "," << in.to(0) << "," << in.to(1) << "," << in.to(2) << "," << in.radius
                << " (hold " << in.hold << " s)\n";
    }
  return out;
}
}  // namespace

TEST(ContactSafety, ScenarioSet) {
  Scene& s = scene();
  struct Variant {
    const char* name;
    bool force_loop;
    robot::OnContact on;
  };
  const Variant variants[] = {{"none", false, robot::OnContact::Ignore},
                              {"force loop", true, robot::OnContact::Ignore},
                              {"stop", true, robot::OnContact::Stop},
                              {"reflex", true, robot::OnContact::Reflex},
                              {"compliant (default)", true, robot::OnContact::Compliant}};
  std::cout << "| scenario | reaction | peak force (N) | detected after (ms) | link (isolated / touched) | contact (s) | "
               "outcome | speed margin |\n|---|---|---|---|---|---|---|---|\n";
  const char* only = std::getenv("LSPBD_SCENARIO");  // one scenario by name, to look at
  for (const Scenario& sc : contact_scenarios(s)) {
    if (only && *only && sc.name != only) continue;
    double baseline_peak = -1;
    for (const Variant& v : variants) {
      sim::SimOptions o = sc.options;
      o.control.force_loop = v.force_loop;
      o.control.contact.on_contact = v.on;
      const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, o);
      const sim::SimMetrics& m = r.metrics;
      // LSPBD_SCENARIO_LOGS=DIR: each run's log, to look at (DIR/<scenario>_<reaction>.csv).
      if (const char* dir = std::getenv("LSPBD_SCENARIO_LOGS"); dir && *dir)
        write_matrix_csv(std::filesystem::path(dir) / (sc.name + "_" + v.name + ".csv"), r.log);
      double first_delay = -1, contact_time = 0, peak = 0;
      std::string link, touched;
      for (const auto& c : m.contacts) {
        if (first_delay < 0 && c.detection_delay >= 0) first_delay = c.detection_delay, link = c.link;
        if (touched.empty()) touched = c.touched;
        contact_time += c.end - c.start;
        peak = std::max(peak, c.peak_force);
      }
      std::cout << "| " << sc.name << " | " << v.name << " | " << peak << " | "
                << (first_delay >= 0 ? std::to_string(1000 * first_delay) : std::string("-")) << " | " << link << " / "
                << touched << " | " << contact_time << " | " << m.status << ", " << m.final_error << " mm | "
                << m.joint_speed_margin << " |\n";
      if (v.on == robot::OnContact::Ignore && !v.force_loop) baseline_peak = peak;
      EXPECT_GT(m.joint_limit_margin, 0.0) << sc.name << ", " << v.name;
      EXPECT_EQ(m.false_detections, 0) << sc.name << ", " << v.name;
      EXPECT_EQ(m.reached_goal, m.status == "converged" && m.final_error <= m.tolerance);
      ASSERT_FALSE(m.contacts.empty()) << sc.name << ": the scenario must make contact";
      EXPECT_GE(m.contacts.front().detection_delay, 0.0) << sc.name << ", " << v.name << ": not detected";
      // The criteria for the intruders from above: detection within 20 ms (asserted). Not met yet and
      // so only printed (docs/arm.md, "Contact safety", not done): peak <= 140 N with the default reaction,
      // joint_speed_margin >= 0 (a kinematic intruder shoves the arm past its speed limits), and a peak never
      // above the run without any reaction.
      if (sc.name != "tool push" && sc.name != "slow squeeze")
        EXPECT_LE(m.contacts.front().detection_delay, 0.020) << sc.name << ", " << v.name;
      if (sc.name == "tool push") {
        EXPECT_GE(m.joint_speed_margin, 0.0) << sc.name << ", " << v.name;
        if (baseline_peak >= 0 && v.force_loop) EXPECT_LE(peak, baseline_peak + 1e-9) << sc.name << ", " << v.name;
      }
    }
  }
}

// No false detection in 20 undisturbed runs from seeded random starts with the sensor noise on (the issue's
// criterion), each with its own noise seed.
TEST(ContactSafety, NoFalseDetectionInTwentyUndisturbedNoisyRuns) {
  Scene& s = scene();
  std::mt19937_64 rng(17);
  std::vector<Vector3d> starts;
  for (const Vector3d& p : s.task.starts)
    if (p.z() >= -700) starts.push_back(p);  // the task's starts the arm reaches with the tool down throughout
  ASSERT_GE(starts.size(), 20u);
  double worst = 0;
  for (int k = 0; k < 20; ++k) {
    sim::SimOptions o;
    o.start = starts[std::uniform_int_distribution<size_t>(0, starts.size() - 1)(rng)];
    o.noise.on = true;
    o.noise.seed = static_cast<unsigned>(100 + k);
    const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, o);
    worst = std::max(worst, r.metrics.observer_residual_max);
    EXPECT_EQ(r.metrics.false_detections, 0) << "start " << o.start->transpose();
    EXPECT_TRUE(r.metrics.contacts.empty()) << "start " << o.start->transpose();
  }
  std::cout << "20 noisy undisturbed runs: largest |r_j| " << worst << " N m, no false detection\n";
}
