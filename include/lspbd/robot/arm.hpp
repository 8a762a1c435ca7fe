#pragma once
// The manipulator's kinematics (paper section 2, Fig. 1: a 7-DOF arm): a KDL chain built from a URDF by
// our own small converter (urdfdom parses; kdl_parser is not used, it pulls in ROS 1), with forward
// kinematics, the Jacobian and inverse kinematics. Lengths in metres, angles in radians.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace lspbd::robot {

//! Limit: the most movable joints a chain may have (the real-time paths keep their matrices on the stack).
inline constexpr int kMaxJoints = 16;
//! Limit: a URDF's XML nests elements at most this deep (checked without recursion, before it is parsed).
inline constexpr int kMaxUrdfDepth = 64;
//! Limit: a URDF holds at most this many joints (and links + 1), checked before urdfdom builds its tree.
inline constexpr int kMaxUrdfJoints = 1000;
//! Limit: every URDF origin's xyz (m) and rpy (rad), and every axis component, lie within +-this.
inline constexpr double kMaxUrdfMagnitude = 1000;
//! Limit: a URDF link's mass (kg) and inertia entries (kg m^2) lie within +-this.
inline constexpr double kMaxUrdfInertial = 1e9;
//! Limit: joint limits (<limit lower upper velocity effort>) lie within +-this (rad, m, rad/s, N m).
inline constexpr double kMaxUrdfJointLimit = 1e4;
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxJoints>;  //!< rows v (3), then omega (3)
using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints>;  //!< linear velocity of a point

//! Per joint, from the URDF's <limit>.
struct JointLimits {
  std::vector<std::string> names;
  Eigen::VectorXd lower, upper;  //!< rad
  Eigen::VectorXd velocity;      //!< rad/s
  Eigen::VectorXd effort;        //!< N m
};

//! How inverse kinematics searches.
struct IkOptions {
  double position_tolerance = 1e-7;     //!< m
  double orientation_tolerance = 1e-7;  //!< rad
  int max_iterations = 500;             //!< per start
  int restarts = 50;                    //!< random seeds tried after the given one (seeded, within limits)
  unsigned seed = 1;
};

struct IkResult {
  bool ok = false;               //!< within the tolerances and the joint limits
  Eigen::VectorXd q;             //!< the best configuration found
  double position_error = 0;     //!< m
  double orientation_error = 0;  //!< rad
  int starts = 0;                //!< seeds tried
};

class Arm {
 public:
  //! Reads a URDF and builds the chain from `base_link` to `tip_link` (empty base: the root link). Every
  //! joint on the way must be revolute, prismatic or fixed (revolute and prismatic ones need <limit>).
  //! Throws InputError naming the file and the problem.
  [[nodiscard]] static Arm from_urdf(const std::filesystem::path& urdf, const std::string& tip_link,
                                     const std::string& base_link = "");
  //! The same from URDF text; `where` names it in messages.
  [[nodiscard]] static Arm from_urdf_string(const std::string& xml, const std::string& tip_link,
                                            const std::string& base_link, const std::string& where);

  Arm(const Arm& other);
  Arm& operator=(const Arm& other);
  Arm(Arm&&) noexcept;
  Arm& operator=(Arm&&) noexcept;
  ~Arm();

  [[nodiscard]] int dof() const noexcept;
  [[nodiscard]] const JointLimits& limits() const noexcept { return limits_; }
  [[nodiscard]] const std::string& base_link() const noexcept { return base_; }
  [[nodiscard]] const std::string& tip_link() const noexcept { return tip_; }

  //! Pose of the tip in the base frame. The real-time overloads allocate nothing and throw nothing; they
  //! use scratch space inside the Arm, so one Arm serves one thread at a time (copy it for another).
  void forward(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Isometry3d& tip) const noexcept;
  [[nodiscard]] Eigen::Isometry3d forward(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  //! Geometric Jacobian of the tip (linear velocity of the tip origin, then angular velocity), base frame.
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& J) const noexcept;
  //! Rigid-body dynamics from the URDF's inertials (KDL ChainDynParam, gravity 9.81 m/s^2 along -z of the
  //! base): the joint-space inertia M(q), the Coriolis and centrifugal torques C(q, qd) qd and the gravity
  //! torques g(q), so that M qdd + C qd + g = tau. Allocates nothing, throws nothing (same scratch rule).
  void dynamics(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                JointMatrix& M, JointVector& c, JointVector& g) const noexcept;
  //! The same with h = C(q, qd) qd + g(q) from one recursive Newton-Euler pass (the observer's, cheaper).
  void dynamics(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                JointMatrix& M, JointVector& h) const noexcept;
  //! Linear Jacobian of the point p (base frame, m) taken as fixed to the link that joint `joint` (0-based)
  //! moves: the columns of the joints after it are zero. Allocates nothing, throws nothing.
  void point_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, int joint, const Eigen::Vector3d& p,
                      PointJacobian& J) const noexcept;
  //! Origins of the joints (column j: joint j) and, last, the tip, base frame (m). Allocates nothing.
  void joint_origins(const Eigen::Ref<const Eigen::VectorXd>& q,
                     Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints + 1>& origins) const noexcept;
  //! The link that joint j moves (the URDF child link of the joint).
  [[nodiscard]] const std::string& joint_link(int j) const noexcept { return joint_links_[static_cast<size_t>(j)]; }

  //! Poses of every segment's tip (one per KDL segment, fixed joints included) with their link names.
  [[nodiscard]] std::vector<std::pair<std::string, Eigen::Isometry3d>> link_poses(
      const Eigen::Ref<const Eigen::VectorXd>& q) const;

  //! Inverse kinematics for the full pose: Levenberg-Marquardt (KDL) from `seed`, then from seeded random
  //! configurations within the limits until one lands within the tolerances and the limits.
  [[nodiscard]] IkResult inverse(const Eigen::Isometry3d& target, const Eigen::Ref<const Eigen::VectorXd>& seed,
                                 const IkOptions& options = {}) const;

  //! Yoshikawa's manipulability sqrt(det(J J^T)) at q.
  [[nodiscard]] double manipulability(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  //! True when lower <= q <= upper everywhere (tolerance in rad).
  [[nodiscard]] bool within_limits(const Eigen::Ref<const Eigen::VectorXd>& q, double tolerance = 0) const noexcept;

 private:
  Arm();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  JointLimits limits_;
  std::vector<std::string> joint_links_;
  std::string base_, tip_;
};

//! Orientation error log(R_target R^T) as a rotation vector (rad, base frame).
[[nodiscard]] Eigen::Vector3d orientation_error(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) noexcept;

}  // namespace lspbd::robot
