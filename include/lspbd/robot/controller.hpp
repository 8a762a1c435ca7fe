#pragma once
// One control step of the paper's system (Fig. 1), at 1 kHz: the force loop corrects the desired
// position, the MotionGenerator gives the next Cartesian reference from where the arm actually is, and
// the differential IK turns it into joint references within the joint and speed limits.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "lspbd/motion/motion_model.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/robot/admittance.hpp"
#include "lspbd/robot/diff_ik.hpp"
#include "lspbd/robot/observer.hpp"

namespace lspbd::robot {

//! Where the task frame {x', y', z'} (the goal frame, in task units) sits in the arm's base frame.
struct TaskFrame {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  //!< X_BG with its translation in metres
  double unit = 0.001;                                     //!< metres per task unit (task files are in mm)

  [[nodiscard]] Eigen::Vector3d to_base(const Eigen::Vector3d& p_task) const noexcept { return pose * (unit * p_task); }
  [[nodiscard]] Eigen::Vector3d to_task(const Eigen::Vector3d& p_base) const noexcept {
    return pose.inverse() * p_base / unit;
  }
  //! An obstacle of the task frame in the base frame (m): moved, turned and scaled.
  [[nodiscard]] Obstacle to_base(const Obstacle& task_obstacle) const;
};

//! What the arm does when the joint-torque observer detects a contact away from the tool (contacts the wrist
//! sensor sees are the force loop's).
enum class OnContact {
  Ignore,  //!< carry on (the observer only reports)
  Stop,  //!< brake to rest within the joint limits and hold (a joint the contact drives yields first); resume when the
         //!< contact is gone
  Reflex,     //!< move back along the estimated external torque for reflex_time, brake, hold, resume
  Compliant,  //!< joint-space admittance on the estimated torque (the arm gives way), then carry on
};
[[nodiscard]] const char* to_string(OnContact c) noexcept;
//! "ignore", "stop", "reflex", "compliant"; throws InvalidArgument naming `where` and the choices otherwise.
[[nodiscard]] OnContact on_contact_from_string(const std::string& name, const std::string& where);

//! Where the motion carries on from once a reaction is over (the contact gone, the arm at rest).
enum class ResumeFrom {
  //! Here for a model that converges from every start (MotionModel::guaranteed_rate() > 0), else Return.
  Auto,
  Here,  //!< the DS restarts from where the reaction left the arm
  //! the arm first goes back to where it was when the contact was detected (on the DS's path), then the DS
  //! carries on from there: a model that converges only near its demonstrations (the paper's ds1, ds2) may not
  //! reach the goal from the displaced state
  Return,
  //! the motion does not carry on: the arm holds where the reaction left it and the reproduction ends
  //! stalled (a cell that wants a person to restart it)
  Never,
};
[[nodiscard]] const char* to_string(ResumeFrom r) noexcept;
//! "auto", "here", "return", "never"; throws InvalidArgument naming `where` and the choices otherwise.
[[nodiscard]] ResumeFrom resume_from_string(const std::string& name, const std::string& where);

struct ContactParams {
  bool observer = true;  //!< run the momentum observer (needs the joint velocities and torques: step(q, qd, tau, F))
  OnContact on_contact = OnContact::Compliant;
  ObserverParams estimator{};
  Eigen::VectorXd max_acceleration;  //!< rad/s^2 per joint during a reaction (empty: 30 for every joint)
  double reflex_speed = 0.3;         //!< rad/s: joint speed of the reflex (the largest joint, along r)
  double reflex_time = 0.15;         //!< s
  //! N m s/rad: the compliant reaction moves each joint along its external torque r_j at (|r_j| - the
  //! observer's threshold_off_j) / D, until the torques fall below the observer's release thresholds
  double compliance_damping = 10;
  double resume_after = 0.5;  //!< s without contact (and at rest) before the motion carries on
  ResumeFrom resume = ResumeFrom::Auto;
  double return_speed = 0.05;         //!< m/s: the tool's top speed going back (ResumeFrom::Return)
  double return_acceleration = 0.25;  //!< m/s^2: and its acceleration
  double return_tolerance = 2e-4;     //!< m: back when the tool is this close to the point
  //! s: a contact this soon after the return goes back to the same point (an obstacle still there would
  //! otherwise walk the arm off the path a little at each touch)
  double return_memory = 1.0;
  //! s: a detection waits this long for the wrist sensor; a contact it sees is the tool's, the force loop's
  double confirm_time = 0.003;
  //! Repeated contacts: when this many reactions have begun within repeat_window s (a body that stays where
  //! the motion goes: each resume runs into it again), the next resume also waits repeat_backoff s more
  //! without contact, so that the arm waits for the body to leave instead of bumping into it. 0: never.
  int repeat_limit = 3;
  double repeat_window = 5.0;
  double repeat_backoff = 3.0;
};

struct ControllerParams {
  DiffIkParams ik{};
  //! Every link kept clear of the reproduction's obstacles (when its options avoid them: modulation on).
  bool avoid_links = true;
  LinkAvoidanceParams links{};
  AdmittanceParams admittance{};
  bool force_loop = true;
  ContactParams contact{};
};

//! What happened in one step.
struct ControlStep {
  Status status = Status::Running;  //!< the reproduction's
  DiffIkEvents events{};
  bool force_active = false;   //!< the external force exceeded the threshold
  bool contact = false;        //!< the observer detects a contact
  bool reacting = false;       //!< a contact reaction drives the joints (not the reproduction)
  bool returning = false;      //!< the arm goes back to where the contact was detected (ResumeFrom::Return)
  bool accel_clamped = false;  //!< the reaction's joint acceleration was held at its limit
};

class ArmController {
 public:
  //! `model` must outlive the controller (the generator keeps a reference). `options` are the
  //! reproduction's in task units; its dt is the control period. `tool_orientation`: the locked orientation
  //! of the tip in the base frame. Throws InvalidArgument on sizes (a 3-D model is needed).
  ArmController(const Arm& arm, const MotionModel& model, const ReproductionOptions& options, const TaskFrame& frame,
                const ControllerParams& params, const Eigen::Ref<const Eigen::VectorXd>& preferred_posture,
                const Eigen::Matrix3d& tool_orientation);

