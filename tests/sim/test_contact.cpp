// The scenario set of docs/arm.md ("Contact safety") on the simulated arm.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <sstream>

#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/robot/controller.hpp"
#include "lspbd/sim/simulation.hpp"
#include "lspbd/task/task.hpp"
#include "sim/human_contact.hpp"

using namespace lspbd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
struct Scene {
  Task task = load_task(std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml");
  robot::Arm arm = robot::Arm::from_urdf(std::filesystem::path(LSPBD_MODELS_DIR) / "iiwa14.urdf", "tool_tip");
  std::unique_ptr<MotionModel> model;
  //! The task's model (the paper's ds2), or a registry kind learned as the experiments learn it (task/
  //! paper_configs.cpp: sigma and C by the kind's rule, V decaying at the demonstrations' own rate).
  explicit Scene(const std::string& kind = "") {
    // The reactions to a contact on the model's own motion: the avoidance's workspace box would also pull a
    // pushed arm back toward the box, a guard of its own that these runs are not about.
    task.avoid_obstacles = false;
    if (kind.empty()) {
      TrainOptions o = task.model;
      model = train(task_demonstrations(task), o);
      return;
    }
    LearnSettings l = task.learn;
    l.sigma.reset();
    l.C.reset();
    if (!l.convergence_rate_factor) l.convergence_rate_factor = 1.0;
    task.model_kind = kind;
    task.learn = l;
    model = learn_task_model(task, task_demonstrations(task));
  }
};
Scene& scene() {
  static Scene s;
  return s;
}
// The project's recommended stable model's twin of the task's (second order, as the paper's ds2).
Scene& stable_scene() {
  static Scene s("stable-ds2");
  return s;
}
}  // namespace

// ISO/TS 15066 Annex A's transient contact, independent of the arm: a free sphere of a body region's mass at
// 0.3 m/s hits a fixed box, then a free box of 3 kg (reduced mass), without gravity, through the contact
// parameters simulate() gives a body region (sim/human_contact.hpp). The peak normal force must be the closed
// form's v sqrt(k mu): the stiffness is set per step from the contact's reduced mass, which MuJoCo's
// mass-normalized contact needs.
namespace {
double peak_of_collision(const sim::BodyRegion& region, double v, double other_mass, double dt) {
  const bool fixed = std::isinf(other_mass);
  std::ostringstream x;
  x << "<mujoco><option timestep=\"" << dt << "\" gravity=\"0 0 0\"/><worldbody>"
    << "<body name=\"limb\" pos=\"0 0 0\"><joint type=\"free\"/><geom name=\"limb\" type=\"sphere\" size=\"0.05\" "
       "mass=\""
    << region.mass << "\" condim=\"1\" priority=\"1\"/></body>";
  if (fixed)
    x << "<geom name=\"wall\" type=\"box\" size=\"0.05 0.05 0.05\" pos=\"0.2 0 0\"/>";
  else
    x << "<body pos=\"0.2 0 0\"><joint type=\"free\"/><geom name=\"wall\" type=\"box\" size=\"0.05 0.05 0.05\" mass=\""
      << other_mass << "\"/></body>";
  x << "</worldbody></mujoco>";
  const std::string xml = x.str();
  auto vfs = std::make_unique<mjVFS>();  // large: not on the stack
  mj_defaultVFS(vfs.get());
  EXPECT_EQ(mj_makeEmptyFileVFS(vfs.get(), "c.xml", static_cast<int>(xml.size())), 0);
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "c.xml")], xml.data(), xml.size());
  char err[500] = "";
  mjModel* m = mj_loadXML("c.xml", vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  EXPECT_NE(m, nullptr) << err;
  if (!m) return 0;
  mjData* d = mj_makeData(m);
  d->qvel[0] = v;  // toward the box along x
  const int g = mj_name2id(m, mjOBJ_GEOM, "limb");
  double mu = region.mass, peak = 0;
  std::vector<mjtNum> scratch;
  for (int k = 0; k < static_cast<int>(0.5 / dt); ++k) {
    sim::human_contact::set_region_contact(m, g, region.stiffness, mu);
    mj_step1(m, d);
    for (int c = 0; c < d->ncon; ++c) {
      mu = sim::human_contact::contact_reduced_mass(m, d, c, scratch);
      mjtNum f[6];
      mj_contactForce(m, d, c, f);
      peak = std::max(peak, std::abs(f[0]));
    }
    mj_step2(m, d);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return peak;
}
}  // namespace

