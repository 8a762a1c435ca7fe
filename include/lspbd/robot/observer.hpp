#pragma once
// Whole-arm contact sensing from the joints (no skin, no extra sensor): the generalized-momentum observer
// of De Luca et al. (2003, 2006; survey: Haddadin, De Luca & Albu-Schaeffer 2017, "Robot collisions").
// With the momentum p = M(q) qd,
//   r(t) = K_O ( p(t) - p(0) - int_0^t (tau_m - D qd - g + C^T qd + r) ds ),
// whose dynamics are r_dot = K_O (tau_ext - r): a first-order filter of the external joint torque with time
// constant 1/K_O, needing no joint accelerations. Detection: per-joint thresholds with hysteresis; isolation:
// the last joint whose residual is significant names the link in contact; identification: the force at an
// assumed contact point on that link, F = argmin |J_p^T F - r| (Haddadin et al. 2017, section 5).
#include <Eigen/Core>
#include <string>

#include "lspbd/robot/arm.hpp"

namespace lspbd::robot {

struct ObserverParams {
  double gain = 100;  //!< K_O, 1/s: the residual follows the external torque with time constant 1/K_O (10 ms)
  //! Per joint (empty: zero): rotor inertia added to M's diagonal (kg m^2) and viscous friction (N m s/rad),
  //! the identified drive parameters the URDF does not carry.
  Eigen::VectorXd armature, viscous;
  //! Per joint (empty: the defaults below for 7 joints, else 5 N m): a contact is detected when any |r_j|
  //! rises above on_j and ends when every |r_j| is back below off_j (hysteresis: no chattering at the edge).
  Eigen::VectorXd threshold_on, threshold_off;
};

//! Default thresholds for the iiwa14 model, N m: about 3 x the largest residual of undisturbed runs with the
//! sensor noise on (docs/arm.md, "Contact safety"), and half of that to release.
[[nodiscard]] Eigen::VectorXd default_threshold_on(int dof);

//! The link a contact is on, as the joints that move it (-1: none). The torques name the last joint that feels
//! the force (contact_joint()); the link after it is also possible when it is a roll link (its segment along
//! its own joint's axis, as the iiwa's links 3, 5, 7): a normal force on its side meets that axis and gives
//! its joint no torque. Of the two, the one whose segment carries a force normal to it (a capsule's contact
//! normal) that explains r; `alternative` is the other when the torques cannot tell them apart.
struct TouchedLink {
  int joint = -1;
  int alternative = -1;
};

class MomentumObserver {
 public:
  //! Throws InvalidArgument on a gain not in (0, 1/dt) or vectors of the wrong size / negative entries.
  MomentumObserver(const Arm& arm, const ObserverParams& params, double dt);

  //! Restarts at the measured joints (p(0) = M(q) qd; r = 0).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;
  //! One period: the measured joints now and the motor torques applied over the last period (N m).
  //! Updates r, the detection state and, while in contact, the isolation. Allocates nothing, throws nothing.
  void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
              const Eigen::Ref<const Eigen::VectorXd>& tau) noexcept;

  [[nodiscard]] const JointVector& residual() const noexcept { return r_; }  //!< r, estimated external torque, N m
  [[nodiscard]] bool in_contact() const noexcept { return contact_; }
  //! The joint that isolates the contact (the last significant one; -1 without contact): the link it moves.
  [[nodiscard]] int contact_joint() const noexcept { return joint_; }
  //! The link most likely touched (see TouchedLink). Allocates nothing.
  [[nodiscard]] TouchedLink touched(const Eigen::Ref<const Eigen::VectorXd>& q) const noexcept;
  //! The estimated contact force (N, base frame) at the assumed point: the middle of the isolated link (the
  //! segment from its joint to the next joint, or the tool tip for the last).
  [[nodiscard]] Eigen::Vector3d contact_force(const Eigen::Ref<const Eigen::VectorXd>& q) const noexcept;
  //! The same with the linear Jacobian of the assumed contact point (3 x dof). Allocates nothing.
  [[nodiscard]] Eigen::Vector3d contact_force(const Eigen::Ref<const Eigen::VectorXd>& q,
                                              PointJacobian& J) const noexcept;
  [[nodiscard]] const ObserverParams& params() const noexcept { return p_; }
  [[nodiscard]] const JointVector& threshold_on() const noexcept { return on_; }
  [[nodiscard]] const JointVector& threshold_off() const noexcept { return off_; }
  [[nodiscard]] const Arm& arm() const noexcept { return arm_; }

 private:
  Arm arm_;  // own copy: its scratch space is the observer's
  ObserverParams p_;
  double dt_;
  JointVector on_, off_, armature_, viscous_;
  JointMatrix M_, M_prev_;
  JointVector h_, p0_, integral_, r_, drive_prev_;  // h = C qd + g; drive_prev_: -h of the last period
  bool started_ = false, contact_ = false;
  int joint_ = -1;
};

}  // namespace lspbd::robot
