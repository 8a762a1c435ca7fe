// Task files, the kinesthetic generator, and the experiment on the bundled replica of the paper's task.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "lspbd/core/error.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/task/experiment.hpp"
#include "lspbd/task/task.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;
using Eigen::Vector3d;

namespace {
const std::filesystem::path kTask = std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml";
}

TEST(Task, BundledReplicaHasThePapersNumbers) {
  const Task t = load_task(kTask);
  EXPECT_EQ(t.starts.size(), 50u);
  EXPECT_EQ(t.starts.front(), Vector3d(0, -600, -1000));
  EXPECT_EQ(t.starts.back(), Vector3d(0, -600, -20));
  EXPECT_EQ(t.tool_diameter, 120.0);
  EXPECT_EQ(t.limits.speed, 50.0);
  EXPECT_EQ(t.limits.acceleration, 20.0);
  ASSERT_EQ(t.obstacles.size(), 2u);
  const auto& cyl = std::get<Cylinder>(t.obstacles[0].shape);
  const auto& box = std::get<Cuboid>(t.obstacles[1].shape);
  EXPECT_EQ(cyl.radius, 20.0);                                                      // diameter 40 mm
  EXPECT_EQ((Eigen::Vector2d(box.size(1), box.size(2))), Eigen::Vector2d(40, 80));  // an 80 x 40 mm top
  EXPECT_NEAR((cyl.center - box.center).norm(), 350.0, 0.1);                        // centres 350 mm apart
  EXPECT_EQ(t.model.lssvm.sigma, 300.0);
  EXPECT_EQ(t.model.lssvm.C, 16.0);
}

TEST(Task, DemonstrationsBypassTheObstaclesNearlyFlatInX) {
  const Task t = load_task(kTask);
  const Demonstrations d = task_demonstrations(t);  // at the training rate
  ASSERT_EQ(d.demos.size(), 2u);                    // the paper used two
  const TaskSpace s = task_space(t);
  for (const auto& demo : d.demos) {
    EXPECT_LT(demo.x.col(0).maxCoeff() - demo.x.col(0).minCoeff(), 10.0);  // x' nearly constant
    EXPECT_NEAR(demo.t(1) - demo.t(0), 0.5, 1e-9);                         // 2 Hz
    for (Eigen::Index i = 0; i < demo.samples(); ++i)
      for (const auto& o : s.obstacles) EXPECT_GT(signed_distance(o, demo.x.row(i).transpose()), s.tool_radius);
    for (Eigen::Index i = 1; i < demo.samples(); ++i)
      EXPECT_LT((demo.x.row(i) - demo.x.row(i - 1)).norm() / 0.5, t.limits.speed);  // within the speed limit
  }
}

