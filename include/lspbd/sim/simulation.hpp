#pragma once
// The arm in MuJoCo 2.2 (physics, contacts, the wrist force/torque sensor), with the paper's control
// loops closed at 1 kHz: joint position control (PD + gravity and Coriolis compensation, torque-limited),
// the reproduction through the differential IK, and the force loop on the wrist sensor. Headless.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/io/io.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/robot/arm.hpp"
#include "lspbd/robot/controller.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::sim {

//! An external wrench on the tool: force (N, base frame) from t0 for `duration` seconds.
struct Push {
  double t0 = 2.0, duration = 1.0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

//! A body that moves into the arm's path and makes real contact: a sphere (kinematic, MuJoCo mocap) that
//! travels from `from` to `to` (task frame, task units) over `duration` seconds from t0, stays, and goes
//! back over the next `duration` seconds.
struct Intruder {
  double t0 = 2.0, duration = 1.0;
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  double radius = 40;  //!< task units
  double hold = 1.0;   //!< s at `to`
};

//! Limit: the simulated seconds one run may take (--t-max; at 1 kHz, 3.6 million steps).
inline constexpr double kMaxSimSeconds = 3600;
//! Limit: the largest push a run may apply to the tool, N (the arm's actuators hold about 300 N m).
inline constexpr double kMaxPushForce = 1e4;

struct SimOptions {
  std::filesystem::path mjcf;            //!< the arm's MJCF (default: models/iiwa14.xml)
  std::optional<Eigen::Vector3d> start;  //!< task frame; default: the first demonstration's start
  std::optional<Push> push;
  std::optional<Intruder> intruder;
  robot::ControllerParams control{};
  double t_max = 0;       //!< s; 0 = the reproduction's t_max; else in (0, kMaxSimSeconds]
  double settle = 0.3;    //!< s: the arm holds the start this long before the motion (sensor zeroing)
  int record_every = 10;  //!< one row of the log every n steps (10: 100 Hz)
  //! Joint PD gains (N m/rad, N m s/rad); empty = defaults for the iiwa14.
  Eigen::VectorXd kp, kd;
};

struct SimMetrics {
  bool reached_goal = false;
  std::string status;
  double final_error = 0;  //!< task units
  //! |commanded - achieved| tool position per control step (the position loop's error), task units
  double tracking_error_max = 0, tracking_error_rms = 0;
  //! Largest distance of the tool from the path of the offline reproduction (reproduce(), same start, same
  //! dt): how far the executed motion strays from the planned one, task units
  double path_deviation = 0;
  double peak_contact_force = 0;              //!< N, summed normal force of arm-scene contacts
  double peak_wrist_force = 0;                //!< N, the (zeroed) sensor's magnitude
  std::vector<std::string> links_in_contact;  //!< "<arm geom> with <scene geom>" for every contact made
  //! MuJoCo's warnings during the run (an unstable simulation, ...), routed here instead of its log file
  std::vector<std::string> mujoco_warnings;
  double joint_limit_margin = 0;             //!< rad, smallest distance of any joint from its limits
  double joint_speed_margin = 0;             //!< smallest (1 - |qdot| / limit) over joints and time
  long speed_clamps = 0, limit_clamps = 0;   //!< control steps where the IK clamped
  std::vector<long> limit_clamps_per_joint;  //!< control steps each joint's reference was held at its limit
  double duration = 0;                       //!< simulated s
  double wall_seconds = 0;
  int steps = 0;
};

struct SimResult {
  NamedMatrix log;  //!< t, q*, qd*, ref_*, tool_* (task frame), f_* (N, base), contact
  SimMetrics metrics;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  //!< the goal the run went to (task frame): the model's or options'
};

//! The task frame of a task (its X_BG, task units to metres by `unit`).
[[nodiscard]] robot::TaskFrame task_frame(const Task& task, double unit = 0.001);

//! The tool orientation the paper keeps: pointing down (-z of the base), and the preferred posture.
[[nodiscard]] Eigen::Matrix3d tool_down() noexcept;
[[nodiscard]] Eigen::VectorXd preferred_posture(const robot::Arm& arm);

//! IK for the tool at p_base (base frame, m) pointing down: from `seed`, or without one from the preferred
//! posture turned toward the target.
[[nodiscard]] robot::IkResult tool_down_ik(const robot::Arm& arm, const Eigen::Vector3d& p_base,
                                           const std::optional<Eigen::VectorXd>& seed,
                                           const robot::IkOptions& options = {});

//! Joints that put the tool at `start` (task frame) pointing down, near the preferred posture; throws
//! InvalidArgument naming the start when it is out of reach.
[[nodiscard]] Eigen::VectorXd start_configuration(const robot::Arm& arm, const robot::TaskFrame& frame,
                                                  const Eigen::Vector3d& start);

//! The MJCF of the scene: the arm's file with the task's obstacles (and the intruder) inserted.
[[nodiscard]] std::string scene_xml(const std::filesystem::path& arm_mjcf, const Task& task,
                                    const robot::TaskFrame& frame, const std::optional<Intruder>& intruder);

//! Runs the task's reproduction on the simulated arm. Throws InputError for a missing or broken model
//! file, InvalidArgument for an unreachable start or bad options.
[[nodiscard]] SimResult simulate(const robot::Arm& arm, const MotionModel& model, const Task& task,
                                 const SimOptions& options);

//! Forward kinematics of the MJCF model (site `site`) at joint angles q, for checking it against the URDF.
[[nodiscard]] Eigen::Vector3d mjcf_site_position(const std::filesystem::path& mjcf, const Eigen::VectorXd& q,
                                                 const std::string& site);

[[nodiscard]] std::filesystem::path default_models_dir();

}  // namespace lspbd::sim