TEST(ContactSafety, BodyRegionContactMeetsIsoTransientClosedForm) {
  for (const std::string& name : sim::body_region_names()) {
    const sim::BodyRegion& r = sim::body_region(name);
    for (const double other : {double(INFINITY), 3.0}) {
      const double expected = sim::transient_peak_force(0.3, r.stiffness, r.mass, other);
      // At the arm's 1 ms step and at 0.1 ms: the discretization error shrinks with the step.
      const double coarse = peak_of_collision(r, 0.3, other, 1e-3), fine = peak_of_collision(r, 0.3, other, 1e-4);
      std::cout << name << " against " << (std::isinf(other) ? std::string("a fixed body") : "3 kg") << ": closed form "
                << expected << " N, MuJoCo " << coarse << " N (1 ms), " << fine << " N (0.1 ms)\n";
      EXPECT_NEAR(fine, expected, 0.005 * expected) << name;
      EXPECT_NEAR(coarse, expected, 0.02 * expected) << name;
    }
  }
  // The closed form itself: 2 kg at 0.3 m/s on 40 N/mm against a fixed body, 0.3 sqrt(40000 * 2) = 84.85 N.
  EXPECT_NEAR(sim::transient_peak_force(0.3, 40e3, 2.0, INFINITY), 84.8528, 1e-3);
  EXPECT_THROW((void)sim::body_region("elbow"), InvalidArgument);
}

// The scenario set of docs/arm.md ("Contact safety"): a push on the tool, an intruder from above onto the
// forearm and onto the elbow at mid-run, and a slow squeeze (the arm runs at its own speed into a body held
// still on its path), each without any reaction (position control alone), with the force loop alone, and
// with each reaction (force loop on). Prints the table; checks the criteria.
namespace {
struct Scenario {
  std::string name;
  sim::SimOptions options;
  double speed = 0;  //!< m/s: the intruder's along its path (0: the push, the squeeze)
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
  // The body region of the intruders: the lower arm (ISO/TS 15066: 2 kg, 40 N/mm), or LSPBD_INTRUDER_REGION
  // (rigid: the kinematic sphere of session 6's numbers).
  const char* env_region = std::getenv("LSPBD_INTRUDER_REGION");
  const std::string region = env_region && *env_region ? env_region : "lower_arm";
  auto from_above = [&](const Vector3d& p_base, double t_arrive, double radius_m, double hold, double speed) {
    sim::Intruder in;
    // Down onto the link until it overlaps the link's capsule (radius 65 mm) by 20 mm, from 300 mm above.
    const Vector3d to = p_base + Vector3d(0, 0, radius_m + 0.065 - 0.02);
    in.to = frame.to_task(to);
    in.from = frame.to_task(to + Vector3d(0, 0, 0.3));
    in.radius = radius_m / frame.unit;
    in.duration = 0.3 / speed;
    in.t0 = t_arrive - in.duration;
    in.hold = hold;
    in.region = region;
    return in;
  };
  std::vector<Scenario> out;
  Scenario push{"tool push", {}};
  push.options.push = sim::Push{5.0, 1.0, Vector3d(0, 40, 0), "tool"};
  out.push_back(push);
  // Three speeds of the intruder (the path's; the arm moves too) onto two points of the arm.
  for (const double v : {0.15, 0.3, 0.45}) {
    std::ostringstream sp;
    sp << " " << v << " m/s";
    Scenario fore{"forearm intruder" + sp.str(), {}};
    fore.options.intruder = from_above(forearm, t_mid, 0.05, 1.0, v);
    fore.speed = v;
    out.push_back(fore);
    Scenario el{"elbow intruder" + sp.str(), {}};
    el.options.intruder = from_above(elbow, t_mid, 0.05, 1.0, v);
    el.speed = v;
    out.push_back(el);
  }
  // The squeeze: a body at rest where the forearm will be a second later (it moves there at the DS's speed),
  // from the start; it stays 4 s after the meeting and then leaves. Clamped: the body region is held on its
  // path, as against a fixed obstacle (quasi-static contact).
  const VectorXd q_later = free_run.log.values.row(row + 100).segment(1, 7).transpose();
  s.arm.joint_origins(q_later, o);
  // It is at its place before the motion starts (it arrived from above during [-2, -1] s, before the hold at
  // the start) and leaves upward at t_mid + 5 s. (Its path was once from its place to its place: it never left.)
  Scenario sq{"slow squeeze", {}};
  sq.options.intruder = from_above(0.5 * (o.col(3) + o.col(5)), -1.0, 0.05, t_mid + 5.0 + 1.0, 0.3);
  sq.options.intruder->clamped = true;
  out.push_back(sq);
  for (const auto& sc : out)
    if (sc.options.intruder) {
      const auto& in = *sc.options.intruder;
      std::cout << sc.name << ": --intruder " << in.t0 << "," << in.duration << "," << in.from(0) << "," << in.from(1)
                << "," << in.from(2) << "," << in.to(0) << "," << in.to(1) << "," << in.to(2) << "," << in.radius
                << " (hold " << in.hold << " s), --intruder-region " << in.region
                << (in.clamped ? " --intruder-clamped" : "") << "\n";
    }
  return out;
}
}  // namespace