TEST(Task, GeneratorIsSeeded) {
  const Task t = load_task(kTask);
  const auto a = generate_demonstrations(*t.demos.generator, 7, t.demos.columns);
  const auto b = generate_demonstrations(*t.demos.generator, 7, t.demos.columns);
  const auto c = generate_demonstrations(*t.demos.generator, 8, t.demos.columns);
  EXPECT_EQ(a.demos[0].x, b.demos[0].x);
  EXPECT_NE(a.demos[0].x.rows() == c.demos[0].x.rows() ? (a.demos[0].x - c.demos[0].x).norm() : 1.0, 0.0);
  // Seed 1 is the bundled file, up to round-off: another compiler or optimisation level may contract
  // multiply-adds differently (FMA), which moves the last bits, never more.
  const auto file = task_demonstrations(t, std::nullopt);
  const auto one = downsample(generate_demonstrations(*t.demos.generator, 1, t.demos.columns), 50);
  ASSERT_EQ(file.demos.size(), one.demos.size());
  for (size_t k = 0; k < file.demos.size(); ++k) {
    ASSERT_EQ(file.demos[k].x.rows(), one.demos[k].x.rows());
    EXPECT_LT((file.demos[k].x - one.demos[k].x).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Task, TheTrembleIsRealAndTheVelocityFieldRemovesIt) {
  // The paper's Fig. 3 vs 4: from the demos' own starts, without the field the DS stops short of the target
  // by more than tol; with it every reproduction ends within tol.
  const Task t = load_task(kTask);
  const Demonstrations d = task_demonstrations(t);
  const auto model = train(d, t.model);
  for (const auto& demo : d.demos) {
    const Eigen::VectorXd start = demo.x.row(0).transpose();
    ReproductionOptions with = t.reproduction, without = t.reproduction;
    without.velocity_field.radius = 0;
    const Reproduction a = reproduce(*model, start, with);
    const Reproduction b = reproduce(*model, start, without);
    EXPECT_EQ(a.status, Status::Converged);
    EXPECT_LT(a.final_error, *t.reproduction.tol);
    EXPECT_NE(b.status, Status::Converged);
    EXPECT_GT(b.final_error, *t.reproduction.tol) << "no tremble: the field would not be needed";
  }
}

TEST(Experiment, SameResultsTwiceAndOnOneOrTwoThreads) {
  const Task t = load_task(kTask);
  auto configs = paper_configs(t);
  configs.resize(3);
  ExperimentOptions one{2, 1, {}}, two{2, 2, {}};
  const auto a = to_json(run_experiment(t, configs, one), t).dump();
  const auto b = to_json(run_experiment(t, configs, two), t).dump();
  const auto c = to_json(run_experiment(t, configs, two), t).dump();
  EXPECT_EQ(a, b);
  EXPECT_EQ(b, c);
  // Draw 0's trajectories are kept by default, every draw's on request, none for tune: the metrics alike.
  ExperimentOptions none = two, all = two;
  none.keep_draw0 = false;
  all.keep_every_draw = true;
  const ExperimentResult rn = run_experiment(t, configs, none), ra = run_experiment(t, configs, all);
  EXPECT_EQ(to_json(rn, t).dump(), b);
  EXPECT_EQ(to_json(ra, t).dump(), b);
  for (size_t i = 0; i < configs.size(); ++i)
    for (size_t k = 0; k < 2; ++k) {
      EXPECT_TRUE(rn.configs[i].draws[k].reproductions.empty());
      EXPECT_EQ(ra.configs[i].draws[k].reproductions.size(), t.starts.size());
    }
}

// The stable configurations share one stable-ds1 per draw (model_of): each reports what it reports when it
// trains its own model (run alone, without the configuration it names), draw for draw.
TEST(Experiment, ASharedModelGivesTheResultsOfItsOwnTraining) {
  const Task t = load_task(kTask);
  std::vector<ExperimentConfig> stable;
  for (const auto& c : paper_configs(t))
    if (c.model_kind == "stable-ds1" || c.model_kind == "stable-ds2") stable.push_back(c);
  ASSERT_EQ(stable.size(), 4u);
  EXPECT_TRUE(stable[0].model_of.empty());
  for (size_t i = 1; i < 4; ++i) EXPECT_EQ(stable[i].model_of, "stable-ds1") << stable[i].name;
  const ExperimentOptions o{2, 2, {}};
  const ExperimentResult shared = run_experiment(t, stable, o);
  const nlohmann::json all = to_json(shared, t);
  for (size_t i = 1; i < 4; ++i) {
    const ExperimentResult alone = run_experiment(t, {stable[i]}, o);
    EXPECT_EQ(to_json(alone, t)["configs"][0], all["configs"][i]) << stable[i].name;
  }
  // A configuration that names one of another kind is refused before anything runs.
  std::vector<ExperimentConfig> wrong = {stable[0], stable[1]};
  wrong[0].model_kind = "prior-ds1";
  EXPECT_THROW((void)run_experiment(t, wrong, o), InvalidArgument);
}

TEST(Experiment, PaperConfigsCoverTheComparisons) {
  const Task t = load_task(kTask);
  std::vector<std::string> names;
  for (const auto& c : paper_configs(t)) names.push_back(c.name);
  for (const char* n : {"position", "ds2", "ds1", "ds2-sigma210", "ds2-sigma1166", "ds2-C0.2", "ds2-C50", "ds2-no-vf",
                        "ds2-soft-start"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

namespace {
std::string task_error(const lspbd::test::TempDir& dir, const std::string& yaml) {
  std::filesystem::copy_file(kTask.parent_path() / "paper_demos.csv", dir.path() / "paper_demos.csv",
                             std::filesystem::copy_options::overwrite_existing);
  const auto p = dir.write_text("task.yaml", yaml);
  try {
    (void)load_task(p);
  } catch (const InputError& e) {
    return std::string(e.what()).substr(p.string().size());
  }
  return "no error";
}
const char* kMinimal = R"(tool: {diameter: 120}
starts: {list: [[0, -600, -100]]}
demonstrations: {file: paper_demos.csv}
model: {type: ds2, sigma: 300, C: 16}
)";
}  // namespace

TEST(Task, ErrorsNameTheLineAndKey) {
  lspbd::test::TempDir dir;
  EXPECT_EQ(task_error(dir, kMinimal), "no error");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "colour: red\n"),
            " line 5, key 'colour': unknown key (expected one of: axes, boundary, demonstrations, experiment, frame, "
            "limits, model, name, obstacles, reproduction, robot, sensors, starts, tool)");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "robot: {on_contact: dodge}\n"),
            " line 5, key 'robot.on_contact': 'dodge' is not one of stop, reflex, compliant, ignore (what the arm "
            "does on a contact)");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "robot: {on_contact: reflex}\n"), "no error");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "robot: {resume: later}\n"),
            " line 5, key 'robot.resume': 'later' is not one of auto, here, return, never (where the motion carries "
            "on after a contact reaction)");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "robot: {on_contact: stop, resume: return}\n"), "no error");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "robot: {resume: never}\n"), "no error");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "obstacles:\n  - {type: sphere, center: [0, 0, 0], radius: -5}\n"),
            " line 6, key 'obstacles[0].radius': must be > 0, got -5");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "boundary: {min: [-10, -10, -10], max: [10, 10, 10]}\n"),
            " line 2, key 'starts': start 1 (   0 -600 -100) is outside the boundary");
  std::string missing = kMinimal;
  missing.replace(missing.find("paper_demos.csv"), 15, "nope.csv");
  EXPECT_EQ(task_error(dir, missing).rfind(" line 3, key 'demonstrations.file': '", 0), 0u) << task_error(dir, missing);
  EXPECT_NE(task_error(dir, missing).find("nope.csv' does not exist"), std::string::npos);
  std::string badtype = kMinimal;
  badtype.replace(badtype.find("ds2"), 3, "ds9");
  EXPECT_EQ(task_error(dir, badtype),
            " line 4, key 'model.type': model kind 'ds9' is not one of position, ds1, ds2, prior-ds1, stable-ds1, gmr, "
            "stable-ds2");
  // Kinds with a rule of their own (registry.hpp) take sigma and C as optional; the formalisms need them.
  std::string stable = kMinimal;
  stable.replace(stable.find("{type: ds2, sigma: 300, C: 16}"), 30, "{type: stable-ds1}");
  EXPECT_EQ(task_error(dir, stable), "no error");
  std::string nosigma = kMinimal;
  nosigma.replace(nosigma.find("{type: ds2, sigma: 300, C: 16}"), 30, "{type: ds2}");
  EXPECT_EQ(task_error(dir, nosigma), " line 4, key 'model.sigma': is missing");
  EXPECT_EQ(task_error(dir, "tool: {diameter: 120}\nstarts: [1, 2\n").substr(0, 23), " line 3: not valid YAML");
}

