#pragma once
// Task files (YAML): everything an experiment of the paper's kind needs -- the goal frame, obstacles, the
// workspace boundary, the tool, the velocity-characteristic limits, the start set, reproduction options,
// the demonstrations (and how they were generated), and the model. Errors name the file, line and key.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/core/geometry.hpp"
#include "lspbd/io/kinesthetic.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/perception/depth_camera.hpp"
#include "lspbd/reproduce/reproduction.hpp"

namespace lspbd {

//! The paper's velocity characteristic: |v| < speed and |a| < acceleration.
struct Limits {
  double speed = 50.0;         //!< units/s (paper: 50 mm/s)
  double acceleration = 20.0;  //!< units/s^2 (paper: 20 mm/s^2)
};

//! Where the demonstrations come from and how they are prepared for training.
struct DemoSource {
  std::filesystem::path file;        //!< CSV (relative paths are relative to the task file)
  std::vector<std::string> columns;  //!< the three task-frame axes' columns in the file (x', y', z')
  //! Training rate, Hz: the recording is downsampled to it before differencing (0 = as recorded).
  double training_rate = 0;
  std::optional<KinestheticGenerator> generator;  //!< how `file` was made; the experiment's draws use it
};

//! A task, as read from a task file.
//! What a camera's obstacle map watches. `region`: the box (task frame) whose returns may be obstacles;
//! unbounded (the default): the task's boundary. For whole-arm avoidance, the space the links pass through
//! above the table. `shadow`: task units an obstacle may reach behind what is seen of it (0: to the region's
//! far side; ObstacleMapParams::shadow_depth).
struct CameraWatch {
  Boundary region;
  double shadow = 0;
};

struct Task {
  std::string name;
  std::filesystem::path path;                              //!< the task file
  Eigen::Isometry3d X_BG = Eigen::Isometry3d::Identity();  //!< the goal frame's pose in the robot base (task units, mm)
  std::vector<Obstacle> obstacles;                         //!< the scene: every obstacle, known or not
  //! Per obstacle: whether the controller is given it (`known`, default true); one that is not reaches the
  //! reproduction only as the sensors see it (reproduce_sensed).
  std::vector<bool> obstacle_known;
  //! `sensors`: the depth cameras over the workspace (task frame, task units).
  std::vector<perception::DepthCamera> cameras;
  //! Per camera: what its obstacle map watches (`sensors[k].region`, `sensors[k].shadow`).
  std::vector<CameraWatch> camera_watch;
  Boundary boundary;
  double tool_diameter = 0;  //!< obstacles are inflated by half of it
  //! The task file's length unit, as its messages print it: mm (the robot layer reads task lengths x 0.001).
  std::string unit = "mm";
  Limits limits;
  std::vector<Eigen::Vector3d> starts;  //!< in the goal frame
  DemoSource demos;
  std::string model_kind = "ds2";  //!< model.type: a registry kind (`lspbd models`)
  LearnSettings learn;             //!< model.sigma, C (when given), stride; the goal at the frame's origin
  //! The same for the LS-SVM formalisms (the paper's comparisons and `lspbd tune` vary its sigma and C).
  TrainOptions model;
  //! The reproduction options as the file gives them (reproduction.*), without the avoidance:
  //! task_reproduction() adds it.
  ReproductionOptions reproduction;
  //! reproduction.avoid_obstacles (default true): reproductions avoid the obstacles by DS modulation, moving
  //! ones where they are at each time (reproduce_among), never entering one inflated by avoidance_margin(),
  //! and stay inside the boundary (task_reproduction()). false: the paper's unguarded motion.
  bool avoid_obstacles = true;
  //! reproduction.safety_margin, units: kept beyond the tool's radius (avoidance_margin()).
  double safety_margin = 0;
  //! robot.on_contact: what the simulated arm does on a contact its joint-torque observer detects (stop,
  //! reflex, compliant, ignore; empty: the default, compliant). `lspbd simulate --on-contact` overrides it.
  std::string on_contact;
  //! robot.resume: where the motion carries on once a reaction is over: here (the DS restarts where the arm
  //! is), return (back to where the contact was detected first), auto (here for a model with a convergence
  //! guarantee, else return; also when empty). `lspbd simulate --resume` overrides it.
  std::string resume;
  int draws = 10;             //!< K seeded demonstration draws per comparison
  double start_window = 2.0;  //!< s: the velocity characteristic is also reported after it
};

//! The distance the tool centre keeps from every obstacle: the tool's radius plus the safety margin.
[[nodiscard]] double avoidance_margin(const Task& task) noexcept;

//! `options` avoiding the task's obstacles: modulation on at avoidance_margin(), options.obstacles the
//! obstacles at t = 0 held still (for reproduce() and the start and goal checks; reproduce_among moves them),
//! and the task's boundary as the workspace box (the reference never leaves it) unless options set one.
[[nodiscard]] ReproductionOptions avoiding(const Task& task, ReproductionOptions options);

//! The task's reproduction options as its runs use them by default: avoiding() its obstacles and boundary
//! when avoid_obstacles, else as written.
[[nodiscard]] ReproductionOptions task_reproduction(const Task& task);

struct SensedRun;

//! One reproduction of the task from `start` among its obstacles, moving ones moving (reproduce_among):
//! avoided when options has modulation on, measured (Reproduction::clearance) either way. With sensors or
//! unknown obstacles, reproduce_sensed() (seed 1); `seen`, when given, gets what the cameras saw, with each
//! frame's record.
[[nodiscard]] Reproduction reproduce_task(const Task& task, const MotionModel& model,
                                          const Eigen::Ref<const Eigen::VectorXd>& start,
                                          const ReproductionOptions& options, SensedRun* seen = nullptr);

//! One line for each run whose tool entered an obstacle (its centre closer than the tool's radius to one): the
//! run (1-based), the obstacle, the depth in the task's unit and the time. Empty when every run kept clear.
[[nodiscard]] std::vector<std::string> collision_warnings(const std::vector<Reproduction>& runs, const Task& task);

//! Whether load_task insists that the demonstrations file exists (generate-demos makes it).
enum class TaskLoad { RequireDemos, AllowMissingDemos };

//! The task's geometry as JSON (obstacles, boundary, tool, axes, starts, goal, tol, field radius), as the result
//! files carry it for plotting.
[[nodiscard]] nlohmann::json geometry_json(const Task& task);

//! Reads and checks a task file; throws InputError "<file> line L, key 'a.b[2].c': <reason>".
[[nodiscard]] Task load_task(const std::filesystem::path& path, TaskLoad mode = TaskLoad::RequireDemos);

//! The task's model kind learned on `demos` with the task's settings (learn_model).
[[nodiscard]] std::unique_ptr<MotionModel> learn_task_model(const Task& task, const Demonstrations& demos,
                                                            LearnReport* report = nullptr);

//! The task's demonstrations as recorded: read from its file, or, with a seed, drawn by its generator.
[[nodiscard]] Demonstrations recorded_demonstrations(const Task& task, std::optional<unsigned> seed = std::nullopt);
//! The task's demonstrations prepared for training: recorded_demonstrations at the task's training rate
//! (at_training_rate and downsample are io's, lspbd/io/demonstrations.hpp).
[[nodiscard]] Demonstrations task_demonstrations(const Task& task, std::optional<unsigned> seed = std::nullopt);

}  // namespace lspbd
