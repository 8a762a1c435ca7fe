// The arm's control step (reproduction + force loop + differential IK, 1 kHz) with p50/p99 from per-call
// timing, and the MuJoCo simulation's speed (simulated seconds per wall second) on the paper task.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "call_times.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/robot/controller.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/task/task.hpp"

namespace {
using namespace lspbd;

struct Scene {
  Task task = load_task(std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml");
  robot::Arm arm = robot::Arm::from_urdf(sim::default_models_dir() / "iiwa14.urdf", "tool_tip");
  std::unique_ptr<MotionModel> model = train(task_demonstrations(task), task.model);
  // What every control-step benchmark starts from: the task's frame, one start, the reproduction at 1 kHz.
  robot::TaskFrame frame = sim::task_frame(task);
  Eigen::VectorXd q0 = sim::start_configuration(arm, frame, Eigen::Vector3d(0, -600, -520));
  ReproductionOptions ro = [this] {
    ReproductionOptions o = task.reproduction;
    o.dt = 0.001;
    return o;
  }();
};
Scene& scene() {
  static Scene s;
  return s;
}

// The reacting steps' own percentiles and their share of all steps.
void report_reacting(benchmark::State& state, const lspbd::bench::CallTimes& all, lspbd::bench::CallTimes& reacting) {
  reacting.report(state, "reacting_");
  state.counters["reacting_share"] = static_cast<double>(reacting.size()) / std::max<size_t>(all.size(), 1);
}

void BM_ControlStep(benchmark::State& state) {
  Scene& s = scene();
  const Eigen::VectorXd& q0 = s.q0;
  robot::ControllerParams p;
  p.force_loop = state.range(0) != 0;
  robot::ArmController c(s.arm, *s.model, s.ro, s.frame, p, sim::preferred_posture(s.arm), sim::tool_down());
  c.reset(q0);
  Eigen::VectorXd q = q0;
  const Eigen::Vector3d F(12, 0, 0);  // above the threshold: the admittance works every step
  lspbd::bench::CallTimes times;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const robot::ControlStep st = c.step(q, F);
    const auto t1 = std::chrono::steady_clock::now();
    q = c.q_ref();  // an ideal position loop
    if (st.status != Status::Running) c.reset(q0), q = q0;
    times.add(t0, t1);
  }
  times.report(state);
  state.SetLabel(p.force_loop ? "generator + force loop + IK" : "generator + IK");
}
BENCHMARK(BM_ControlStep)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// The step as `lspbd simulate` runs it by default: the task's obstacles avoided by the tool (modulation and
// barrier) and by every link (DiffIk's link avoidance), with a ball above the elbow close enough that the
// links' escape and damper work every step.
void BM_ControlStepAvoidingLinks(benchmark::State& state) {
  Scene& s = scene();
  Task task = s.task;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::kMaxJoints + 1> o;
  s.arm.joint_origins(s.q0, o);
  task.obstacles.push_back(
      {"ball", Sphere{s.frame.to_task(Eigen::Vector3d(o.col(3)) + Eigen::Vector3d(0, 0, 0.2)), 50}});
  ReproductionOptions ro = task_reproduction(task);
  ro.dt = 0.001;
  robot::ControllerParams p;
  robot::ArmController c(s.arm, *s.model, ro, s.frame, p, sim::preferred_posture(s.arm), sim::tool_down());
  c.reset(s.q0);
  Eigen::VectorXd q = s.q0;
  const Eigen::Vector3d F = Eigen::Vector3d::Zero();
  lspbd::bench::CallTimes times;
  double nearest = INFINITY;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const robot::ControlStep st = c.step(q, F);
    const auto t1 = std::chrono::steady_clock::now();
    q = c.q_ref();
    for (int j = 0; j < s.arm.dof(); ++j)
      nearest = std::min(nearest, c.link_clearances()[static_cast<size_t>(j)].clearance);
    if (st.status != Status::Running) c.reset(s.q0), q = s.q0;
    times.add(t0, t1);
  }
  times.report(state);
  state.counters["nearest_link_mm"] = 1000 * nearest;
  state.SetLabel("generator (avoiding) + force loop + IK with link avoidance");
}
BENCHMARK(BM_ControlStepAvoidingLinks)->Unit(benchmark::kMicrosecond);