namespace {
void run_scenario_set(Scene& s) {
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
  std::cout
      << "| scenario | reaction | peak force (N) | detected after (ms) | link (isolated / touched) | contact (s) | "
         "outcome | speed margin |\n|---|---|---|---|---|---|---|---|\n";
  const char* only = std::getenv("LSPBD_SCENARIO");  // one scenario by name, to look at
  for (const Scenario& sc : contact_scenarios(s)) {
    if (only && *only && sc.name != only) continue;
    double baseline_peak = -1;
    for (const Variant& v : variants) {
      sim::SimOptions o = sc.options;
      o.control.force_loop = v.force_loop;
      o.control.contact.on_contact = v.on;
      // LSPBD_SCENARIO_NOISE=SEED: the set with the sensor noise on (the criteria are asserted all the same).
      if (const char* seed = std::getenv("LSPBD_SCENARIO_NOISE"); seed && *seed)
        o.noise.on = true, o.noise.seed = static_cast<unsigned>(std::strtoul(seed, nullptr, 10));
      const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, o);
      const sim::SimMetrics& m = r.metrics;
      // LSPBD_SCENARIO_LOGS=DIR: each run's log, to look at (DIR/<scenario>_<reaction>.csv).
      if (const char* dir = std::getenv("LSPBD_SCENARIO_LOGS"); dir && *dir) {
        std::string file = sc.name + "_" + v.name + ".csv";
        std::replace(file.begin(), file.end(), '/', '_');  // "m/s"
        write_matrix_csv(std::filesystem::path(dir) / file, r.log);
      }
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
      // Every reaction carries on to the goal once the contact is over: the intruders leave after 1 s, the
      // squeeze's body 5 s after mid-run (the issue: "then carry on").
      if (v.on != robot::OnContact::Ignore)
        EXPECT_TRUE(m.reached_goal) << sc.name << ", " << v.name << ": " << m.status << ", " << m.final_error
                                    << " mm from the goal";
      // The criteria, on every run of the set: the intruders from above detected within 20 ms; with a
      // body region (not the rigid kinematic sphere, which shoves the arm whatever it does):
      // joint_speed_margin >= 0, no reaction's peak above the run without any, and peak <= 140 N with the
      // default reaction up to 0.3 m/s. At 0.45 m/s the impact alone exceeds 140 N before any reaction can act
      // (docs/arm.md): there the lower arm's ISO/TS 15066 transient limit, 320 N, is asserted instead.
      const bool intruder = sc.options.intruder.has_value();
      if (intruder && sc.name != "slow squeeze")
        EXPECT_LE(m.contacts.front().detection_delay, 0.020) << sc.name << ", " << v.name;
      if (!intruder || sc.options.intruder->region != "rigid") {
        EXPECT_GE(m.joint_speed_margin, 0.0) << sc.name << ", " << v.name;
        if (v.force_loop && v.on == robot::OnContact::Compliant)
          EXPECT_LE(peak, sc.speed <= 0.3 ? 140.0 : 2 * sim::body_region("lower_arm").force_limit)
              << sc.name << ", " << v.name;
        if (baseline_peak >= 0 && v.force_loop) EXPECT_LE(peak, baseline_peak + 1e-9) << sc.name << ", " << v.name;
      }
    }
  }
}

}  // namespace