namespace {
Task load_text(const lspbd::test::TempDir& dir, const std::string& yaml) {
  std::filesystem::copy_file(kTask.parent_path() / "paper_demos.csv", dir.path() / "paper_demos.csv",
                             std::filesystem::copy_options::overwrite_existing);
  return load_task(dir.write_text("task.yaml", yaml));
}
}  // namespace

TEST(Task, ObstaclesMayMoveAndTheReproductionMayAvoidThem) {
  lspbd::test::TempDir dir;
  const Task plain = load_text(dir, kMinimal);
  EXPECT_TRUE(plain.avoid_obstacles);                   // safe by default
  EXPECT_FALSE(plain.reproduction.modulation.enabled);  // the file's options, as written
  EXPECT_TRUE(task_reproduction(plain).modulation.enabled);
  EXPECT_DOUBLE_EQ(avoidance_margin(plain), 60.0);
  const Task unguarded = load_text(dir, std::string(kMinimal) + "reproduction: {avoid_obstacles: false}\n");
  EXPECT_FALSE(unguarded.avoid_obstacles);
  EXPECT_FALSE(task_reproduction(unguarded).modulation.enabled);
  const Task t = load_text(dir, std::string(kMinimal) + R"(obstacles:
  - {name: ball, type: sphere, center: [0, -300, -50], radius: 20, velocity: [0, 10, -40]}
  - {name: post, type: cylinder, center: [0, -400, -300], radius: 20, height: 200, velocity: [1, 2, 3]}
  - {name: box, type: cuboid, center: [0, -71, -420], size: [200, 40, 80]}
reproduction: {avoid_obstacles: true, safety_margin: 5}
)");
  ASSERT_EQ(t.obstacles.size(), 3u);
  EXPECT_EQ(t.obstacles[0].velocity, Vector3d(0, 10, -40));
  EXPECT_EQ(t.obstacles[1].velocity, Vector3d(1, 2, 3));
  EXPECT_EQ(t.obstacles[2].velocity, Vector3d::Zero());
  EXPECT_TRUE(t.avoid_obstacles);
  EXPECT_DOUBLE_EQ(t.safety_margin, 5.0);
  const ReproductionOptions ro = task_reproduction(t);
  EXPECT_TRUE(ro.modulation.enabled);
  EXPECT_DOUBLE_EQ(ro.modulation.margin, 65.0);  // the tool's radius + the safety margin
  ASSERT_EQ(ro.obstacles.size(), 3u);
  EXPECT_EQ(ro.obstacles[0].velocity, Vector3d::Zero());  // held at t = 0; reproduce_among moves them
  // The obstacle at t is at centre + velocity * t.
  std::vector<Obstacle> now;
  obstacles_at(t.obstacles, 2.0, now);
  EXPECT_EQ(std::get<Sphere>(now[0].shape).center, Vector3d(0, -280, -130));
  EXPECT_EQ(std::get<Cylinder>(now[1].shape).center, Vector3d(2, -396, -294));
}