// The same step with the momentum observer (KDL M, C, g every step), as `lspbd simulate` runs it: measured
// joint velocities and torques in, no contact (the reaction does not run; the observer always does).
void BM_ControlStepWithObserver(benchmark::State& state) {
  Scene& s = scene();
  const Eigen::VectorXd& q0 = s.q0;
  robot::ControllerParams p;
  p.contact.estimator.armature = Eigen::VectorXd::Constant(7, 0.05);
  p.contact.estimator.viscous = Eigen::VectorXd::Constant(7, 0.5);
  robot::ArmController c(s.arm, *s.model, s.ro, s.frame, p, sim::preferred_posture(s.arm), sim::tool_down());
  Eigen::VectorXd q = q0, qd = Eigen::VectorXd::Zero(7), tau = Eigen::VectorXd::Zero(7);
  c.reset(q0, qd);
  const Eigen::Vector3d F(12, 0, 0);
  // The reaction's steps apart too: the loop's bound is on every step, the reacting ones included.
  lspbd::bench::CallTimes times, reacting;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const robot::ControlStep st = c.step(q, qd, tau, F);
    const auto t1 = std::chrono::steady_clock::now();
    qd = c.qdot_ref();
    q = c.q_ref();  // an ideal position loop; the residual stays meaningless but costs the same
    if (st.status != Status::Running) c.reset(q0, Eigen::VectorXd::Zero(7)), q = q0;
    times.add(t0, t1);
    if (st.reacting) reacting.add(t0, t1);
  }
  times.report(state);
  report_reacting(state, times, reacting);
  state.SetLabel("observer + generator + force loop + IK");
}
BENCHMARK(BM_ControlStepWithObserver)->Unit(benchmark::kMicrosecond);

// The step while a contact reaction runs (stop, reflex, compliant), the costlier path: zero motor torques
// read as the arm's whole weight pressing on it, so the observer detects a contact at once and keeps it; no
// wrist force, so the reaction (not the force loop) answers. Compliant also estimates the contact force at
// the isolated link every step (its point Jacobian and the joint origins).
void BM_ControlStepReacting(benchmark::State& state) {
  Scene& s = scene();
  const Eigen::VectorXd& q0 = s.q0;
  robot::ControllerParams p;
  const robot::OnContact how[] = {robot::OnContact::Stop, robot::OnContact::Reflex, robot::OnContact::Compliant};
  p.contact.on_contact = how[state.range(0)];
  p.contact.confirm_time = 0;
  robot::ArmController c(s.arm, *s.model, s.ro, s.frame, p, sim::preferred_posture(s.arm), sim::tool_down());
  Eigen::VectorXd q = q0, qd = Eigen::VectorXd::Zero(7);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  c.reset(q0, qd);
  const Eigen::Vector3d F = Eigen::Vector3d::Zero();
  lspbd::bench::CallTimes times, reacting;
  size_t steps = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const robot::ControlStep st = c.step(q, qd, tau, F);
    const auto t1 = std::chrono::steady_clock::now();
    qd = c.qdot_ref();
    q = c.q_ref();
    // A fresh contact every 2000 steps: detection, the reaction's start and its steady state all counted.
    if (st.status != Status::Running || ++steps % 2000 == 0)
      c.reset(q0, Eigen::VectorXd::Zero(7)), q = q0, qd.setZero();
    times.add(t0, t1);
    if (st.reacting) reacting.add(t0, t1);
  }
  times.report(state);
  report_reacting(state, times, reacting);
  state.SetLabel(std::string("observer + ") + robot::to_string(p.contact.on_contact) + " reaction");
}
BENCHMARK(BM_ControlStepReacting)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

void BM_Simulate(benchmark::State& state) {
  Scene& s = scene();
  sim::SimOptions o;
  double simulated = 0, wall = 0;
  for (auto _ : state) {
    const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, o);
    simulated += r.metrics.duration;
    wall += r.metrics.wall_seconds;
  }
  state.counters["sim_s_per_wall_s"] = wall > 0 ? simulated / wall : 0;
  state.SetLabel("paper task, demo 1 start, 1 kHz");
}
BENCHMARK(BM_Simulate)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