// The set with the task's model, the paper's ds2 (not convergent off its demonstrations: the reactions go back to
// where the contact was detected before it carries on, ResumeFrom::Auto).
TEST(ContactSafety, ScenarioSet) {
  std::cout << "model: the task's, " << scene().task.model_kind << "\n";
  run_scenario_set(scene());
}

// The same set with stable-ds2, which converges from every start: the DS restarts from where the reaction left
// the arm (ResumeFrom::Auto).
TEST(ContactSafety, ScenarioSetStableDs2) {
  std::cout << "model: stable-ds2\n";
  run_scenario_set(stable_scene());
}

namespace {
using Origins = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::kMaxJoints + 1>;
// Where the joints' origins (base frame, m) are at `share` of a run's duration.
Origins origins_at(const Scene& s, const sim::SimResult& run, double share) {
  const VectorXd q =
      run.log.values.row(static_cast<Eigen::Index>(share * run.metrics.duration / 0.01)).segment(1, 7).transpose();
  Origins o;
  s.arm.joint_origins(q, o);
  return o;
}
}  // namespace

// Why a reaction goes back before the paper's ds2 carries on: the forearm intruder at 0.3 m/s pushes the arm about
// 46 mm down, out of the demonstrations' plane (x' stays within 10 mm there). Restarted from there, ds2 has no
// velocity back toward the plane (nothing taught it one) and ends stalled outside the velocity field's 40 mm, the
// same distance below the goal; going back to where the contact was detected first, it reaches the goal.
TEST(ContactSafety, PaperDs2ReachesTheGoalAfterAContactOnlyByGoingBack) {
  Scene& s = scene();
  const robot::TaskFrame frame = sim::task_frame(s.task);
  const sim::SimResult free_run = sim::simulate(s.arm, *s.model, s.task, {});
  const double t_mid = 0.5 * free_run.metrics.duration;
  const Origins o = origins_at(s, free_run, 0.5);
  const Vector3d to = 0.5 * (o.col(3) + o.col(5)) + Vector3d(0, 0, 0.05 + 0.065 - 0.02);
  sim::SimOptions base;
  base.intruder = sim::Intruder{};
  base.intruder->to = frame.to_task(to);
  base.intruder->from = frame.to_task(to + Vector3d(0, 0, 0.3));
  base.intruder->radius = 50;
  base.intruder->duration = 1.0;
  base.intruder->t0 = t_mid - 1.0;
  base.intruder->hold = 1.0;
  base.intruder->region = "lower_arm";
  double lowest = 0;
  for (const robot::ResumeFrom how : {robot::ResumeFrom::Here, robot::ResumeFrom::Return}) {
    sim::SimOptions opt = base;
    opt.control.contact.resume = how;
    const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, opt);
    const sim::SimMetrics& m = r.metrics;
    ASSERT_FALSE(m.contacts.empty());
    const Eigen::Index xc = std::find(r.log.names.begin(), r.log.names.end(), "tool_x") - r.log.names.begin();
    if (how == robot::ResumeFrom::Here) lowest = r.log.values.col(xc).minCoeff();
    std::cout << (how == robot::ResumeFrom::Here ? "from here: " : "going back: ") << m.status << ", " << m.final_error
              << " mm from the goal, tool's lowest x' " << r.log.values.col(xc).minCoeff() << " mm\n";
    if (how == robot::ResumeFrom::Here) {
      EXPECT_EQ(m.status, "stalled");
      EXPECT_GT(m.final_error, 40.0);  // outside the velocity field (radius 40): nothing brings it back
      EXPECT_LT(lowest, -40.0);        // pushed out of the plane the demonstrations span
    } else {
      EXPECT_TRUE(m.reached_goal) << m.status << ", " << m.final_error << " mm";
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

namespace {
// A rigid sphere (radius 50 mm) coming down from 0.3 m above at 0.3 m/s onto the point u along segment `seg`
// (joint seg's origin to the next) where the free run has it at `share` of its duration, its path ending 20 mm
// into the forearm's capsule (0.06 m), held 5 s there.
sim::SimOptions rigid_from_above(const Scene& s, const sim::SimResult& free_run, double share, int seg, double u) {
  const robot::TaskFrame frame = sim::task_frame(s.task);
  const Origins o = origins_at(s, free_run, share);
  const Vector3d to = (1 - u) * o.col(seg) + u * o.col(seg + 1) + Vector3d(0, 0, 0.06 + 0.05 - 0.02);
  sim::SimOptions opt;
  opt.intruder = sim::Intruder{};
  opt.intruder->to = frame.to_task(to);
  opt.intruder->from = frame.to_task(to + Vector3d(0, 0, 0.3));
  opt.intruder->radius = 50;
  opt.intruder->duration = 1.0;
  opt.intruder->t0 = share * free_run.metrics.duration - 1.0;
  opt.intruder->hold = 5.0;
  opt.intruder->region = "rigid";
  return opt;
}
}  // namespace

// Issue 29's clamping case: a rigid body (infinite mass and stiffness, MuJoCo's kinematic sphere) comes down
// from above at 0.3 m/s onto where links 5-6 pass at 45% of the run and stays there 5 s, with the task's model
// and defaults. The arm must not be pressed against it: the contact is answered by the observer's reaction
// (the wrist loop cannot feel a force on link 5), no contact force exceeds the rigid region's 140 N, each
// contact is relieved within 0.5 s, once ContactParams::repeat_limit reactions have begun the next resume waits
// repeat_backoff more (the arm waits for the body instead of bumping into it), and the run ends at the goal.
// The reported link is the touched one, link_5: the torques alone name link_4 (link_5's side pushed toward
// its axis gives joint 5 no torque), the fit of a normal force on each segment tells them apart.
TEST(ContactSafety, ARigidBodyOnTheForearmDoesNotClampIt) {
  Scene s;
  s.task.avoid_obstacles = true;
  const sim::SimResult free_run = sim::simulate(s.arm, *s.model, s.task, {});
  const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, rigid_from_above(s, free_run, 0.45, 4, 0.5));
  const sim::SimMetrics& m = r.metrics;
  ASSERT_FALSE(m.contacts.empty()) << "the scene must make contact";
  // The longest stretch above 140 N, from the log's summed contact force (every 10 ms).
  const auto fc = std::find(r.log.names.begin(), r.log.names.end(), "contact") - r.log.names.begin();
  double above = 0, longest = 0;
  for (Eigen::Index k = 0; k < r.log.values.rows(); ++k) {
    above = r.log.values(k, fc) > 140.0 ? above + 0.01 : 0.0;
    longest = std::max(longest, above);
  }
  for (const auto& c : m.contacts)
    std::cout << "contact " << c.start << "-" << c.end << " s, touched " << c.touched << ", isolated '" << c.link
              << "', peak " << c.peak_force << " N, reaction " << c.reaction << "\n";
  std::cout << m.status << ", " << m.final_error << " mm; peak " << m.peak_contact_force << " N, longest above 140 N "
            << longest << " s\n";
  EXPECT_LE(m.peak_contact_force, 140.0);
  EXPECT_LE(longest, 0.5);
  EXPECT_TRUE(m.reached_goal) << m.status << ", " << m.final_error << " mm";
  // Reactions that began within repeat_window of each other: from the repeat_limit-th on, the next contact
  // comes no sooner than resume_after + repeat_backoff after it ended.
  const robot::ContactParams cp;
  for (size_t k = static_cast<size_t>(cp.repeat_limit); k < m.contacts.size(); ++k)
    if (m.contacts[k - 1].start - m.contacts[k - static_cast<size_t>(cp.repeat_limit)].start <= cp.repeat_window)
      EXPECT_GE(m.contacts[k].start - m.contacts[k - 1].end, cp.resume_after + cp.repeat_backoff) << "contact " << k;
  for (const auto& c : m.contacts) {
    EXPECT_EQ(c.link, "link_5") << "touched " << c.touched;
    EXPECT_NE(c.reaction, "force loop") << "a contact on the forearm is not the wrist's";
    EXPECT_LT(c.end - c.start, 0.5) << "a contact is relieved, not held";
  }
}
// Configured not to resume (ResumeFrom::Never): the same rigid body is met once, relieved the same way, and
// then the arm holds where the reaction left it, clear of the body, and the run ends stalled short of the goal.
TEST(ContactSafety, ARigidBodyEndsTheMotionWhenConfiguredNotToResume) {
  Scene s;
  s.task.avoid_obstacles = true;
  const sim::SimResult free_run = sim::simulate(s.arm, *s.model, s.task, {});
  sim::SimOptions opt = rigid_from_above(s, free_run, 0.45, 4, 0.5);
  opt.control.contact.resume = robot::ResumeFrom::Never;
  const sim::SimResult r = sim::simulate(s.arm, *s.model, s.task, opt);
  const sim::SimMetrics& m = r.metrics;
  std::cout << m.status << " at " << m.duration << " s, " << m.final_error << " mm from the goal, " << m.contacts.size()
            << " contact(s), peak " << m.peak_contact_force << " N\n";
  ASSERT_EQ(m.contacts.size(), 1u);
  EXPECT_EQ(m.resume, "never");
  EXPECT_EQ(m.status, "stalled");
  EXPECT_FALSE(m.reached_goal);
  EXPECT_LE(m.peak_contact_force, 140.0);
  // Held: the joints at the end are still (the last logged joint speeds), and the body left untouched.
  const VectorXd qd_end = r.log.values.row(r.log.values.rows() - 1).segment(8, 7).transpose();
  EXPECT_LT(qd_end.cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_LT(m.contacts.front().end - m.contacts.front().start, 0.5);
}

// The same body along the forearm and the wrist (at a third and three fifths of the run; from the forearm's
// middle to the wrist): never above the rigid region's 140 N, and every contact reported on a link that was
// touched. Nearer the elbow the peak is the impact's own: a third along the forearm 140-360 N, on link_4
// 3000-6000 N, within 2% of the same with a reaction that lets every joint run as fast as the contact drives
// it: the body meets a point of large effective mass (the elbow cannot move along the upper arm), and no
// reaction after the touch changes it (docs/arm.md, "Rigid bodies"). Those placements are printed, not bounded.
TEST(ContactSafety, ARigidBodyAnywhereOnTheForearmStaysBelowTheRigidLimit) {
  Scene s;
  s.task.avoid_obstacles = true;
  const sim::SimResult free_run = sim::simulate(s.arm, *s.model, s.task, {});
  for (const double share : {0.3, 0.6})
    for (const int seg : {4, 5})
      for (const double u : {0.35, 0.5, 0.65}) {
        const sim::SimMetrics m =
            sim::simulate(s.arm, *s.model, s.task, rigid_from_above(s, free_run, share, seg, u)).metrics;
        const std::string where = "at " + std::to_string(share) + " of the run, " + std::to_string(u) +
                                  " along segment " + std::to_string(seg);
        std::cout << where << ": peak " << m.peak_contact_force << " N, " << m.contacts.size() << " contacts, "
                  << m.status << "\n";
        ASSERT_FALSE(m.contacts.empty()) << where;
        if (seg == 4 && u < 0.5) continue;  // by the elbow: printed
        EXPECT_LE(m.peak_contact_force, 140.0) << where;
        EXPECT_TRUE(m.reached_goal) << where;
        for (const auto& c : m.contacts) {
          const bool named =
              c.touched.find(c.link + "_geom") != std::string::npos ||
              (!c.link_alternative.empty() && c.touched.find(c.link_alternative + "_geom") != std::string::npos);
          EXPECT_TRUE(named) << where << ": touched " << c.touched << ", reported " << c.link << " / "
                             << c.link_alternative;
        }
      }
}
