#pragma once
// Differential inverse kinematics for the position control loop: damped least squares on the full 6-D
// task (position from the reproduction, orientation locked as in the paper), null-space motion toward a
// preferred posture and away from the joint limits, and hard clamps: joint references never leave the
// limits (minus a margin) and joint speeds never exceed theirs.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "lspbd/core/geometry.hpp"
#include "lspbd/robot/arm.hpp"

namespace lspbd::robot {

struct DiffIkParams {
  double position_gain = 20;           //!< 1/s: Cartesian position error to velocity
  double orientation_gain = 20;        //!< 1/s: orientation error (rad) to angular velocity
  double damping = 0.05;               //!< largest DLS damping lambda (m)
  double manipulability_floor = 0.02;  //!< below this manipulability the damping grows to `damping`
  double posture_gain = 1.0;           //!< 1/s: null-space pull toward the preferred posture
  double limit_gain = 2.0;             //!< 1/s: null-space push from the joint limits (cubic in the range)
  double limit_margin = 0.035;         //!< rad (2 deg): references stay this far inside the limits
  double speed_share = 0.95;           //!< joint speeds stay below this share of their limits
  double max_lag = 0.1;                //!< rad: the reference never leads the measured joints by more
};

//! Whole-arm obstacle avoidance (set_obstacles): every link is a capsule of `radius` around the segment from its
//! joint's origin to the next one's (the last one to the tool tip). Where a link's clearance d (signed distance
//! of the segment's closest point to an obstacle, less the radius) is below `influence`, the null space of the
//! tip task moves it away at gain (influence - d) (Maciejewski & Klein 1985: the tip keeps its path); and the
//! tip task itself is slowed, down to a stop, so that no link approaches faster than
//! approach_speed (d - margin) / (influence - margin) (Faverjon & Tournassoud 1987's velocity damper): a link at
//! `margin` no longer approaches at all. Lengths in m.
struct LinkAvoidanceParams {
  double radius = 0.075;         //!< m: the links' capsule radius (the iiwa's links are about 0.09-0.15 m across)
  std::vector<double> radii;     //!< m: each link's own radius (dof() entries; empty: `radius` for all)
  double margin = 0.02;          //!< m: the clearance a link keeps
  double influence = 0.10;       //!< m: the clearance below which the avoidance acts
  double gain = 2.0;             //!< rad/s: the null-space escape's joint speed at the margin (0 at the influence)
  double approach_speed = 0.25;  //!< m/s: the fastest approach allowed at the edge of the influence
};

//! One link's clearance this step.
struct LinkClearance {
  double clearance = 0;  //!< m (+inf: no obstacle)
  int obstacle = -1;     //!< the nearest obstacle (-1: none)
};

//! What one step had to do to stay within the limits.
struct DiffIkEvents {
  bool speed_clamped = false;  //!< the joint velocity was scaled down to the speed limits
  bool limit_clamped = false;  //!< a joint reference was held at its limit (minus the margin)
  unsigned limit_joints = 0;   //!< bit j set: joint j was held
  //! The tip task was slowed (task_scale < 1) so that no link approaches an obstacle too fast; 0 is a stop.
  bool link_slowed = false;
  double task_scale = 1;
};

class DiffIk {
 public:
  //! Throws InvalidArgument on bad parameters or a posture of the wrong size / outside the limits.
  DiffIk(const Arm& arm, const DiffIkParams& params, const Eigen::Ref<const Eigen::VectorXd>& preferred_posture);

  //! One step of dt: the tip error is measured at the joints q_meas (the arm as it is), and the joint
  //! reference q_ref (in/out) moves so the tip follows x_ref (base frame, m) with feed-forward velocity
  //! v_ref (m/s) and orientation R_ref; qdot gets the joint velocity used. q_ref is kept within max_lag of
  //! q_meas (anti-windup: a blocked arm is not wound up). Offline, pass q_ref as q_meas too.
  //! Allocates nothing, throws nothing.
  DiffIkEvents step(const Eigen::Vector3d& x_ref, const Eigen::Vector3d& v_ref, const Eigen::Matrix3d& R_ref, double dt,
                    const Eigen::Ref<const Eigen::VectorXd>& q_meas, Eigen::Ref<Eigen::VectorXd> q_ref,
                    Eigen::Ref<Eigen::VectorXd> qdot) noexcept {
    (void)measure(q_meas);
    return step_measured(x_ref, v_ref, R_ref, dt, q_meas, q_ref, qdot);
  }

  //! The two halves of step(), for a caller that needs the measured tip before it has the reference (the
  //! controller feeds it to the reproduction): measure() computes the tip pose and the Jacobian at q_meas,
  //! step_measured() uses them (q_meas must be the same joints). Allocate nothing, throw nothing.
  const Eigen::Isometry3d& measure(const Eigen::Ref<const Eigen::VectorXd>& q_meas) noexcept;
  DiffIkEvents step_measured(const Eigen::Vector3d& x_ref, const Eigen::Vector3d& v_ref, const Eigen::Matrix3d& R_ref,
                             double dt, const Eigen::Ref<const Eigen::VectorXd>& q_meas,
                             Eigen::Ref<Eigen::VectorXd> q_ref, Eigen::Ref<Eigen::VectorXd> qdot) noexcept;

  //! The obstacles (base frame, m) every link keeps clear of from the next step on (empty: none). Allocates.
  void set_obstacles(std::vector<Obstacle> obstacles, const LinkAvoidanceParams& params);
  [[nodiscard]] const std::vector<Obstacle>& obstacles() const noexcept { return obstacles_; }
  //! Each link's clearance at q (what the next step would start from). Allocates nothing, throws nothing.
  const std::array<LinkClearance, kMaxJoints>& measure_link_clearances(
      const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
    measure_links(q);
    return clear_;
  }
  //! Each link's clearance at the joints of the last step (dof() entries; link j is the one joint j moves).
  [[nodiscard]] const std::array<LinkClearance, kMaxJoints>& link_clearances() const noexcept { return clear_; }

  [[nodiscard]] const Arm& arm() const noexcept { return arm_; }
  [[nodiscard]] const DiffIkParams& params() const noexcept { return params_; }
  //! The tip's Jacobian at the joints of the last measure() (rows v, then omega).
  [[nodiscard]] const Jacobian& jacobian() const noexcept { return J_; }

 private:
  Arm arm_;  // own copy: its scratch space is this controller's
  DiffIkParams params_;
  LinkAvoidanceParams links_;
  JointVector preferred_;
  Jacobian J_;
  Eigen::Isometry3d tip_;
  std::vector<Obstacle> obstacles_;
  std::array<LinkClearance, kMaxJoints> clear_{};
  // The links near an obstacle this step: the closest point's row of d(distance)/dq, and its clearance.
  struct Near {
    JointVector grad;
    double d = 0;
  };
  std::array<Near, kMaxJoints> near_{};
  int near_count_ = 0;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints + 1> origins_;
  PointJacobian Jp_;
  JointVector escape_;  // the null-space escape's direction last step (empty: none yet)
  using NullSpace = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;
  void measure_links(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  void add_link_escape(const NullSpace& N, JointVector& v0) noexcept;
  [[nodiscard]] double allowed_approach(double d) const noexcept;
  JointVector damp_link_approach(const JointVector& v_task, const JointVector& v_null, DiffIkEvents& ev) const noexcept;
};

}  // namespace lspbd::robot