TEST(Task, AvoidanceKeysAndStartsOrGoalInsideAnObstacleAreRefusedWithTheLine) {
  lspbd::test::TempDir dir;
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "reproduction: {avoid_obstacles: maybe}\n"),
            " line 5, key 'reproduction.avoid_obstacles': expected true or false");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "reproduction: {safety_margin: -1}\n"),
            " line 5, key 'reproduction.safety_margin': must be >= 0, got -1");
  EXPECT_EQ(task_error(dir, std::string(kMinimal) +
                                "obstacles: [{type: sphere, center: [0, 0, 0], radius: 5, velocity: [1, 2]}]\n"),
            " line 5, key 'obstacles[0].velocity': expected a list of 3 numbers");
  // The start (0, -600, -100) is 50 from the ball's surface: inside it inflated by 60 (tool radius).
  EXPECT_EQ(task_error(dir, std::string(kMinimal) + "obstacles: [{name: ball, type: sphere, center: [0, -600, -170], "
                                                    "radius: 20}]\n"),
            " line 2, key 'starts': start 1 (   0 -600 -100) is inside obstacle 'ball' inflated by 60 (the tool's "
            "radius 60 + reproduction.safety_margin 0): its distance is 50; move the start or the obstacle");
  // ... and clear of it with a tool of diameter 90, until a safety margin of 10 is asked for.
  std::string small = kMinimal;
  small.replace(small.find("120"), 3, "90");
  const std::string ball = "obstacles: [{name: ball, type: sphere, center: [0, -600, -170], radius: 20}]\n";
  EXPECT_EQ(task_error(dir, small + ball), "no error");
  EXPECT_NE(task_error(dir, small + ball + "reproduction: {safety_margin: 10}\n")
                .find("inside obstacle 'ball' inflated by 55"),
            std::string::npos);
  EXPECT_EQ(
      task_error(dir, std::string(kMinimal) + "obstacles:\n  - {name: b, type: cuboid, center: [0, 0, 30], size: "
                                              "[10, 10, 10]}\n"),
      " line 6, key 'obstacles[0]': the goal (the task frame's origin) is inside obstacle 'b' inflated by 60 "
      "(the tool's radius 60 + reproduction.safety_margin 0): its distance is 25; move the obstacle or the frame");
  // Obstacles that touch or overlap each other are allowed (the modulation shares a reference point).
  EXPECT_EQ(
      task_error(dir, std::string(kMinimal) + "obstacles:\n  - {type: sphere, center: [0, -300, -300], radius: 30}\n"
                                              "  - {type: sphere, center: [0, -300, -250], radius: 30}\n"),
      "no error");
}

TEST(Experiment, TheStableKindsAvoidTheObstaclesBesideThePapersUnguardedConfigs) {
  const Task t = load_task(kTask);
  for (const auto& c : paper_configs(t)) {
    const bool avoid = c.name.size() > 6 && c.name.substr(c.name.size() - 6) == "-avoid";
    EXPECT_EQ(c.reproduction.modulation.enabled, avoid) << c.name;
    if (!avoid) continue;
    EXPECT_TRUE(c.model_kind == "stable-ds1" || c.model_kind == "stable-ds2") << c.name;
    EXPECT_DOUBLE_EQ(c.reproduction.modulation.margin, 0.5 * t.tool_diameter);
    EXPECT_EQ(c.reproduction.obstacles.size(), t.obstacles.size());
  }
}

TEST(Task, ReproduceTaskAmongStaticObstaclesIsReproduce) {
  const Task t = load_task(kTask);
  const auto model = learn_task_model(t, task_demonstrations(t));
  const ReproductionOptions o = avoiding(t, t.reproduction);
  const Reproduction a = reproduce(*model, t.starts[10], o), b = reproduce_task(t, *model, t.starts[10], o);
  EXPECT_EQ(a.trajectory.x, b.trajectory.x);
  EXPECT_EQ(a.clearance, b.clearance);
  EXPECT_GE(a.clearance, o.modulation.margin - 1e-6);
  // Without modulation reproduce() is the unguarded motion, and still reports its clearance.
  const Reproduction plain = reproduce(*model, t.starts[10], t.reproduction);
  EXPECT_TRUE(std::isinf(plain.clearance));  // the task's options hold no obstacles when avoidance is off
}
