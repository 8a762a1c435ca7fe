#pragma once
// The arm in MuJoCo 2.2 (physics, contacts, the wrist force/torque sensor), with the paper's control
// loops closed at 1 kHz: joint position control (PD + gravity and Coriolis compensation, torque-limited),
// the reproduction through the differential IK, and the force loop on the wrist sensor. Headless.
#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/io/io.hpp"
#include "lspbd/motion/motion_model.hpp"
#include "lspbd/perception/camera_feed.hpp"
#include "lspbd/robot/arm.hpp"
#include "lspbd/robot/controller.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::sim {

//! An external force (N, base frame) on a body of the arm, at its centre of mass, from t0 for `duration` s.
struct Push {
  double t0 = 2.0, duration = 1.0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  std::string body = "tool";  //!< a body of the MJCF (link_1 ... link_7, tool)
};

//! What the simulated arm's joint sensors add to the true values: Gaussian, seeded. Off: exact readings.
struct SensorNoise {
  bool on = false;
  double q = 2e-5;   //!< rad (a 19-bit encoder's step is 1.2e-5)
  double qd = 2e-3;  //!< rad/s (encoder differences, filtered)
  double tau = 0.1;  //!< N m (joint torque sensors; the iiwa's resolve about 0.1 N m)
  unsigned seed = 1;
};

//! A human body region as ISO/TS 15066:2016 Annex A models it in a contact: an effective mass and an
//! effective spring constant (the two-body model of its transient contact), with the region's force limit.
//! Values from secondary sources (docs/arm.md, "ISO/TS 15066"), not checked against the standard.
struct BodyRegion {
  std::string name;
  double mass = 0;         //!< kg, effective mass (Table A.3)
  double stiffness = 0;    //!< N/m, effective spring constant (Table A.2, N/mm there)
  double force_limit = 0;  //!< N, quasi-static (Table A.2); a transient contact may have twice it
};

//! The regions lspbd models: hand, lower_arm, upper_arm, chest. Throws InvalidArgument naming them (and
//! "rigid", the kinematic body of no region) for another name.
[[nodiscard]] const BodyRegion& body_region(const std::string& name);
[[nodiscard]] std::vector<std::string> body_region_names();

//! ISO/TS 15066:2016 Annex A's transient contact: a mass m1 meeting a mass m2 at relative speed v through a
//! spring k (N/m) stores all of the relative kinetic energy, F^2 / (2 k) = mu v^2 / 2, so F_peak = v sqrt(k mu)
//! with the reduced mass mu = m1 m2 / (m1 + m2) (m2 = infinity: a fixed body, mu = m1).
[[nodiscard]] double transient_peak_force(double v, double k, double m1, double m2) noexcept;

//! A body that moves into the arm's path and makes real contact: a sphere that travels from `from` to `to`
//! (task frame, task units) over `duration` seconds from t0, stays, and goes back over the next `duration`
//! seconds. A human body region (default: the lower arm) is a free body of the region's effective mass, driven
//! along that path by a spring-damper (kIntruderDriveOmega, critically damped, its weight compensated), with
//! the region's effective stiffness in its contacts (frictionless): it yields when the arm pushes it.
//! `clamped`: the region is held on its path (backed by a fixed body, the clamping case), with its stiffness.
//! Region "rigid": the kinematic sphere of MuJoCo's default contact (infinite mass and stiffness).
struct Intruder {
  double t0 = 2.0, duration = 1.0;
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  double radius = 40;                //!< task units
  double hold = 1.0;                 //!< s at `to`
  std::string region = "lower_arm";  //!< a body_region() name, or "rigid"
  bool clamped = false;
};