  //! Starts from the measured joints q (the reproduction starts where the tip is).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q);
  //! The goal (task frame, 3 entries) from the next step on; the motion carries on toward it.
  void set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal_task);
  //! The obstacles (task frame) where they are now: the generator's (the tool avoids them and reports its
  //! clearance), and, with avoid_links and the options avoiding, every link's (DiffIk::set_obstacles), from the
  //! next step on. Allocates.
  void set_obstacles(std::vector<Obstacle> obstacles);
  //! Each link's clearance at the last step, m (link j: the one joint j moves).
  [[nodiscard]] const std::array<LinkClearance, kMaxJoints>& link_clearances() const noexcept {
    return ik_.link_clearances();
  }

  //! Starts from the measured joints q and velocities qd (the observer's p(0)).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd);

  //! One period: measured joints q, measured external force at the wrist F (N, base frame). Updates the
  //! joint references. No observer, no contact reaction. Allocates nothing, throws nothing.
  ControlStep step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Vector3d& F) noexcept;
  //! The same with the joint-torque observer: measured velocities qd and the motor torques tau applied over
  //! the last period; a contact it detects is met as params.contact.on_contact says. Allocates nothing,
  //! throws nothing.
  ControlStep step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                   const Eigen::Ref<const Eigen::VectorXd>& tau, const Eigen::Vector3d& F) noexcept;
  //! The observer (null when params.contact.observer is off).
  [[nodiscard]] const MomentumObserver* observer() const noexcept { return observer_ ? &*observer_ : nullptr; }

  [[nodiscard]] const Eigen::VectorXd& q_ref() const noexcept { return q_ref_; }
  [[nodiscard]] const Eigen::VectorXd& qdot_ref() const noexcept { return qdot_ref_; }
  [[nodiscard]] const Eigen::Vector3d& reference() const noexcept { return x_ref_; }  //!< base frame, m (incl. x_c)
  [[nodiscard]] const Eigen::Vector3d& measured() const noexcept { return x_meas_; }  //!< base frame, m
  [[nodiscard]] const Admittance& admittance() const noexcept { return admittance_; }
  [[nodiscard]] const MotionGenerator& generator() const noexcept { return gen_; }
  //! The generator's output of the last step (reference, status, clearance to the obstacles).
  [[nodiscard]] const GeneratorOutput& generator_output() const noexcept { return out_; }
  [[nodiscard]] const TaskFrame& frame() const noexcept { return frame_; }
  [[nodiscard]] double dt() const noexcept { return dt_; }
  //! Whether a reaction ends by going back to where the contact was detected (ResumeFrom resolved).
  [[nodiscard]] bool returns_after_contact() const noexcept { return return_to_path_; }
  //! Whether a reaction ends the motion (ResumeFrom::Never).
  [[nodiscard]] bool stops_after_contact() const noexcept { return params_.contact.resume == ResumeFrom::Never; }

 private:
  MotionGenerator gen_;
  DiffIk ik_;
  Admittance admittance_;
  TaskFrame frame_;
  ControllerParams params_;
  Eigen::Matrix3d R_tool_;
  double dt_;
  Eigen::VectorXd q_ref_, qdot_ref_;
  Eigen::Vector3d x_ref_ = Eigen::Vector3d::Zero(), x_meas_ = Eigen::Vector3d::Zero();
  GeneratorInput in_;  // this cycle's measured position (less the force loop's correction), goal, obstacles
  GeneratorOutput out_;
  std::optional<MomentumObserver> observer_;
  JointVector max_acc_;
  bool reacting_ = false;
  double react_t_ = 0, quiet_t_ = 0, pending_t_ = -1;
  double clock_ = 0;                         // s of observed steps since reset
  std::array<double, 8> reaction_starts_{};  // the latest reactions' start times (ring)
  int reaction_count_ = 0;
  double resume_wait_ = 0;  // s without contact this reaction needs before the resume
  bool tool_contact_ = false;
  // ResumeFrom::Return: the point (base frame) where the first reaction of an episode began, and the
  // reference going back to it.
  bool return_to_path_ = false, returning_ = false, have_return_ = false;
  double since_return_ = -1;  // s since the last return ended (-1: none pending)
  Eigen::Vector3d x_return_ = Eigen::Vector3d::Zero(), p_ret_ = Eigen::Vector3d::Zero(),
                  v_ret_ = Eigen::Vector3d::Zero();
  JointVector reflex_dir_;
  JointVector qd_meas_;    // the measured joint speeds of this cycle (the reactions' yielding)
  bool links_on_ = false;  // the links avoid the obstacles (avoid_links, and the options avoid)
  void set_link_obstacles(const std::vector<Obstacle>& task_obstacles);
  ControlStep react(const Eigen::Ref<const Eigen::VectorXd>& q, ControlStep out) noexcept;
  ControlStep go_back(const Eigen::Ref<const Eigen::VectorXd>& q, ControlStep out) noexcept;
};

}  // namespace lspbd::robot