//! The natural frequency of the drive that moves a body-region intruder along its path, rad/s: a person
//! moving the limb deliberately (about 3 Hz), soft enough that the limb yields to the arm within a contact.
inline constexpr double kIntruderDriveOmega = 20;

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
  SensorNoise noise{};
  double t_max = 0;       //!< s; 0 = the reproduction's t_max; else in (0, kMaxSimSeconds]
  double settle = 0.3;    //!< s: the arm holds the start this long before the motion (sensor zeroing)
  int record_every = 10;  //!< one row of the log every n steps (10: 100 Hz)
  //! Joint PD gains (N m/rad, N m s/rad); empty = defaults for the iiwa14.
  Eigen::VectorXd kp, kd;
  //! The task's obstacles avoided as its reproduction.avoid_obstacles says (task_reproduction); false: the
  //! model's own motion through them, whatever the task says.
  bool avoid = true;
  //! Seeds the task's depth cameras' noise (task key `sensors`; each camera k draws from camera_seed + k).
  unsigned camera_seed = 1;
  //! Keep each camera frame's perceived obstacles and occupied voxels (SimResult::perception), for drawing.
  bool record_perception = false;
};

//! One contact of the arm with the scene (or one push): from MuJoCo's contacts, with what the joint-torque
//! observer made of it.
struct ContactEvent {
  double start = 0, end = 0;       //!< s (motion time): first and last step with a physical contact force
  double detected = -1;            //!< s: when the observer detected it (-1: never)
  double detection_delay = -1;     //!< s: detected - start (-1: never)
  std::string link;                //!< the link the observer isolated ("": not detected)
  std::string link_alternative;    //!< the other link the joint torques also fit ("": they decide)
  std::string touched;             //!< the arm geoms that touched, from MuJoCo ("tool_geom, link_4_geom")
  double peak_force = 0;           //!< N: the largest summed normal force of the contact (MuJoCo)
  double peak_force_estimate = 0;  //!< N: the observer's largest estimate at the isolated link
  std::string reaction;            //!< stop, reflex, compliant, force loop (at the tool), none
};

struct SimMetrics {
  //! The run converged and the tool ended within the task's tolerance of the goal (both are needed)
  bool reached_goal = false;
  std::string status;
  double final_error = 0;                          //!< task units: the tool's distance from the goal at the end
  double tolerance = 0;                            //!< task units: the reproduction's convergence tolerance
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  //!< task frame
  //! How the wrist sensor was zeroed: "at rest" (samples at rest, without contact) or "tool weight model"
  std::string sensor_zeroing;
  Eigen::Vector3d sensor_bias = Eigen::Vector3d::Zero();  //!< N, sensor frame: what zeroing subtracts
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
  std::vector<ContactEvent> contacts;
  //! Per link (the one joint j moves, named as the URDF's child link): its smallest clearance from the task's
  //! obstacles over the run, known or not, where they truly are, task units (the capsule of the link's radius
  //! around its segment from its joint to the next; +inf without obstacles)
  std::vector<std::pair<std::string, double>> link_clearance;
  long link_slowed_steps = 0;  //!< control steps the tip task was slowed (or stopped) to keep a link clear
  //! The tool's smallest clearance over the run (its centre's signed distance to an obstacle where it is then,
  //! less the tool's radius), task units (+inf: no obstacles); the obstacle and the motion time, s
  double tool_clearance = std::numeric_limits<double>::infinity();
  std::string tool_clearance_obstacle;
  double tool_clearance_time = 0;
  //! Detections with no physical contact (nor push) within 0.1 s: false alarms
  int false_detections = 0;
  std::string on_contact;            //!< the reaction in force ("ignore" also when the observer is off)
  std::string resume;                //!< where the motion carried on after a reaction: "here" or "return"
  double observer_residual_max = 0;  //!< N m, largest |r_j| over the run outside contacts
  long accel_clamps = 0;             //!< control steps where a reaction's joint acceleration was held
  //! The task's depth cameras: frames taken (all cameras), the most obstacles perceived at once, and the
  //! longest map update (wall time on the map's thread, ms)
  long camera_frames = 0;
  int most_perceived = 0;
  double perception_update_ms_max = 0;
  double duration = 0;  //!< simulated s
  double wall_seconds = 0;
  int steps = 0;
};

struct SimResult {
  NamedMatrix log;  //!< t, q*, qd*, ref_*, tool_* (task frame), f_* (N, base), contact
  SimMetrics metrics;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  //!< the goal the run went to (task frame): the model's or options'
  //! With SimOptions::record_perception: each camera frame's result, its times in motion time (s)
  std::vector<perception::PerceptionRecord> perception;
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
